"""A planner written in Python beside the paper's planner, bug and grid, on the same
seeded random fields as experiments/compare.toml (10 seeds a cell instead of 100),
and a figure of success against obstacle density.

    pip install ./crates/python matplotlib
    python examples/python/compare.py [OUT.png]
"""

import re
import sys
from pathlib import Path

import dubins_avoid as da

ROOT = Path(__file__).resolve().parents[2]


class TurnAway:
    """Fly the Dubins path to the goal; while a ray sees something within `near`
    metres, steer away from the side the hits are on at the full rate; once clear
    for a second, plan the Dubins path to the goal again."""

    def __init__(self, problem):
        self.r, self.goal = problem["turn_radius"], problem["goal"]
        self.near = problem["params"].get("near", 12.0)
        self.blocked, self.replans, self.detections = None, 0, 0

    def begin(self, start, goal):
        return da.Follow(da.shortest_path(start, goal, self.r))

    def tick(self, o):
        close = o.distance < self.near
        if close.any():
            self.detections += int(close.sum())
            self.blocked = o.time
            side = 1.0 if o.bearing[close].mean() <= 0.0 else -1.0  # hits on the right: turn left
            return da.Steer(side / self.r)
        if self.blocked is not None and o.time - self.blocked >= 1.0:
            self.blocked, self.replans = None, self.replans + 1
            return da.Follow(da.shortest_path(o.pose, self.goal, self.r))
        return da.Keep()

    def counters(self):
        return (self.replans, 0, self.detections)


PLANNERS = """
[[planners]]
name = "online"
kind = "online"

[[planners]]
name = "bug"
kind = "bug"
rays = 31
field_of_view = 2.0943951023931953

[[planners]]
name = "grid"
kind = "grid"
rays = 31
field_of_view = 2.0943951023931953

[[planners]]
name = "turn-away (Python)"
kind = "python"
class = "turn_away"
rays = 31
field_of_view = 2.0943951023931953

[planners.params]
near = 12.0
"""


def main():
    text = (ROOT / "experiments" / "compare.toml").read_text()
    head, rest = text.split("[[planners]]", 1)
    sweeps = re.sub(r"\[\[plots\]\].*", "", rest[rest.index("[[sweep]]"):], flags=re.S)
    head = head.replace("seeds = { start = 0, count = 100 }", "seeds = { start = 0, count = 10 }")
    head = re.sub(r"references = \[.*\]\n", "", head)
    experiment = da.parse(head + PLANNERS + "\n" + sweeps, "compare_python.toml")
    rows = experiment.run(planners={"turn_away": TurnAway}).to_pandas()
    # The cells: turning radius 3 m then 8 m, each with 16, 32 and 64 obstacles.
    rows["obstacles"] = rows["cell"].map(lambda c: [16, 32, 64][c % 3])
    success = rows.assign(ok=rows["outcome"] == "success").groupby(["planner", "obstacles"])["ok"].mean().unstack()
    print((100 * success).round(1).to_string())
    try:
        import matplotlib.pyplot as plt
    except ImportError:
        print("(matplotlib is not installed: no figure)")
        return
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "compare_python.png")
    fig, ax = plt.subplots(figsize=(6, 4))
    # Each planner a little to the side, so that equal rates do not hide each other.
    for k, (planner, row) in enumerate(success.iterrows()):
        dodge = 1.2 * (k - (len(success) - 1) / 2)
        ax.plot(row.index + dodge, 100 * row.values, marker="osD^v"[k % 5], label=planner)
    ax.set_xlabel("obstacles in the 160 x 60 m field")
    ax.set_ylabel("success (%), 20 episodes a point")
    ax.set_ylim(0, 105)
    ax.legend(loc="lower left")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"-> {out}")


if __name__ == "__main__":
    main()
