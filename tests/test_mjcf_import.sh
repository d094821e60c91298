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
*) fail "unknown case $case" ;;
esac
