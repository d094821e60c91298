#!/bin/sh
# Scene errors a user can act on (issue 19 item 2): `--strict` turns an unknown
# scene key into an error for run and check (one `error:` line with the file
# and the JSON path, exit 1) where without it the key is a warning and the
# command runs (exit 0, stdout bitwise as with the key removed); "hold": true
# from the command line: the held crank's q0 / u0 in the first CSV row (a
# four-bar, Bricard's 6R), the refusal of two holds the loop cannot join.
#   test_strict.sh KANESIM SCENE_DIR WORKDIR CASE
set -u
cli=$1; scenes=$2; work=$3; case=$4
mkdir -p "$work" && cd "$work" || exit 2
rm -f ./*.csv ./*.txt ./*.json
fail() { echo "FAIL: $*" >&2; exit 1; }

# Run the CLI with the arguments; stdout in out.txt, stderr in err.txt, status in $rc.
k() { "$cli" "$@" > out.txt 2> err.txt; rc=$?; }

# The last k exited 1 with nothing on stdout and exactly one stderr line equal to $1.
one_error() { # $1 = the line   $2 = what ran
  [ "$rc" = 1 ] || fail "$2: exit status $rc, not 1 ($(cat err.txt))"
  [ -s out.txt ] && fail "$2: printed on stdout: $(head -2 out.txt)"
  [ "$(wc -l < err.txt)" = 1 ] || fail "$2: not one line on stderr: $(cat err.txt)"
  [ "$(cat err.txt)" = "$1" ] || fail "$2: the line is '$(cat err.txt)', not '$1'"
}

# four_bar.json with the crank's end '"u0": 0}' replaced by $1, into $2.
crank() { sed "s/\"q0\": 1.0471975511965976, \"u0\": 0}/$1/" "$scenes/four_bar.json" > "$2"; }

case $case in
strict)
  crank '"q0": 1.0471975511965976, "u0": 0, "hold_": true}' typo.json
  grep -q hold_ typo.json || fail "the typo was not written"
  cp "$scenes/four_bar.json" clean.json
  want='error: typo.json:11:134: joints[0].hold_: unknown key (did you mean '"'hold'"'?)'
  for cmd in check run; do
    extra=; [ $cmd = run ] && extra="--t-end 0.02 -o -"
    k $cmd typo.json $extra
    [ "$rc" = 0 ] || fail "$cmd without --strict: exit $rc ($(cat err.txt))"
    grep -qx "warning: typo.json: joints\[0\].hold_: unknown key, ignored (did you mean 'hold'?)" err.txt ||
      fail "$cmd without --strict: no warning ($(cat err.txt))"
    mv out.txt typo_out.txt
    k $cmd clean.json $extra
    cmp -s out.txt typo_out.txt || fail "$cmd: the unknown key changed stdout"
    k $cmd typo.json --strict $extra
    one_error "$want" "$cmd --strict"
    k $cmd --strict typo.json $extra
    one_error "$want" "$cmd --strict before the scene"
    k $cmd --strict clean.json $extra
    [ "$rc" = 0 ] || fail "$cmd --strict on a clean scene: exit $rc ($(cat err.txt))"
    [ -s err.txt ] && fail "$cmd --strict on a clean scene: stderr $(cat err.txt)"
    cmp -s out.txt typo_out.txt || fail "$cmd --strict: stdout of a clean scene differs"
  done
  # generated scenes have only known keys; standard input is loaded strictly like a file
  k check --strict gen:chain:n=3
  [ "$rc" = 0 ] || fail "check --strict gen:chain:n=3: exit $rc ($(cat err.txt))"
  k check --strict - < clean.json
  [ "$rc" = 0 ] && ! [ -s err.txt ] || fail "check --strict - on a clean scene: exit $rc ($(cat err.txt))"
  k check --strict - < typo.json
  [ "$rc" != 0 ] && [ "$(wc -l < err.txt)" = 1 ] && grep -qx "error: <stdin>:11:134: joints\[0\].hold_: unknown key (did you mean 'hold'?)" err.txt \
    || fail "check --strict - on a misspelt key: exit $rc ($(cat err.txt))"
  k check --strict=1 clean.json
  one_error "error: check: option '--strict' takes no value" "check --strict=1"
  ;;
hold)
  crank '"q0": 0.3, "u0": 0.5, "hold": true}' held.json
  crank '"q0": 0.3, "u0": 0.5}' free.json
  k run held.json --t-end 0.01 -o held.csv
  [ "$rc" = 0 ] || fail "run held.json: exit $rc ($(cat err.txt))"
  row=$(sed -n 2p held.csv | cut -d, -f1-3)
  echo "$row" | awk -F, '{ d = $2 - 0.3; e = $3 - 0.5; exit !($1 == 0 && d < 1e-14 && d > -1e-14 && e < 1e-14 && e > -1e-14) }' ||
    fail "held crank: first row t,q,u = $row, not 0,0.3,0.5 (to 1e-14)"
  k run free.json --t-end 0.01 -o free.csv
  [ "$rc" = 0 ] || fail "run free.json: exit $rc ($(cat err.txt))"
  grep -q "largest q change .* rad at joint 'crank_pin' (crank_pin.q)" err.txt || fail "free crank: no adjustment at crank_pin ($(cat err.txt))"
  q=$(sed -n 2p free.csv | cut -d, -f2)
  awk -v q="$q" 'BEGIN { d = q - 0.3; exit !(d > 0.1 || d < -0.1) }' || fail "free crank: q $q, not moved"
  # Bricard's 6R is mobile only where its loop closes (six rows of full rank off it): pin1 held
  # 0.05 rad off the closed q0 = 0 is assembled by closing the loop first, then moving back along it
  sed '0,/"q0": 0, "u0": 0}/s//"q0": 0.05, "u0": 0.1, "hold": true}/' "$scenes/iftomm_bricard.json" > bricard.json
  grep -q '"hold": true' bricard.json || fail "bricard.json: the hold was not written"
  k run bricard.json --t-end 0.001 -o bricard.csv
  [ "$rc" = 0 ] || fail "run bricard.json: exit $rc ($(cat err.txt))"
  sed -n 2p bricard.csv | awk -F, '{ d = $2 - 0.05; e = $3 - 0.1; exit !(d < 1e-14 && d > -1e-14 && e < 1e-14 && e > -1e-14) }' ||
    fail "bricard: pin1 q, u = $(sed -n 2p bricard.csv | cut -d, -f2-3), not 0.05, 0.1"
  crank '"q0": 0.3, "u0": 0, "hold": true}' both0.json
  sed 's/"q0": 1.4530116432395255, "u0": 0}/"q0": 1.4530116432395255, "u0": 0, "hold": true}/' both0.json > both.json
  k check both.json
  one_error "error: both.json: joints[2].hold (rocker_pin): cannot assemble with this joint held: the loop closures and the other held joints already fix its coordinate, so its q0 / u0 cannot be kept" "check both.json"
  ;;
*) echo "unknown case $case" >&2; exit 2 ;;
esac
exit 0
