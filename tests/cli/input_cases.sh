#!/usr/bin/env bash
# Every shipped case starts and runs three steps, writing the run's output files.
set -u
isph=$1
inputs=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
for case in "$inputs"/*.nml; do
  name=$(basename "$case" .nml)
  out="$work/$name"
  if ! OMP_NUM_THREADS=2 "$isph" "$case" time.max_steps=3 output.directory="$out" >"$work/log" 2>&1; then
    echo "FAIL $name: isph failed"; cat "$work/log"; fail=1; continue
  fi
  for f in parameters.nml forces.csv restart.h5 summary.txt status.txt; do
    [ -s "$out/$f" ] || { echo "FAIL $name: no $f"; fail=1; }
  done
  rows=$(($(wc -l < "$out/forces.csv") - 1))
  [ "$rows" -eq 3 ] || { echo "FAIL $name: $rows rows in forces.csv"; fail=1; }
  grep -q "^particles: fluid" "$work/log" || { echo "FAIL $name: no particle counts"; fail=1; }
  echo "ok $name: $(grep '^particles' "$work/log")"
done
exit $fail
