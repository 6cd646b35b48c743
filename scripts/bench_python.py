#!/usr/bin/env python3
"""The Python package's two costs, measured (the numbers the guide quotes):

1. `shortest_lengths` per query on one thread, on queries drawn like the Rust bench's
   (`cargo bench -p geometry --bench dubins`: positions uniform in [-10, 10]^2,
   headings uniform, radii log-uniform in [0.1, 10]; here each query is scaled to
   radius 1, which the solver answers with the same arithmetic), median of 5 runs.
2. The per-tick overhead of a planner written in Python: the planner time per tick
   (`timing.csv`'s `compute_us` over the ticks flown) of a Python planner that only
   answers `Keep()`, beside the Rust `direct` planner's, on fig6's scene.

    RAYON_NUM_THREADS=1 python scripts/bench_python.py   (with the package installed)
"""
import os

os.environ.setdefault("RAYON_NUM_THREADS", "1")

import csv
import importlib.util
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

import dubins_avoid as da

ROOT = Path(__file__).resolve().parent.parent


def dubins():
    rng = np.random.default_rng(2026)
    n = 1_000_000
    r = 10.0 ** rng.uniform(-1.0, 1.0, n)
    starts = np.column_stack([rng.uniform(-10, 10, (n, 2)) / r[:, None], rng.uniform(0, 2 * np.pi, n)])
    goals = np.column_stack([rng.uniform(-10, 10, (n, 2)) / r[:, None], rng.uniform(0, 2 * np.pi, n)])
    times = []
    for _ in range(5):
        t = time.perf_counter()
        da.shortest_lengths(starts, goals, 1.0)
        times.append(time.perf_counter() - t)
    ns = 1e9 * statistics.median(times) / n
    print(f"shortest_lengths, {os.environ['RAYON_NUM_THREADS']} thread(s): {ns:.0f} ns a query (median of 5 x {n})")


def keep_flying():
    """examples/python/direct.py's planner, reading the sensor: the bridge's whole cost
    (observation, call, decision) every tick."""
    spec = importlib.util.spec_from_file_location("direct", ROOT / "examples" / "python" / "direct.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return type("KeepFlying", (module.Direct,), {"senses": True})


def per_tick():
    text = (ROOT / "experiments" / "fig6.toml").read_text().split("[[planners]]", 1)[0]
    text = text.split("[[sweep]]", 1)[0]
    planners = '\n[[planners]]\nname = "direct"\nkind = "direct"\n\n' \
               '[[planners]]\nname = "python"\nkind = "python"\nclass = "keep"\n'
    e = da.parse(text + planners, "per_tick.toml")
    with tempfile.TemporaryDirectory() as tmp:
        rows = e.run(out=Path(tmp) / "o", planners={"keep": keep_flying()})
        timing = list(csv.DictReader(open(Path(tmp) / "o" / "timing.csv")))
    rate = 20.0
    for name in ("direct", "python"):
        us = sum(float(t["compute_us"]) for t in timing if t["planner"] == name)
        ticks = sum(rate * rows["flight_time"][i] for i in range(rows.rows) if rows["planner"][i] == name)
        print(f"{name}: {us / ticks:.2f} µs of planner time a tick ({ticks:.0f} ticks)")


if __name__ == "__main__":
    dubins()
    per_tick()
