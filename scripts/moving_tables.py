#!/usr/bin/env python3
"""Prints docs/results.md's moving-obstacle tables from the committed summaries: success
rates per encounter and obstacle speed for the circle (results/moving/summary.csv)
and the rectangle (results/moving_rectangle/summary.csv), and success rates with
collision counts per traffic density (results/traffic/summary.csv). RESULTS=DIR reads
DIR instead of results/. scripts/results_page.py writes them into docs/results.md.

    python3 scripts/moving_tables.py
"""
import csv
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ENCOUNTERS = {
    "head_on": "head-on",
    "cross_left_90": "crossing 90°, left",
    "cross_right_90": "crossing 90°, right",
    "cross_left_45": "converging 45°, left",
    "cross_right_45": "converging 45°, right",
    "overtaking": "overtaking",
}


def rows(name):
    path = Path(os.environ.get("RESULTS", ROOT / "results")) / name / "summary.csv"
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"{path}: {e}")


def planners_of(table):
    seen = []
    for r in table:
        if r["planner"] not in seen:
            seen.append(r["planner"])
    return seen


def parameter(r, key):
    for part in r["parameters"].split(";"):
        k, _, v = part.partition("=")
        if k == key:
            return v
    sys.exit(f"summary row {r['cell']} has no {key}")


def encounters(name):
    """The success-rate table's lines per encounter and obstacle speed (speed 0 left out)."""
    table = rows(name)
    planners = planners_of(table)
    cells = {}
    for r in table:
        key = (r["sweep"], float(parameter(r, "obstacle_speed")))
        cells.setdefault(key, {})[r["planner"]] = float(r["success_rate"])
    lines = ["| encounter | u (m/s) | " + " | ".join(planners) + " |", "|---|---|" + "---|" * len(planners)]
    for sweep, label in ENCOUNTERS.items():
        for (s, u), rates in sorted(cells.items(), key=lambda kv: kv[0][1]):
            if s != sweep or u == 0.0:
                continue
            lines.append(f"| {label} | {u:g} | " + " | ".join(f"{rates[p]:.2f}" for p in planners) + " |")
    return lines


def traffic(labels=None):
    """The traffic table's lines; labels renames planners in the header ({name: label})."""
    labels = labels or {}
    table = rows("traffic")
    planners = planners_of(table)
    cells = {}
    for r in table:
        n = int(parameter(r, "field_count"))
        cells.setdefault(n, {})[r["planner"]] = (float(r["success_rate"]), int(r["collisions"]))
    lines = ["| obstacles | " + " | ".join(labels.get(p, p) for p in planners) + " |", "|---|" + "---|" * len(planners)]
    for n in sorted(cells):
        lines.append(f"| {n} | " + " | ".join(f"{s:.2f} ({c})" for s, c in (cells[n][p] for p in planners)) + " |")
    return lines


def main():
    print("\n\n".join("\n".join(t) for t in (encounters("moving"), encounters("moving_rectangle"), traffic())))


if __name__ == "__main__":
    main()
