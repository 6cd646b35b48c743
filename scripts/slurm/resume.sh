#!/usr/bin/env bash
# Finishes failed or killed shards of an array that scripts/slurm/submit.sh started,
# then merges again.
#
#   scripts/slurm/resume.sh OUT K[,K...] [sbatch options...]
#
# Resubmits just those array indices of OUT/shard.sbatch with --resume (a shard that
# holds an interrupted run keeps its finished episodes and runs the rest; one that
# holds none runs afresh), then OUT/merge.sbatch depending on them. The merged result
# is byte for byte the one an uninterrupted array gives. Prints `array=<id>` and
# `merge=<id>`.
set -euo pipefail

(($# >= 2)) || { echo "usage: $0 OUT K[,K...] [sbatch options...]" >&2; exit 2; }
OUT=$1 TASKS=$2
shift 2
[[ -f $OUT/shard.sbatch && -f $OUT/merge.sbatch ]] ||
    { echo "$0: $OUT holds no array from scripts/slurm/submit.sh" >&2; exit 2; }
[[ $TASKS =~ ^[1-9][0-9]*(,[1-9][0-9]*)*$ ]] ||
    { echo "$0: K must be array indices like 2 or 2,5, got $TASKS" >&2; exit 2; }
# shellcheck source=scripts/slurm/lib.sh
. "$(dirname "$0")/lib.sh"
submit_with_merge "$OUT" "$TASKS" "resume: shards $TASKS" --resume "$@"
