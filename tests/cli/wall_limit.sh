#!/usr/bin/env bash
# time.wall_limit ends a run cleanly after the step that passes it, on every rank after the
# same step (2 ranks here: a rank leaving the loop alone would hang the other), with the
# restart, summary and status written, and the run continues from that restart.
# Usage: wall_limit.sh ISPH CASE.nml
set -u
isph=$1
case_file=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
export OMP_NUM_THREADS=1
fail=0
short=(geometry.downstream_length=5 steady.enabled=.false.)
timeout 300 mpirun -np 2 --bind-to none "$isph" "$case_file" "${short[@]}" time.wall_limit=1e-6 \
  output.directory="$work/limited" >"$work/limited.log" 2>&1 ||
  { echo "FAIL: the wall-limited run exited with $?"; cat "$work/limited.log"; exit 1; }
grep -q "^end = wall_limit" "$work/limited/summary.txt" || { echo "FAIL: summary does not say end = wall_limit"; fail=1; }
grep -q "^steps = 1$" "$work/limited/summary.txt" || { echo "FAIL: a 1e-6 s limit should end the run after its first step"; fail=1; }
grep -q "^completed: reached wall_limit" "$work/limited/status.txt" || { echo "FAIL: status.txt"; cat "$work/limited/status.txt"; fail=1; }
[ -f "$work/limited/restart.h5" ] && [ -f "$work/limited/forces.csv" ] || { echo "FAIL: restart.h5 or forces.csv missing"; fail=1; }
"$isph" "$case_file" "${short[@]}" restart.file="$work/limited/restart.h5" time.max_steps=2 \
  output.directory="$work/continued" >"$work/continued.log" 2>&1 ||
  { echo "FAIL: the continuation exited with $?"; cat "$work/continued.log"; fail=1; }
[ "$(tail -1 "$work/continued/forces.csv" | cut -d, -f1)" = 3 ] || { echo "FAIL: the continuation did not reach step 3"; fail=1; }
[ $fail -eq 0 ] && echo ok
exit $fail
