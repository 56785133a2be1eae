#!/usr/bin/env bash
# studies/shedding_error_vs_time end to end on a short channel: the D/10 source run, then a
# uniform and a graded layout started from its state; the table holds both with numbers, the
# graded one at D/20 at the body, the wall times name the source's share, and the same command
# again reuses the runs instead of running them afresh. The runs are far too short to shed:
# this checks the chain, not St.
# Usage: shedding_error_vs_time_quick.sh BUILD_DIR SOURCE_DIR
set -u
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
study=(bash "$src/studies/shedding_error_vs_time" --layouts "uniform0.1 graded1" --t-start 0.3 --t-end 0.3
       --transient 0.1 --keys "geometry.downstream_length=6 refinement.level1_x_min=-2 refinement.level1_x_max=4"
       --out "$work/study")
ISPH_BUILD="$build" timeout 900 "${study[@]}" >"$work/log" 2>&1 ||
  { echo "FAIL: studies/shedding_error_vs_time exited non-zero"; cat "$work/log"; exit 1; }
md=$work/study/shedding_error_vs_time.md
[ -s "$md" ] && [ -s "$work/study/shedding_error_vs_time.csv" ] || { echo "FAIL: no table"; cat "$work/log"; exit 1; }
grep -q "^| uniform0.1 | modern | 0.2 | D/10 | [0-9]" "$md" || { echo "FAIL: no row for the uniform layout"; fail=1; }
grep -q "^| graded1, strays absorb | modern | 0.2 | D/20 | [0-9]" "$md" || { echo "FAIL: no row for the graded layout"; fail=1; }
[ "$(grep -c " source) |" "$md")" -eq 2 ] || { echo "FAIL: the wall times do not show the source run's share"; fail=1; }
grep -q "initial_velocity_file *= '.*source_modern_cfl0.2_t0.3/restart.h5'" \
  "$work/study/square_re100_modern_cfl0.2_graded1/parameters.nml" ||
  { echo "FAIL: the graded layout did not start from the source's state"; fail=1; }
ISPH_BUILD="$build" timeout 300 "${study[@]}" >"$work/log2" 2>&1 || { echo "FAIL: the second call exited non-zero"; fail=1; }
[ "$(grep -c ": reusing " "$work/log2")" -eq 3 ] || { echo "FAIL: the second call did not reuse the three runs"; cat "$work/log2"; fail=1; }
[ $fail -eq 0 ] && echo ok && cat "$md"
[ $fail -eq 0 ] || { cat "$md"; cat "$work/log"; }
exit $fail
