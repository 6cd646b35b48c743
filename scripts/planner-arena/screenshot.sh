#!/usr/bin/env bash
# The screenshot in docs/planner_arena.png, taken by hand (not in CI): exports
# results/compare, starts Planner Arena on it at 127.0.0.1:8888, and has headless
# Chromium (driven by playwright-core) select every planner and ATTRIBUTE on the
# performance page.
#
#   scripts/planner-arena/screenshot.sh [ATTRIBUTE [OUT.png]]   (status, docs/planner_arena.png)
#
# Needs: Debian's chromium, Node.js with npm, and network for pip and npm (a venv in
# target/planner-arena-venv, playwright-core in target/planner-arena-node).
set -euo pipefail
cd "$(dirname "$0")/../.."
ATTRIBUTE=${1:-status}
OUT=${2:-docs/planner_arena.png}
work=target/planner-arena
mkdir -p "$work"
[[ -x $work/venv/bin/plannerarena ]] || { python3 -m venv "$work/venv" && "$work/venv/bin/pip" install -q plannerarena; }
[[ -d $work/node/node_modules/playwright-core ]] || npm install -q --prefix "$work/node" playwright-core
cargo build --release -q -p runner
"$(scripts/slurm/target-dir.sh)/release/runner" export planner-arena results/compare --out "$work/compare.db"
DATABASE="$PWD/$work/compare.db" "$work/venv/bin/plannerarena" >"$work/server.log" 2>&1 &
server=$!
trap 'kill $server' EXIT
for _ in $(seq 100); do curl -sf http://127.0.0.1:8888/ >/dev/null && break; sleep 0.2; done
NODE_PATH="$work/node/node_modules" node scripts/planner-arena/screenshot.js http://127.0.0.1:8888/ "$ATTRIBUTE" "$OUT"
echo "wrote $OUT"
