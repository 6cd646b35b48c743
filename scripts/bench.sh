#!/usr/bin/env bash
# Measures every figure docs/results.md quotes, side by side where they are ratios.
# Slow (several minutes) and noisy on a shared machine: compare ratios from one run.
#
#   scripts/bench.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench -p geometry --bench dubins      # ours vs dubins_paths, 10,000 queries
cargo bench -p sensor --bench ray           # first hit at 10 / 100 / 1,000 obstacles; rays among moving ones
cargo bench -p planner --bench planning     # known-map 10 / 50 / 200, replan, episodes (static and moving), long tracks
cargo build --release -p runner
if command -v hyperfine >/dev/null; then
  hyperfine -w 1 -r 5 'target/release/runner experiments/sweep.toml --no-progress --out /tmp/dubins-avoid-sweep'
  # The whole reproduction, into a scratch folder (results/ is left alone).
  hyperfine -w 1 -r 7 'for f in experiments/*.toml; do target/release/runner "$f" --no-progress --out "/tmp/dubins-avoid-repro/$(basename "$f" .toml)" 2>/dev/null; done'
else
  echo "hyperfine not found (Debian package hyperfine): skipping the end-to-end timings"
fi
# The two steppings side by side (docs/results.md "The two steppings"), 5 interleaved runs each, medians.
for exp in experiments/sweep.toml experiments/bench/long_flight.toml; do
  for run in 1 2 3 4 5; do
    for mode in ticks events; do
      t0=$(date +%s.%N)
      target/release/runner "$exp" --stepping "$mode" --no-progress --out "/tmp/dubins-avoid-stepping-$mode" 2>/dev/null
      echo "$mode $(echo "$(date +%s.%N) - $t0" | bc)"
    done
  done | sort -k1,1 -k2,2n | awk -v e="$exp" '{t[$1] = t[$1] " " $2; n[$1]++; v[$1, n[$1]] = $2}
    END { for (m in n) printf "%s --stepping %s: median %.2f s (runs:%s)\n", e, m, v[m, int((n[m] + 1) / 2)], t[m] }'
done
