#!/usr/bin/env python3
"""Prints the README's moving-obstacle tables from the committed summaries: success
rates per encounter and obstacle speed for the circle (results/moving/summary.csv)
and the rectangle (results/moving_rectangle/summary.csv), and success rates with
collision counts per traffic density (results/traffic/summary.csv).

    python3 scripts/moving_tables.py
"""
import csv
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
    path = Path(__import__("os").environ.get("RESULTS", ROOT / "results")) / name / "summary.csv"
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
    table = rows(name)
    planners = planners_of(table)
    cells = {}
    for r in table:
        key = (r["sweep"], float(parameter(r, "obstacle_speed")))
        cells.setdefault(key, {})[r["planner"]] = float(r["success_rate"])
    print("| encounter | u (m/s) | " + " | ".join(planners) + " |")
    print("|---|---|" + "---|" * len(planners))
    for sweep, label in ENCOUNTERS.items():
        for (s, u), rates in sorted(cells.items(), key=lambda kv: kv[0][1]):
            if s != sweep or u == 0.0:
                continue
            print(f"| {label} | {u:g} | " + " | ".join(f"{rates[p]:.2f}" for p in planners) + " |")


def traffic():
    table = rows("traffic")
    planners = planners_of(table)
    cells = {}
    for r in table:
        n = int(parameter(r, "field_count"))
        cells.setdefault(n, {})[r["planner"]] = (float(r["success_rate"]), int(r["collisions"]))
    print("| obstacles | " + " | ".join(planners) + " |")
    print("|---|" + "---|" * len(planners))
    for n in sorted(cells):
        print(f"| {n} | " + " | ".join(f"{s:.2f} ({c})" for s, c in (cells[n][p] for p in planners)) + " |")


if __name__ == "__main__":
    encounters("moving")
    print()
    encounters("moving_rectangle")
    print()
    traffic()
