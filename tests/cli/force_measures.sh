#!/usr/bin/env bash
# postproc/force_measures.py on a state written by the solver (square and circle, a short
# channel, 2 steps), with its pressure replaced by fields whose force is known:
#   p = 7 (uniform): every measure gives 0 (the pair sum through its level, the surface
#     integral because the MLS fit reproduces constants and the normals close);
#   p = 7 - G x: the surface integral gives the buoyancy-like force G times the body's area,
#     cd_p = 2 G A / D (MLS is exact for linear fields), to 1e-6 relative; the edge-particle
#     polygon integral gives G times the polygon's area (the square's; on the circle the
#     inscribed polygon's, by the shoelace formula), to 1e-9;
#   u = k d e_x, d the distance from the surface (circle: all round; square: u = k (|y| - D/2)
#     over the top and bottom faces, 0 beside the front and rear ones): the wall shear is
#     mu k on the faces it acts along, so cd_v_surface = 2 mu k P / (rho U0^2 D), P the
#     perimeter (circle) or 2 D (square), to 1e-9 (the fit's basis holds the field).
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
import numpy as np
sys.path.insert(0, sys.argv[3])
import force_measures
run, body = sys.argv[1], sys.argv[2]
real = force_measures.measures(run)
for key in ("cd_p_pair", "cd_p_surface", "cd_p_edge", "cd_v_surface"):
    assert math.isfinite(real[key]), real
G = 0.37
bad = []
with h5py.File(run + "/restart.h5", "r") as state:
    edge = (state["kind"][:] == force_measures.EDGE) & (state["wall"][:] == force_measures.BODY)
    ex, ey = state["x"][:][edge], state["y"][:][edge]
order = np.argsort(np.arctan2(ey, ex))
ex, ey = ex[order], ey[order]
polygon_area = 0.5 * abs(np.sum(ex * np.roll(ey, -1) - np.roll(ex, -1) * ey))
if body == "square" and abs(polygon_area - 1.0) > 1e-12:
    bad.append(f"the square's edge particles enclose {polygon_area}, not D^2 = 1")
area = 1.0 if body == "square" else math.pi / 4
for name, field, expected in [("uniform", lambda x: 7.0 + 0 * x, 0.0),
                              ("linear", lambda x: 7.0 - G * x, 2 * G * area)]:
    with h5py.File(run + "/restart.h5", "r+") as state:
        state["p"][:] = field(state["x"][:])
    got = force_measures.measures(run, points=100 if name == "uniform" else 2000)
    if name == "uniform":
        for key in ("cd_p_pair", "cd_p_surface", "cd_p_edge"):
            if abs(got[key]) > 1e-9: bad.append(f"{name}: {key} = {got[key]:.3g}, expected 0")
    else:
        if abs(got["cd_p_edge"] - 2 * G * polygon_area) > 1e-9:
            bad.append(f"{name}: cd_p_edge = {got['cd_p_edge']:.12f}, expected {2 * G * polygon_area:.12f}")
        # Exact on the square's faces (MLS reproduces linear fields, midpoint rule on a linear
        # integrand); on the circle the midpoint rule's error is O(points^-2), far below 1e-6 at 8000 points.
        if abs(got["cd_p_surface"] - expected) > 1e-6 * expected:
            bad.append(f"{name}: cd_p_surface = {got['cd_p_surface']:.9f}, expected {expected:.9f}")
    print(f"{body} {name}: cd_p_pair {got['cd_p_pair']:.6g} cd_p_surface {got['cd_p_surface']:.9g} (expected {expected:.9g}) cd_p_edge {got['cd_p_edge']:.9g}")
k = 0.8
with h5py.File(run + "/restart.h5", "r+") as state:
    x, y = state["x"][:], state["y"][:]
    u = k * (np.maximum(np.abs(y) - 0.5, 0.0) if body == "square" else np.hypot(x, y) - 0.5)
    state["u"][:], state["v"][:] = u, 0.0 * u
got = force_measures.measures(run, points=200)
params = force_measures.read_parameters(run + "/parameters.nml")
rho, u0, D = (float(params[k_]) for k_ in ("physics.density", "physics.bulk_velocity", "geometry.diameter"))
mu = rho * u0 * D / float(params["physics.reynolds"])
expected = 2 * mu * k * (2 * D if body == "square" else math.pi * D) / (rho * u0 * u0 * D)
if abs(got["cd_v_surface"] - expected) > 1e-9 * expected:
    bad.append(f"shear: cd_v_surface = {got['cd_v_surface']:.12f}, expected {expected:.12f}")
print(f"{body} shear: cd_v_surface {got['cd_v_surface']:.9g} (expected {expected:.9g})")
for b in bad: print("FAIL:", body, b)
sys.exit(1 if bad else 0)
PY
done
/usr/bin/python3 "$src/postproc/force_measures.py" "$work/square" >"$work/cli.txt" 2>&1 &&
  grep -q "^cd_per_unit_level = " "$work/cli.txt" || { echo "FAIL: the command line:"; cat "$work/cli.txt"; fail=1; }
/usr/bin/python3 "$src/postproc/force_measures.py" "$work/none" >"$work/missing.txt" 2>&1 &&
  { echo "FAIL: a missing run folder exited 0"; fail=1; }
grep -q "no parameters.nml" "$work/missing.txt" && ! grep -q Traceback "$work/missing.txt" ||
  { echo "FAIL: a missing run folder gave no clear message:"; cat "$work/missing.txt"; fail=1; }
/usr/bin/python3 "$src/postproc/force_measures.py" "$work/square" --points many >"$work/points.txt" 2>&1 &&
  { echo "FAIL: --points many exited 0"; fail=1; }
grep -q "whole number" "$work/points.txt" ||
  { echo "FAIL: --points many gave no clear message:"; cat "$work/points.txt"; fail=1; }
/usr/bin/python3 "$src/postproc/force_measures.py" --help | grep -q "^usage:" ||
  { echo "FAIL: --help gave no usage"; fail=1; }
[ $fail -eq 0 ] && echo ok
exit $fail
