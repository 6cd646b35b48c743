#!/usr/bin/env bash
# Regenerates results/ from every experiment under experiments/, on purpose: for a
# change that is meant to move path lengths, replan counts or outcomes. Commit the new
# results with a message that says why they moved. `runner check` compares against
# what this writes. Then docs/results.md's generated tables are rewritten from the new
# results (scripts/results_page.py).
#
#   scripts/update-results.sh            # every experiment
#   scripts/update-results.sh fig6 fig8  # some
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p runner
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for f in experiments/*.toml; do names+=("$(basename "$f" .toml)"); done
fi
start=$(date +%s.%N)
for n in "${names[@]}"; do
  ./target/release/runner "experiments/$n.toml" --no-progress --out "results/$n"
done
end=$(date +%s.%N)
echo "regenerated ${#names[@]} experiments in $(echo "$end - $start" | bc) s"
python3 scripts/results_page.py
echo "rewrote docs/results.md's generated tables"
