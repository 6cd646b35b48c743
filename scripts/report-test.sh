#!/usr/bin/env bash
# The HTML report in a real browser (CI runs it): Debian's Chromium installed if it is
# missing, Playwright in a fresh virtual environment, then `runner report` on a copy of
# results/compare and scripts/report_browser_test.py on the page it writes.
#
#   bash scripts/report-test.sh [SCREENSHOT.png]   # default target/report-screenshot.png
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null; then
  apt-get install -y -q chromium >/dev/null || { apt-get update -q && apt-get install -y -q chromium >/dev/null; }
fi
venv="${REPORT_VENV:-$PWD/target/report-venv}"
python3 -m venv "$venv"
"$venv/bin/pip" install -q "playwright==1.66.1"
cargo build --release -q -p runner
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
cp -r results/compare "$dir/compare"
./target/release/runner report "$dir/compare" --experiment experiments/compare.toml
shot="${1:-$PWD/target/report-screenshot.png}"
"$venv/bin/python" scripts/report_browser_test.py "$dir/compare/report.html" "$dir/compare" "$shot"
