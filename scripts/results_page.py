#!/usr/bin/env python3
"""Writes docs/results.md's generated blocks from the committed results: the paper's
claims table (from results/*/summary.csv), the planner comparison tables (from
results/compare*/comparison.csv) and the moving-obstacle tables (from the moving,
moving_rectangle and traffic summaries). Only the blocks change; the prose around them
is the page's own. A block runs from

    <!-- generated: python3 scripts/results_page.py (NAME); experiments: A B; edit the script, not this table -->

to the next `<!-- end generated -->`.

    python3 scripts/results_page.py                    # rewrite the blocks in place
    python3 scripts/results_page.py --check            # exit 1 with a diff if the page is stale
    python3 scripts/results_page.py --check --page P   # check another copy of the page
    RESULTS=DIR python3 scripts/results_page.py --check  # against results in DIR

Exit codes: 0 written or up to date; 1 the check failed (the page differs from what
this would write, or its blocks are malformed); 2 bad input when writing.
"""
import argparse
import difflib
import pathlib
import re
import sys

import claims
import comparison_table
import moving_tables

ROOT = pathlib.Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "results.md"
# A block's marker names the experiments its table is read from, for `runner report`
# (which shows the blocks of the experiment it reports on).
BEGIN = "<!-- generated: python3 scripts/results_page.py ({}); experiments: {}; edit the script, not this table -->"
BEGIN_RE = re.compile(
    r"<!-- generated: python3 scripts/results_page\.py \(([\w-]+)\); (?:experiments: [\w ]+; )?edit the script, not this table -->"
)
END = "<!-- end generated -->"


# ---- formatting -------------------------------------------------------------------


def num(x, d):
    return f"{float(x):.{d}f}"


def g(x):
    """A swept parameter as written in the experiment (15, 2.5, 0.1)."""
    return f"{float(x):g}"


def pm(r, metric, d):
    """mean ± 95% CI half-width, d decimals."""
    return f"{num(r[metric + '_mean'], d)} ± {num(r[metric + '_ci95'], d)}"


def mean(r, metric):
    return float(r[metric + "_mean"])


def span(values, d):
    """min–max of the values, d decimals."""
    return f"{min(values):.{d}f}–{max(values):.{d}f}"


def and_list(items):
    items = list(items)
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def collisions(n, of=None):
    if n == 0:
        return f"no collision in {of}" if of else "no collision"
    word = "collision" if n == 1 else "collisions"
    return f"{n} {word} in {of}" if of else f"{n} {word}"


def params(r):
    return dict(p.partition("=")[::2] for p in r["parameters"].split(";") if p)


def select(name, planner=None, sweep=None, **keys):
    """The summary rows of one experiment, by planner, sweep and parameters."""
    out = []
    for r in claims.rows(name):
        p = params(r)
        if planner is not None and r["planner"] != planner:
            continue
        if sweep is not None and r["sweep"] != sweep:
            continue
        if all(k in p and float(p[k]) == float(v) for k, v in keys.items()):
            out.append(r)
    if not out:
        sys.exit(f"{name}: no summary row for planner={planner} sweep={sweep} {keys}")
    return out


def one(name, planner, **keys):
    rows = select(name, planner, **keys)
    if len(rows) != 1:
        sys.exit(f"{name}: {len(rows)} summary rows for planner={planner} {keys}, expected 1")
    return rows[0]


def by(rows, column):
    return sorted(rows, key=lambda r: float(r[column]))


def count_of(rows):
    counts = {r["count"] for r in rows}
    if len(counts) != 1:
        sys.exit(f"episode counts differ across cells: {sorted(counts)}")
    return counts.pop()


# ---- the claims table ---------------------------------------------------------------


def fig6a_row():
    cells = by(select("fig6", sweep="6a"), "turn_radius")
    lengths = ", ".join(pm(r, "flown_length", 1) for r in cells)
    radii = ", ".join(g(r["turn_radius"]) for r in cells)
    success = ", ".join(r["successes"] for r in cells)
    replans = ", ".join(num(r["replans_mean"], 1) for r in cells)
    return (
        "Fig 6(a): the detour grows with `r` (D_safe = 15 m)",
        f"flown length {lengths} m for r = {radii} m; success {success} of {count_of(cells)}",
        f"**no** on this scene: no trend beyond the CIs. Replans fall with r ({replans}). "
        "The rectangle (16 x 24 m, enclosing radius 14.4 m) is larger than every swept r, "
        "so the estimates, not r, set the detour",
    )


def fig6a_small_row():
    cells = by(select("fig6_small", sweep="6a"), "turn_radius")
    lengths = ", ".join(pm(r, "flown_length", 1) for r in cells)
    radii = ", ".join(g(r["turn_radius"]) for r in cells)
    success = ", ".join(r["successes"] for r in cells)
    return (
        "Fig 6(a), second scene (`fig6_small.toml`: the rectangle at 8 x 12 m; the paper gives no size)",
        f"{lengths} m for r = {radii} m; success {success} of {count_of(cells)}",
        "**yes**: the detour grows with r once the obstacle is smaller than the larger radii",
    )


def fig6_r12_row():
    cells = by(select("fig6_r12"), "safe_distance")
    success = ", ".join(r["successes"] for r in cells)
    distances = ", ".join(g(r["safe_distance"]) for r in cells)
    lengths = span([mean(r, "flown_length") for r in cells], 1)
    clear = [r for i, r in enumerate(cells) if all(int(s["collisions"]) == 0 for s in cells[i:])]
    if clear:
        d, radius = float(clear[0]["safe_distance"]), float(clear[0]["turn_radius"])
        gone = f"are gone from D_safe = {d:g} m ({d / radius:g} r)"
    else:
        gone = f"are not gone by D_safe = {g(cells[-1]['safe_distance'])} m"
    return (
        "Fig 6(a) at r = 12 m: how much look-ahead it needs (`fig6_r12.toml`, fig6's scene)",
        f"success {success} of {count_of(cells)} for D_safe = {distances} m; lengths {lengths} m throughout",
        "at D_safe = 15 m the first estimate lies on the start-goal line, both sides tie, the tie "
        "goes left and the left full-rate circle already cuts the rectangle: the forward ray gives "
        f"nothing to choose by. The collisions fall with look-ahead and {gone}",
    )


def fig6b_length_row():
    main = [r for r in by(select("fig6", sweep="6b"), "safe_distance") if r["flown_length_ci95"]]
    small = [r for r in by(select("fig6_small", sweep="6b"), "safe_distance") if r["flown_length_ci95"]]
    distances = [g(r["safe_distance"]) for r in main]
    small_distances = [g(r["safe_distance"]) for r in small]
    small_text = ", ".join(pm(r, "flown_length", 1) for r in small) + " m"
    if small_distances != distances:
        small_text += f" for D_safe = {', '.join(small_distances)} m"
    return (
        "Fig 6(b): the distance flown shrinks as D_safe grows (r = 5 m)",
        f"{', '.join(pm(r, 'flown_length', 1) for r in main)} m for D_safe = {', '.join(distances)} m; "
        f"second scene: {small_text}",
        "**partly** on fig6 (shrinks from 6 to 15 m, then flat within the CIs); **yes** on the second scene",
    )


def zero_tail(cells):
    """The cells before the trailing run without collisions, and that run."""
    i = len(cells)
    while i > 0 and int(cells[i - 1]["collisions"]) == 0:
        i -= 1
    return cells[:i], cells[i:]


def fig6b_collision_row():
    main = by(select("fig6", sweep="6b"), "safe_distance")
    small = by(select("fig6_small", sweep="6b"), "safe_distance")
    head, tail = zero_tail(main)
    parts = []
    for i, r in enumerate(head):
        d, c = g(r["safe_distance"]), r["collisions"]
        parts.append(f"D_safe = {d} m: {c} of {r['count']} collide" if i == 0 else f"{d} m: {c}")
    if tail:
        parts.append(f"{and_list(g(r['safe_distance']) for r in tail)} m: 0")
    small_head, small_tail = zero_tail(small)
    second = ", ".join(r["collisions"] for r in small_head)
    if small_tail:
        second += ", then 0" if small_head else "0"
    return (
        "Fig 6(b): too small a D_safe collides",
        "; ".join(parts) + f". Second scene: {second}",
        "**yes** on both scenes",
    )


def fig7_row():
    dynamic, known = one("fig7", "dynamic"), one("fig7", "known-map")
    c = int(dynamic["collisions"])
    outcome = "with no collision" if c == 0 else f"({collisions(c)})"
    return (
        "Fig 7: a collision-free path among several non-circular obstacles",
        f"{dynamic['successes']} of {dynamic['count']} variants reach the goal {outcome} "
        f"({pm(dynamic, 'flown_length', 1)} m against the known-map {pm(known, 'flown_length', 1)} m)",
        "**yes**",
    )


def collision_free(r):
    return f"{int(r['count']) - int(r['collisions'])} of {r['count']}"


def fig8a_row():
    dynamic, known = one("fig8", "dynamic"), one("fig8", "known-map")
    return (
        "Fig 8(a): dynamic slightly longer than known-map, both collision-free",
        f"{pm(dynamic, 'flown_length', 1)} m against {pm(known, 'flown_length', 1)} m "
        f"(ratio {pm(dynamic, 'length_ratio', 3)}); {collision_free(dynamic)} and "
        f"{collision_free(known)} collision-free; minimum clearance {pm(dynamic, 'min_clearance', 2)} m "
        f"against {num(known['min_clearance_mean'], 2)} m",
        "**yes**",
    )


def fig8b_row():
    fitted, unfitted = one("fig8", "dynamic, shape known"), one("fig8", "dynamic")
    return (
        "Fig 8(b): shape known (3-point fit) is closer to the known-map path than 8(a)",
        f"path deviation {pm(fitted, 'path_deviation', 2)} m against {pm(unfitted, 'path_deviation', 2)} m; "
        f"length {pm(fitted, 'flown_length', 1)} m against {pm(unfitted, 'flown_length', 1)} m; "
        f"{collisions(int(fitted['collisions']), fitted['count'])}; minimum clearance "
        f"{pm(fitted, 'min_clearance', 2)} m against {pm(unfitted, 'min_clearance', 2)} m",
        "**no** in length, **not significantly** in deviation. Length rewards the unfitted planner for "
        "flying inside the 2 m clearance band: its enclosing-circle estimates underestimate the circles "
        f"(min clearance {num(unfitted['min_clearance_mean'], 2)} m), the fitted ones do not "
        f"({num(fitted['min_clearance_mean'], 2)} m). The fit does happen "
        f"({pm(fitted, 'fitted_estimates', 2)} circumcircle estimates an episode) and gives the obstacle "
        "itself (the Fig 5 mechanism, tested in `planner`), but after one or two enclosing-circle "
        "estimates have already turned the vehicle away",
    )


def fig8b_sensitivity_row():
    fitted = one("fig8", "dynamic, shape known, clearance 0.1")
    unfitted = one("fig8", "dynamic, clearance 0.1")
    return (
        "Fig 8(b), sensitivity (declared): clearance 0.1 m instead of 2 m",
        f"shape known {pm(fitted, 'flown_length', 1)} m, deviation {pm(fitted, 'path_deviation', 2)} m, "
        f"{collisions(int(fitted['collisions']), fitted['count'])}; shape unknown "
        f"{pm(unfitted, 'flown_length', 1)} m, deviation {pm(unfitted, 'path_deviation', 2)} m, "
        f"{collisions(int(unfitted['collisions']))}",
        "with the band nearly gone, the fitted planner is the shorter one (and collides less), as the paper says",
    )


def growth_cells(name, **keys):
    return sorted(select(name, **keys), key=lambda r: (float(params(r)["r1"]), float(params(r)["growth"])))


def replans_row():
    sparse = growth_cells("growth", growth=1)
    dense = growth_cells("growth_dense", growth=1)
    r1s = ", ".join(g(params(r)["r1"]) for r in sparse)
    dense_all = claims.rows("growth_dense")
    n = count_of(dense_all)
    share = span([100 * int(r["collisions"]) / int(r["count"]) for r in dense_all], 0)
    success = "–".join(str(f(int(r["successes"]) for r in dense_all)) for f in (min, max))
    return (
        "§4.2: small estimates give more replans",
        f"growth.toml: replans {', '.join(num(r['replans_mean'], 2) for r in sparse)} (R1 = {r1s} m, growth 1), "
        "flat in growth. Dense fields (`growth_dense.toml`, 48 obstacles, one per 200 m²): "
        f"{', '.join(num(r['replans_mean'], 1) for r in dense)}",
        "**no** in both: in the sparse fields an episode meets one or two obstacles; in the dense ones "
        "large estimates replan as often or more (they reach the neighbours), and "
        f"{share}% of episodes collide (success {success} of {n} a cell)",
    )


def detour_row():
    def by_r1(name, r1):
        return [mean(r, "flown_length") for r in growth_cells(name, r1=r1)]

    big = growth_cells("growth", r1=8)
    first, last = big[0], big[-1]
    return (
        "§4.2: large estimates give longer detours",
        f"growth.toml: R1 = 8 m: {num(first['flown_length_mean'], 1)} → {num(last['flown_length_mean'], 1)} m "
        f"as growth goes {g(params(first)['growth'])} → {g(params(last)['growth'])}; "
        f"R1 = 2 m: {span(by_r1('growth', 2), 1)} m. "
        f"Dense: R1 = 8 m: {span(by_r1('growth_dense', 8), 1)} m; R1 = 2 m: {span(by_r1('growth_dense', 2), 1)} m",
        "**yes** in both",
    )


CLAIMS = [
    fig6a_row,
    fig6a_small_row,
    fig6_r12_row,
    fig6b_length_row,
    fig6b_collision_row,
    fig7_row,
    fig8a_row,
    fig8b_row,
    fig8b_sensitivity_row,
    replans_row,
    detour_row,
]


def claims_table():
    lines = ["| claim ([design §11](design.md)) | measured | holds? |", "|---|---|---|"]
    lines += ["| " + " | ".join(row()) + " |" for row in CLAIMS]
    return lines


# ---- the forest table ---------------------------------------------------------------


def forest_table():
    """Per planner and density: successes, collisions and timeouts of the seeds, and
    the mean flown length of the successful ones."""
    rows = claims.rows("forest")
    densities = sorted({params(r)["forest_density"] for r in rows}, key=float)
    planners = list(dict.fromkeys(r["planner"] for r in rows))
    header = "| planner | " + " | ".join(f"{d} trees/m²" for d in densities) + " |"
    lines = [header, "|---|" + "---|" * len(densities)]
    for p in planners:
        cells = []
        for d in densities:
            r = next(x for x in rows if x["planner"] == p and params(x)["forest_density"] == d)
            n, ok, hit = int(r["count"]), int(r["successes"]), int(r["collisions"])
            length = f", {float(r['flown_length_mean']):.1f} m" if r["flown_length_mean"] else ""
            cells.append(f"{ok} / {hit} / {n - ok - hit}{length}")
        lines.append(f"| {p} | " + " | ".join(cells) + " |")
    return lines


# ---- the blocks -------------------------------------------------------------------

BLOCKS = {
    "claims": claims_table,
    "compare-all": lambda: comparison_table.table("compare", "all"),
    "compare-cell-2": lambda: comparison_table.table("compare", "2"),
    "compare-cell-5": lambda: comparison_table.table("compare", "5"),
    "fixed-wing-all": lambda: comparison_table.table("compare_fixed_wing", "all"),
    "moving-circle": lambda: moving_tables.encounters("moving"),
    "moving-rectangle": lambda: moving_tables.encounters("moving_rectangle"),
    "traffic": lambda: moving_tables.traffic({"known": "known (clairvoyant)"}),
    "forest": forest_table,
}

# The experiments each block reads.
EXPERIMENTS = {
    "claims": claims.EXPERIMENTS,
    "compare-all": ["compare"],
    "compare-cell-2": ["compare"],
    "compare-cell-5": ["compare"],
    "fixed-wing-all": ["compare_fixed_wing"],
    "moving-circle": ["moving"],
    "moving-rectangle": ["moving_rectangle"],
    "traffic": ["traffic"],
    "forest": ["forest"],
}


class Malformed(Exception):
    pass


def regenerate(text):
    """The page with every generated block rewritten from the results."""
    lines = text.split("\n")
    out, seen, i = [], [], 0
    while i < len(lines):
        line = lines[i]
        m = BEGIN_RE.fullmatch(line)
        if m is None:
            if line.startswith("<!-- generated") or line.strip() == END:
                raise Malformed(f"line {i + 1}: a block marker out of place: {line}")
            out.append(line)
            i += 1
            continue
        name = m.group(1)
        if name not in BLOCKS:
            raise Malformed(f"line {i + 1}: unknown block {name!r} (known: {', '.join(BLOCKS)})")
        if name in seen:
            raise Malformed(f"line {i + 1}: block {name!r} appears twice")
        seen.append(name)
        j = i + 1
        while j < len(lines) and lines[j].strip() != END:
            if lines[j].startswith("<!-- generated"):
                raise Malformed(f"line {j + 1}: block {name!r} (line {i + 1}) has no {END} before the next block")
            j += 1
        if j == len(lines):
            raise Malformed(f"line {i + 1}: block {name!r} has no {END}")
        out += [BEGIN.format(name, " ".join(EXPERIMENTS[name])), ""] + BLOCKS[name]() + ["", END]
        i = j + 1
    missing = [n for n in BLOCKS if n not in seen]
    if missing:
        raise Malformed(f"missing blocks: {', '.join(missing)}")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="exit 1 with a diff if the page is not what this writes")
    ap.add_argument("--page", type=pathlib.Path, default=PAGE, help="the page (default docs/results.md)")
    args = ap.parse_args()
    try:
        text = args.page.read_text(encoding="utf-8")
    except OSError as e:
        print(f"{args.page}: {e}", file=sys.stderr)
        return 1 if args.check else 2
    try:
        new = regenerate(text)
    except Malformed as e:
        print(f"{args.page}: {e}", file=sys.stderr)
        return 1 if args.check else 2
    if args.check:
        if new == text:
            return 0
        sys.stdout.writelines(
            difflib.unified_diff(
                text.splitlines(keepends=True),
                new.splitlines(keepends=True),
                fromfile=f"{args.page} (as committed)",
                tofile=f"{args.page} (from the results)",
            )
        )
        print(f"{args.page} is not what the results give: run python3 scripts/results_page.py", file=sys.stderr)
        return 1
    if new != text:
        args.page.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
