#!/usr/bin/env bash
# A run started from a coarser run's final state (time.initial_velocity = 'interpolated'):
# it reads and interpolates the state and runs; a state of another channel is refused with a
# message naming the key, exit status 2 and no output folder. The post-processing of the run
# does not need the state it started from (moved away here).
# Usage: initial_field.sh ISPH CASE.nml
set -u
isph=$1
case_file=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
short="geometry.downstream_length=5"
"$isph" "$case_file" $short time.max_steps=10 output.directory="$work/coarse" >"$work/coarse.log" 2>&1 ||
  { echo "FAIL: coarse run exited non-zero"; cat "$work/coarse.log"; exit 1; }
[ -f "$work/coarse/restart.h5" ] || { echo "FAIL: the coarse run left no restart.h5"; exit 1; }
"$isph" "$case_file" $short geometry.dr=0.05 time.initial_velocity=interpolated \
  time.initial_velocity_file="$work/coarse/restart.h5" time.max_steps=16 output.directory="$work/fine" \
  >"$work/fine.log" 2>&1 || { echo "FAIL: the interpolated start exited non-zero"; cat "$work/fine.log"; fail=1; }
grep -q "^initial field: .*restart.h5 (t = .*, dr = 0.1) interpolated to [0-9]* fluid particles, 0 outside" "$work/fine.log" ||
  { echo "FAIL: no 'initial field' line"; cat "$work/fine.log"; fail=1; }
grep -q "^ *initial_velocity_file *= '$work/coarse/restart.h5'" "$work/fine/parameters.nml" ||
  { echo "FAIL: parameters.nml does not record the source"; fail=1; }
mv "$work/coarse/restart.h5" "$work/moved.h5"
"$(dirname "$isph")/postproc/isph-forces" "$work/fine" >"$work/forces.log" 2>&1 ||
  { echo "FAIL: isph-forces needs the start state of the run:"; cat "$work/forces.log"; fail=1; }
mv "$work/moved.h5" "$work/coarse/restart.h5"
"$isph" "$case_file" geometry.downstream_length=6 time.initial_velocity=interpolated \
  time.initial_velocity_file="$work/coarse/restart.h5" time.max_steps=3 output.directory="$work/other" \
  >"$work/other.log" 2>&1
rc=$?
[ $rc -eq 2 ] || { echo "FAIL: another channel's state: exit status $rc, expected 2"; fail=1; }
grep -q "command line argument 3: key 'time.initial_velocity_file': .*upstream/downstream_length differ" "$work/other.log" ||
  { echo "FAIL: message does not name the key and the mismatch:"; cat "$work/other.log"; fail=1; }
[ -e "$work/other" ] && { echo "FAIL: output folder written for a refused start"; fail=1; }
[ $fail -eq 0 ] && echo ok
exit $fail
