#!/usr/bin/env bash
# The short stress suite (run/stress --quick) on the modern scheme: every run ends either at its step count or with a
# detected and reported blow-up (never another exit), time steps up to CFL 0.3 and a start
# perturbed by 0.2 dr run, the larger ones run or are caught as a blow-up (with the shifts
# capped, doc/stability.md, the modern scheme runs CFL 0.8 too), and every run logs quality.csv.
# Then the long run's quick version (run/stress --quick --long): stopped by --wall-limit after
# its first step, continued by the same command to its end, and its table of windows written.
# Usage: stress_quick.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
ISPH_BUILD="$build" bash "$src/run/stress" --quick --out "$work" -- scheme.scheme=modern >"$work/log" 2>&1 ||
  { echo "FAIL: run/stress --quick exited non-zero"; cat "$work/log"; fail=1; }
table="$work/stress.md"
[ -f "$table" ] || { echo "FAIL: no stress.md"; cat "$work/log"; exit 1; }
[ "$(grep -c '^| [a-z]' "$table")" -eq 13 ] || { echo "FAIL: expected 12 runs"; cat "$table"; fail=1; }
for run in cfl_0.1 cfl_0.2 cfl_0.3 noise_0.2dr square_re20 square_re1000; do
  grep -q "^| $run | .* | ran | " "$table" || { echo "FAIL: $run did not run its steps"; grep "^| $run " "$table"; fail=1; }
done
# Past CFL 0.3 a run either keeps going or is caught: each outcome is one of the two, named.
for run in cfl_0.35 cfl_0.4 cfl_0.6 cfl_0.8; do
  grep -Eq "^\| $run \| .* \| (ran|blow-up detected in step [0-9]*: [a-z].*) \| " "$table" ||
    { echo "FAIL: $run neither ran nor was reported as a blow-up"; grep "^| $run " "$table"; fail=1; }
done
for dir in "$work"/*/; do
  [ -s "$dir/quality.csv" ] || { echo "FAIL: no quality.csv in $dir"; fail=1; }
done
long=$work/long
ISPH_BUILD="$build" bash "$src/run/stress" --quick --long --wall-limit 1e-6 --out "$long" -- scheme.scheme=modern >"$long.log1" 2>&1 ||
  { echo "FAIL: run/stress --quick --long --wall-limit exited non-zero"; cat "$long.log1"; fail=1; }
grep -q "stopped at the wall limit at t = 0.0 .*the same command continues it" "$long.log1" ||
  { echo "FAIL: the long run was not reported stopped at the wall limit"; cat "$long.log1"; fail=1; }
[ -f "$long/square_re100_t520/long_run.md" ] && { echo "FAIL: a table of part of a run was written"; fail=1; }
ISPH_BUILD="$build" bash "$src/run/stress" --quick --long --out "$long" -- scheme.scheme=modern >"$long.log2" 2>&1 ||
  { echo "FAIL: run/stress --quick --long exited non-zero"; cat "$long.log2"; fail=1; }
grep -q "continuing .* from its restart.h5" "$long.log2" || { echo "FAIL: the long run was not continued"; fail=1; }
lrun=$long/square_re100_t520
grep -q "^completed: reached t_end" "$lrun/status.txt" || { echo "FAIL: the long run did not complete"; fail=1; }
awk -F, 'NR > 1 && $1 != NR - 1 { bad = 1 } END { exit bad || NR < 3 }' "$lrun/forces.csv" ||
  { echo "FAIL: the long run's forces.csv is not one row per step from step 1"; fail=1; }
# Four windows of 0.5 to t = 2: quality in all, forces in all but the first (the transient).
[ "$(grep -c '^| [0-9]' "$lrun/long_run.md")" -eq 4 ] || { echo "FAIL: expected 4 windows"; cat "$lrun/long_run.md"; fail=1; }
[ "$(grep -c '^| [0-9][^|]*|[^|]*|[^|]*|[^|]*| [0-9]' "$lrun/long_run.md")" -eq 3 ] ||
  { echo "FAIL: expected force statistics in the last 3 windows"; cat "$lrun/long_run.md"; fail=1; }
[ -s "$lrun/long_run.png" ] || { echo "FAIL: no long_run.png"; fail=1; }
[ $fail -eq 0 ] && echo "ok" && cat "$table" "$lrun/long_run.md"
exit $fail
