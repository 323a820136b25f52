#!/usr/bin/env python3
"""Compares two result folders of the same spec (e.g. CPU and CUDA backends): byte identity of
curve.csv and bond_stats.csv, else R^2 of the piston force over the shared rows and the largest
relative difference of the bond-state counts at the last shared row (issue 11's whole-run
criteria: R^2 >= 0.9999, counts within 0.5 %). Standard library only.

    scripts/compare-runs.py DIR_A DIR_B     # exit 0 when the criteria hold, 1 otherwise
"""
import csv
import sys
from pathlib import Path


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(a, b):
    a, b = Path(a), Path(b)
    same = {n: (a / n).read_bytes() == (b / n).read_bytes() for n in ("curve.csv", "bond_stats.csv")}
    ca, cb = rows(a / "curve.csv"), rows(b / "curve.csv")
    n = min(len(ca), len(cb))
    fa = [float(r["piston_force_n"]) for r in ca[:n]]
    fb = [float(r["piston_force_n"]) for r in cb[:n]]
    mean = sum(fa) / n
    ss_tot = sum((x - mean) ** 2 for x in fa)
    ss_res = sum((x - y) ** 2 for x, y in zip(fa, fb))
    r2 = 1 - ss_res / ss_tot if ss_tot > 0 else float("nan")
    ba, bb = rows(a / "bond_stats.csv"), rows(b / "bond_stats.csv")
    m = min(len(ba), len(bb)) - 1
    worst = 0.0
    for key in ("intact", "quasi_broken_compression", "quasi_broken_tension", "removed"):
        x, y = float(ba[m][key]), float(bb[m][key])
        total = float(ba[m]["intact"]) + float(ba[m]["quasi_broken_compression"]) + \
            float(ba[m]["quasi_broken_tension"]) + float(ba[m]["removed"])
        worst = max(worst, abs(x - y) / total)
    print(f"curve.csv identical: {same['curve.csv']}, bond_stats.csv identical: "
          f"{same['bond_stats.csv']}; rows {len(ca)} vs {len(cb)}; force R^2 over {n} rows "
          f"{r2:.9f}; bond-state counts differ by at most {100 * worst:.3f} % of the bonds")
    return 0 if (r2 >= 0.9999 and worst <= 0.005) else 1


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
