"""Dubins paths from Python: one path sampled for plotting, and a million lengths at
once on every core.

    pip install ./crates/python
    python examples/python/dubins.py
"""

import math
import time

import numpy as np

import dubins_avoid as da

path = da.shortest_path((0.0, 0.0, 0.0), (10.0, 4.0, math.pi), 3.0)
print(f"{path.word}: {path.length:.3f} m, pieces {path.segments}")
xy = path.sample(0.25)  # (n, 3): x, y, heading
print(f"{len(xy)} poses, ending at {xy[-1].round(6)}")

rng = np.random.default_rng(0)
n = 1_000_000
starts = np.column_stack([rng.uniform(-100, 100, n), rng.uniform(-100, 100, n), rng.uniform(-math.pi, math.pi, n)])
goals = np.column_stack([rng.uniform(-100, 100, n), rng.uniform(-100, 100, n), rng.uniform(-math.pi, math.pi, n)])
t = time.perf_counter()
lengths = da.shortest_lengths(starts, goals, 5.0)
seconds = time.perf_counter() - t
print(f"{n} lengths in {seconds:.3f} s ({1e9 * seconds / n:.0f} ns a query on every core), median {np.median(lengths):.2f} m")
