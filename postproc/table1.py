#!/usr/bin/python3
"""Table 1 of Lee et al. (2007) from finished runs: Cd, Cl, Lr and St per case beside the
paper's ISPH and STAR-CD values, with particle counts and wall time.

usage: table1.py OUT_DIR CASE [CASE ...]
Reads OUT_DIR/CASE/{summary.txt,status.txt,force_stats.txt,recirculation.txt,parameters.nml};
writes OUT_DIR/table1.md and OUT_DIR/table1.csv (atomically) and prints the Markdown table.
A case whose run did not complete is listed as failed with the reason, never with numbers.
"""
import csv
import io
import os
import sys

from run_files import key_values, write_atomically

# The paper's Table 1 (dr = 0.1 D) and section 5 (dr = 0.05 D: Lr only). St: section 4.2
# (a period of 1.95 s and 2 s, D = 1 m, U0 = 1 m/s).
PAPER = {
    "circle_re20": {"label": "circle, Re = 20, dr = D/10",
                    "isph": {"cd": 3.99, "cl": 0.05, "lr": 1.28}, "starcd": {"cd": 3.11, "cl": 0.00, "lr": 0.44}},
    "square_re20": {"label": "square, Re = 20, dr = D/10",
                    "isph": {"cd": 3.26, "cl": 0.00, "lr": 1.30}, "starcd": {"cd": 4.23, "cl": 0.00, "lr": 0.70}},
    "square_re100": {"label": "square, Re = 100, dr = D/10",
                     "isph": {"cd": 3.21, "cl": -0.08, "lr": 1.80, "st": 0.51},
                     "starcd": {"cd": 2.72, "cl": 0.00, "lr": 2.10, "st": 0.50}},
    "circle_re20_dr005": {"label": "circle, Re = 20, dr = D/20",
                          "isph": {"lr": 1.0}, "starcd": {}},
}


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def fmt(value, digits=3):
    return "-" if value is None or value != value else f"{value:.{digits}f}"


def row_for(out_dir, case):
    d = os.path.join(out_dir, case)
    status = open(os.path.join(d, "status.txt")).read().strip() if os.path.exists(os.path.join(d, "status.txt")) else "not run"
    summary = key_values(os.path.join(d, "summary.txt"))
    forces = key_values(os.path.join(d, "force_stats.txt"))
    recirc = key_values(os.path.join(d, "recirculation.txt"))
    paper = PAPER.get(case, {"label": case, "isph": {}, "starcd": {}})
    row = {"case": case, "label": paper["label"], "status": status}
    completed = status.startswith("completed")
    row["completed"] = completed
    if completed:
        row["end"] = summary.get("end", "")
        row["t"] = number(summary.get("t"))
        row["cd"] = number(forces.get("cd_mean"))
        row["cd_rms"] = number(forces.get("cd_rms"))
        row["cl"] = number(forces.get("cl_mean"))
        row["cl_rms"] = number(forces.get("cl_rms"))
        row["lr"] = number(recirc.get("lr"))
        row["lr_sigma"] = number(recirc.get("lr_sigma"))
        oscillates = forces.get("lift_oscillates") == "yes"
        row["st"] = number(forces.get("st")) if oscillates else float("nan")
        row["st_spread"] = number(forces.get("st_half_window_spread")) if oscillates else float("nan")
        row["window"] = f'{number(forces.get("window_start")):.1f}-{number(forces.get("window_end")):.1f}'
        row["particles"] = f'{summary.get("fluid", "?")}/{summary.get("edge", "?")}/{summary.get("dummy", "?")}'
        row["wall_min"] = number(summary.get("wall_seconds")) / 60
        row["threads"] = summary.get("threads", "?")
    for source in ("isph", "starcd"):
        for k in ("cd", "cl", "lr", "st"):
            row[f"paper_{source}_{k}"] = paper[source].get(k)
    return row


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    out_dir, cases = sys.argv[1], sys.argv[2:]
    rows = [row_for(out_dir, c) for c in cases]
    md = io.StringIO()
    md.write("| case | Cd | Cl | Lr | St | paper ISPH Cd / Cl / Lr / St | paper STAR-CD Cd / Cl / Lr / St "
             "| fluid/edge/dummy | averaged over t | wall time |\n")
    md.write("|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        paper = lambda s: " / ".join(fmt(r[f"paper_{s}_{k}"], 2) for k in ("cd", "cl", "lr", "st"))
        if not r["completed"]:
            state = r["status"] if r["status"] == "not run" else f"failed: {r['status']}"
            md.write(f'| {r["label"]} | {state} | | | | {paper("isph")} | {paper("starcd")} | | | |\n')
            continue
        lr = fmt(r["lr"]) + (f' ± {fmt(r["lr_sigma"])}' if r["lr_sigma"] == r["lr_sigma"] else "")
        st = fmt(r["st"], 4) + (f' ± {fmt(r["st_spread"], 4)}' if r["st"] == r["st"] else "")
        md.write(f'| {r["label"]} | {fmt(r["cd"])} (rms {fmt(r["cd_rms"])}) | {fmt(r["cl"])} (rms {fmt(r["cl_rms"])}) '
                 f'| {lr} | {st} | {paper("isph")} | {paper("starcd")} | {r["particles"]} | {r["window"]} '
                 f'| {r["wall_min"]:.1f} min ({r["threads"]} thread{"s" if r["threads"] != "1" else ""}, '
                 f'{r["end"]} at t = {r["t"]:.1f}) |\n')
    fields = ["case", "status", "end", "t", "cd", "cd_rms", "cl", "cl_rms", "lr", "lr_sigma", "st", "st_spread",
              "window", "particles", "wall_min", "threads"] + \
             [f"paper_{s}_{k}" for s in ("isph", "starcd") for k in ("cd", "cl", "lr", "st")]
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=fields, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({k: r.get(k, "") for k in fields})
    write_atomically(os.path.join(out_dir, "table1.md"), md.getvalue())
    write_atomically(os.path.join(out_dir, "table1.csv"), out.getvalue())
    print(md.getvalue(), end="")


if __name__ == "__main__":
    main()
