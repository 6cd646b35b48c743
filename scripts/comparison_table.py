#!/usr/bin/env python3
"""Prints the README's comparison tables (markdown) from results/<name>/comparison.csv
and the run's comparison_timing.csv (run the experiment first: the timing file is not
committed).

    python3 scripts/comparison_table.py compare [cell]
"""
import csv
import pathlib
import sys

root = pathlib.Path(__file__).resolve().parent.parent / "results"
name = sys.argv[1] if len(sys.argv) > 1 else "compare"
cell = sys.argv[2] if len(sys.argv) > 2 else "all"
rows = [r for r in csv.DictReader(open(root / name / "comparison.csv")) if r["cell"] == cell]
timing_file = root / name / "comparison_timing.csv"
timing = {}
if timing_file.exists():
    timing = {(r["cell"], r["planner"]): r for r in csv.DictReader(open(timing_file))}


def pct(r, k):
    return f"{100 * float(r[k]):.1f} [{100 * float(r[k + '_lo']):.1f}, {100 * float(r[k + '_hi']):.1f}]"


def num(x, fmt):
    return format(float(x), fmt) if x else "-"


print(f"| planner | success % | collision % | timeout % | ratio median | ratio p90 | replans | µs per plan (mean / max) |")
print("|---|---|---|---|---|---|---|---|")
for r in rows:
    t = timing.get((cell, r["planner"]))
    compute = f"{t['mean_us_per_plan']} / {t['max_replan_us']}" if t else "-"
    print(
        f"| {r['planner']} | {pct(r, 'success')} | {pct(r, 'collision')} | {pct(r, 'timeout')} "
        f"| {num(r['ratio_median'], '.3f')} | {num(r['ratio_p90'], '.3f')} | {num(r['mean_replans'], '.1f')} | {compute} |"
    )
