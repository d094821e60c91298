#!/bin/sh
# kanesim run's output options (issue 18 item 3): -o FILE.h5 writes HDF5
# (/data rows x columns, its columns attribute the CSV header, the file's
# scene / options / version), read with h5dump (Debian hdf5-tools); a run
# stopped by SIGINT leaves a readable file holding the rows the error line
# counts; --poses puts BODY.qw .. BODY.qz after each BODY.z, --energy T, V
# last, in CSV and HDF5 alike.
#   test_cli_outputs.sh KANESIM SCENE_DIR TMPDIR CASE   (CASE: hdf5 | interrupt | columns)
K=$1; S=$2; T=$3; CASE=$4
mkdir -p "$T"
fail=0
bad() { echo "FAIL: $*"; fail=1; }
dims() { h5dump -H -d /data "$1" | sed -n 's/.*DATASPACE  SIMPLE { ( \([0-9]*\), \([0-9]*\) ).*/\1 \2/p'; }
attr() { h5dump -a "$2" "$1" | sed -n 's/^ *(0): "\(.*\)"$/\1/p'; }
command -v h5dump >/dev/null || { echo "skipped: no h5dump (Debian hdf5-tools)"; exit 77; }
case $CASE in
hdf5)
  "$K" run "$S/rhombic_linkage.json" --reactions -o "$T/r.h5" || bad "run -o r.h5 failed"
  "$K" run "$S/rhombic_linkage.json" --reactions -o "$T/r.csv" || bad "run -o r.csv failed"
  rows=$(($(wc -l < "$T/r.csv") - 1)); cols=$(head -1 "$T/r.csv" | tr ',' '\n' | wc -l)
  [ "$(dims "$T/r.h5")" = "$rows $cols" ] || bad "/data is '$(dims "$T/r.h5")', the CSV $rows x $cols"
  [ "$(attr "$T/r.h5" /data/columns)" = "$(head -1 "$T/r.csv")" ] || bad "columns attribute differs from the CSV header"
  [ "$(attr "$T/r.h5" /scene)" = "$S/rhombic_linkage.json" ] || bad "scene attribute '$(attr "$T/r.h5" /scene)'"
  attr "$T/r.h5" /options | grep -q -- "--reactions -o $T/r.h5" || bad "options attribute '$(attr "$T/r.h5" /options)'"
  [ "$(attr "$T/r.h5" /version)" = "$("$K" --version | sed 's/^kanesim //')" ] || bad "version attribute"
  # the last row's time and first coordinate as h5dump prints them (%.17g-round trip not needed: 6 digits)
  last=$(tail -1 "$T/r.csv" | cut -d, -f1); [ "$last" = 1 ] || bad "CSV last time $last"
  h5dump -d /data -s "$((rows - 1)),0" -c "1,1" "$T/r.h5" | grep -q '(100,0): 1$' || bad "HDF5 last time is not 1"
  [ $(wc -c < "$T/r.h5") -lt $(wc -c < "$T/r.csv") ] || bad "HDF5 not smaller than CSV" ;;
interrupt)
  "$K" gen chain --n 300 > "$T/c.json"
  "$K" run "$T/c.json" --formulation maximal --no-planar --t-end 100 --dt-out 0.0001 --force -o "$T/c.h5" 2> "$T/err" &
  pid=$!
  sleep 2
  kill -INT $pid
  wait $pid; st=$?
  [ $st = 130 ] || bad "exit status $st after SIGINT, expected 130: $(cat "$T/err")"
  n=$(sed -n 's/.*; \([0-9]*\) rows written.*/\1/p' "$T/err")
  d=$(dims "$T/c.h5")
  [ -n "$n" ] && [ "$d" = "$n 1801" ] && [ "$n" -gt 0 ] || bad "after SIGINT: /data '$d', the error line says '$(cat "$T/err")'" ;;
columns)
  "$K" run "$S/rhombic_linkage.json" --reactions --poses --energy -o "$T/p.csv" || bad "run --poses --energy failed"
  h=$(head -1 "$T/p.csv")
  echo "$h" | grep -q ',rod1.x,rod1.y,rod1.z,rod1.qw,rod1.qx,rod1.qy,rod1.qz,rod2.x,' || bad "poses not after rod1.z: $h"
  echo "$h" | grep -q ',pin4.Mz,T,V$' || bad "T, V not last: $h"
  "$K" run "$S/rhombic_linkage.json" --reactions --poses --energy -o "$T/p.h5" || bad "HDF5 with poses failed"
  [ "$(attr "$T/p.h5" /data/columns)" = "$h" ] || bad "HDF5 columns differ from the CSV's with --poses --energy"
  "$K" run "$S/rhombic_linkage.json" --reactions -o "$T/plain.csv"
  # every plain column is unchanged: drop the added ones by name
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) keep[i] = ($i !~ /\.q[wxyz]$/ && $i != "T" && $i != "V") }
           { s = ""; for (i = 1; i <= NF; i++) if (keep[i]) s = s (s == "" ? "" : ",") $i; print s }' "$T/p.csv" > "$T/p_plain.csv"
  cmp -s "$T/p_plain.csv" "$T/plain.csv" || bad "the other columns changed with --poses --energy" ;;
esac
[ $fail = 0 ] && echo "cli_outputs.$CASE: ok"
exit $fail
