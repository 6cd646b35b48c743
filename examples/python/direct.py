"""The smallest planner in Python: `direct` (the obstacle-free Dubins path, never
replanned), flown by the Rust loop beside the built-in `direct` on fig6's scene; their
rows are the same.

    pip install ./crates/python
    python examples/python/direct.py
"""

from pathlib import Path

import dubins_avoid as da

ROOT = Path(__file__).resolve().parents[2]


class Direct:
    """Follows the Dubins path from start to goal and keeps it."""

    senses = False  # it reads no sensor

    def __init__(self, problem):
        self.r = problem["turn_radius"]

    def begin(self, start, goal):
        return da.Follow(da.shortest_path(start, goal, self.r))

    def tick(self, observation):
        return da.Keep()


PLANNERS = """
[[planners]]
name = "direct"
kind = "direct"

[[planners]]
name = "direct (Python)"
kind = "python"
class = "direct"
"""


def main():
    scene = (ROOT / "experiments" / "fig6.toml").read_text().split("[[planners]]", 1)[0].split("[[sweep]]", 1)[0]
    rows = da.parse(scene + PLANNERS, "direct.toml").run(planners={"direct": Direct}).to_pandas()
    # Both fly into fig6's rectangle: direct never avoids anything.
    print(rows.groupby("planner").agg(outcome=("outcome", "first"), flown_length=("flown_length", "mean")))


if __name__ == "__main__":
    main()
