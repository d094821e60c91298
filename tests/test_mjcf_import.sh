#!/bin/sh
# MJCF import beyond the four-bar (issue 18; FORMAT.md "MJCF"): default classes, several joints
# in one body, <include>. Each model is checked against one that writes the same scene out in
# full: `kanesim convert` of both must give the same file.
#   test_mjcf_import.sh KANESIM MODEL_DIR WORKDIR CASE      (MODEL_DIR: tests/scenes/mjcf)
set -u
cli=$1; models=$2; work=$3; case=$4
mkdir -p "$work" && cd "$work" || exit 2
fail() { echo "FAIL: $*" >&2; exit 1; }

# `convert` of $1 and $2 give the same scene file.
same_scene() { # $1 $2 = models
  "$cli" convert "$1" -o a.json 2> err_a.txt || fail "convert $1: $(cat err_a.txt)"
  "$cli" convert "$2" -o b.json 2> err_b.txt || fail "convert $2: $(cat err_b.txt)"
  cmp a.json b.json > /dev/null || fail "$1 and $2 give different scenes: $(diff a.json b.json | head -n 20)"
}

# `check MODEL` fails with one line `error: MODEL:LINE:COL: ...` at $2 (LINE:COL) containing $3.
bad_model() { # $1 = model   $2 = LINE:COL   $3 = text in the message
  "$cli" check "$1" > out.txt 2> err.txt && fail "$1: check accepted it"
  [ "$(wc -l < err.txt)" = 1 ] || fail "$1: not one line on stderr: $(cat err.txt)"
  grep -q "^error: $1:$2: [^ ]" err.txt || fail "$1: not 'error: $1:$2: ...': $(cat err.txt)"
  grep -qF "$3" err.txt || fail "$1: the message does not say '$3': $(cat err.txt)"
}

# The warnings of `check MODEL`: exactly one `warning: MODEL:LINE:COL: ...` line at each LINE:COL of $2.
warnings_at() { # $1 = model   $2 = the LINE:COL list, in the order printed
  "$cli" check "$1" > out.txt 2> err.txt || fail "$1: check failed: $(cat err.txt)"
  got=$(sed -n "s|^warning: $1:\([0-9]*:[0-9]*\): .*|\1|p" err.txt | tr '\n' ' ')
  [ "$got" = "$2 " ] || fail "$1: warnings at '$got', expected '$2 '"
}

case $case in
defaults)
  same_scene "$models/defaults.xml" "$models/defaults_flat.xml"
  # the class's unread attribute and element are warned about once, at the class, never at the elements
  warnings_at "$models/defaults.xml" "9:5 11:5"
  grep -q "9:5: mujoco/default/joint: unsupported attribute 'damping'" err.txt || fail "no damping warning: $(cat err.txt)"
  # the classes matter: the flat model without one of their values is another scene
  sed 's/ density="2000"//' "$models/defaults_flat.xml" > light.xml
  "$cli" convert light.xml -o c.json 2> /dev/null || fail "convert light.xml"
  if cmp a.json c.json > /dev/null; then fail "the density of class 'heavy' changes nothing"; fi
  ;;
defaults_bad)
  bad_model "$models/bad/unknown_class.xml" 5:7 "mujoco/worldbody/body[a]/joint: attribute class: unknown default class 'leg'"
  bad_model "$models/bad/unknown_childclass.xml" 3:5 "attribute childclass: unknown default class 'arm'"
  bad_model "$models/bad/default_no_class.xml" 3:5 "a nested <default> needs a class attribute"
  bad_model "$models/bad/default_twice.xml" 5:7 "default class 'arm' is defined twice (first at line 3)"
  ;;
multi_joint)
  # universal, cylindrical (hinge first: MuJoCo's qpos order differs from the scene's), planar
  # against the hand-written JSON scene, every column over 1 s to 1e-12
  "$cli" run "$models/multi_joint.xml" -o mjcf.csv 2> err.txt || fail "run multi_joint.xml: $(cat err.txt)"
  [ ! -s err.txt ] || fail "multi_joint.xml warns: $(cat err.txt)"
  "$cli" run "$models/multi_joint.json" -o json.csv || fail "run multi_joint.json"
  [ "$(head -n 1 mjcf.csv)" = "$(head -n 1 json.csv)" ] || fail "the headers differ"
  [ "$(wc -l < mjcf.csv)" = "$(wc -l < json.csv)" ] && [ "$(wc -l < json.csv)" -gt 100 ] || fail "row counts"
  awk -F, 'NR == FNR { for (i = 1; i <= NF; i++) a[FNR, i] = $i; next }
    FNR > 1 { for (i = 1; i <= NF; i++) { d = $i - a[FNR, i]; if (d < 0) d = -d; if (d > max) max = d } }
    END { printf "multi_joint, MJCF against JSON: max abs difference %.3g\n", max; exit !(max <= 1e-12) }' \
    mjcf.csv json.csv || fail "MJCF and JSON differ above 1e-12"
  # the start against MuJoCo's kinematics by hand: cyl's mass centre (0, 0.1, -0.4) turned 0.4 rad about
  # x through (0, 0, 0.1), slid 0.1 along x, from (2, 0, 2); pl's (0, 0, -0.3) turned 0.5 about -y
  # through (0.1, 0, 0), slid by (0.1, -0.2) along x and z, from (4, 0, 2)
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    NR == 2 { s = sin(0.4); k = cos(0.4)
      e1 = sqrt(($c["cyl.x"] - 2.1) ^ 2 + ($c["cyl.y"] - (0.1 * k + 0.5 * s)) ^ 2 + ($c["cyl.z"] - (2.1 + 0.1 * s - 0.5 * k)) ^ 2)
      s = sin(0.5); k = cos(0.5)
      e2 = sqrt(($c["pl.x"] - (4.2 - 0.1 * k + 0.3 * s)) ^ 2 + $c["pl.y"] ^ 2 + ($c["pl.z"] - (1.8 - 0.1 * s - 0.3 * k)) ^ 2)
      printf "start against the hand kinematics: cyl %.3g m, pl %.3g m\n", e1, e2; exit !(e1 <= 1e-14 && e2 <= 1e-14) }' \
    mjcf.csv || fail "the initial poses are not MuJoCo's"
  ;;
multi_joint_bad)
  bad_model "$models/bad/joints_hinge_ball.xml" 3:5 "body 'arm' has the joints hinge (line 4), ball (line 5): kanesim imports several joints in one body only as"
  bad_model "$models/bad/joints_not_perpendicular.xml" 3:5 "body 'arm' has the joints hinge (line 4), hinge (line 5)"
  ;;
include)
  # four_bar.xml split over three files (an include inside a body, one relative to an included file)
  same_scene "$models/four_bar.xml" "$models/include_four_bar.xml"
  # messages name the file an element came from
  "$cli" check "$models/include_four_bar.xml" > /dev/null 2> err.txt || fail "check: $(cat err.txt)"
  grep -q "^warning: $models/include/four_bar_rocker.xml:3:5: .*body\[rocker\]/joint\[pinC\]: unsupported attribute 'damping'" err.txt \
    || fail "the warning does not name the included file: $(cat err.txt)"
  ;;
include_bad)
  bad_model "$models/bad/include_missing.xml" 3:5 "cannot read included file '$models/bad/no_such_part.xml': No such file or directory"
  # a nested include found neither beside the main file (MuJoCo's rule) nor beside the including file
  "$cli" check "$models/bad/include_nested_missing.xml" > /dev/null 2> err.txt && fail "include_nested_missing.xml accepted"
  grep -qxF "error: $models/bad/include_sub/part.xml:2:3: mujoco/include: cannot read included file '$models/bad/nothing.xml' (relative to the main file, as MuJoCo) or '$models/bad/include_sub/nothing.xml' (relative to the including file): No such file or directory" err.txt \
    || fail "include_nested_missing.xml: $(cat err.txt)"
  # the cycle is reported at the <include> that closes it, in the part
  "$cli" check "$models/bad/include_cycle.xml" > /dev/null 2> err.txt && fail "include_cycle.xml accepted"
  [ "$(wc -l < err.txt)" = 1 ] || fail "include_cycle.xml: not one line on stderr: $(cat err.txt)"
  grep -qF "error: $models/bad/include_cycle_part.xml:3:3: mujoco/include: include cycle: '$models/bad/include_cycle_part.xml' includes '$models/bad/include_cycle.xml'" err.txt \
    || fail "include_cycle.xml: $(cat err.txt)"
  bad_model "$models/bad/include_twice.xml" 4:20 "'$models/bad/include_body.xml' is included a second time (first at $models/bad/include_twice.xml:3)"
  "$cli" check "$models/bad/include_inner_error.xml" > /dev/null 2> err.txt && fail "include_inner_error.xml accepted"
  grep -qx "error: $models/bad/include_body.xml:2:3: mujoco/worldbody/body\[a\]/joint: attribute pos=\"0 0 x\": 'x' is not a number" err.txt \
    || fail "an error inside an included file does not name it: $(cat err.txt)"
  ;;
*) fail "unknown case $case" ;;
esac
