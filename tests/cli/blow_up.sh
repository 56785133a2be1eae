#!/usr/bin/env bash
# A run driven past its stable time step is stopped with a clear message and exit status 3;
# the last good state is kept, and no row of the bad step is written as data.
set -u
isph=$1
input=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out="$work/run"
OMP_NUM_THREADS=2 "$isph" "$input" geometry.downstream_length=7 time.cfl=1 time.visc_coeff=1 \
  time.force_coeff=1 time.max_steps=300 output.directory="$out" >"$work/stdout" 2>"$work/stderr"
rc=$?
fail=0
[ $rc -eq 3 ] || { echo "FAIL: exit status $rc, expected 3"; fail=1; }
grep -q "isph: error: blow-up in step" "$work/stderr" || { echo "FAIL: no blow-up message"; cat "$work/stderr"; fail=1; }
[ -s "$out/restart_last_good.h5" ] || { echo "FAIL: no restart_last_good.h5"; fail=1; }
grep -q "^failed: blow-up" "$out/status.txt" || { echo "FAIL: status.txt does not say failed"; fail=1; }
[ ! -e "$out/restart.h5" ] || { echo "FAIL: a regular restart file was written"; fail=1; }
step=$(grep -o "blow-up in step [0-9]*" "$work/stderr" | grep -o "[0-9]*$")
rows=$(($(wc -l < "$out/forces.csv") - 1))
[ "$rows" -eq $((step - 1)) ] || { echo "FAIL: $rows rows for a blow-up in step $step"; fail=1; }
[ $fail -eq 0 ] && echo "ok: $(head -1 "$work/stderr")"
exit $fail
