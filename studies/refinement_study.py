#!/usr/bin/python3
"""The table of studies/refinement_study: each graded run beside the uniform D/40 run of the
same case and scheme, with particles, steps, wall time (the D/20 run it starts from included),
Cd (mean over the steady window; the pair sum the solver reports and the surface integral of
force_stats.txt, cd_surface_mean) and Lr, and the graded run's share of the uniform run's
particles and wall time and its Cd and Lr differences.
The uniform D/40 rows are those of doc/validation.md, "Accuracy against run time"
(`run/error_vs_time --drs "0.1 0.05 0.025" --sequence ...`, modern scheme, from the D/20 state),
or those of the run folders given with --uniform (a run/error_vs_time folder: its label.txt
names the case and the run it started from, whose wall time counts too), e.g. the uniform D/40
run with the graded runs' corrected viscous sum (scheme label modern_visccorr).
usage: refinement_study.py OUT [--uniform RUN_DIR ...] RUN_DIR...   writes OUT/refinement_study.md
and .csv (rows in the order given; RUN_DIR may lie under another OUT, e.g. an earlier code's runs)"""
import math
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "postproc"))
from error_vs_time import chain_wall, read_label  # noqa: E402
from run_files import key_values, run_status, run_wall, write_atomically, write_csv_atomically  # noqa: E402

# Uniform D/40, modern scheme, from the D/20 state, 2 ranks (doc/validation.md): particles,
# steps, wall minutes (the D/20 run before included), Cd, Lr.
UNIFORM_D40 = {
    "circle_re20": dict(particles=258413, steps=8792, wall_min=192.6, cd=4.556, lr=0.963),
    "square_re20": dict(particles=258199, steps=7717, wall_min=207.6, cd=5.378, lr=1.186),
}


def resolution_label(run_dir):
    """'graded D/10-D/20-D/40' from the run's parameters.nml: the spacing per diameter by level."""
    values = {}
    with open(os.path.join(run_dir, "parameters.nml")) as f:
        for line in f:
            m = re.match(r"\s*(\w+)\s*=\s*([-+0-9.eE]+)\s*$", line)
            if m:
                values[m.group(1)] = float(m.group(2))
    per_d = values["diameter"] / values["dr"]
    resampling = "plain"  # a parameters.nml without the key: a build whose one rule is 'plain'
    strays = "wait"  # without the key: strays wait
    correction = "renormalised"  # the modern preset's
    with open(os.path.join(run_dir, "parameters.nml")) as f:
        for line in f:
            m = re.match(r"\s*(resampling|strays|gradient_correction)\s*=\s*'(\w+)'", line)
            if m and m.group(1) == "resampling":
                resampling = m.group(2)
            elif m and m.group(1) == "strays":
                strays = m.group(2)
            elif m:
                correction = m.group(2)
    levels = "-".join(f"D/{per_d * 2 ** level:g}" for level in range(int(values.get("levels", 0)) + 1))
    return (f"graded {levels}, {resampling} resampling" + (", strays absorbed" if strays == "absorb" else "")
            + (f", gradient correction {correction}" if correction != "renormalised" else ""))


def uniform_row(run_dir):
    """(case, the uniform reference row) from a finished run/error_vs_time run folder."""
    case, scheme, dr, _ = read_label(run_dir)
    ended, status = run_status(run_dir)
    if not ended:
        sys.exit(f"refinement_study.py: the uniform run {run_dir} has not ended ({status})")
    p = key_values(os.path.join(run_dir, "summary.txt"))
    r = key_values(os.path.join(run_dir, "recirculation.txt"))
    return case, dict(particles=int(p["fluid"]) + int(p["edge"]) + int(p["dummy"]), steps=int(p["total_steps"]),
                      wall_min=(run_wall(p) + chain_wall(run_dir)) / 60, cd=float(p["cd_window_mean"]),
                      cd_surface=surface_cd(run_dir),
                      lr=float(r.get("lr", "nan")), label=f"uniform D/{round(1 / dr)}, {scheme}",
                      source=os.path.basename(run_dir.rstrip("/")))


def surface_cd(run_dir):
    """The surface-integral Cd over the steady window (force_stats.txt), NaN without it."""
    return float(key_values(os.path.join(run_dir, "force_stats.txt")).get("cd_surface_mean", "nan"))


def cell(value, digits):
    return f"{value:.{digits}f}" if math.isfinite(value) else "-"


def main():
    args = sys.argv[1:]
    uniform = {}
    while len(args) >= 2 and args[1] == "--uniform":
        case, row = uniform_row(args[2])
        uniform[case] = row
        del args[1:3]
    if len(args) < 2:
        sys.exit(__doc__)
    out, run_dirs = args[0], args[1:]
    md = ["| case | resolution | particles (share) | steps | wall time (share) | Cd (difference) | Cd, surface integral "
          "| Lr (difference) | status |",
          "|---|---|---|---|---|---|---|---|---|"]
    rows = []
    shown = set()  # cases whose uniform row is in the table
    for d in run_dirs:
        case = re.sub(r"_graded.*$", "", os.path.basename(d.rstrip("/")))
        ref = uniform.get(case, UNIFORM_D40.get(case))
        ended, status = run_status(d)
        if ref and case not in shown:
            shown.add(case)
            wall = f"{ref['wall_min']:.1f} min" if ref["wall_min"] else "-"
            md.append(f"| {case} | {ref.get('label', 'uniform D/40')} | {ref['particles']} | {ref['steps'] or '-'} | {wall} | "
                      f"{ref['cd']:.3f} | {cell(ref.get('cd_surface', math.nan), 4)} | {ref['lr']:.3f} | "
                      f"{ref.get('source', 'doc/validation.md')} |")
        row = dict(case=case, status="completed" if ended else status)
        if ended:
            p = key_values(os.path.join(d, "summary.txt"))
            r = key_values(os.path.join(d, "recirculation.txt"))
            start = open(os.path.join(d, "label.txt")).read().strip().removeprefix("start=") \
                if os.path.exists(os.path.join(d, "label.txt")) else ""
            before = run_wall(key_values(os.path.join(start, "summary.txt"))) / 60 if start else 0.0
            particles = int(p["fluid"]) + int(p["edge"]) + int(p["dummy"])
            levels = " / ".join(p[k] for k in sorted(p) if k.startswith("fluid_level"))
            row.update(resolution=resolution_label(d), particles=particles, levels=levels, steps=int(p["total_steps"]),
                       wall_min=run_wall(p) / 60 + before, before_min=before,
                       cd=float(p["cd_window_mean"]), cd_surface=surface_cd(d), lr=float(r.get("lr", "nan")))
        rows.append(row)
        if not ended:
            md.append(f"| {case} | graded | - | - | - | - | - | - | {status} |")
            continue

        def share(k):
            return f" ({100 * row[k] / ref[k]:.0f} %)" if ref and ref.get(k) else ""

        def diff(k):
            return f" ({100 * (row[k] - ref[k]) / ref[k]:+.2f} %)" if ref and math.isfinite(row[k]) else ""

        md.append(f"| {case} | {row['resolution']} (fluid by level {row['levels']}) | {row['particles']}{share('particles')} | "
                  f"{row['steps']} | {row['wall_min']:.1f} min ({row['before_min']:.1f} before){share('wall_min')} | "
                  f"{row['cd']:.3f}{diff('cd')} | {cell(row['cd_surface'], 4)} | {row['lr']:.3f}{diff('lr')} | completed |")
    md.append("")
    md.append("Particles at the end of the run; wall time on 2 ranks, the uniform D/20 run the graded run "
              "starts from included (in brackets); Cd the mean over the steady window (the pair sum; the surface "
              "integral of force_stats.txt beside it), Lr from the "
              "time-averaged field (isph-recirculation).")
    write_atomically(os.path.join(out, "refinement_study.md"), "\n".join(md) + "\n")
    keys = ["case", "status", "resolution", "particles", "levels", "steps", "wall_min", "before_min", "cd", "cd_surface",
            "lr"]
    write_csv_atomically(os.path.join(out, "refinement_study.csv"), rows, keys)
    print("\n".join(md))


if __name__ == "__main__":
    main()
