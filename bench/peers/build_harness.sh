#!/bin/sh
# Builds the independent Simbody harness (simbody_plain.cpp) and the variants
# of simbody_factors.cpp that bench/peers/factors.sh compares (issue 16):
#   bench/peers/build_harness.sh [OUTDIR]   (default /tmp/sbh)
# Needs Debian's libsimbody-dev; the kanesim-linked variants need the peers
# build ($PEERS_BUILD, default /work/build-peers) for libkanesim.a and the
# exact link line CMake gives peer_simbody.
set -eu
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
OUT=${1:-/tmp/sbh}
BUILD=${PEERS_BUILD:-/work/build-peers}
mkdir -p "$OUT"
SB="-I/usr/include/simbody -Wno-deprecated-declarations"
L="-lSimTKsimbody -lSimTKmath -lSimTKcommon"
P=$ROOT/bench/peers
g++ -O2 $SB "$P/simbody_plain.cpp" -o "$OUT/simbody_plain" $L
g++ -O2 $SB "$P/simbody_factors.cpp" -o "$OUT/sbf_O2" $L
g++ -O3 -DNDEBUG $SB "$P/simbody_factors.cpp" -o "$OUT/sbf_O3" $L
if [ -f "$BUILD/bench/CMakeFiles/peer_simbody.dir/link.txt" ]; then
  # peer_simbody's own link line (Simbody + libkanesim.a + its dependencies, libgomp among them)
  LINK=$(sed 's/^.*peer_simbody.cpp.o -o peer_simbody //' "$BUILD/bench/CMakeFiles/peer_simbody.dir/link.txt" | sed "s#\.\./lib/#$BUILD/lib/#")
  KI="-DKS_LINK -I$ROOT/lib/include -I$BUILD/lib/include"
  g++ -O3 -DNDEBUG -std=gnu++14 $SB $KI "$P/simbody_factors.cpp" -o "$OUT/sbf_O3_ks" $LINK
  g++ -O2 $SB $KI "$P/simbody_factors.cpp" -o "$OUT/sbf_O2_ks" $LINK
  # the same with libgomp (and every other library on the line) really loaded
  g++ -O3 -DNDEBUG -std=gnu++14 $SB $KI "$P/simbody_factors.cpp" -o "$OUT/sbf_O3_ks_gomp" -Wl,--no-as-needed $LINK
fi
gcc -O2 -std=c11 -Wall "$P/proctime.c" -o "$OUT/proctime"
