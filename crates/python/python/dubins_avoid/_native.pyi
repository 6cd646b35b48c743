"""Type stubs of the Rust extension module (units: metres, radians, seconds)."""

from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

Pose = Tuple[float, float, float]

class DubinsPath:
    """The shortest path of bounded curvature between two poses."""

    @property
    def length(self) -> float:
        """Length, metres."""
    @property
    def word(self) -> str:
        """``"LSL"``, ``"RSR"``, ``"LSR"``, ``"RSL"``, ``"RLR"`` or ``"LRL"``."""
    @property
    def turn_radius(self) -> float:
        """Turning radius, metres."""
    @property
    def segments(self) -> List[Tuple[str, float]]:
        """The three pieces as ``(kind, length)``: ``"L"``/``"R"`` arcs or ``"S"``, metres."""
    def sample(self, step: float) -> npt.NDArray[np.float64]:
        """Poses every ``step`` metres, the end pose last: shape ``(n, 3)`` of x, y, heading."""

def shortest_path(start: Pose, goal: Pose, radius: float) -> DubinsPath:
    """The shortest Dubins path; ``ValueError`` for a non-finite pose or a bad radius."""

def shortest_lengths(
    starts: npt.NDArray[np.float64], goals: npt.NDArray[np.float64], radius: float
) -> npt.NDArray[np.float64]:
    """Lengths of many queries (arrays of shape ``(n, 3)``), on every core, GIL released."""

class Keep:
    """Go on with the current path, turn or steering."""
    def __init__(self) -> None: ...

class Follow:
    """Fly ``path`` (planned from the vehicle's pose) from now on."""
    def __init__(self, path: DubinsPath) -> None: ...

class Turn:
    """Turn at the full rate, ``"left"`` or ``"right"``."""
    def __init__(self, side: str) -> None: ...

class Steer:
    """Steer at ``curvature`` (1/m, positive to the left), clamped to ``[-1/r, 1/r]``."""
    def __init__(self, curvature: float) -> None: ...

class Observation:
    """What a Python planner is told each tick."""

    time: float
    """Seconds since the start."""
    pose: Pose
    """The vehicle's pose."""
    bearing: npt.NDArray[np.float64]
    """Each hit's ray angle from the heading, radians, in ray order."""
    distance: npt.NDArray[np.float64]
    """Each hit's distance, metres (with the sensor's noise)."""
    x: npt.NDArray[np.float64]
    """Each hit point's x, metres."""
    y: npt.NDArray[np.float64]
    """Each hit point's y, metres."""
    range_rate: npt.NDArray[np.float64]
    """Each hit's range rate, m/s (NaN without range rates)."""
    turn_flown: Optional[str]
    """How the vehicle turned in the last tick: ``"left"``, ``"right"`` or ``None``."""

class _Experiment:
    name: str
    episode_count: int
    cell_count: int
    planner_names: List[str]
    seeds: Tuple[int, int]
    def run(
        self,
        out: Path,
        threads: Optional[int] = None,
        resume: bool = False,
        progress: bool = False,
        planners: Optional[Dict[str, Any]] = None,
    ) -> Path: ...
    def fly(
        self, cell: int, planner: int, seed: int, planners: Optional[Dict[str, Any]] = None
    ) -> Tuple[List[Tuple[str, str]], str]: ...

def load(path: Path) -> _Experiment: ...
def parse(text: str, path: str = "experiment.toml") -> _Experiment: ...
