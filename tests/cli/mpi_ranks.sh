#!/usr/bin/env bash
# The same case on 1, 2 and 4 MPI ranks (slabs along the channel) gives the same forces to the
# pressure solver's tolerance, the same particle counts and flow rate; a run written by 2 ranks
# continues on 1; a blow-up on 2 ranks is reported like one on 1 rank. The same agreement holds
# for the modern scheme with the extrapolated wall conditions (wall particles as PPE unknowns,
# their stencils and mirrored velocities across the slab cuts) and for dummies interpolated
# between edge particles of two ranks, for a graded run (splits and merges on each rank) and for
# the midpoint rule on it.
# Usage: mpi_ranks.sh ISPH INPUT
set -u
isph=$1
input=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
export OMP_NUM_THREADS=1
fail=0
common=(time.max_steps=40 steady.enabled=.false. output.restart_interval=0 sampling.interval=0.05 ppe.tolerance=1e-6
        ppe.amg_reuse_steps=7 time.sort_interval=5)
run() {  # ranks folder [extra keys]
  local ranks=$1 dir=$2
  shift 2
  if [ "$ranks" -eq 1 ]; then
    "$isph" "$input" "${common[@]}" output.directory="$dir" "$@" >"$dir.log" 2>&1
  else
    mpirun -np "$ranks" --bind-to none "$isph" "$input" "${common[@]}" output.directory="$dir" "$@" \
      >"$dir.log" 2>&1
  fi
}
for ranks in 1 2 4; do
  run "$ranks" "$work/r$ranks" || { echo "FAIL: $ranks rank(s) exited with $?"; cat "$work/r$ranks.log"; fail=1; }
done
[ $fail -eq 0 ] || exit 1
grep -q "ranks: 4 slabs" "$work/r4.log" || { echo "FAIL: 4 ranks did not decompose"; fail=1; }
compare() {  # reference_dir other_dir label: counts and per-row forces against the reference
  local ref=$1 other=$2 label=$3
  for key in fluid edge dummy steps; do
    a=$(grep "^$key = " "$ref/summary.txt"); b=$(grep "^$key = " "$other/summary.txt")
    [ "$a" = "$b" ] || { echo "FAIL: $label: '$b', 1 rank: '$a'"; fail=1; }
  done
  # Per row, against 1 rank: Cd (by the pair sum and by the surface integral), Cl and the momentum budget (body and plate forces over the
  # drive, and its residual) to 1e-5 of Cd or of the drive, bulk velocity to 1e-9. The solver
  # tolerance is set to 1e-6 here: the ranks' partial sums and hypre's parallel coarsening
  # change the solution only at that level (measured below 1e-6 over 40 steps).
  report=$(paste -d, "$ref/forces.csv" "$other/forces.csv" | awk -F, '
    function abs(x) { return x < 0 ? -x : x }
    NR == 1 { n = NF / 2; for (i = 1; i <= n; i++) col[$i] = i; next }
    { cd = abs($col["cd"]); drive = abs($col["drive_x"])
      d[1] = abs($col["cd"] - $(n + col["cd"])) / cd
      if ("cd_surface" in col) {  # the true-surface force: its points are shared out by slab
        s = abs($col["cd_surface"] - $(n + col["cd_surface"])) / cd
        if (s > d[1]) d[1] = s
        s = abs($col["cl_surface"] - $(n + col["cl_surface"])) / cd
        if (s > d[1]) d[1] = s
      }
      d[2] = abs($col["cl"] - $(n + col["cl"])) / cd
      d[3] = abs($col["bulk_velocity"] - $(n + col["bulk_velocity"]))
      d[4] = ("body_x" in col) ? abs($col["body_x"] - $(n + col["body_x"])) / drive : 0
      d[5] = ("plates_x" in col) ? abs($col["plates_x"] - $(n + col["plates_x"])) / drive : 0
      d[6] = ("budget_residual" in col) ? abs($col["budget_residual"] - $(n + col["budget_residual"])) : 0
      for (k = 1; k <= 6; k++) if (d[k] > m[k]) m[k] = d[k]
      rows++ }
    END { printf "%d %.3g %.3g %.3g %.3g\n", rows, m[1], m[2], m[3], (m[4] > m[5] ? (m[4] > m[6] ? m[4] : m[6]) : (m[5] > m[6] ? m[5] : m[6])) }')
  read -r rows max_cd max_cl max_ub max_budget <<<"$report"
  [ "$rows" -eq 40 ] || { echo "FAIL: $label: $rows force rows"; fail=1; }
  summary="max |dCd|/Cd $max_cd, |dCl|/Cd $max_cl, |dU_b| $max_ub, budget forces $max_budget"
  awk -v a="$max_cd" -v b="$max_cl" -v c="$max_ub" -v d="$max_budget" \
    'BEGIN { exit !(a <= 1e-5 && b <= 1e-5 && c <= 1e-9 && d <= 1e-5) }' ||
    { echo "FAIL: $label differs from 1 rank: $summary"; fail=1; }
  echo "$label vs 1 rank over $rows steps: $summary"
  [ -s "$other/fields_mean.h5" ] || { echo "FAIL: $label wrote no averaged fields"; fail=1; }
}
for ranks in 2 4; do compare "$work/r1" "$work/r$ranks" "$ranks ranks"; done
modern=(scheme.scheme=modern scheme.wall_pressure=extrapolated scheme.wall_velocity=extrapolated)
for ranks in 1 2; do
  run "$ranks" "$work/m$ranks" "${modern[@]}" ||
    { echo "FAIL: modern scheme, $ranks rank(s) exited with $?"; cat "$work/m$ranks.log"; fail=1; }
done
[ $fail -eq 0 ] && compare "$work/m1" "$work/m2" "modern scheme, extrapolated walls, 2 ranks"
# Dummies interpolated between two edge particles (scheme.dummy_pressure_point = 'foot_point')
# in a channel 3 D either side of the body, where the equal-count cut of 2 ranks falls through
# it: the cut moves behind the last edge particle a dummy interpolates to (x = 0.49 D), so that
# a dummy's two edge particles share a rank, and the run agrees with 1 rank (solver tolerance
# 1e-9: in this short channel the 1e-6 of the other runs moves U_b by 5e-9; measured 1e-9 in Cd).
foot=(scheme.scheme=modern scheme.dummy_pressure_point=foot_point geometry.downstream_length=3
      ppe.tolerance=1e-9)
for ranks in 1 2; do
  run "$ranks" "$work/f$ranks" "${foot[@]}" ||
    { echo "FAIL: foot-point dummies, $ranks rank(s) exited with $?"; cat "$work/f$ranks.log"; fail=1; }
done
cut=$(sed -n 's/^ranks: 2 slabs along x, cuts at //p' "$work/f2.log")
awk -v c="$cut" 'BEGIN { exit !(c > 0.4 && c < 0.6) }' ||
  { echo "FAIL: foot-point dummies: the slab cut (x = '$cut') is not just behind the body"; fail=1; }
[ $fail -eq 0 ] && compare "$work/f1" "$work/f2" "foot-point dummies, 2 ranks, the cut moved behind the body"
# Graded resolution (refinement/zones.hpp): a zone around the body, in which particles split
# and out of which they merge during the 40 steps, on 1 and 2 ranks (splits and merges are each
# rank's own; new ids come from a global count): the same particle counts and forces.
graded=(scheme.scheme=modern scheme.shifting=lind2012 refinement.levels=1 refinement.level1_x_min=-1.5 refinement.level1_x_max=3
        refinement.level1_y_min=-1.5 refinement.level1_y_max=1.5 time.max_steps=40)
for ranks in 1 2; do
  run "$ranks" "$work/g$ranks" "${graded[@]}" ||
    { echo "FAIL: graded resolution, $ranks rank(s) exited with $?"; cat "$work/g$ranks.log"; fail=1; }
done
[ $fail -eq 0 ] && compare "$work/g1" "$work/g2" "graded resolution, 2 ranks"
for key in fluid_level0 fluid_level1; do
  a=$(grep "^$key = " "$work/g1/summary.txt"); b=$(grep "^$key = " "$work/g2/summary.txt")
  [ -n "$a" ] && [ "$a" = "$b" ] || { echo "FAIL: graded resolution, 2 ranks: '$b', 1 rank: '$a'"; fail=1; }
done
echo "graded resolution: $(grep -h '^fluid_level' "$work/g1/summary.txt" | tr '\n' ' ')"
# The midpoint rule (scheme.time_integration): neighbours found again after the half step, on
# a halo wide enough for its motion, in the graded run: as on 1 rank.
for ranks in 1 2; do
  run "$ranks" "$work/t$ranks" "${graded[@]}" scheme.time_integration=midpoint ||
    { echo "FAIL: midpoint rule, $ranks rank(s) exited with $?"; cat "$work/t$ranks.log"; fail=1; }
done
[ $fail -eq 0 ] && compare "$work/t1" "$work/t2" "midpoint rule, graded resolution, 2 ranks"
# Slabs re-cut by cost (parallel/domain_decomposition.hpp) at every AMG rebuild step
# (run.rebalance_threshold = 1: at any imbalance), walls moving rank with the cuts: the graded
# run and the foot-point run (whose cuts must keep a dummy's two edge particles on one rank)
# agree with 1 rank as before, and the graded run's pairs are balanced better than uncut.
run 2 "$work/g2r" "${graded[@]}" run.rebalance_threshold=1 ||
  { echo "FAIL: graded resolution re-cut, 2 ranks exited with $?"; cat "$work/g2r.log"; fail=1; }
run 2 "$work/f2r" "${foot[@]}" run.rebalance_threshold=1 ||
  { echo "FAIL: foot-point dummies re-cut, 2 ranks exited with $?"; cat "$work/f2r.log"; fail=1; }
if [ $fail -eq 0 ]; then
  compare "$work/g1" "$work/g2r" "graded resolution, 2 ranks, slabs re-cut by cost"
  compare "$work/f1" "$work/f2r" "foot-point dummies, 2 ranks, slabs re-cut by cost"
  for d in g2r f2r; do
    recuts=$(sed -n 's/^slab_recuts = //p' "$work/$d/summary.txt")
    [ "${recuts:-0}" -gt 0 ] || { echo "FAIL: $d: no slab re-cut (slab_recuts = '$recuts')"; fail=1; }
  done
  uncut=$(sed -n 's/^rank_pairs_max_over_mean = //p' "$work/g2/summary.txt")
  recut=$(sed -n 's/^rank_pairs_max_over_mean = //p' "$work/g2r/summary.txt")
  awk -v a="$uncut" -v b="$recut" 'BEGIN { exit !(b < a && b < 1.01) }' ||
    { echo "FAIL: re-cut pairs max/mean $recut, uncut $uncut"; fail=1; }
  echo "graded resolution, 2 ranks: pairs max/mean $uncut with the initial cut, $recut re-cut by cost"
fi
# The 2-rank restart file holds the whole state: one rank continues it.
run 1 "$work/cont" restart.file="$work/r2/restart.h5" time.max_steps=5 ||
  { echo "FAIL: 1 rank could not continue the 2-rank restart"; cat "$work/cont.log"; fail=1; }
grep -q "^steps = 5$" "$work/cont/summary.txt" 2>/dev/null || { echo "FAIL: continued run did not take 5 steps"; fail=1; }
# On 2 ranks a continuation agrees with the uninterrupted run to the solver tolerance (its
# particle order per rank is not the uninterrupted run's): 17 + 23 steps against 40 straight.
run 2 "$work/leg17" time.max_steps=17 || { echo "FAIL: the 17-step 2-rank leg"; cat "$work/leg17.log"; fail=1; }
run 2 "$work/leg23" time.max_steps=23 restart.file="$work/leg17/restart.h5" ||
  { echo "FAIL: the 2-rank continuation"; cat "$work/leg23.log"; fail=1; }
/usr/bin/python3 - "$work/r2/forces.csv" "$work/leg23/forces.csv" <<'PY' || { echo "FAIL: 2-rank continuation beyond the bound"; fail=1; }
import csv, sys
straight = list(csv.DictReader(open(sys.argv[1])))[17:]
continued = list(csv.DictReader(open(sys.argv[2])))
assert len(straight) == len(continued) == 23, (len(straight), len(continued))
cd = max(abs(float(a["cd"]) - float(b["cd"])) / abs(float(a["cd"])) for a, b in zip(straight, continued))
cl = max(abs(float(a["cl"]) - float(b["cl"])) for a, b in zip(straight, continued))
print(f"2-rank continuation: max relative Cd difference {cd:.2e}, max Cl difference {cl:.2e} (bound 1e-4)")
sys.exit(0 if cd < 1e-4 and cl < 1e-4 else 1)
PY
# A blow-up on 2 ranks: exit 3, one message, the last good state kept.
mpirun -np 2 --bind-to none "$isph" "$input" geometry.downstream_length=7 time.cfl=1 time.visc_coeff=1 \
  time.force_coeff=1 time.max_steps=300 output.directory="$work/blow" >"$work/blow.out" 2>"$work/blow.err"
rc=$?
[ $rc -eq 3 ] || { echo "FAIL: 2-rank blow-up exit status $rc, expected 3"; cat "$work/blow.err"; fail=1; }
[ "$(grep -c "isph: error: blow-up in step" "$work/blow.err")" -eq 1 ] ||
  { echo "FAIL: expected one blow-up message"; cat "$work/blow.err"; fail=1; }
[ -s "$work/blow/restart_last_good.h5" ] || { echo "FAIL: no restart_last_good.h5 from 2 ranks"; fail=1; }
[ $fail -eq 0 ] && echo "ok"
exit $fail
