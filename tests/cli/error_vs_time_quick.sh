#!/usr/bin/env bash
# run/error_vs_time --quick from a build: both schemes (shipped, modern) on both cases run, and
# the table, CSV and PNG are written with one row per case x scheme (numbers, or the reason a
# row has none: the quick runs are 3 time units, too short for a steady wake).
# Usage: error_vs_time_quick.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
ISPH_BUILD="$build" bash "$src/run/error_vs_time" --quick --out "$work" >"$work/log" 2>&1 ||
  { echo "FAIL: run/error_vs_time --quick exited non-zero"; cat "$work/log"; exit 1; }
for f in error_vs_time.md error_vs_time.csv error_vs_time.png; do
  [ -s "$work/$f" ] || { echo "FAIL: no $f"; fail=1; }
done
for case in circle_re20 square_re20; do
  for scheme in shipped modern; do
    grep -q "^| $case | $scheme | 0.1 | " "$work/error_vs_time.md" ||
      { echo "FAIL: no row for $case $scheme"; fail=1; }
    grep -q "^completed" "$work/${case}_${scheme}_dr0.1/status.txt" ||
      { echo "FAIL: $case $scheme did not complete"; fail=1; }
  done
done
[ $fail -eq 0 ] && echo "ok" && cat "$work/error_vs_time.md"
[ $fail -eq 0 ] || cat "$work/log"
exit $fail
