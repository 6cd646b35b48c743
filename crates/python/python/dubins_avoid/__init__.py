"""dubins_avoid: online Dubins-path obstacle avoidance from Python.

The Rust solver and runner of the dubins-avoid workspace, as a Python package:

- ``shortest_path(start, goal, radius)`` and ``shortest_lengths(starts, goals, radius)``:
  exact Dubins paths (poses ``(x, y, heading)`` in metres and radians).
- ``load(path)``: an experiment file, validated as the ``runner`` command does;
  ``Experiment.run()`` flies every episode and returns the rows of ``episodes.csv`` as
  a ``Table`` of NumPy columns; ``Experiment.fly(cell, planner, seed)`` flies one again
  with its per-tick trace.
- Planners written in Python: a class with ``begin(start, goal)`` and
  ``tick(observation)`` returning ``Keep()``, ``Follow(path)``, ``Turn(side)`` or
  ``Steer(curvature)``, named in an experiment file as ``kind = "python"`` with
  ``class = "..."`` and supplied by ``Experiment.run(planners={"...": YourClass})``.
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Tuple, Union

import numpy as np

from ._native import (
    DubinsPath,
    Follow,
    Keep,
    Observation,
    Steer,
    Turn,
    shortest_lengths,
    shortest_path,
)
from . import _native

__all__ = [
    "DubinsPath",
    "Experiment",
    "Follow",
    "Keep",
    "Observation",
    "Steer",
    "Table",
    "Turn",
    "load",
    "parse",
    "shortest_lengths",
    "shortest_path",
]

# Columns of episodes.csv (and of a trace) that hold whole numbers or names; every
# other column is a float (an empty field is NaN).
_INTEGER = {
    "cell", "seed", "replans", "infeasible_replans", "detections", "fitted_estimates",
    "detection", "track", "replan",
}
_TEXT = {"experiment", "planner", "outcome", "sweep", "decision"}


class Table(dict):
    """Columns by name, each a NumPy array of one row per episode (or tick).

    Whole-number columns are ``int64`` (a column with an empty field is ``float64``
    with NaN), names are ``object`` arrays of ``str``, the rest ``float64`` with NaN
    for an empty field. ``to_pandas()`` and ``to_polars()`` convert it when those
    packages are installed.
    """

    @property
    def rows(self) -> int:
        """The number of rows (``len`` of a ``Table`` is its number of columns, as for
        any dict)."""
        return len(next(iter(self.values()))) if dict.__len__(self) else 0

    @property
    def columns(self) -> list:
        return list(self.keys())

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame(dict(self))

    def to_polars(self):
        import polars as pl

        return pl.DataFrame({k: (v.tolist() if v.dtype == object else v) for k, v in self.items()})


def _column(name: str, values: list) -> np.ndarray:
    if name in _TEXT:
        return np.array(values, dtype=object)
    if name in _INTEGER and all(v != "" for v in values):
        return np.array([int(v) for v in values], dtype=np.int64)
    return np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)


def _table(text: str) -> Table:
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return Table()
    header, body = rows[0], rows[1:]
    return Table((name, _column(name, [r[i] for r in body])) for i, name in enumerate(header))


class Experiment:
    """An experiment file, read and validated (``load`` or ``parse`` make one)."""

    def __init__(self, native: "_native._Experiment", path: Optional[Path]):
        self._native = native
        self.path = path

    @property
    def name(self) -> str:
        """Its name: the output folder's."""
        return self._native.name

    @property
    def episode_count(self) -> int:
        """Cells x planners x seeds."""
        return self._native.episode_count

    @property
    def cell_count(self) -> int:
        """The number of cells."""
        return self._native.cell_count

    @property
    def planner_names(self) -> list:
        """The planners' names, in the file's order."""
        return self._native.planner_names

    @property
    def seeds(self) -> Tuple[int, int]:
        """The scene seeds, ``(start, count)``."""
        return self._native.seeds

    def run(
        self,
        threads: Optional[int] = None,
        out: Union[str, os.PathLike, None] = None,
        progress: bool = False,
        planners: Optional[Mapping[str, Any]] = None,
        resume: bool = False,
    ) -> Table:
        """Flies every episode, as ``runner FILE --out OUT`` does, and returns the rows.

        ``out``: the folder to write (``episodes.csv``, ``summary.csv``,
        ``manifest.json``, the figures; byte-identical to the command's); ``None``
        writes to a temporary folder that is removed. ``threads``: worker threads
        (``None``: every core). ``planners``: the classes of the file's
        ``kind = "python"`` planners by their ``class`` name; their episodes run one
        at a time under the GIL, the others in parallel. ``resume``: finish a run
        that was interrupted (or stopped by a planner that raised) in ``out``.

        Raises ``ValueError`` for bad input and ``RuntimeError`` for a run that
        failed: when a Python planner raised, its exception is the ``__cause__`` and
        the message names the episode (cell, planner, seed); the episodes finished
        before it are kept in ``out`` and ``resume=True`` finishes the run.
        """
        planners = dict(planners or {})
        if out is None:
            with tempfile.TemporaryDirectory(prefix="dubins_avoid_") as tmp:
                folder = self._native.run(Path(tmp) / self.name, threads, resume, progress, planners)
                return _table((Path(folder) / "episodes.csv").read_text())
        folder = self._native.run(Path(out), threads, resume, progress, planners)
        return _table((Path(folder) / "episodes.csv").read_text())

    def fly(
        self,
        cell: int,
        planner: Union[int, str],
        seed: int,
        planners: Optional[Mapping[str, Any]] = None,
    ) -> Tuple[Dict[str, Any], Table]:
        """Flies one episode again, exactly as its row of ``episodes.csv`` was flown.

        ``planner`` is an index or a name. Returns its record (a dict of the row's
        columns) and its trace (a ``Table`` with a row per tick, the columns of
        ``runner fly --trace``: time, pose, nearest hit, detections, track, replan,
        estimate, avoidance radius, decision).
        """
        if isinstance(planner, str):
            names = self.planner_names
            if planner not in names:
                raise ValueError(f"no planner named {planner!r} (have: {', '.join(names)})")
            planner = names.index(planner)
        record, trace = self._native.fly(cell, planner, seed, dict(planners or {}))
        fields = {k: _column(k, [v])[0] for k, v in record}
        return fields, _table(trace)


def load(path: Union[str, os.PathLike]) -> Experiment:
    """Reads and validates an experiment file (``ValueError`` naming its line and key)."""
    return Experiment(_native.load(Path(path)), Path(path))


def parse(text: str, path: str = "experiment.toml") -> Experiment:
    """Parses and validates experiment text, errors naming ``path``."""
    return Experiment(_native.parse(text, path), None)
