#!/bin/sh
# URDF and MJCF models on the command line (issue 18; FORMAT.md "URDF and MJCF models"):
#   test_xml_models.sh KANESIM MODEL_DIR WORKDIR CASE
# MODEL_DIR is tests/scenes (urdf/, mjcf/ below it).
set -u
cli=$1; models=$2; work=$3; case=$4
mkdir -p "$work" && cd "$work" || exit 2
fail() { echo "FAIL: $*" >&2; exit 1; }

# Max abs difference of every column of two CSVs with the same header and rows; fails above $3.
same_csv() { # $1 $2 = CSV files   $3 = tolerance   $4 = what
  [ "$(head -n 1 "$1")" = "$(head -n 1 "$2")" ] || fail "$4: the headers differ"
  [ "$(wc -l < "$1")" = "$(wc -l < "$2")" ] || fail "$4: the row counts differ"
  [ "$(wc -l < "$1")" -gt 100 ] || fail "$4: fewer than 101 rows over 1 s"
  awk -F, -v tol="$3" -v what="$4" '
    NR == FNR { if (FNR > 1) for (i = 1; i <= NF; i++) a[FNR, i] = $i; next }
    FNR > 1 { for (i = 1; i <= NF; i++) { d = $i - a[FNR, i]; if (d < 0) d = -d; if (d > max) { max = d; col = i; row = FNR } } }
    END { printf "%s: max abs difference %.3g (column %d, row %d)\n", what, max, col, row
          if (!(max <= tol)) exit 1 }' "$1" "$2" || fail "$4: differences above $3"
}

# `check MODEL` fails with one line `error: MODEL:LINE:COL: ...` at $2 (LINE:COL) containing $3.
bad_model() { # $1 = model   $2 = LINE:COL   $3 = text in the message
  "$cli" check "$1" > out.txt 2> err.txt && fail "$1: check accepted it"
  [ "$(wc -l < err.txt)" = 1 ] || fail "$1: not one line on stderr: $(cat err.txt)"
  grep -q "^error: $1:$2: [^ ]" err.txt || fail "$1: not 'error: $1:$2: ...': $(cat err.txt)"
  grep -qF "$3" err.txt || fail "$1: the message does not say '$3': $(cat err.txt)"
  [ ! -s out.txt ] || fail "$1: check printed a structure"
}

# The warnings of `check MODEL`: exactly one `warning: MODEL:LINE:COL: ...` line at each LINE:COL of $2.
warnings_at() { # $1 = model   $2 = the LINE:COL list, in the order printed
  "$cli" check "$1" > out.txt 2> err.txt || fail "$1: check failed: $(cat err.txt)"
  grep -v "^warning: $1:[0-9]*:[0-9]*: [^ ]" err.txt && fail "$1: a stderr line that is not a warning at a place"
  got=$(sed -n "s|^warning: $1:\([0-9]*:[0-9]*\): .*|\1|p" err.txt | tr '\n' ' ')
  [ "$got" = "$2 " ] || fail "$1: warnings at '$got', expected '$2 '"
}

case $case in
urdf_pendulum)
  # the URDF double pendulum and its hand-written JSON equivalent, every column over 1 s
  "$cli" run "$models/urdf/double_pendulum.urdf" --reactions -o urdf.csv 2> err.txt || fail "run urdf: $(cat err.txt)"
  "$cli" run "$models/urdf/double_pendulum.json" --reactions -o json.csv || fail "run json"
  same_csv urdf.csv json.csv 1e-12 "double pendulum, URDF against JSON"
  # it moves: the elbow starts at -0.3 rad, swings under gravity
  awk -F, 'NR == 2 { q0 = $5 } END { if (!($5 - q0 > 0.01 || q0 - $5 > 0.01)) exit 1 }' urdf.csv || fail "the elbow does not move"
  ;;
mjcf_fourbar)
  "$cli" run "$models/mjcf/four_bar.xml" --reactions -o mjcf.csv 2> err.txt || fail "run mjcf: $(cat err.txt)"
  "$cli" run "$models/mjcf/four_bar.json" --reactions -o json.csv || fail "run json"
  same_csv mjcf.csv json.csv 1e-12 "four-bar, MJCF against JSON"
  ;;
mjcf_closure)
  # the loop holds to 1e-10 at rtol 1e-9, atol 1e-11: the solver's own measure, and the rocker tip D
  # rebuilt from the three hinge angles of the CSV through the chain A-B-C-D against the anchor (3, 0, 1)
  # (R(t) turns (x, z) about y: (x cos t + z sin t, -x sin t + z cos t)); the connect carries a load
  "$cli" run "$models/mjcf/four_bar.xml" --rtol 1e-9 --atol 1e-11 --reactions --stats -o fb.csv 2> err.txt \
    || fail "run: $(cat err.txt)"
  v=$(sed -n 's/^stat.max_position_violation=//p' err.txt)
  awk -v v="$v" 'BEGIN { exit !(v != "" && v <= 1e-10) }' || fail "stat.max_position_violation=$v above 1e-10"
  echo "stat.max_position_violation=$v"
  awk -F, '
    function rx(t, x, z) { return x * cos(t) + z * sin(t) }
    function rz(t, x, z) { return -x * sin(t) + z * cos(t) }
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { t1 = $c["pinA.q"]; t2 = t1 + $c["pinB.q"]; t3 = t2 + $c["pinC.q"]
      x = rx(t1, 0, 1) + rx(t2, 3, 4) + rx(t3, 0, -4); z = rz(t1, 0, 1) + rz(t2, 3, 4) + rz(t3, 0, -4)
      e = sqrt((x - 3) ^ 2 + (z - 1) ^ 2); if (e > max) max = e
      f = sqrt($c["connect_0.Fx"] ^ 2 + $c["connect_0.Fy"] ^ 2 + $c["connect_0.Fz"] ^ 2); if (f > fmax) fmax = f
      if (NR == 2 || t3 > hi) hi = t3; if (NR == 2 || t3 < lo) lo = t3 }
    END { printf "rocker tip through the chain from the anchor: max %.3g m; connect_0 load |F| up to %.4g N; rocker turned %.3g rad\n", max, fmax, hi - lo
          if (!(max <= 1e-10) || !(fmax > 1) || !(hi - lo > 0.05)) exit 1 }' fb.csv \
    || fail "the loop does not close to 1e-10, the connect carries no load, or nothing moves"
  for col in Fx Fy Fz Mx My Mz; do head -n 1 fb.csv | tr , '\n' | grep -qx "connect_0.$col" || fail "no column connect_0.$col"; done
  ;;
convert)
  # convert writes a scene that runs bit for bit as the model, and converts to itself again
  for m in urdf/double_pendulum.urdf mjcf/four_bar.xml; do
    b=$(basename "$m")
    "$cli" convert "$models/$m" -o "$b.json" 2> err.txt || fail "convert $m: $(cat err.txt)"
    "$cli" run "$models/$m" --reactions -o "$b.model.csv" 2> /dev/null || fail "run $m"
    "$cli" run "$b.json" --reactions -o "$b.json.csv" 2> err.txt || fail "run $b.json: $(cat err.txt)"
    [ ! -s err.txt ] || fail "the converted $b.json warns: $(cat err.txt)"
    same_csv "$b.model.csv" "$b.json.csv" 0 "$m against its conversion"
    "$cli" convert "$b.json" -o "$b.again.json" || fail "convert $b.json"
    cmp "$b.json" "$b.again.json" || fail "$b.json converts to something else"
  done
  "$cli" convert "$models/urdf/double_pendulum.urdf" > stdout.json 2> /dev/null || fail "convert to stdout"
  cmp stdout.json double_pendulum.urdf.json || fail "convert to stdout differs from -o"
  "$cli" convert "$models/urdf/double_pendulum.urdf" -o no_such_dir/x.json 2> err.txt && fail "convert into a missing directory"
  grep -q '^error: no_such_dir/x.json: cannot open for writing: ' err.txt || fail "convert open error: $(cat err.txt)"
  ;;
urdf_bad)
  bad_model "$models/urdf/bad/unclosed_tag.urdf" 5:3 "malformed XML: mismatched tag"
  bad_model "$models/urdf/bad/bad_number.urdf" 5:7 "robot[r]/link[a]/inertial/mass: attribute value=\"1.5kg\": '1.5kg' is not a number"
  bad_model "$models/urdf/bad/unknown_joint_type.urdf" 6:3 "robot[r]/joint[j]: unknown joint type 'hinge'"
  bad_model "$models/urdf/bad/missing_parent_link.urdf" 7:5 "robot[r]/joint[j]/parent: unknown link 'base'"
  bad_model "$models/urdf/bad/cycle.urdf" 8:3 "the links form a cycle through joint 'ca'"
  bad_model "$models/urdf/bad/two_parents.urdf" 5:60 "link 'a' is already the child of joint 'j1' (line 4)"
  bad_model "$models/urdf/bad/no_body.urdf" 1:1 "robot[r]: a scene needs at least one body"
  ;;
mjcf_bad)
  bad_model "$models/mjcf/bad/unclosed_tag.xml" 5:5 "malformed XML: mismatched tag"
  bad_model "$models/mjcf/bad/bad_number.xml" 3:5 "mujoco/worldbody/body[a]: attribute pos=\"0 0 x\": 'x' is not a number"
  bad_model "$models/mjcf/bad/unknown_joint_type.xml" 4:7 "unknown joint type 'revolute' (known: hinge, slide, ball, free)"
  bad_model "$models/mjcf/bad/unknown_body.xml" 9:5 "mujoco/equality/connect: attribute body2: unknown body 'b'"
  bad_model "$models/mjcf/bad/mesh_inertia.xml" 5:7 "geom type 'mesh'"
  ;;
urdf_warnings)
  warnings_at "$models/urdf/warnings.urdf" "15:5 16:5 17:5 4:3 7:5 8:5 19:3 20:3 21:3"
  ;;
mjcf_warnings)
  warnings_at "$models/mjcf/warnings.xml" "17:30 3:3 4:3 5:12 6:3 6:48 8:5 10:7 11:7 12:7 15:3 16:3"
  ;;
*) fail "unknown case $case" ;;
esac
