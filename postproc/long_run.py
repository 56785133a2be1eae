#!/usr/bin/python3
"""A long run over time (doc/stability.md: the Re = 100 square to t = 520): whether its forces and its
particle distribution hold or drift. Per consecutive window of WINDOW time units from t = 0:
the particle-distribution quality from quality.csv (kernel-sum rms spread, its worst; closest
spacing / dr; divergence error rms, its worst) and, for the windows after the start-up
transient, the force statistics from force_windows.csv (isph-forces --windows: Cd mean and rms,
Cl mean and rms, St of the lift).

usage: long_run.py RUN_DIR WINDOW
RUN_DIR holds a run that has ended (status.txt 'completed'), its quality.csv, and
force_windows.csv written by `isph-forces RUN_DIR --windows WINDOW`. Writes
RUN_DIR/long_run.{md,csv,png} atomically and prints the table; a run that has not ended is
refused (never a table of part of a run).
"""
import csv
import io
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from run_files import run_status, write_atomically  # noqa: E402


def read_columns(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"long_run.py: {path} has no rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def quality_windows(quality, length):
    """Per window [a, a + length): mean and worst of the kernel-sum rms and divergence rms, and
    the closest spacing, over the quality rows whose t lies in it."""
    t = quality["t"]
    windows = []
    a = 0.0
    while a < t[-1]:
        rows = [i for i, ti in enumerate(t) if a <= ti < a + length]
        if rows:
            ks = [quality["kernel_sum_rms"][i] for i in rows]
            div = [quality["divergence_rms"][i] for i in rows]
            windows.append({"a": a, "b": a + length, "samples": len(rows),
                            "kernel_sum_rms": sum(ks) / len(ks), "kernel_sum_rms_max": max(ks),
                            "min_spacing": min(quality["min_spacing"][i] for i in rows),
                            "divergence_rms": sum(div) / len(div), "divergence_rms_max": max(div)})
        a += length
    return windows


def fmt(x, spec):
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else format(x, spec)


def main():
    if len(sys.argv) != 3:
        raise SystemExit("usage: long_run.py RUN_DIR WINDOW")
    run_dir, length = sys.argv[1], float(sys.argv[2])
    if not length > 0:
        raise SystemExit(f"long_run.py: WINDOW must be positive, got {sys.argv[2]}")
    ended, status = run_status(run_dir)
    if not ended:
        raise SystemExit(f"long_run.py: {run_dir}: {status}; no table of part of a run")
    quality = read_columns(os.path.join(run_dir, "quality.csv"))
    forces = read_columns(os.path.join(run_dir, "force_windows.csv"))
    windows = quality_windows(quality, length)
    by_start = {round(a / length): i for i, a in enumerate(forces["window_start"])}
    lines = ["| t | kernel-sum rms (mean / max) | min spacing / dr | divergence rms (mean / max, h/U0) | Cd mean | Cd rms | Cl mean | Cl rms | St |",
             "|---|---|---|---|---|---|---|---|---|"]
    out = io.StringIO()
    w = csv.writer(out)
    w.writerow(["window_start", "window_end", "kernel_sum_rms_mean", "kernel_sum_rms_max", "min_spacing",
                "divergence_rms_mean", "divergence_rms_max", "cd_mean", "cd_rms", "cl_mean", "cl_rms", "st"])
    for q in windows:
        # The force windows start at the transient's end, not on this grid: a force window is
        # shown against the quality window whose start it matches to within 1 % of a window.
        k = by_start.get(round(q["a"] / length))
        if k is not None and abs(forces["window_start"][k] - q["a"]) > 0.01 * length:
            k = None
        f = {name: (forces[name][k] if k is not None else None)
             for name in ("window_start", "cd_mean", "cd_rms", "cl_mean", "cl_rms", "st")}
        lines.append(f"| {q['a']:g}-{q['b']:g} | {q['kernel_sum_rms']:.4f} / {q['kernel_sum_rms_max']:.4f} | "
                     f"{q['min_spacing']:.3f} | {q['divergence_rms']:.2e} / {q['divergence_rms_max']:.2e} | "
                     f"{fmt(f['cd_mean'], '.4f')} | {fmt(f['cd_rms'], '.4f')} | {fmt(f['cl_mean'], '.4f')} | "
                     f"{fmt(f['cl_rms'], '.4f')} | {fmt(f['st'], '.4f')} |")
        w.writerow([q["a"], q["b"], q["kernel_sum_rms"], q["kernel_sum_rms_max"], q["min_spacing"],
                    q["divergence_rms"], q["divergence_rms_max"]] +
                   ["" if f[n] is None else f[n] for n in ("cd_mean", "cd_rms", "cl_mean", "cl_rms", "st")])
    note = (f"\nWindows of {length:g} time units from t = 0 ({status}). Quality from quality.csv (every "
            "output.quality_interval steps); forces from force_windows.csv, windows after the start-up "
            "transient only (- before it); St: the lift's spectral peak, - where a window holds fewer "
            "than 3 periods of it.\n")
    table = "\n".join(lines) + "\n" + note
    write_atomically(os.path.join(run_dir, "long_run.md"), table)
    write_atomically(os.path.join(run_dir, "long_run.csv"), out.getvalue())

    fig, ax = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    ax[0][0].plot(quality["t"], quality["kernel_sum_rms"], lw=0.5)
    ax[0][0].set_ylabel("kernel-sum rms")
    ax[0][1].plot(quality["t"], quality["divergence_rms"], lw=0.5)
    ax[0][1].set_ylabel("divergence rms (h/U0)")
    ax[0][1].set_yscale("log")
    mid = [0.5 * (a + b) for a, b in zip(forces["window_start"], forces["window_end"])]
    ax[1][0].plot(mid, forces["cd_mean"], "o-", label="Cd mean")
    ax[1][0].plot(mid, forces["cl_rms"], "s-", label="Cl rms")
    ax[1][0].set_ylabel("per window")
    ax[1][0].legend()
    st = [(m, s) for m, s in zip(mid, forces["st"]) if not math.isnan(s)]
    if st:
        ax[1][1].plot([m for m, _ in st], [s for _, s in st], "o-")
    ax[1][1].set_ylabel("St (lift)")
    for a in ax[1]:
        a.set_xlabel("t (D/U0)")
    fig.suptitle(os.path.basename(os.path.abspath(run_dir)) + f": {length:g}-unit windows")
    fig.tight_layout()
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=110)
    write_atomically(os.path.join(run_dir, "long_run.png"), png.getvalue())
    print(table, end="")


if __name__ == "__main__":
    main()
