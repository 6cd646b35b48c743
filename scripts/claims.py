#!/usr/bin/env python3
"""Prints the numbers behind docs/results.md's table of the paper's claims, from the
committed results/*/summary.csv (run scripts/update-results.sh first to refresh them;
scripts/results_page.py writes the table itself). RESULTS=DIR reads DIR instead of
results/.

    python3 scripts/claims.py
"""
import csv
import os
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXPERIMENTS = ["fig6", "fig6_small", "fig6_r12", "fig7", "fig8", "growth", "growth_dense", "sweep"]


def results_dir():
    return pathlib.Path(os.environ.get("RESULTS", ROOT / "results"))


def rows(name):
    path = results_dir() / name / "summary.csv"
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"{path}: {e}")


def fmt(r, m):
    mean, ci = r[f"{m}_mean"], r[f"{m}_ci95"]
    if not mean:
        return "-"
    return f"{float(mean):.2f} ± {float(ci):.2f}" if ci else f"{float(mean):.2f}"


def main():
    for name in EXPERIMENTS:
        print(f"== {name}")
        for r in rows(name):
            print(
                f"  cell {r['cell']:>2} {r['sweep']:<5} {r['parameters']:<40} {r['planner']:<36}"
                f" success {int(r['successes']):>3}/{r['count']:<3} collisions {r['collisions']:>3}"
                f"  length {fmt(r, 'flown_length'):>16}  ratio {fmt(r, 'length_ratio'):>13}"
                f"  deviation {fmt(r, 'path_deviation'):>13}  replans {fmt(r, 'replans'):>12}"
                f"  fitted {fmt(r, 'fitted_estimates'):>12}  min clearance {fmt(r, 'min_clearance'):>12}"
            )


if __name__ == "__main__":
    main()
