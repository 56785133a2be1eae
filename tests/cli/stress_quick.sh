#!/usr/bin/env bash
# The short stress suite (run/stress --quick) on the modern scheme: every run ends either at its step count or with a
# detected and reported blow-up (never another exit), time steps up to CFL 0.3 and a start
# perturbed by 0.2 dr run, CFL 0.8 is caught as a blow-up, and every run logs quality.csv.
# Usage: stress_quick.sh ISPH SOURCE_DIR
set -u
isph=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
ISPH="$isph" bash "$src/run/stress" --quick --out "$work" -- scheme.scheme=modern >"$work/log" 2>&1 ||
  { echo "FAIL: run/stress --quick exited non-zero"; cat "$work/log"; fail=1; }
table="$work/stress.md"
[ -f "$table" ] || { echo "FAIL: no stress.md"; cat "$work/log"; exit 1; }
[ "$(grep -c '^| [a-z]' "$table")" -eq 12 ] || { echo "FAIL: expected 11 runs"; cat "$table"; fail=1; }
for run in cfl_0.1 cfl_0.2 cfl_0.3 noise_0.2dr square_re20 square_re1000; do
  grep -q "^| $run | .* | ran | " "$table" || { echo "FAIL: $run did not run its steps"; grep "^| $run " "$table"; fail=1; }
done
grep -q "^| cfl_0.8 | .* | blow-up detected in step [0-9]*: " "$table" ||
  { echo "FAIL: CFL 0.8 not reported as a blow-up"; grep "^| cfl_0.8 " "$table"; fail=1; }
for dir in "$work"/*/; do
  [ -s "$dir/quality.csv" ] || { echo "FAIL: no quality.csv in $dir"; fail=1; }
done
[ $fail -eq 0 ] && echo "ok" && cat "$table"
exit $fail
