#!/usr/bin/python3
"""Scaling report from the CSV that run/scaling collects with run/bench (BENCH_CSV).

Usage: postproc/scaling.py SCALING_CSV OUT_DIR
Writes OUT_DIR/scaling.md (tables: cost per particle-step against size, strong scaling, weak
scaling) and OUT_DIR/scaling.png (cost per particle-step against particles per configuration;
speed-up over 1 rank x 1 thread).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("dr", "ms_per_step", "particle_steps_per_second", "kib_per_particle",
                  "ppe_solve_ms", "amg_setup_ms", "neighbours_ms", "operators_ms",
                  "ppe_assembly_ms"):
            r[k] = float(r[k])
        for k in ("ranks", "threads", "particles", "steps"):
            r[k] = int(r[k])
        r["config"] = f"{r['ranks']}x{r['threads']}"
    return rows


def ns_per_particle_step(r):
    return 1e9 / r["particle_steps_per_second"]


def size_table(rows):
    sweep = [r for r in rows if r["case"] == "circle_re20" and not r["keys"]]
    configs = sorted({r["config"] for r in sweep})
    sizes = sorted({r["particles"] for r in sweep})
    out = ["| particles | dr/D | " + " | ".join(f"{c} ms/step" for c in configs) + " | " +
           " | ".join(f"{c} us/(particle step)" for c in configs) + " | KiB/particle (2x1) |",
           "|---" * (2 + 2 * len(configs) + 1) + "|"]
    for n in sizes:
        by = {r["config"]: r for r in sweep if r["particles"] == n}
        dr = next(iter(by.values()))["dr"]
        ms = [f"{by[c]['ms_per_step']:.1f}" if c in by else "-" for c in configs]
        us = [f"{ns_per_particle_step(by[c]) / 1000:.2f}" if c in by else "-" for c in configs]
        kib = f"{by['2x1']['kib_per_particle']:.2f}" if "2x1" in by else "-"
        out.append(f"| {n} | {dr:g} | " + " | ".join(ms) + " | " + " | ".join(us) + f" | {kib} |")
    # Cost growth from the smallest to the largest size, per configuration.
    notes = []
    for c in configs:
        pts = sorted((r["particles"], ns_per_particle_step(r)) for r in sweep if r["config"] == c)
        if len(pts) >= 2:
            notes.append(f"{c}: cost per particle-step at {pts[-1][0]} particles = "
                         f"{pts[-1][1] / pts[0][1]:.2f} x that at {pts[0][0]}")
    return out, notes


def strong_table(rows):
    out = ["| case | particles | config | ms/step | speed-up over 1x1 | ppe_solve ms | amg_setup ms |",
           "|---|---|---|---|---|---|---|"]
    for case in ("circle_re20", "square_re100"):
        base = [r for r in rows if r["case"] == case and not r["keys"] and r["dr"] == 0.1]
        ref = next((r for r in base if r["config"] == "1x1"), None)
        for r in sorted(base, key=lambda r: (r["ranks"], r["threads"])):
            speed = f"{ref['ms_per_step'] / r['ms_per_step']:.2f}" if ref else "-"
            out.append(f"| {case} | {r['particles']} | {r['config']} | {r['ms_per_step']:.1f} | "
                       f"{speed} | {r['ppe_solve_ms']:.1f} | {r['amg_setup_ms']:.1f} |")
    return out


def weak_table(rows):
    one = next((r for r in rows if r["case"] == "circle_re20" and not r["keys"]
                and r["dr"] == 0.1 and r["config"] == "1x1"), None)
    long_runs = [r for r in rows if r["case"] == "circle_re20" and r["keys"] and r["dr"] == 0.1]
    out = ["| channel | particles | config | ms/step | efficiency t(1 rank, N) / t(2 ranks, 2N) |",
           "|---|---|---|---|---|"]
    if one:
        out.append(f"| L_D = 28 D | {one['particles']} | 1x1 | {one['ms_per_step']:.1f} | 1 |")
    for r in long_runs:
        eff = f"{one['ms_per_step'] / r['ms_per_step']:.2f}" if one and r["ranks"] == 2 else "-"
        out.append(f"| {r['keys']} | {r['particles']} | {r['config']} | {r['ms_per_step']:.1f} | {eff} |")
    return out


def plot(rows, path):
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    sweep = [r for r in rows if r["case"] == "circle_re20" and not r["keys"]]
    for c in sorted({r["config"] for r in sweep}):
        pts = sorted((r["particles"], ns_per_particle_step(r) / 1000) for r in sweep if r["config"] == c)
        left.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=f"{c} (ranks x threads)")
    left.set_xscale("log")
    left.set_yscale("log")
    left.set_xlabel("particles")
    left.set_ylabel("wall time per particle-step [us]")
    left.set_title("cost per particle-step, circle Re = 20")
    left.grid(True, which="both", alpha=0.3)
    left.legend()
    labels, speeds = [], []
    for case in ("circle_re20", "square_re100"):
        base = [r for r in rows if r["case"] == case and not r["keys"] and r["dr"] == 0.1]
        ref = next((r for r in base if r["config"] == "1x1"), None)
        if not ref:
            continue
        for r in sorted(base, key=lambda r: (r["ranks"], r["threads"])):
            labels.append(case.replace("_re", " Re ") + "\n" + r["config"])
            speeds.append(ref["ms_per_step"] / r["ms_per_step"])
    right.bar(range(len(speeds)), speeds, color="tab:blue")
    right.set_xticks(range(len(speeds)))
    right.set_xticklabels(labels, fontsize=8)
    right.axhline(1.0, color="k", lw=0.8)
    right.axhline(1.7, color="tab:red", lw=0.8, ls="--", label="target 1.7 (2 ranks)")
    right.set_ylabel("speed-up over 1 rank x 1 thread")
    right.set_title("strong scaling, dr = D/10 (2 cores)")
    right.legend()
    fig.tight_layout()
    fig.savefig(path + ".part.png", dpi=110)
    os.replace(path + ".part.png", path)


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = load(sys.argv[1])
    out_dir = sys.argv[2]
    sizes, notes = size_table(rows)
    text = ["## Cost against size (circle Re = 20, run/bench)", ""] + sizes + [""] + \
           [f"- {n}" for n in notes] + ["", "## Strong scaling", ""] + strong_table(rows) + \
           ["", "## Weak scaling (channel length doubled with the ranks)", ""] + weak_table(rows) + [""]
    md = os.path.join(out_dir, "scaling.md")
    with open(md + ".part", "w") as f:
        f.write("\n".join(text))
    os.replace(md + ".part", md)
    plot(rows, os.path.join(out_dir, "scaling.png"))
    print("\n".join(text))


if __name__ == "__main__":
    main()
