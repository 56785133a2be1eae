#!/usr/bin/python3
"""Replays the steady-state stop on recorded force histories (forces.csv of finished runs).

Usage: studies/steady_study.py CAP FORCES_CSV...
For each history: the first time at which two successive 5-unit windows of Cd, Cl, U_b and F_e
agree either to 0.1 % (the solver's rule, diagnostics/steady_state.hpp) or to within two
standard errors of their difference, the standard errors from 5 batch means per window, where
that standard error is itself at most CAP x 0.1 % (so a window that still holds a transient,
whose batch means spread widely, never counts as noise). Prints the stop time, the window-mean
Cd there and the mean Cd over the last 10 time units of the run, to show what an earlier,
noise-aware stop would have cost.
"""
import csv
import math
import sys

WINDOW, TOLERANCE, BATCHES = 5.0, 1e-3, 5


def load(path):
    with open(path, newline="") as f:
        return [(float(r["t"]), float(r["cd"]), float(r["cl"]), float(r["bulk_velocity"]),
                 float(r["body_force"])) for r in csv.DictReader(f)]


def mean(values):
    return sum(values) / len(values)


def window_stats(samples, t0, t1):
    inside = [s for s in samples if t0 < s[0] <= t1]
    means = [mean([s[k] for s in inside]) for k in range(1, 5)]
    batches = []
    for b in range(BATCHES):
        a0, a1 = t0 + (t1 - t0) * b / BATCHES, t0 + (t1 - t0) * (b + 1) / BATCHES
        part = [s for s in inside if a0 < s[0] <= a1]
        batches.append([mean([s[k] for s in part]) for k in range(1, 5)])
    errors = [math.sqrt(sum((bm[k] - means[k]) ** 2 for bm in batches) / (BATCHES - 1) / BATCHES)
              for k in range(4)]
    return means, errors


def first_stop(samples, cap):
    t, end = 2 * WINDOW, samples[-1][0]
    while t <= end:
        now, e_now = window_stats(samples, t - WINDOW, t)
        before, e_before = window_stats(samples, t - 2 * WINDOW, t - WINDOW)
        scales = [abs(now[0]), max(abs(now[0]), 1.0), 1.0, abs(now[3])]
        ok = True
        for k in range(4):
            d = abs(now[k] - before[k])
            noise = math.sqrt(e_now[k] ** 2 + e_before[k] ** 2)
            within_noise = d <= 2 * noise and noise <= cap * TOLERANCE * scales[k]
            ok = ok and (d <= TOLERANCE * scales[k] or within_noise)
        if ok:
            return t, now[0]
        t += 0.5
    return None, None


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    cap = float(sys.argv[1])
    for path in sys.argv[2:]:
        samples = load(path)
        end = samples[-1][0]
        long_run = mean([s[1] for s in samples if s[0] > end - 10])
        t, cd = first_stop(samples, cap)
        stop = f"t = {t:.1f}, window Cd {cd:.4f} ({(cd - long_run) / long_run:+.2%})" if t else "never"
        print(f"{path}: stop {stop}; run ended t = {end:.1f}, Cd over its last 10 units {long_run:.4f}")


if __name__ == "__main__":
    main()
