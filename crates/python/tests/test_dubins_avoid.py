"""The dubins_avoid package against the Rust runner: the solver, experiments, replays
and planners written in Python, and its errors."""

import importlib.util
import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import dubins_avoid as da

ROOT = Path(__file__).resolve().parents[3]


def experiment_text(name):
    return (ROOT / "experiments" / f"{name}.toml").read_text()


def example(name):
    """A module of examples/python, imported from its file."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / "python" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# --- geometry ---------------------------------------------------------------


def test_shortest_path_quarter_turn():
    p = da.shortest_path((0.0, 0.0, 0.0), (1.0, 1.0, math.pi / 2), 1.0)
    assert abs(p.length - math.pi / 2) < 1e-12 and p.word in ("LSL", "LSR", "LRL")
    assert "".join(k for k, _ in p.segments) == p.word
    assert abs(sum(l for _, l in p.segments) - p.length) < 1e-12
    straight = da.shortest_path((0.0, 0.0, 0.0), (5.0, 0.0, 0.0), 1.0)
    assert (straight.length, straight.word, straight.turn_radius) == (5.0, "LSL", 1.0)


def test_sample_runs_from_start_to_goal():
    p = da.shortest_path((0.0, 0.0, 0.0), (10.0, 5.0, 1.0), 2.0)
    s = p.sample(0.5)
    assert s.shape == (int(p.length / 0.5) + 2, 3)
    assert np.allclose(s[0], [0.0, 0.0, 0.0])
    assert np.allclose(s[-1, :2], [10.0, 5.0], atol=1e-9)
    steps = np.hypot(np.diff(s[:, 0]), np.diff(s[:, 1]))
    assert np.all(steps <= 0.5 + 1e-9)


def test_shortest_lengths_equal_one_query_at_a_time():
    rng = np.random.default_rng(3)
    starts = rng.uniform(-50, 50, (2000, 3))
    goals = rng.uniform(-50, 50, (2000, 3))
    lengths = da.shortest_lengths(starts, goals, 3.0)
    assert lengths.dtype == np.float64 and lengths.shape == (2000,)
    for i in range(0, 2000, 97):
        one = da.shortest_path(tuple(starts[i]), tuple(goals[i]), 3.0).length
        assert lengths[i] == one


def test_a_million_lengths_equal_the_rust_solver():
    """Element for element, against the Rust solver as the `dubins` example prints it
    (17 significant digits: every f64 exactly)."""
    rng = np.random.default_rng(11)
    n = 1_000_000
    starts = np.column_stack([rng.uniform(-10, 10, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    goals = np.column_stack([rng.uniform(-10, 10, (n, 2)), rng.uniform(-math.pi, math.pi, n)])
    lengths = da.shortest_lengths(starts, goals, 1.5)
    rows = np.column_stack([starts, goals, np.full(n, 1.5)])
    text = "\n".join(",".join(repr(float(v)) for v in row) for row in rows) + "\n"
    binary = ROOT / "target" / "release" / "examples" / "dubins"
    command = [str(binary)] if binary.exists() else ["cargo", "run", "--release", "-q", "-p", "geometry", "--example", "dubins"]
    out = subprocess.run(command, input=text, capture_output=True, text=True, check=True, cwd=ROOT).stdout
    theirs = np.array([float(line.split(",")[0]) for line in out.splitlines()])
    assert theirs.shape == (n,)
    assert np.array_equal(lengths, theirs)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: da.shortest_path((0, 0, float("nan")), (1, 1, 1), 1), "heading must be finite"),
        (lambda: da.shortest_path((0, 0, 0), (1, 1, 1), -1.0), "radius must be finite and positive, got -1"),
        (lambda: da.shortest_lengths(np.zeros((3, 2)), np.zeros((3, 2)), 1.0), "shape (n, 3)"),
        (lambda: da.shortest_lengths(np.zeros((3, 3)), np.zeros((2, 3)), 1.0), "shape (n, 3)"),
        (lambda: da.shortest_lengths(np.full((2, 3), np.nan), np.zeros((2, 3)), 1.0), "row 0"),
        (lambda: da.shortest_path((0, 0, 0), (1, 1, 1), 1).sample(0.0), "step must be finite and positive"),
    ],
)
def test_bad_geometry_input_is_a_value_error(call, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        call()


# --- experiments ------------------------------------------------------------


def test_run_writes_the_committed_fig6_rows(tmp_path):
    e = da.load(ROOT / "experiments" / "fig6.toml")
    table = e.run(out=tmp_path / "fig6", threads=2)
    assert (tmp_path / "fig6" / "episodes.csv").read_bytes() == (ROOT / "results/fig6/episodes.csv").read_bytes()
    assert table.rows == e.episode_count == 500
    assert table["outcome"].dtype == object and table["replans"].dtype == np.int64
    assert set(table["outcome"]) <= {"success", "collision", "timeout"}


def test_tables_convert_to_pandas_and_polars(tmp_path):
    table = da.load(ROOT / "experiments" / "fig7.toml").run()
    frame = table.to_pandas()
    assert len(frame) == table.rows and list(frame.columns) == table.columns
    pl = pytest.importorskip("polars")
    assert table.to_polars().shape == (table.rows, len(table.columns))
    assert isinstance(table.to_polars(), pl.DataFrame)


def test_fly_replays_a_row_with_its_trace():
    e = da.load(ROOT / "experiments" / "fig8.toml")
    table = e.run()
    record, trace = e.fly(0, "dynamic", 3)
    row = [i for i in range(table.rows) if table["planner"][i] == "dynamic" and table["seed"][i] == 3]
    assert len(row) == 1
    assert record["flown_length"] == table["flown_length"][row[0]]
    assert record["replans"] == table["replans"][row[0]]
    assert trace.columns[:4] == ["t", "x", "y", "heading"] and trace.rows > 100
    assert np.all(np.diff(trace["t"]) > 0)


def test_bad_files_name_their_line_and_key(tmp_path):
    text = 'name = "t"\nseeds = { count = 1 }\n\n[scene]\nstart = [0.0, 0.0, 0.0]\ngoal = [50.0, 0.0, 0.0]\n'
    bad = tmp_path / "bad.toml"
    bad.write_text(text + "\n[vehicle]\nturn_radius = -5.0\n")
    with pytest.raises(ValueError, match=r"bad\.toml:9: field `vehicle\.turn_radius`: turn_radius must be finite"):
        da.load(bad)
    bad.write_text(text + '\n[[planners]]\nkind = "python"\nclass = "x"\nstandoff = 2.0\n')
    with pytest.raises(ValueError, match=r"bad\.toml:11: field `planners\[0\]\.standoff`: standoff is a key of kind"):
        da.load(bad)
    with pytest.raises(ValueError, match="cannot read"):
        da.load(tmp_path / "missing.toml")
    e = da.load(ROOT / "experiments" / "fig6.toml")
    with pytest.raises(ValueError, match="seed 999"):
        e.fly(0, 0, 999)
    with pytest.raises(ValueError, match="no planner named"):
        e.fly(0, "nobody", 0)


# --- planners in Python -----------------------------------------------------


def with_planners(name, planners):
    """Experiment `name` with its planners replaced by `planners` (TOML text)."""
    text = experiment_text(name)
    head, rest = text.split("[[planners]]", 1)
    tail = rest[rest.index("[[sweep]]"):]
    tail = re.sub(r"\[\[plots\]\].*", "", tail, flags=re.S)
    return head + planners + "\n" + tail


def test_a_python_direct_flies_the_rows_of_direct_on_moving():
    planners = '[[planners]]\nname = "direct"\nkind = "direct"\n\n' \
               '[[planners]]\nname = "py-direct"\nkind = "python"\nclass = "direct"\n'
    e = da.parse(with_planners("moving", planners), "moving_py.toml")
    table = e.run(planners={"direct": example("direct").Direct})
    ours = [i for i in range(table.rows) if table["planner"][i] == "py-direct"]
    theirs = [i for i in range(table.rows) if table["planner"][i] == "direct"]
    assert len(ours) == len(theirs) == e.episode_count // 2
    for a, b in zip(ours, theirs):
        for column in table.columns:
            if column == "planner":
                continue
            x, y = table[column][a], table[column][b]
            same = (x == y) or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
            assert same, (column, table["cell"][a], table["seed"][a], x, y)


def small_compare(planners):
    text = experiment_text("fig7")
    head = text.split("[[planners]]", 1)[0]
    head = re.sub(r"seeds = \{[^}]*\}", "seeds = { start = 0, count = 4 }", head)
    return da.parse(head + planners, "small.toml")


def test_a_python_planner_with_params_flies_beside_rust_ones():
    planners = '[[planners]]\nname = "online"\nkind = "online"\n\n' \
               '[[planners]]\nname = "mine"\nkind = "python"\nclass = "turn_away"\nrays = 15\n' \
               'field_of_view = 1.5\n\n[planners.params]\nnear = 12.0\n'
    table = small_compare(planners).run(planners={"turn_away": example("compare").TurnAway})
    mine = [i for i in range(table.rows) if table["planner"][i] == "mine"]
    assert len(mine) == 4
    assert all(table["detections"][i] > 0 for i in mine)
    assert all(table["outcome"][i] in ("success", "collision", "timeout") for i in mine)


def direct():
    return example("direct").Direct


class Raises(direct()):
    senses = True

    def tick(self, observation):
        if observation.time > 3.0:
            raise ZeroDivisionError("planner bug at t > 3")
        return da.Keep()


class NotADecision(direct()):
    senses = True

    def tick(self, observation):
        return "keep"


def test_a_planner_that_raises_stops_the_run_and_keeps_what_finished(tmp_path):
    planners = '[[planners]]\nname = "direct"\nkind = "direct"\n\n' \
               '[[planners]]\nname = "bad"\nkind = "python"\nclass = "bad"\n'
    e = small_compare(planners)
    out = tmp_path / "run"
    with pytest.raises(RuntimeError, match=r"cell 0, planner 1, seed 0\): the planner failed: ZeroDivisionError") as info:
        e.run(out=out, planners={"bad": Raises}, threads=1)
    assert isinstance(info.value.__cause__, ZeroDivisionError)
    assert not (out / "episodes.csv").exists()
    # Planner 0's four episodes came before the failing one: kept, as after a kill.
    kept = (out / ".episodes.partial.csv").read_text().splitlines()
    assert len(kept) == 1 + 4 and all(",direct," in row for row in kept[1:])
    # Resumed with a planner that works, the run finishes.
    table = e.run(out=out, planners={"bad": direct()}, resume=True)
    assert table.rows == e.episode_count


@pytest.mark.parametrize(
    "cls, message",
    [
        (NotADecision, "tick returned 'keep', not a decision"),
        (type("NoTick", (), {"__init__": direct().__init__, "begin": direct().begin}), "has no attribute 'tick'"),
    ],
)
def test_bad_planners_are_python_errors(cls, message):
    planners = '[[planners]]\nname = "bad"\nkind = "python"\nclass = "bad"\n'
    with pytest.raises(RuntimeError, match=re.escape(message)):
        small_compare(planners).run(planners={"bad": cls})


def test_a_python_planner_flies_again_as_in_its_run():
    planners = '[[planners]]\nname = "mine"\nkind = "python"\nclass = "turn_away"\nrays = 9\nfield_of_view = 1.0\n'
    e = small_compare(planners)
    supplied = {"turn_away": example("compare").TurnAway}
    table = e.run(planners=supplied)
    for i in range(table.rows):
        record, trace = e.fly(0, 0, int(table["seed"][i]), planners=supplied)
        assert record["flown_length"] == table["flown_length"][i]
        assert record["detections"] == table["detections"][i] and trace.rows > 10


def test_a_missing_class_is_named():
    planners = '[[planners]]\nname = "mine"\nkind = "python"\nclass = "mine"\n'
    with pytest.raises(ValueError, match=r'planner "mine" names class "mine": pass it as planners='):
        small_compare(planners).run()
