"""Planner Arena's own loader reads `runner export planner-arena` of results/compare.

Run by scripts/python-test.sh (CI) in a virtual environment with `plannerarena`
installed; RUNNER names the runner binary (default: target/release/runner).
"""

import csv
import json
import os
import shutil
import subprocess
from pathlib import Path

from plannerarena.database import load_database

ROOT = Path(__file__).resolve().parents[4]
RESULTS = ROOT / "results" / "compare"
RUNNER = os.environ.get("RUNNER", str(ROOT / "target" / "release" / "runner"))


def export(tmp_path):
    """The committed files only (a clean checkout keeps no timing.csv)."""
    results = tmp_path / "compare"
    results.mkdir()
    for name in ["manifest.json", "episodes.csv"]:
        shutil.copy(RESULTS / name, results / name)
    out = tmp_path / "compare.db"
    subprocess.run([RUNNER, "export", "planner-arena", "--out", str(out), str(results)], check=True)
    return out


def test_planner_arena_finds_every_planner_run_and_attribute(tmp_path):
    data = load_database(export(tmp_path))
    manifest = json.loads((RESULTS / "manifest.json").read_text())
    with open(RESULTS / "episodes.csv", newline="") as f:
        rows = list(csv.DictReader(f))

    assert data["problem_names"] == ["compare"]
    # Experiment parameters: the swept keys (underscores shown as spaces).
    assert data["parameters"] == ["sweep", "field count", "turn radius"]
    assert len(data["experiments"]) == len(manifest["cells"])

    planners = [p["name"] for p in manifest["config"]["planners"]]
    assert sorted(data["planner_configs"]["planner"].cast(str).to_list()) == sorted(planners)

    runs = data["runs"]
    assert len(runs) == len(rows) == manifest["episodes"]
    per_planner = dict(runs.group_by("planner").len().iter_rows())
    for name in planners:
        assert per_planner[name] == sum(r["planner"] == name for r in rows), name

    for attribute in ["time", "solved", "status", "solution length", "solution clearance", "replans",
                      "flown length", "length ratio", "min clearance"]:
        assert attribute in data["attributes"], attribute
    assert int(runs["solved"].sum()) == manifest["successes"]

    # Outcomes through the status enum, as Planner Arena's bar chart joins them.
    enums = data["enums"]
    joined = runs.join(enums.select("value", "description"), left_on="status", right_on="value")
    counts = dict(joined.group_by("description").len().iter_rows())
    assert counts == {"Exact solution": manifest["successes"], "Collision": manifest["collisions"],
                      "Timeout": manifest["timeouts"]}

    # One run, value for value, and its cell's parameters.
    first = runs.filter((runs["planner"] == rows[0]["planner"]) & (runs["seed"] == int(rows[0]["seed"]))
                        & (runs["experimentid"] == int(rows[0]["cell"]) + 1))
    assert len(first) == 1
    assert first["flown length"][0] == float(rows[0]["flown_length"])
    assert first["replans"][0] == int(rows[0]["replans"])
    cell = manifest["cells"][int(rows[0]["cell"])]["set"]
    assert first["field count"][0] == cell["field_count"]
    assert first["turn radius"][0] == cell["turn_radius"]
