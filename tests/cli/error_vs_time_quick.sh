#!/usr/bin/env bash
# run/error_vs_time --quick from a build: both schemes (shipped, modern) on both cases run, and
# the table, CSV and PNG are written with one row per case x scheme (numbers, or the reason a
# row has none: the quick runs are 3 time units, too short for a steady wake). The runs are
# first stopped by --wall-limit after their first step (the table says so), then the same
# command without it continues each in its folder to its end: one row per step, from step 1.
# Then a call killed after its run's first restart: the next call continues the run.
# Usage: error_vs_time_quick.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
ISPH_BUILD="$build" bash "$src/run/error_vs_time" --quick --wall-limit 1e-6 --out "$work" >"$work/log" 2>&1 ||
  { echo "FAIL: run/error_vs_time --quick --wall-limit exited non-zero"; cat "$work/log"; exit 1; }
[ "$(grep -c "stopped at the wall limit at t = 0.0 .*the same command continues it" "$work/error_vs_time.md")" = 4 ] ||
  { echo "FAIL: the table should show 4 runs stopped at the wall limit"; cat "$work/error_vs_time.md"; fail=1; }
ISPH_BUILD="$build" bash "$src/run/error_vs_time" --quick --out "$work" >"$work/log" 2>&1 ||
  { echo "FAIL: run/error_vs_time --quick exited non-zero"; cat "$work/log"; exit 1; }
[ "$(grep -c "continuing .* from its restart.h5" "$work/log")" = 4 ] ||
  { echo "FAIL: the second call should continue the 4 runs"; fail=1; }
for f in error_vs_time.md error_vs_time.csv error_vs_time.png; do
  [ -s "$work/$f" ] || { echo "FAIL: no $f"; fail=1; }
done
for case in circle_re20 square_re20; do
  for scheme in shipped modern; do
    grep -q "^| $case | $scheme | 0.1 | " "$work/error_vs_time.md" ||
      { echo "FAIL: no row for $case $scheme"; fail=1; }
    run=$work/${case}_${scheme}_dr0.1
    grep -q "^completed: reached t_end" "$run/status.txt" ||
      { echo "FAIL: $case $scheme did not complete"; fail=1; }
    awk -F, 'NR > 1 && $1 != NR - 1 { bad = 1 } END { exit bad || NR < 3 }' "$run/forces.csv" ||
      { echo "FAIL: $case $scheme: forces.csv is not one row per step from step 1"; fail=1; }
  done
done
# A call killed (script and solver together) after a run's first restart: the next call
# continues that run from its restart.h5, as it would one stopped at the wall limit.
killed=$work/killed
mkdir -p "$killed"
ISPH_BUILD="$build" setsid bash "$src/run/error_vs_time" --quick --cases circle_re20 --schemes shipped \
  --wall-limit 1e6 --out "$killed" >"$killed/log" 2>&1 &
call=$!
run=$killed/circle_re20_shipped_dr0.1
for _ in $(seq 3000); do
  [ -f "$run/restart.h5" ] && break
  kill -0 $call 2>/dev/null || break
  sleep 0.1
done
# The whole process session (pkill -s): mpirun puts each rank in a process group of its own, so killing the
# call's group would leave the ranks running on (holding the folder's lock) for seconds.
pkill -KILL -s $call 2>/dev/null
wait $call 2>/dev/null
for _ in $(seq 300); do pgrep -s $call >/dev/null || break; sleep 0.1; done
if [ -f "$run/restart.h5" ] && [ ! -f "$run/status.txt" ]; then
  # The killed run is labelled (label.txt written before it started), so a table lists it.
  /usr/bin/python3 "$src/postproc/error_vs_time.py" "$killed/table" "$run" >/dev/null 2>&1 &&
    grep -q "^| circle_re20 | shipped | 0.1 | .* stopped before its end (killed: .*continues it from its restart.h5)" \
      "$killed/table/error_vs_time.md" ||
    { echo "FAIL: the killed run is not in a table as killed and continuable"; fail=1; }
  ISPH_BUILD="$build" bash "$src/run/error_vs_time" --quick --cases circle_re20 --schemes shipped \
    --out "$killed" >"$killed/log2" 2>&1
  grep -q "continuing .* from its restart.h5" "$killed/log2" ||
    { echo "FAIL: a run killed after a restart was not continued"; cat "$killed/log2"; fail=1; }
  grep -q "^completed: reached t_end" "$run/status.txt" ||
    { echo "FAIL: the continued run did not complete"; cat "$killed/log2" "$run.log"; fail=1; }
else
  echo "FAIL: the call to be killed ended before it could be killed after a restart"; cat "$killed/log"; fail=1
fi
[ $fail -eq 0 ] && echo "ok" && cat "$work/error_vs_time.md"
[ $fail -eq 0 ] || cat "$work/log"
exit $fail
