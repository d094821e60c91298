#!/bin/sh
# Scene errors a user can act on (issue 19 item 2, part): an unknown key close
# to a known one names it ('postion': did you mean 'position'?), a far one does
# not; a UTF-8 byte-order mark before the JSON is skipped (the scene loads as
# without it).
#   test_scene_hints.sh KANESIM TMPDIR
K=$1; T=$2
mkdir -p "$T"
fail=0
bad() { echo "FAIL: $*"; fail=1; }
scene='{"bodies": [{"name": "b", "mass": 1, "inertia": [1, 1, 1], "KEY": [0, 0, 0]}],
 "joints": [{"name": "j", "type": "revolute", "parent": "ground", "child": "b"}]}'
echo "$scene" | sed 's/KEY/postion/' > "$T/typo.json"
"$K" check "$T/typo.json" > /dev/null 2> "$T/typo.err" || bad "typo: check failed: $(cat "$T/typo.err")"
grep -qx "warning: $T/typo.json: bodies\[0\].postion: unknown key, ignored (did you mean 'position'?)" "$T/typo.err" ||
  bad "typo: '$(cat "$T/typo.err")'"
echo "$scene" | sed 's/KEY/colour/' > "$T/far.json"
"$K" check "$T/far.json" > /dev/null 2> "$T/far.err" || bad "far: check failed"
grep -qx "warning: $T/far.json: bodies\[0\].colour: unknown key, ignored" "$T/far.err" || bad "far: '$(cat "$T/far.err")'"
echo "$scene" | sed 's/, "KEY": \[0, 0, 0\]//' > "$T/plain.json"
printf '\357\273\277' > "$T/bom.json"
cat "$T/plain.json" >> "$T/bom.json"
"$K" check "$T/plain.json" > "$T/plain.out" 2>&1
"$K" check "$T/bom.json" > "$T/bom.out" 2>&1 || bad "BOM: $(cat "$T/bom.out")"
cmp -s "$T/plain.out" "$T/bom.out" || bad "BOM: check prints '$(head -2 "$T/bom.out")' against '$(head -2 "$T/plain.out")'"
[ $fail = 0 ] && echo "scene_hints: ok"
exit $fail
