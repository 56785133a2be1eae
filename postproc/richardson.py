#!/usr/bin/python3
"""Richardson extrapolation from three resolutions refined by one ratio: the observed order
p = log((f1 - f2) / (f2 - f3)) / log(ratio) and the limit f3 + (f3 - f2) / (ratio^p - 1), where
f1, f2, f3 are the values at the coarse, middle and fine resolution. Used by error_vs_time.py
on its runs, and on its own for values read off a table:

usage: richardson.py F_COARSE F_MIDDLE F_FINE [RATIO (2)] [REFERENCE]
prints the order, the extrapolated value and, with REFERENCE, its relative difference from it.
"""
import math
import sys


def extrapolate(f1, f2, f3, ratio=2.0):
    """(order, limit), or None where the differences change sign or vanish (not in the
    asymptotic range: no order can be read)."""
    d1, d2 = f1 - f2, f2 - f3
    if d1 * d2 <= 0:
        return None
    order = math.log(d1 / d2) / math.log(ratio)
    return order, f3 - d2 / (ratio ** order - 1)


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    try:
        f1, f2, f3 = (float(a) for a in sys.argv[1:4])
        ratio = float(sys.argv[4]) if len(sys.argv) > 4 else 2.0
        reference = float(sys.argv[5]) if len(sys.argv) > 5 else None
    except ValueError as e:
        sys.exit(f"richardson.py: {e}")
    result = extrapolate(f1, f2, f3, ratio)
    if result is None:
        print("differences change sign or vanish: not in the asymptotic range, no order")
        return
    order, limit = result
    line = f"order {order:.2f}, extrapolated {limit:.4f}"
    if reference:
        line += f" ({100 * (limit - reference) / reference:+.1f} % against {reference:g})"
    print(line)


if __name__ == "__main__":
    main()
