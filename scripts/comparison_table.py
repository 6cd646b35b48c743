#!/usr/bin/env python3
"""Prints docs/results.md's comparison tables (markdown) from results/<name>/comparison.csv
and the run's comparison_timing.csv (run the experiment first: the timing file is not
committed; without it the timing column shows "-"). RESULTS=DIR reads DIR instead of
results/. scripts/results_page.py writes the tables into the page, without the timing
column.

    python3 scripts/comparison_table.py compare [cell]
"""
import csv
import os
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent


def results_dir():
    return pathlib.Path(os.environ.get("RESULTS", ROOT / "results"))


def comparison(name, cell):
    path = results_dir() / name / "comparison.csv"
    try:
        with open(path, newline="") as f:
            return [r for r in csv.DictReader(f) if r["cell"] == cell]
    except OSError as e:
        sys.exit(f"{path}: {e}")


def timing_of(name):
    """{(cell, planner): row} from the run's comparison_timing.csv, {} without one."""
    path = results_dir() / name / "comparison_timing.csv"
    if not path.exists():
        return {}
    with open(path, newline="") as f:
        return {(r["cell"], r["planner"]): r for r in csv.DictReader(f)}


def pct(r, k):
    return f"{100 * float(r[k]):.1f} [{100 * float(r[k + '_lo']):.1f}, {100 * float(r[k + '_hi']):.1f}]"


def num(x, fmt):
    return format(float(x), fmt) if x else "-"


def table(name="compare", cell="all", timing=None):
    """The table's lines; with timing (a timing_of dict), the µs-per-plan column too."""
    header = "| planner | success % | collision % | timeout % | ratio median | ratio p90 | replans |"
    rule = "|---|---|---|---|---|---|---|"
    if timing is not None:
        header += " µs per plan (mean / max) |"
        rule += "---|"
    lines = [header, rule]
    for r in comparison(name, cell):
        line = (
            f"| {r['planner']} | {pct(r, 'success')} | {pct(r, 'collision')} | {pct(r, 'timeout')} "
            f"| {num(r['ratio_median'], '.3f')} | {num(r['ratio_p90'], '.3f')} | {num(r['mean_replans'], '.1f')} |"
        )
        if timing is not None:
            t = timing.get((cell, r["planner"]))
            line += f" {t['mean_us_per_plan']} / {t['max_replan_us']} |" if t else " - |"
        lines.append(line)
    return lines


def main(argv):
    name = argv[1] if len(argv) > 1 else "compare"
    cell = argv[2] if len(argv) > 2 else "all"
    print("\n".join(table(name, cell, timing_of(name))))


if __name__ == "__main__":
    main(sys.argv)
