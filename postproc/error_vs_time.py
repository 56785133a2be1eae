#!/usr/bin/python3
"""Error against run time: |Cd - Cd_ref| and |Lr - Lr_ref| of finished steady runs against their
wall-clock time, per scheme and resolution, with the Pareto front (no other run both faster and
more accurate) marked.

usage: error_vs_time.py OUT_DIR RUN_DIR [RUN_DIR ...]
Each RUN_DIR holds a finished run (summary.txt, parameters.nml) and its post-processing
(force_stats.txt from isph-forces, recirculation.txt from isph-recirculation), and a file
`label.txt` with three lines: case (circle_re20 | square_re20), scheme label, dr/D, and an
optional fourth: the run folder whose final state started this one (run/error_vs_time
--sequence). The wall time of such a run counts the whole chain of runs it took.
Writes OUT_DIR/error_vs_time.{md,csv,png} atomically and prints the table. A run that did not
finish is listed as such, never with numbers.
"""
import csv
import io
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from control_volume import balance  # noqa: E402
from force_measures import measures  # noqa: E402
from richardson import extrapolate  # noqa: E402
from run_files import key_values, run_status, run_wall, write_atomically  # noqa: E402

# Grid-converged finite-volume values of this geometry, external references (not computed here):
# periodic channel 5 D high, body centred, constant bulk velocity U0, L_D = 28 D.
REFERENCE = {
    "circle_re20": {"cd": (4.640, 0.004), "lr": (0.942, 0.004)},
    "square_re20": {"cd": (5.445, 0.015), "lr": (1.161, 0.005)},
}


def read_label(run_dir):
    with open(os.path.join(run_dir, "label.txt")) as f:
        lines = [line.strip() for line in f.readlines()] + [""]
    return lines[0], lines[1], float(lines[2]), lines[3]


def chain_wall(run_dir):
    """Wall seconds of the runs before this one in its chain of starts (0 for a fresh start)."""
    source = read_label(run_dir)[3]
    if not source:
        return 0.0
    summary = key_values(os.path.join(source, "summary.txt"))
    if "wall_seconds" not in summary:
        raise SystemExit(f"error_vs_time.py: {run_dir} started from {source}, which has no summary.txt")
    return run_wall(summary) + chain_wall(source)


def load(run_dir):
    case, scheme, dr, source = read_label(run_dir)
    row = {"run": os.path.basename(run_dir.rstrip("/")), "case": case, "scheme": scheme,
           "dr": dr, "ok": False, "source": os.path.basename(source.rstrip("/")),
           "start": f"D/{round(1 / read_label(source)[2])} state" if source else "Poiseuille"}
    ended, status = run_status(run_dir)
    summary = key_values(os.path.join(run_dir, "summary.txt"))
    forces = key_values(os.path.join(run_dir, "force_stats.txt"))
    recirc = key_values(os.path.join(run_dir, "recirculation.txt"))
    if not ended or "cd_mean" not in forces or "lr" not in recirc:
        row["status"] = status
        return row
    ref = REFERENCE[case]
    row.update(ok=True, status="completed",
               particles=int(summary["fluid"]) + int(summary["edge"]) + int(summary["dummy"]),
               ranks=int(summary.get("ranks", "1")), own_wall=run_wall(summary),
               wall=run_wall(summary) + chain_wall(run_dir),
               steps=int(summary.get("total_steps", summary["steps"])), cd=float(forces["cd_mean"]), lr=float(recirc["lr"]))
    row["cd_drift"] = window_drift(run_dir, float(forces["window_start"]), float(forces["window_end"]))
    row["cd_error"] = (row["cd"] - ref["cd"][0]) / ref["cd"][0]
    row["lr_error"] = (row["lr"] - ref["lr"][0]) / ref["lr"][0]
    row["cd_cv"], row["cd_cv_spread"], row["cd_surface"] = other_measures(run_dir)
    for key in ("cd_cv", "cd_surface"):
        row[key + "_error"] = (row[key] - ref["cd"][0]) / ref["cd"][0]
    return row


def other_measures(run_dir):
    """The drag by the two measures that do not go through the wall particles (doc/accuracy_studies.md,
    "Three force measures on the same states"): the control-volume balance on the window's averaged
    fields (mean over control_volume.py's three boxes, and their spread) and the true-surface
    integral, the solver's window mean (forces.csv cd_surface) where the run has it, else
    force_measures.py's cd_surface on the last state; NaN where a run lacks their input (a graded
    run without the solver's column too: force_measures.py takes one spacing)."""
    nan = float("nan")
    try:
        _, cds = balance(run_dir)
        cv, spread = sum(cds) / len(cds), max(cds) - min(cds)
    except (SystemExit, KeyError, OSError, ValueError):
        cv, spread = nan, nan
    stats = key_values(os.path.join(run_dir, "force_stats.txt"))
    if "cd_surface_mean" in stats:  # the solver's own, over the window
        return cv, spread, float(stats["cd_surface_mean"])
    try:
        graded = "fluid_level1" in key_values(os.path.join(run_dir, "summary.txt"))
        surface = nan if graded else measures(run_dir)["cd_surface"]
    except (SystemExit, KeyError, OSError, ValueError, IndexError):
        surface = nan
    return cv, spread, surface


def window_drift(run_dir, start, end):
    """Relative change of the mean Cd from the window before the averaging window to the
    averaging window (the same length): how far the statistic still moves."""
    length = end - start
    sums = {0: [0.0, 0], 1: [0.0, 0]}
    with open(os.path.join(run_dir, "forces.csv")) as f:
        for r in csv.DictReader(f):
            t = float(r["t"])
            k = 0 if start - length <= t < start else 1 if start <= t <= end else None
            if k is not None:
                sums[k][0] += float(r["cd"])
                sums[k][1] += 1
    if sums[0][1] == 0 or sums[1][1] == 0:
        return float("nan")
    before, last = sums[0][0] / sums[0][1], sums[1][0] / sums[1][1]
    return (last - before) / last


def measure_cell(value, error, spread=None):
    if math.isnan(value):
        return "-"
    cell = f"{value:.3f} ({spread:.3f})" if spread is not None else f"{value:.3f}"
    return cell + f" {100 * error:+.1f} %"


def pareto(rows, key):
    """Runs that no other run of the same case beats in both wall time and |error|."""
    front = set()
    for r in rows:
        dominated = any(o is not r and o["case"] == r["case"] and o["wall"] <= r["wall"] and
                        abs(o[key]) <= abs(r[key]) and (o["wall"] < r["wall"] or abs(o[key]) < abs(r[key]))
                        for o in rows)
        if not dominated:
            front.add(r["run"])
    return front


def series(done):
    """Per case and scheme, one run per resolution, coarse to fine: where a resolution has a
    fresh and a sequenced run, the one the next finer run started from (else the fresh one)."""
    out = {}
    for case in sorted({r["case"] for r in done}):
        for scheme in sorted({r["scheme"] for r in done}):
            runs = [r for r in done if r["case"] == case and r["scheme"] == scheme]
            sources = {r["source"] for r in runs}
            chosen = {}
            for r in sorted(runs, key=lambda r: (r["run"] not in sources, r["start"] != "Poiseuille")):
                chosen.setdefault(r["dr"], r)
            if chosen:
                out[(case, scheme)] = [chosen[dr] for dr in sorted(chosen, reverse=True)]
    return out


def observed_orders(done):
    """Order of convergence of |Cd| and |Lr| error between successive resolutions of one case
    and scheme: p = log(|e_coarse| / |e_fine|) / log(dr_coarse / dr_fine), the errors taken
    against the references (so two resolutions give one order); with three resolutions refined
    by the same ratio also the reference-free order from the differences of the values,
    p = log((f1 - f2) / (f2 - f3)) / log(ratio), with the Richardson limit (richardson.py)."""
    lines = []
    for (case, scheme), runs in series(done).items():
        for coarse, fine in zip(runs, runs[1:]):
            parts = []
            for key, name in (("cd_error", "Cd"), ("lr_error", "Lr")):
                ec, ef = abs(coarse[key]), abs(fine[key])
                order = math.log(ec / ef) / math.log(coarse["dr"] / fine["dr"]) if ec > 0 and ef > 0 else float("nan")
                parts.append(f"{name} {order:.1f}")
            lines.append(f"- {case} {scheme}, D/{round(1 / coarse['dr'])} -> D/{round(1 / fine['dr'])}: " + ", ".join(parts))
        for a, b, c in zip(runs, runs[1:], runs[2:]):
            ratio = a["dr"] / b["dr"]
            if abs(b["dr"] / c["dr"] - ratio) > 1e-6 * ratio:
                continue
            parts = []
            for key, name in (("cd", "Cd"), ("cd_cv", "Cd (control volume)"), ("cd_surface", "Cd (surface)"), ("lr", "Lr")):
                if any(math.isnan(r[key]) for r in (a, b, c)):
                    continue
                result = extrapolate(a[key], b[key], c[key], ratio)
                if result is None:
                    parts.append(f"{name} - (differences change sign: not in the asymptotic range)")
                    continue
                order, limit = result
                reference = REFERENCE.get(case, {}).get(key[:2], (None,))[0]
                against = f", {100 * (limit - reference) / reference:+.1f} %" if reference else ""
                parts.append(f"{name} {order:.1f} towards {limit:.4f}{against}")
            lines.append(f"- {case} {scheme}, D/{round(1 / a['dr'])}, D/{round(1 / b['dr'])}, D/{round(1 / c['dr'])}, "
                         "from the values alone: " + ", ".join(parts))
    return lines


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out_dir, dirs = sys.argv[1], sys.argv[2:]
    rows = [load(d) for d in dirs]
    done = [r for r in rows if r["ok"]]
    front_cd, front_lr = pareto(done, "cd_error"), pareto(done, "lr_error")
    lines = ["| case | scheme | dr/D | start | particles | ranks | steps | wall time | ms/step | Cd | Cd window drift | Cd error | "
             "Cd control volume (box spread) | Cd surface | Lr | Lr error | Pareto (Cd / Lr) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    table = io.StringIO()
    w = csv.writer(table)
    w.writerow(["case", "scheme", "dr", "start", "particles", "ranks", "steps", "wall_seconds", "own_wall_seconds",
                "ms_per_step", "cd", "cd_window_drift", "cd_error", "cd_control_volume", "cd_control_volume_spread",
                "cd_surface", "lr", "lr_error", "pareto_cd", "pareto_lr", "status"])
    for r in sorted(rows, key=lambda r: (r["case"], r["scheme"], -r["dr"], r["start"])):
        if not r["ok"]:
            lines.append(f"| {r['case']} | {r['scheme']} | {r['dr']:g} | {r['start']} | - | - | - | - | - | - | - | - | - | - | - | - | {r['status']} |")
            w.writerow([r["case"], r["scheme"], r["dr"], r["start"]] + [""] * 16 + [r["status"]])
            continue
        mark = ("yes" if r["run"] in front_cd else "-") + " / " + ("yes" if r["run"] in front_lr else "-")
        wall = f"{r['wall'] / 60:.1f} min"
        if r["wall"] > r["own_wall"]:
            wall += f" ({r['own_wall'] / 60:.1f} + {(r['wall'] - r['own_wall']) / 60:.1f} before)"
        lines.append(f"| {r['case']} | {r['scheme']} | {r['dr']:g} | {r['start']} | {r['particles']} | {r['ranks']} | "
                     f"{r['steps']} | {wall} | {1000 * r['own_wall'] / r['steps']:.1f} | {r['cd']:.3f} | "
                     f"{100 * r['cd_drift']:+.2f} % | {100 * r['cd_error']:+.1f} % | "
                     f"{measure_cell(r['cd_cv'], r['cd_cv_error'], r['cd_cv_spread'])} | "
                     f"{measure_cell(r['cd_surface'], r['cd_surface_error'])} | "
                     f"{r['lr']:.3f} | {100 * r['lr_error']:+.1f} % | {mark} |")
        w.writerow([r["case"], r["scheme"], r["dr"], r["start"], r["particles"], r["ranks"], r["steps"],
                    f"{r['wall']:.1f}", f"{r['own_wall']:.1f}", f"{1000 * r['own_wall'] / r['steps']:.2f}", f"{r['cd']:.5f}",
                    f"{r['cd_drift']:.5f}", f"{r['cd_error']:.5f}", f"{r['cd_cv']:.5f}", f"{r['cd_cv_spread']:.5f}",
                    f"{r['cd_surface']:.5f}", f"{r['lr']:.5f}",
                    f"{r['lr_error']:.5f}", r["run"] in front_cd, r["run"] in front_lr, r["status"]])
    md = "\n".join(lines) + "\n\nCd: the solver's pair sum (forces.csv), mean over the averaging window (the steady " \
         "window); window drift: its change from the window before, of the same length. Cd control volume: the momentum " \
         "balance on the fields averaged over that window (postproc/control_volume.py, mean of three boxes); Cd surface: " \
         "the true-surface integral (the window mean of forces.csv cd_surface, or postproc/force_measures.py's cd_surface on the last state for runs without that column); both with their error " \
         "against the reference. Lr from the fields averaged over the same window. Start: the " \
         "Poiseuille profile, or the final state of the coarser run named (wall time: this run + the runs before it).\n\nReferences (finite volume, converged, external): " + "; ".join(
        f"{c}: Cd {v['cd'][0]} +- {v['cd'][1]}, Lr {v['lr'][0]} +- {v['lr'][1]}" for c, v in REFERENCE.items()) + "\n"
    orders = observed_orders(done)
    if orders:
        md += "\nObserved orders of convergence of the errors (two resolutions give one number, with the " \
              "run-to-run noise of the steady window in it):\n\n" + "\n".join(orders) + "\n"
    os.makedirs(out_dir, exist_ok=True)
    write_atomically(os.path.join(out_dir, "error_vs_time.md"), md)
    write_atomically(os.path.join(out_dir, "error_vs_time.csv"), table.getvalue())

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.3))
    for ax, key, front, name in ((axes[0], "cd_error", front_cd, "Cd"), (axes[1], "lr_error", front_lr, "Lr")):
        for case, marker in (("circle_re20", "o"), ("square_re20", "s")):
            for scheme in sorted({r["scheme"] for r in done}):
                pts = sorted((r["wall"], max(abs(r[key]), 1e-4), r) for r in done
                             if r["case"] == case and r["scheme"] == scheme)
                if not pts:
                    continue
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker + "-", label=f"{case} {scheme}")
                for t, e, r in pts:
                    ax.annotate(f"D/{round(1 / r['dr'])}", (t, e), textcoords="offset points", xytext=(4, 4), fontsize=7)
            fr = sorted((r["wall"], max(abs(r[key]), 1e-4)) for r in done if r["case"] == case and r["run"] in front)
            if fr:
                ax.plot([p[0] for p in fr], [p[1] for p in fr], "k:", lw=1)
                ax.scatter([p[0] for p in fr], [p[1] for p in fr], s=120, facecolors="none", edgecolors="k")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel(f"|{name} error| (relative)")
        ax.set_title(f"{name}: error against run time (circled: Pareto front)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    write_atomically(os.path.join(out_dir, "error_vs_time.png"), buf.getvalue())
    print(md)


if __name__ == "__main__":
    main()
