#!/usr/bin/env bash
# Runs an experiment as a Slurm job array of N shards and a merge that waits for them.
#
#   scripts/slurm/submit.sh EXP.toml N OUT [sbatch options...]
#
# Builds the release runner once (or takes $RUNNER_BIN) and copies it and the
# experiment file into OUT, so that every task runs the same binary on the same text
# whatever is rebuilt or edited while the array waits. Then submits
#   - OUT/shard.sbatch as --array=1-N: task K runs shard K/N into OUT/shard-K with
#     --threads $SLURM_CPUS_PER_TASK (1 when unset: Slurm's default allocation);
#   - OUT/merge.sbatch with --dependency=afterok:<array>: `runner merge` of the N
#     shards into OUT (episodes.csv, summary.csv, manifest.json, the figures: byte for
#     byte what one machine writes; timing.csv and run.json).
# The sbatch options (partition, time, --cpus-per-task, ...) go to both submissions.
# Logs: OUT/logs/shard-K.log and OUT/logs/merge.log. Prints `array=<id>` and
# `merge=<id>`. A failed task: scripts/slurm/resume.sh OUT K.
set -euo pipefail

usage() {
    echo "usage: $0 EXP.toml N OUT [sbatch options...]" >&2
    exit 2
}
(($# >= 3)) || usage
EXP=$1 N=$2 OUT=$3
shift 3
[[ -f $EXP ]] || { echo "$0: no experiment file $EXP" >&2; exit 2; }
[[ $N =~ ^[1-9][0-9]*$ ]] || { echo "$0: N must be a positive whole number, got $N" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "$0: sbatch not found (is this a Slurm login node?)" >&2; exit 2; }

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$OUT/bin" "$OUT/experiment" "$OUT/logs"
OUT=$(cd "$OUT" && pwd)
if [[ -z ${RUNNER_BIN:-} ]]; then
    echo "submit: building the release runner" >&2
    (cd "$ROOT" && cargo build --release --quiet -p runner)
    # Where cargo put it: `target/` unless CARGO_TARGET_DIR (or a config) says otherwise.
    RUNNER_BIN=$("$ROOT/scripts/slurm/target-dir.sh")/release/runner
fi
cp "$RUNNER_BIN" "$OUT/bin/runner.tmp" && mv "$OUT/bin/runner.tmp" "$OUT/bin/runner"
NAME=$(basename "$EXP")
cp "$EXP" "$OUT/experiment/$NAME"
# Bad input fails here, once, not in N tasks.
"$OUT/bin/runner" "$OUT/experiment/$NAME" --shard "1/$N" --out "$OUT/shard-1" --dry-run >&2

cat >"$OUT/shard.sbatch" <<EOF
#!/usr/bin/env bash
#SBATCH --job-name=${NAME%.toml}-shards
#SBATCH --output=$OUT/logs/shard-%a.log
# One shard of $NAME: task K of the array runs shard K/$N. Extra arguments go to the
# runner; with --resume, a shard that holds an interrupted run (its partial
# .episodes.partial.resume) is finished, and any other is run afresh.
set -euo pipefail
K=\${SLURM_ARRAY_TASK_ID:?run this as a task of a job array}
args=("\$@")
if [[ " \${args[*]} " == *" --resume "* && ! -e $OUT/shard-\$K/.episodes.partial.resume ]]; then
    args=()
    for a in "\$@"; do [[ \$a == --resume ]] || args+=("\$a"); done
fi
# Threads: the CPUs Slurm gave the task (one unless --cpus-per-task says more).
exec $OUT/bin/runner $OUT/experiment/$NAME --shard "\$K/$N" --out $OUT/shard-\$K --no-progress --threads "\${SLURM_CPUS_PER_TASK:-1}" "\${args[@]}"
EOF

SHARDS=""
for ((k = 1; k <= N; k++)); do SHARDS+=" $OUT/shard-$k"; done
cat >"$OUT/merge.sbatch" <<EOF
#!/usr/bin/env bash
#SBATCH --job-name=${NAME%.toml}-merge
#SBATCH --output=$OUT/logs/merge.log
# Joins the $N shards of $NAME into $OUT.
set -euo pipefail
exec $OUT/bin/runner merge --out $OUT --threads "\${SLURM_CPUS_PER_TASK:-1}"$SHARDS
EOF
chmod +x "$OUT/shard.sbatch" "$OUT/merge.sbatch"

# shellcheck source=scripts/slurm/lib.sh
. "$ROOT/scripts/slurm/lib.sh"
submit_with_merge "$OUT" "1-$N" "submit: $NAME as $N shards" "" "$@"
