#!/usr/bin/env bash
# The short stress suite (run/stress --quick) on the modern scheme: every run ends either at its step count or with a
# detected and reported blow-up (never another exit), time steps up to CFL 0.3 and a start
# perturbed by 0.2 dr run, the larger ones run or are caught as a blow-up (with the shifts
# capped, doc/stability.md, the modern scheme runs CFL 0.8 too), and every run logs quality.csv.
# The same on the graded layouts (run/stress --quick --graded): the viscous coefficient follows
# the CFL one (CFL 0.4 gets past CFL 0.3 in as many steps), each row carries the fluid particles
# of all three levels at its end and the most waiting merges; --graded with --long is refused
# (exit 2) before anything is written.
# Then the long run's quick version (run/stress --quick --long): stopped by --wall-limit after
# its first step, continued by the same command to its end, and its table of windows written.
# Usage: stress_quick.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
# check_suite NAME DIR: the table of run/stress --quick in DIR, and a quality.csv in every run.
check_suite() {
  local name=$1 dir=$2 table=$2/stress.md run
  [ -f "$table" ] || { echo "FAIL: $name: no stress.md"; return 1; }
  local bad=0
  [ "$(grep -c '^| [a-z]' "$table")" -eq 13 ] || { echo "FAIL: $name: expected 12 runs"; cat "$table"; bad=1; }
  for run in cfl_0.1 cfl_0.2 cfl_0.3 noise_0.2dr square_re20 square_re1000; do
    grep -q "^| $run | .* | ran | " "$table" || { echo "FAIL: $name: $run did not run its steps"; grep "^| $run " "$table"; bad=1; }
  done
  # Past CFL 0.3 a run either keeps going or is caught: each outcome is one of the two, named.
  for run in cfl_0.35 cfl_0.4 cfl_0.6 cfl_0.8; do
    grep -Eq "^\| $run \| .* \| (ran|blow-up detected in step [0-9]*: [a-z].*) \| " "$table" ||
      { echo "FAIL: $name: $run neither ran nor was reported as a blow-up"; grep "^| $run " "$table"; bad=1; }
  done
  for run in "$dir"/*/; do
    [ -s "$run/quality.csv" ] || { echo "FAIL: $name: no quality.csv in $run"; bad=1; }
  done
  return $bad
}
ISPH_BUILD="$build" bash "$src/run/stress" --quick --out "$work" -- scheme.scheme=modern >"$work/log" 2>&1 ||
  { echo "FAIL: run/stress --quick exited non-zero"; cat "$work/log"; fail=1; }
check_suite uniform "$work" || fail=1
table="$work/stress.md"

rc=0
ISPH_BUILD="$build" bash "$src/run/stress" --graded --long --out "$work/refused" >"$work/log0" 2>&1 || rc=$?
[ $rc -eq 2 ] || { echo "FAIL: --graded --long exited $rc, not 2"; cat "$work/log0"; fail=1; }
[ -e "$work/refused" ] && { echo "FAIL: a refused call wrote $work/refused"; fail=1; }
graded=$work/graded
ISPH_BUILD="$build" bash "$src/run/stress" --quick --graded --out "$graded" >"$graded.log" 2>&1 ||
  { echo "FAIL: run/stress --quick --graded exited non-zero"; cat "$graded.log"; fail=1; }
check_suite graded "$graded" || fail=1
gtable=$graded/stress.md
grep -q "^| cfl_0.4 | time.cfl=0.4 time.visc_coeff=0.25 " "$gtable" ||
  { echo "FAIL: graded cfl_0.4 did not scale the viscous coefficient"; grep "^| cfl_0.4 " "$gtable"; fail=1; }
t03=$(awk -F'|' '$2 ~ /cfl_0.3 / { print $5 }' "$gtable")
t04=$(awk -F'|' '$2 ~ /cfl_0.4 / && $4 ~ /ran/ { print $5 }' "$gtable")
[ -z "$t04" ] || awk -v a="$t03" -v b="$t04" 'BEGIN { exit !(b + 0 > a + 0) }' ||
  { echo "FAIL: graded cfl_0.4 reached t = $t04, not past cfl_0.3's $t03 in as many steps"; fail=1; }
# Three levels with particles in every row that ran; the waiting merges a count.
awk -F'|' '$2 ~ /^ [a-z]/ && $4 ~ /ran/ { if ($11 !~ /^ [1-9][0-9]* \/ [1-9][0-9]* \/ [1-9][0-9]* $/ || $12 !~ /^ [0-9]+ $/) { print; bad = 1 } }
  END { exit bad }' "$gtable" || { echo "FAIL: a graded row lacks the fluid by level or the waiting merges"; fail=1; }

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
[ $fail -eq 0 ] && echo "ok" && cat "$table" "$gtable" "$lrun/long_run.md"
exit $fail
