#!/usr/bin/env python3
"""Prints the numbers behind the README's table of the paper's claims, from the
committed results/*/summary.csv (run scripts/update-results.sh first to refresh them).

    python3 scripts/claims.py
"""
import csv
import pathlib

root = pathlib.Path(__file__).resolve().parent.parent / "results"


def rows(name):
    with open(root / name / "summary.csv", newline="") as f:
        return list(csv.DictReader(f))


def fmt(r, m):
    mean, ci = r[f"{m}_mean"], r[f"{m}_ci95"]
    if not mean:
        return "-"
    return f"{float(mean):.2f} ± {float(ci):.2f}" if ci else f"{float(mean):.2f}"


for name in ["fig6", "fig6_small", "fig6_r12", "fig7", "fig8", "growth", "growth_dense", "sweep"]:
    print(f"== {name}")
    for r in rows(name):
        print(
            f"  cell {r['cell']:>2} {r['sweep']:<5} {r['parameters']:<40} {r['planner']:<36}"
            f" success {int(r['successes']):>3}/{r['count']:<3} collisions {r['collisions']:>3}"
            f"  length {fmt(r, 'flown_length'):>16}  ratio {fmt(r, 'length_ratio'):>13}"
            f"  deviation {fmt(r, 'path_deviation'):>13}  replans {fmt(r, 'replans'):>12}"
            f"  fitted {fmt(r, 'fitted_estimates'):>12}  min clearance {fmt(r, 'min_clearance'):>12}"
        )
