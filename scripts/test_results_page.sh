#!/usr/bin/env bash
# Tests the check that docs/results.md's generated tables match the committed results
# (scripts/results_page.py --check): it passes on the committed page; it fails when a
# summary used by a table changes without regenerating the page; it fails when a number
# inside a generated block is edited by hand.
#
#   bash scripts/test_results_page.sh
set -euo pipefail
cd "$(dirname "$0")/.."

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# Runs the check with the given environment assignments and arguments; prints its exit code.
check_rc() {
  local rc=0
  env "$@" >"$tmp/out" 2>&1 || rc=$?
  echo "$rc"
}

echo "== the committed page matches the committed results"
python3 scripts/results_page.py --check || fail "the committed docs/results.md is stale: run python3 scripts/results_page.py"

echo "== a changed result without regenerating fails the check"
mkdir "$tmp/results"
for d in results/*/; do
  name=$(basename "$d")
  mkdir "$tmp/results/$name"
  cp "$d"*.csv "$tmp/results/$name/" 2>/dev/null || true
done
# fig8's "dynamic" planner: its flown_length_mean (the Fig 8(a) claim's 165.2 m) becomes 170.
python3 - "$tmp/results/fig8/summary.csv" <<'PY'
import csv, sys
path = sys.argv[1]
with open(path, newline="") as f:
    rows = list(csv.DictReader(f))
fields = list(rows[0])
hit = [r for r in rows if r["planner"] == "dynamic"]
assert len(hit) == 1, hit
hit[0]["flown_length_mean"] = "170"
with open(path, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=fields, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
PY
cmp -s results/fig8/summary.csv "$tmp/results/fig8/summary.csv" && fail "the copied summary did not change"
rc=$(check_rc RESULTS="$tmp/results" python3 scripts/results_page.py --check)
[ "$rc" = 1 ] || { cat "$tmp/out"; fail "check against a changed summary exited $rc, expected 1"; }
grep -q '^+.*170\.0 ± 0\.5 m against 163\.0 ± 0\.2 m' "$tmp/out" || { cat "$tmp/out"; fail "the diff does not show the changed length"; }
# The unchanged copy passes: the failure above is the change, not the copy.
cp results/fig8/summary.csv "$tmp/results/fig8/summary.csv"
rc=$(check_rc RESULTS="$tmp/results" python3 scripts/results_page.py --check)
[ "$rc" = 0 ] || { cat "$tmp/out"; fail "check against an unchanged copy of results/ exited $rc, expected 0"; }

echo "== a number edited by hand inside a generated block fails the check"
# In the traffic block, vo's success at 10 obstacles, 1.00 (0), becomes 0.99 (0).
python3 - docs/results.md "$tmp/results.md" <<'PY'
import sys
src, dst = sys.argv[1:]
text = open(src, encoding="utf-8").read()
begin = text.index("scripts/results_page.py (traffic)")
end = text.index("<!-- end generated -->", begin)
block = text[begin:end]
assert block.count("| 1.00 (0) |") == 1, block
open(dst, "w", encoding="utf-8").write(text[:begin] + block.replace("| 1.00 (0) |", "| 0.99 (0) |") + text[end:])
PY
rc=$(check_rc python3 scripts/results_page.py --check --page "$tmp/results.md")
[ "$rc" = 1 ] || { cat "$tmp/out"; fail "check of a hand-edited page exited $rc, expected 1"; }
grep -q '^-.*0\.99 (0)' "$tmp/out" || { cat "$tmp/out"; fail "the diff does not show the edited number"; }

echo "== an edit outside the blocks is the page's own: the check passes"
{ cat docs/results.md; printf '\nA sentence added by hand.\n'; } >"$tmp/prose.md"
rc=$(check_rc python3 scripts/results_page.py --check --page "$tmp/prose.md")
[ "$rc" = 0 ] || { cat "$tmp/out"; fail "check of a page with new prose exited $rc, expected 0"; }

echo "== a block whose end marker was deleted fails the check"
python3 - docs/results.md "$tmp/broken.md" <<'PY'
import sys
src, dst = sys.argv[1:]
text = open(src, encoding="utf-8").read()
line = "\n<!-- end generated -->\n"
assert line in text
open(dst, "w", encoding="utf-8").write(text.replace(line, "\n", 1))
PY
rc=$(check_rc python3 scripts/results_page.py --check --page "$tmp/broken.md")
[ "$rc" = 1 ] || { cat "$tmp/out"; fail "check of a page without an end marker exited $rc, expected 1"; }

echo "results page check: ok"
