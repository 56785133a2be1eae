#!/usr/bin/env bash
# studies/shedding_ladder end to end on a short channel: a coarse square Re = 100 run, its force
# statistics, then one finer rung started from its state (interpolated); the table holds both
# rungs with numbers, the finer one's start named, and its parameters record the start state.
# The runs are far too short to shed: this checks the chain, not St.
# Usage: shedding_ladder_quick.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_NUM_THREADS=1
fail=0
short=(geometry.downstream_length=6)
timeout 300 "$build/isph" "$src/input/square_re100.nml" "${short[@]}" time.t_end=1 output.snapshot_interval=0 \
  output.directory="$work/coarse" >"$work/coarse.log" 2>&1 || { echo "FAIL: the coarse run"; cat "$work/coarse.log"; exit 1; }
"$build/postproc/isph-forces" "$work/coarse" --transient 0.3 >/dev/null || { echo "FAIL: isph-forces on the coarse run"; exit 1; }
ISPH_BUILD="$build" timeout 600 bash "$src/studies/shedding_ladder" --from "$work/coarse/restart.h5" --drs 0.0625 \
  --t-end 0.5 --transient 0.2 --keys "${short[*]}" --out "$work/ladder" >"$work/log" 2>&1 ||
  { echo "FAIL: studies/shedding_ladder exited non-zero"; cat "$work/log"; exit 1; }
md=$work/ladder/shedding_ladder.md
[ -s "$md" ] && [ -s "$work/ladder/shedding_ladder.csv" ] || { echo "FAIL: no table"; cat "$work/log"; exit 1; }
grep -q "^| 0.1 | lee2007 | its own run | [0-9]" "$md" || { echo "FAIL: no row for the coarse rung"; fail=1; }
grep -q "^| 0.0625 | modern | D/10 state | [0-9]" "$md" || { echo "FAIL: no row for the finer rung"; fail=1; }
grep -q "initial_velocity_file *= '.*coarse/restart.h5'" "$work/ladder/square_re100_modern_dr0.0625/parameters.nml" ||
  { echo "FAIL: the finer rung did not start from the coarse state"; fail=1; }
[ $fail -eq 0 ] && echo ok && cat "$md"
[ $fail -eq 0 ] || { cat "$md"; cat "$work/log"; }
exit $fail
