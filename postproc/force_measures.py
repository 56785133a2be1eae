#!/usr/bin/env python3
"""Pressure drag of one state measured three ways, to show how much of a Cd error is the force
measure rather than the flow (doc/validation.md, "The force measure").

Usage: postproc/force_measures.py RUN_DIR [--points N]
Reads RUN_DIR/restart.h5 (the run's last state) and RUN_DIR/parameters.nml; prints key = value:
  cd_p_pair              the solver's measure (doc/design.md, "Reading of the paper"): the pair forces
                         of the fluid on the body's wall particles, sum V^2 (p_a + p_b - 2 p_0)
                         grad W_ab, p_0 the body's mean edge pressure (forces.csv's cd_p, here on
                         the restart positions, which the last step's move has already shifted)
  cd_p_pair_level_zero   the same sum with p_0 = 0
  cd_per_unit_level      -d cd_p_pair / d p_0: the drag a uniform pressure of 1 would exert
                         through the pair sum; 0 for a closed body in the continuum
  front_weight_per_D,    the x-force of a unit pressure through the pairs of the fluid particles
  rear_weight_per_D      with x < 0 (x > 0), over D: +1 (-1) in the continuum if the interface
                         were the surface; the particle interface lies half a spacing outside it
                         (edge particles sit on the surface), which adds about dr/D on each side
                         and the corners; cd_per_unit_level is 2 (front + rear), so a front weight
                         larger than minus the rear one means the pair sum counts the front
                         pressure more than the rear
  front_gap_dr,          square only: mean distance of the first fluid layer from the front
  rear_gap_dr            (rear) face, in dr
  cd_p_surface           -2/(rho U0^2 D) \\oint p n_x ds with p at N points on the true surface
                         (N a side of the square, 4N on the circle; N = 400) from a linear
                         moving-least-squares fit to the fluid particles within the kernel
                         support (kernel-weighted): level-free and independent of the gap, but it
                         smooths the pressure peaks over the support
  cd_p_edge              -2/(rho U0^2 D) \\oint p n_x ds on the polygon through the body's edge
                         particles (which sit on the surface, doc/design.md) with
                         their own PPE pressures, trapezoidal rule: level-free (the polygon's n ds
                         sum to 0) and exact for a linear pressure on the polygon, whose area is the
                         body's (square) or the inscribed polygon's (circle)
  cd_v_surface           2/(rho U0^2 D) \\oint mu du_x/dn ds at the surface points: at a no-slip wall
                         the viscous traction is mu du/dn; du/dn from a kernel-weighted least-squares
                         fit u = g d + c d^2 + e d s to the fluid particles (d: distance from the
                         surface, s: along it; u = 0 on the surface built in; on the square only the
                         fluid over the same face), so it sits on the true surface, unlike the pair
                         sum (forces.csv's cd_v), whose interface is half a spacing outside it
  cd_surface             cd_p_edge + cd_v_surface: the drag with both parts on the true surface
"""
import math
import os
import sys

import numpy as np

try:
    import h5py
except ImportError:  # pragma: no cover
    sys.exit("force_measures.py: needs python3-h5py (run/setup installs it)")

KERNELS = {  # (support in h, sigma, f(q)) as in src/sph/kernels.hpp (2-D)
    "quintic": (3.0, 7.0 / (478.0 * math.pi),
                lambda q: np.maximum(3 - q, 0) ** 5 - 6 * np.maximum(2 - q, 0) ** 5 + 15 * np.maximum(1 - q, 0) ** 5),
    "cubic": (2.0, 10.0 / (7.0 * math.pi),
              lambda q: np.where(q < 1, 1 - 1.5 * q * q + 0.75 * q ** 3, 0.25 * np.maximum(2 - q, 0) ** 3)),
    "wendland2": (2.0, 7.0 / (4.0 * math.pi),
                  lambda q: np.maximum(1 - 0.5 * q, 0) ** 4 * (2 * q + 1)),
}
KERNEL_DF_OVER_Q = {  # f'(q) / q
    "quintic": lambda q: -5 * (np.maximum(3 - q, 0) ** 4 - 6 * np.maximum(2 - q, 0) ** 4
                               + 15 * np.maximum(1 - q, 0) ** 4) / q,
    "cubic": lambda q: np.where(q < 1, -3 + 2.25 * q, -0.75 * np.maximum(2 - q, 0) ** 2 / q),
    "wendland2": lambda q: -5 * np.maximum(1 - 0.5 * q, 0) ** 3,
}
FLUID, EDGE = 0, 1
BODY = 3


def read_parameters(path):
    """group.key -> value (strings unquoted) from a resolved parameters.nml."""
    values, group = {}, ""
    for line in open(path):
        line = line.split("!", 1)[0].strip()
        if line.startswith("&"):
            group = line[1:]
        elif "=" in line:
            key, value = (s.strip() for s in line.split("=", 1))
            values[f"{group}.{key}"] = value.strip("'\"")
    return values


def surface_points(body, diameter, points):
    """Quadrature points, outward normals and arc lengths of the body surface (centred at 0)."""
    half = 0.5 * diameter
    if body == "square":
        s = ((np.arange(points) + 0.5) / points - 0.5) * diameter
        xy, normal = [], []
        for nx, ny in [(-1, 0), (1, 0), (0, -1), (0, 1)]:
            xy.append(np.c_[half * nx + s * abs(ny), half * ny + s * abs(nx)])
            normal.append(np.tile([nx, ny], (points, 1)))
        return np.vstack(xy), np.vstack(normal), np.full(4 * points, diameter / points)
    theta = (np.arange(4 * points) + 0.5) / (4 * points) * 2 * math.pi
    normal = np.c_[np.cos(theta), np.sin(theta)]
    return half * normal, normal, np.full(4 * points, math.pi * diameter / (4 * points))


def edge_polygon_normals(x, y):
    """Order the body's edge particles round the body (centred at 0) and give each the outward
    n ds of the polygon through them: half the chord between its two neighbours, turned out."""
    order = np.argsort(np.arctan2(y, x))
    xs, ys = x[order], y[order]
    return order, 0.5 * (np.roll(ys, -1) - np.roll(ys, 1)), -0.5 * (np.roll(xs, -1) - np.roll(xs, 1))


def wall_coordinates(body, diameter, point, normal, fx, fy):
    """Distance d from the surface and offset s along it of fluid particles (fx, fy) seen from a
    surface point, and which of them belong to that point's stretch of wall (d > 0; on the square
    only the fluid over the same face, so that a face's fit never sees the flow past a corner)."""
    half = 0.5 * diameter
    if body == "circle":
        radius = np.hypot(fx, fy)
        angle = np.arctan2(fx * normal[1] - fy * normal[0], fx * normal[0] + fy * normal[1])
        d, s = radius - half, -half * angle
        return d, s, d > 0
    tangent = np.array([-normal[1], normal[0]])
    d = (fx - point[0]) * normal[0] + (fy - point[1]) * normal[1]
    along = fx * tangent[0] + fy * tangent[1]
    return d, along - (point[0] * tangent[0] + point[1] * tangent[1]), (d > 0) & (np.abs(along) <= half)


def wall_shear(body, diameter, pts, normal, fx, fy, fu, fv, radius, h, f):
    """du/dn (both components) at each surface point from the fit u = g d + c d^2 + e d s."""
    gradient = np.zeros((len(pts), 2))
    for i, (q, n) in enumerate(zip(pts, normal)):
        near = np.where(np.hypot(fx - q[0], fy - q[1]) < radius)[0]
        d, s, own = wall_coordinates(body, diameter, q, n, fx[near], fy[near])
        near, d, s = near[own], d[own], s[own]
        weight = f(np.hypot(fx[near] - q[0], fy[near] - q[1]) / h)
        basis = np.c_[d, d * d, d * s]
        moment = basis.T @ (weight[:, None] * basis)
        rhs = basis.T @ (weight[:, None] * np.c_[fu[near], fv[near]])
        gradient[i] = np.linalg.solve(moment, rhs)[0]
    return gradient


def measures(run_dir, points=400):
    p_ = read_parameters(f"{run_dir}/parameters.nml")
    body = p_["geometry.body"]
    if body not in ("square", "circle"):
        raise SystemExit(f"force_measures.py: {run_dir}: no body (geometry.body = '{body}')")
    diameter, dr = float(p_["geometry.diameter"]), float(p_["geometry.dr"])
    rho, u0 = float(p_["physics.density"]), float(p_["physics.bulk_velocity"])
    kernel = p_["scheme.kernel"]
    h = float(p_["scheme.h_over_dr"]) * dr
    support, sigma, f = KERNELS[kernel]
    radius = support * h
    with h5py.File(f"{run_dir}/restart.h5", "r") as state:
        x, y, p = state["x"][:], state["y"][:], state["p"][:]
        u, v = state["u"][:], state["v"][:]
        kind, wall = state["kind"][:], state["wall"][:]
    volume = dr * dr
    scale = 2.0 / (rho * u0 * u0 * diameter)
    reach = 0.5 * diameter * math.sqrt(2) + radius
    near = np.hypot(x, y) < reach + radius
    fluid = np.where(near & (kind == FLUID))[0]
    solid = np.where(near & (wall == BODY))[0]
    edge_level = p[(kind == EDGE) & (wall == BODY)].mean()

    # Pair sums over fluid (a) - body (b) pairs, in chunks of fluid particles; grad_a W_ab = r_ab F(r).
    force_x = 0.0
    unit_x = np.zeros(len(fluid))  # per fluid particle: the x-force through its pairs if p = 1
    for lo in range(0, len(fluid), 500):
        a = fluid[lo:lo + 500]
        rx = x[a][:, None] - x[solid][None, :]
        ry = y[a][:, None] - y[solid][None, :]
        r = np.hypot(rx, ry)
        F = np.where(r < radius, sigma * KERNEL_DF_OVER_Q[kernel](np.maximum(r, 1e-12) / h) / h ** 4, 0.0)
        force_x += volume * volume * np.sum((p[a][:, None] + p[solid][None, :]) * F * rx)  # m V / rho
        unit_x[lo:lo + 500] = volume * volume * np.sum(2 * F * rx, axis=1)
    cd_pair_zero = scale * force_x
    cd_per_level = scale * unit_x.sum()
    out = {
        "cd_p_pair": cd_pair_zero - edge_level * cd_per_level,
        "cd_p_pair_level_zero": cd_pair_zero,
        "edge_level": edge_level,
        "cd_per_unit_level": cd_per_level,
        # A unit pressure's x-force through the fluid ahead of / behind the body (docstring).
        "front_weight_per_D": unit_x[x[fluid] < 0].sum() / diameter,
        "rear_weight_per_D": unit_x[x[fluid] > 0].sum() / diameter,
    }
    if body == "square":
        half = 0.5 * diameter
        first = np.abs(y[fluid]) < half
        gap_front = -half - x[fluid][first & (x[fluid] < -half) & (x[fluid] > -half - 1.5 * dr)]
        gap_rear = x[fluid][first & (x[fluid] > half) & (x[fluid] < half + 1.5 * dr)] - half
        out["front_gap_dr"] = gap_front.mean() / dr if len(gap_front) else float("nan")
        out["rear_gap_dr"] = gap_rear.mean() / dr if len(gap_rear) else float("nan")

    # Surface pressure by linear MLS from the fluid particles alone.
    pts, normal, ds = surface_points(body, diameter, points)
    surface_p = np.empty(len(pts))
    for lo in range(0, len(pts), 100):
        q = pts[lo:lo + 100]
        dx = x[fluid][None, :] - q[:, 0][:, None]
        dy = y[fluid][None, :] - q[:, 1][:, None]
        dist = np.hypot(dx, dy)
        weight = np.where(dist < radius, f(dist / h), 0.0)
        basis = np.stack([np.ones_like(dx), dx, dy], axis=-1)  # (points, fluid, 3)
        moment = np.einsum("pf,pfi,pfj->pij", weight, basis, basis)
        rhs = np.einsum("pf,pfi,f->pi", weight, basis, p[fluid])
        surface_p[lo:lo + 100] = np.linalg.solve(moment, rhs[..., None])[:, 0, 0]
    out["cd_p_surface"] = -scale * np.sum(surface_p * normal[:, 0] * ds)
    out["surface_points"] = len(pts)

    # The edge particles' own pressures on the polygon through them.
    edge = np.where((kind == EDGE) & (wall == BODY))[0]
    order, ndx, _ = edge_polygon_normals(x[edge], y[edge])
    out["cd_p_edge"] = -scale * np.sum(p[edge][order] * ndx)

    # Wall shear on the true surface: traction mu du/dn at a no-slip wall.
    viscosity = rho * u0 * diameter / float(p_["physics.reynolds"])
    shear = wall_shear(body, diameter, pts, normal, x[fluid], y[fluid], u[fluid], v[fluid], radius, h, f)
    out["cd_v_surface"] = scale * viscosity * np.sum(shear[:, 0] * ds)
    out["cd_surface"] = out["cd_p_edge"] + out["cd_v_surface"]
    return out


USAGE = "usage: postproc/force_measures.py RUN_DIR [--points N]"


def main(argv):
    if len(argv) == 2 and argv[1] in ("-h", "--help"):
        print(USAGE)
        return
    if len(argv) not in (2, 4) or (len(argv) == 4 and argv[2] != "--points"):
        sys.exit(USAGE)
    try:
        points = int(argv[3]) if len(argv) == 4 else 400
    except ValueError:
        sys.exit(f"force_measures.py: --points wants a whole number, not '{argv[3]}'\n{USAGE}")
    if points < 8:
        sys.exit(f"force_measures.py: --points {points}: at least 8 surface points\n{USAGE}")
    for name in ("parameters.nml", "restart.h5"):
        if not os.path.isfile(os.path.join(argv[1], name)):
            sys.exit(f"force_measures.py: {argv[1]}: no {name} (RUN_DIR is a finished run's output folder)")
    for key, value in measures(argv[1], points).items():
        print(f"{key} = {value:.6g}" if isinstance(value, float) else f"{key} = {value}")


if __name__ == "__main__":
    main(sys.argv)
