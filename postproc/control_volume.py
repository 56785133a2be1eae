#!/usr/bin/python3
"""Drag and lift of a steady run by a control-volume momentum balance on its time-averaged
fields (RUN_DIR/fields_mean.h5, the solver's MLS interpolation of the particles to a grid),
beside the solver's pair sum: a third force measure, independent of how the wall particles
carry the force.

For the fluid in a box around the body, in a steady (time-averaged) state, the force of the
fluid on the body is

    F = - sum over the box faces of (rho u (u . n) + p n - tau . n) dS  +  rho F_e (A_box - A_body) e_x

with n the outward normal of the box, tau = mu (grad u + grad u^T), and the driving body force
F_e acting on the fluid inside the box (it acts on the fluid only, so it is part of the
fluid's balance and not of the body's force: ../doc/design.md and the notes on the driving
force). Face integrals by the trapezoidal rule on the grid lines, velocity gradients by
second-order central differences. The time average drops the Reynolds stresses rho <u'u'>,
so the balance is exact for a steady flow only.

usage: control_volume.py RUN_DIR [--boxes "X0,X1,Y0,Y1 ..."]
  boxes in units of D around the body centre (default: three nested boxes, which must agree);
  writes RUN_DIR/control_volume.txt (key = value) and prints it."""
import argparse
import math
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_files import key_values, write_atomically  # noqa: E402

DEFAULT_BOXES = "-1.5,2.5,-1.5,1.5 -1.2,2.0,-1.2,1.2 -1.8,3.0,-1.8,1.8"


def namelist(path):
    """group.key -> text value of a parameters.nml."""
    values, group = {}, None
    for line in open(path):
        s = line.split("!")[0].strip()
        if s.startswith("&"):
            group = s[1:].strip()
        elif "=" in s and group:
            k, v = (p.strip() for p in s.split("=", 1))
            values[f"{group}.{k}"] = v.strip("'\"")
    return values


def face_force(x, y, u, v, p, mu, rho, box):
    """Sum over the box faces of -(rho u (u.n) + p n - tau.n) dS: (F_x, F_y) and its parts.
    The box's sides lie on grid lines (nearest nodes taken); returns the box actually used."""
    i0, i1 = (int(np.argmin(np.abs(x - b))) for b in box[:2])
    j0, j1 = (int(np.argmin(np.abs(y - b))) for b in box[2:])
    if not (0 < i0 < i1 < len(x) - 1 and 0 < j0 < j1 < len(y) - 1):
        raise ValueError(f"box {box} does not fit inside the sampled grid with a node to spare")
    dx, dy = x[1] - x[0], y[1] - y[0]
    # Central differences (arrays are [row j (y), column i (x)]).
    dudx = (u[:, 2:] - u[:, :-2]) / (2 * dx)
    dvdx = (v[:, 2:] - v[:, :-2]) / (2 * dx)
    dudy = (u[2:, :] - u[:-2, :]) / (2 * dy)
    dvdy = (v[2:, :] - v[:-2, :]) / (2 * dy)
    parts = {"flux": np.zeros(2), "pressure": np.zeros(2), "viscous": np.zeros(2)}

    def add(values, length_weights):
        return float(np.sum(values * length_weights))

    def trapezoid_weights(n, h):
        w = np.full(n, h)
        w[0] = w[-1] = 0.5 * h
        return w

    # Vertical faces x = x[i], nodes j0..j1, outward normal -x (left) or +x (right).
    wy = trapezoid_weights(j1 - j0 + 1, dy)
    for i, sign in ((i0, -1.0), (i1, 1.0)):
        js = slice(j0, j1 + 1)
        uu, vv, pp = u[js, i], v[js, i], p[js, i]
        txx = 2 * mu * dudx[js, i - 1]
        txy = mu * (dudy[j0 - 1:j1, i] + dvdx[js, i - 1])
        un = sign * uu
        parts["flux"] -= [add(rho * uu * un, wy), add(rho * vv * un, wy)]
        parts["pressure"] -= [add(pp * sign, wy), 0.0]
        parts["viscous"] += [add(txx * sign, wy), add(txy * sign, wy)]
    # Horizontal faces y = y[j], nodes i0..i1, outward normal -y (bottom) or +y (top).
    wx = trapezoid_weights(i1 - i0 + 1, dx)
    for j, sign in ((j0, -1.0), (j1, 1.0)):
        is_ = slice(i0, i1 + 1)
        uu, vv, pp = u[j, is_], v[j, is_], p[j, is_]
        tyy = 2 * mu * dvdy[j - 1, is_]
        txy = mu * (dudy[j - 1, is_] + dvdx[j, i0 - 1:i1])
        vn = sign * vv
        parts["flux"] -= [add(rho * uu * vn, wx), add(rho * vv * vn, wx)]
        parts["pressure"] -= [0.0, add(pp * sign, wx)]
        parts["viscous"] += [add(txy * sign, wx), add(tyy * sign, wx)]
    used = (x[i0], x[i1], y[j0], y[j1])
    return parts, used


def balance(run, boxes=DEFAULT_BOXES):
    """The balance on each box of `boxes` (text as --boxes): (key = value lines, the boxes' Cd)."""
    for f in ("parameters.nml", "fields_mean.h5", "summary.txt"):
        if not os.path.isfile(os.path.join(run, f)):
            raise SystemExit(f"control_volume.py: {run}/{f} is missing")
    nml = namelist(os.path.join(run, "parameters.nml"))
    D = float(nml["geometry.diameter"])
    rho, u0 = float(nml["physics.density"]), float(nml["physics.bulk_velocity"])
    mu = rho * u0 * D / float(nml["physics.reynolds"])
    body = nml["geometry.body"]
    body_area = {"circle": math.pi * D * D / 4, "square": D * D}.get(body, 0.0)
    summary = key_values(os.path.join(run, "summary.txt"))
    body_force = float(summary["body_force"])  # F_e at the end (steady: its window mean to 0.1 %)
    with h5py.File(os.path.join(run, "fields_mean.h5"), "r") as h:
        x, y, u, v, p = h["x"][:], h["y"][:], h["u"][:], h["v"][:], h["p"][:]
        t_first = float(np.ravel(h["t_first"][()])[0])
        t_last = float(np.ravel(h["t_last"][()])[0])
    scale = 2.0 / (rho * u0 * u0 * D)
    lines = [f"fields = t {t_first:.4g}-{t_last:.4g}", f"body_force = {body_force:.8g}",
             f"cd_pair_sum = {summary.get('cd_window_mean', 'nan')}"]
    cds = []
    for k, text in enumerate(boxes.split(), 1):
        box = [float(c) * D for c in text.split(",")]
        parts, used = face_force(x, y, u, v, p, mu, rho, box)
        if not all(np.all(np.isfinite(parts[name])) for name in parts):
            raise SystemExit(f"control_volume.py: box {text} crosses nodes without fluid (NaN): keep it off the body and walls")
        area = (used[1] - used[0]) * (used[3] - used[2]) - body_area
        drive = np.array([rho * body_force * area, 0.0])
        total = parts["flux"] + parts["pressure"] + parts["viscous"] + drive
        cds.append(total[0] * scale)
        lines += [f"box{k} = {used[0] / D:.4g},{used[1] / D:.4g},{used[2] / D:.4g},{used[3] / D:.4g}",
                  f"box{k}_cd = {total[0] * scale:.6f}", f"box{k}_cl = {total[1] * scale:.6f}",
                  f"box{k}_cd_flux = {parts['flux'][0] * scale:.6f}",
                  f"box{k}_cd_pressure = {parts['pressure'][0] * scale:.6f}",
                  f"box{k}_cd_viscous = {parts['viscous'][0] * scale:.6f}",
                  f"box{k}_cd_body_force = {drive[0] * scale:.6f}"]
    lines += [f"cd_mean = {np.mean(cds):.6f}", f"cd_box_spread = {max(cds) - min(cds):.6f}"]
    return lines, cds


def main():
    parser = argparse.ArgumentParser(prog="control_volume.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", metavar="RUN_DIR")
    parser.add_argument("--boxes", default=DEFAULT_BOXES)
    args = parser.parse_args()
    lines, _ = balance(args.run, args.boxes)
    text = "\n".join(lines) + "\n"
    write_atomically(os.path.join(args.run, "control_volume.txt"), text)
    print(text, end="")


if __name__ == "__main__":
    main()
