#!/bin/sh
# Regenerate the pictures of apps/scenes/FORMAT.md and README.md from the tools themselves:
#   rhombic_view.png   kanesim view of the rhombic linkage (planar: the 2-D canvas) at t = 0.5 s
#   bricard_view.png   kanesim view of the IFToMM Bricard mechanism (3-D: three.js) at t = 1.2 s
#   rhombic_loads.svg  the rhombic linkage's pin reaction forces, drawn by plot_loads.py from the CSV
# Screenshots by headless Chromium (Debian chromium; software WebGL). No network is used.
#   usage: apps/scenes/img/make.sh [BUILD_DIR]     (default: build; run from anywhere)
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=${1:-$root/build}
kanesim=$build/bin/kanesim
chromium=${CHROMIUM:-chromium}
scenes=$root/apps/scenes
[ -x "$kanesim" ] || { echo "error: $kanesim: not built (cmake --build $build)" >&2; exit 1; }
command -v "$chromium" >/dev/null || { echo "error: no $chromium (Debian chromium)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM

# shot PAGE FRAGMENT OUT.png WIDTH HEIGHT: a screenshot of PAGE#FRAGMENT
shot() {
  "$chromium" --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --window-size="$4,$5" --hide-scrollbars --force-device-scale-factor=1 --virtual-time-budget=3000 \
    --no-first-run --user-data-dir="$tmp/profile" --proxy-server=127.0.0.1:9 \
    --host-resolver-rules='MAP * ~NOTFOUND' --screenshot="$tmp/shot.png" "file://$1#$2" \
    >"$tmp/chromium.log" 2>&1 || { cat "$tmp/chromium.log" >&2; echo "error: chromium failed on $1" >&2; exit 1; }
  [ -s "$tmp/shot.png" ] || { echo "error: chromium wrote no screenshot of $1" >&2; exit 1; }
  mv "$tmp/shot.png" "$3"
  echo "wrote $3"
}

# the rhombic linkage (the CLI's default scene): 1 s with poses and loads
"$kanesim" run "$scenes/rhombic_linkage.json" --reactions --poses -o "$tmp/rhombic.csv" --no-progress
"$kanesim" view "$tmp/rhombic.csv" "$scenes/rhombic_linkage.json" -o "$tmp/rhombic.html"
shot "$tmp/rhombic.html" "t=0.5" "$here/rhombic_view.png" 720 440
python3 "$here/plot_loads.py" "$tmp/rhombic.csv" "$here/rhombic_loads.svg" pin2.Fx pin2.Fy pin4.Fx pin4.Fy \
  --title "rhombic linkage: pin reaction forces (kanesim run --reactions)" --ylabel "force on the child (N)"
echo "wrote $here/rhombic_loads.svg"

# Bricard's overconstrained 3-D loop: 3 s from HDF5
"$kanesim" run "$scenes/iftomm_bricard.json" --t-end 3 --reactions --poses -o "$tmp/bricard.h5" --no-progress
"$kanesim" view "$tmp/bricard.h5" "$scenes/iftomm_bricard.json" -o "$tmp/bricard.html"
shot "$tmp/bricard.html" "t=1.2" "$here/bricard_view.png" 720 440
