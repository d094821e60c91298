#!/bin/sh
# Scene errors carry the line and column of the offending value (issue 19
# item 2; scene/json_locate.c): 'FILE:LINE:COL: JSON.PATH: what is wrong'. Each
# case writes a scene byte for byte and checks the one error line `check`
# prints, the line and column counted by hand in the text below (columns in
# characters, 1-based, as jansson counts a malformed file's):
#   child: joints[1].child on line 8, column 30 (a file, standard input, CRLF line ends);
#   bom: a UTF-8 byte-order mark is not a column: bodies[0].mass at 1:35;
#   unicode: a key written with \u escapes and a raw two-byte 'ä' before it: 1:79,
#     the path with the key decoded (--strict);
#   surrogate: a key of a \ud83d\ude00 pair and a tab escape, its value an object: 1:56;
#   missing: a missing required key: the object that lacks it, 2:3;
#   numbers: the range check after parsing (scene_check.c): bodies[0].mass at 2:22.
#   test_scene_errors.sh KANESIM_CLI WORKDIR
cli=$1
work=$2
mkdir -p "$work" && cd "$work" || exit 1
failed=0
fail() { echo "FAIL: $*"; failed=1; }
# one_error WANT ARGS...: check ARGS exits 1 with exactly the one line WANT on stderr
one_error() {
  want=$1
  shift
  "$cli" check "$@" > out.txt 2> err.txt < "${stdin:-/dev/null}"
  rc=$?
  [ "$rc" = 1 ] || fail "check $*: exit $rc, expected 1"
  [ "$(cat err.txt)" = "$want" ] || fail "check $*: stderr '$(cat err.txt)', expected '$want'"
  [ -s out.txt ] && fail "check $*: stdout '$(cat out.txt)'"
}

printf '{\n  "bodies": [\n    {"name": "a", "mass": 1, "inertia": [1, 1, 1]}\n  ],\n  "joints": [\n    {"name": "j1", "type": "revolute", "parent": "ground", "child": "a"},\n    {"name": "j2", "type": "revolute",\n     "parent": "a", "child": "zz"}\n  ]\n}\n' > child.json
one_error "error: child.json:8:30: joints[1].child: unknown body 'zz'" child.json
stdin=child.json
one_error "error: <stdin>:8:30: joints[1].child: unknown body 'zz'" -
stdin=
sed 's/$/\r/' child.json > crlf.json
one_error "error: crlf.json:8:30: joints[1].child: unknown body 'zz'" crlf.json

printf '\357\273\277{"bodies": [{"name": "a", "mass": -1}]}\n' > bom.json
one_error "error: bom.json:1:35: bodies[0].mass: must be positive, got -1" bom.json

printf '{"bodies": [{"name": "\303\244\\u00e9", "mass": 1, "inertia": [1, 1, 1], "m\\u00e4ss": 2}]}\n' > unicode.json
one_error "error: unicode.json:1:79: bodies[0].m$(printf '\303\244')ss: unknown key" --strict unicode.json

printf '{"bodies": [{"name": "a", "mass": 1, "\\ud83d\\ude00\\t": {"x": 1}, "inertia": [1, 1, 1]}]}\n' > surrogate.json
one_error "error: surrogate.json:1:56: bodies[0].$(printf '\360\237\230\200')\\t: unknown key" --strict surrogate.json

printf '{"bodies": [\n  {"name": "a"}\n]}\n' > missing.json
one_error "error: missing.json:2:3: bodies[0].mass: required field is missing" missing.json

printf '{"bodies": [{"name": "a",\n             "mass": 1e200, "inertia": [1, 1, 1]}]}\n' > numbers.json
one_error "error: numbers.json:2:22: bodies[0].mass: body 'a': mass 1e+200 exceeds 1e+150, the largest magnitude a scene may hold (the integrator's norms square it)" numbers.json

exit $failed
