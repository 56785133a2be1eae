#!/usr/bin/env bash
# postproc/force_measures.py on a state written by the solver (square and circle, a short
# channel, 2 steps), with its pressure replaced by fields whose force is known:
#   p = 7 (uniform): every measure gives 0 (the pair sum through its level, the surface
#     integral because the MLS fit reproduces constants and the normals close);
#   p = 7 - G x: the surface integral gives the buoyancy-like force G times the body's area,
#     cd_p = 2 G A / D (MLS is exact for linear fields), to 1e-6 relative.
# Usage: force_measures.sh ISPH SOURCE_DIR
set -u
isph=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail=0
for body in square circle; do
  "$isph" "$src/input/${body}_re20.nml" geometry.downstream_length=5 time.max_steps=2 \
    output.directory="$work/$body" >"$work/$body.log" 2>&1 ||
    { echo "FAIL: $body run exited non-zero"; cat "$work/$body.log"; exit 1; }
  /usr/bin/python3 - "$work/$body" "$body" "$src/postproc" <<'PY' || fail=1
import math, sys
import h5py
sys.path.insert(0, sys.argv[3])
import force_measures
run, body = sys.argv[1], sys.argv[2]
real = force_measures.measures(run)
assert math.isfinite(real["cd_p_pair"]) and math.isfinite(real["cd_p_surface"]), real
area = 1.0 if body == "square" else math.pi / 4
G = 0.37
bad = []
for name, field, expected in [("uniform", lambda x: 7.0 + 0 * x, 0.0),
                              ("linear", lambda x: 7.0 - G * x, 2 * G * area)]:
    with h5py.File(run + "/restart.h5", "r+") as state:
        state["p"][:] = field(state["x"][:])
    got = force_measures.measures(run, points=100 if name == "uniform" else 2000)
    if name == "uniform":
        for key in ("cd_p_pair", "cd_p_surface"):
            if abs(got[key]) > 1e-9: bad.append(f"{name}: {key} = {got[key]:.3g}, expected 0")
    else:
        # Exact on the square's faces (MLS reproduces linear fields, midpoint rule on a linear
        # integrand); on the circle the midpoint rule's error is O(points^-2), far below 1e-6 at 8000 points.
        if abs(got["cd_p_surface"] - expected) > 1e-6 * expected:
            bad.append(f"{name}: cd_p_surface = {got['cd_p_surface']:.9f}, expected {expected:.9f}")
    print(f"{body} {name}: cd_p_pair {got['cd_p_pair']:.6g} cd_p_surface {got['cd_p_surface']:.9g} (expected {expected:.9g})")
for b in bad: print("FAIL:", body, b)
sys.exit(1 if bad else 0)
PY
done
/usr/bin/python3 "$src/postproc/force_measures.py" "$work/square" >"$work/cli.txt" 2>&1 &&
  grep -q "^cd_per_unit_level = " "$work/cli.txt" || { echo "FAIL: the command line:"; cat "$work/cli.txt"; fail=1; }
/usr/bin/python3 "$src/postproc/force_measures.py" "$work/none" >"$work/missing.txt" 2>&1 &&
  { echo "FAIL: a missing run folder exited 0"; fail=1; }
[ $fail -eq 0 ] && echo ok
exit $fail
