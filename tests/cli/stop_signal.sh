#!/usr/bin/env bash
# A stop signal ends a run cleanly after the step in progress, like time.wall_limit: exit 0,
# restart, summary (end = stop_signal) and status written, forces.csv finished, and the run
# continues from that restart. Two ways in: SIGUSR1 to mpirun (which forwards it to every
# rank; the ranks agree on the step to stop after) and SIGTERM to a plain one-rank isph.
# Usage: stop_signal.sh ISPH CASE.nml
set -u
isph=$1
case_file=$2
work=$(mktemp -d)
pid=""
trap '[ -n "$pid" ] && kill -9 "$pid" 2>/dev/null; rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
export OMP_NUM_THREADS=1
fail=0
# Long enough that only the signal can end it (the waits below bound the test, not timeout(1),
# which would not pass SIGUSR1 on).
long=(geometry.downstream_length=5 steady.enabled=.false. time.t_end=1e6)

# stop_run NAME SIGNAL LAUNCHER...: starts the run, waits for its third force row (the handlers
# are in place once the stepping has begun), sends SIGNAL to the launcher, and checks the end.
stop_run() {
  local name=$1 signal=$2; shift 2
  local dir="$work/$name"
  "$@" "$case_file" "${long[@]}" output.directory="$dir" >"$work/$name.log" 2>&1 &
  pid=$!
  local waited=0
  until [ "$(cat "$dir/forces.csv.part" 2>/dev/null | wc -l)" -ge 4 ]; do
    sleep 0.2; waited=$((waited + 1))
    if [ $waited -ge 1500 ] || ! kill -0 "$pid" 2>/dev/null; then
      echo "FAIL: $name: no third force row within 300 s, or the run ended"; cat "$work/$name.log"; return 1
    fi
  done
  kill -s "$signal" "$pid"
  local rc=0 waited_end=0
  while kill -0 "$pid" 2>/dev/null && [ $waited_end -lt 600 ]; do sleep 0.2; waited_end=$((waited_end + 1)); done
  if kill -0 "$pid" 2>/dev/null; then echo "FAIL: $name: still running 120 s after $signal"; return 1; fi
  wait "$pid"; rc=$?; pid=""
  [ $rc -eq 0 ] || { echo "FAIL: $name: exit status $rc after $signal"; cat "$work/$name.log"; return 1; }
  local ok=0
  grep -q "^end = stop_signal$" "$dir/summary.txt" || { echo "FAIL: $name: summary does not say end = stop_signal"; ok=1; }
  grep -q "^completed: stopped by $signal$" "$dir/status.txt" || { echo "FAIL: $name: status.txt"; cat "$dir/status.txt"; ok=1; }
  [ -f "$dir/restart.h5" ] && [ -f "$dir/forces.csv" ] && [ ! -e "$dir/forces.csv.part" ] ||
    { echo "FAIL: $name: restart.h5 / forces.csv missing or forces.csv.part left"; ok=1; }
  return $ok
}

stop_run ranks2 SIGUSR1 mpirun -np 2 --bind-to none "$isph" || fail=1
stop_run rank1 SIGTERM "$isph" || fail=1

# The stopped run goes on from its restart, one step after the last it wrote.
if [ $fail -eq 0 ]; then
  last=$(tail -1 "$work/ranks2/forces.csv" | cut -d, -f1)
  "$isph" "$case_file" "${long[@]}" restart.file="$work/ranks2/restart.h5" time.max_steps=1 \
    output.directory="$work/continued" >"$work/continued.log" 2>&1 ||
    { echo "FAIL: the continuation exited with $?"; cat "$work/continued.log"; fail=1; }
  [ "$(tail -1 "$work/continued/forces.csv" | cut -d, -f1)" = $((last + 1)) ] ||
    { echo "FAIL: the continuation did not take step $((last + 1))"; fail=1; }
fi
[ $fail -eq 0 ] && echo ok
exit $fail
