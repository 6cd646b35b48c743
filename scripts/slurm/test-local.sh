#!/usr/bin/env bash
# The Slurm test (CI runs it after the README's test command): on a real single-node
# Slurm started here, run an experiment as a job array of shards plus the dependent
# merge with scripts/slurm/submit.sh, and compare every deterministic output with a
# single-machine run byte for byte. Then kill one shard's runner part-way, resubmit
# that array index with scripts/slurm/resume.sh, and compare the new merge again.
# The cluster is stopped whatever happens; each wait is bounded (5 minutes).
#
#   scripts/slurm/test-local.sh [EXP.toml [N]]      (default experiments/sweep.toml 4)
set -euo pipefail
cd "$(dirname "$0")/../.."

EXP=${1:-experiments/sweep.toml}
N=${2:-4}
WORK=$(mktemp -d /tmp/dubins-slurm-test.XXXXXX)
export DUBINS_SLURM_DIR=$WORK/cluster
export SLURM_CONF=$DUBINS_SLURM_DIR/slurm.conf
cleanup() {
    scripts/slurm/local-cluster.sh stop || true
    rm -rf "$WORK"
}
trap cleanup EXIT

fail() {
    echo "slurm test: FAILED: $*" >&2
    for f in "$WORK"/array/logs/*.log "$DUBINS_SLURM_DIR"/slurmctld.log; do
        [[ -f $f ]] && { echo "--- $f" >&2; tail -20 "$f" >&2; }
    done
    exit 1
}

# The state of a job (for an array, the first task not yet done, else COMPLETED).
job_state() {
    scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 | sort -u |
        grep -v '^COMPLETED$' | head -1 || true
}

wait_for() {
    local job=$1 t0=$SECONDS state
    while ((SECONDS - t0 < 300)); do
        state=$(job_state "$job")
        case $state in
        "") return 0 ;; # every task COMPLETED
        PENDING | CONFIGURING | RUNNING | COMPLETING) sleep 0.2 ;;
        *) fail "job $job is $state ($(scontrol -o show job "$job" | grep -o 'Reason=[^ ]*' | sort -u | tr '\n' ' '))" ;;
        esac
    done
    fail "job $job did not finish in 5 minutes"
}

same_outputs() {
    local single=$1 merged=$2 n=0
    for f in "$single"/*; do
        local name
        name=$(basename "$f")
        [[ $name == timing.csv || $name == run.json ]] && continue
        cmp -s "$f" "$merged/$name" || fail "$name differs between the single run and the merge in $merged"
        n=$((n + 1))
    done
    ((n >= 3)) || fail "only $n deterministic files to compare"
    diff <(cut -d, -f1-3 "$single/timing.csv") <(cut -d, -f1-3 "$merged/timing.csv") >/dev/null ||
        fail "timing.csv rows differ in order"
    echo "slurm test: $n deterministic files identical to the single run ($(cd "$single" && ls | grep -v -e timing.csv -e run.json | tr '\n' ' '))"
}

id_of() { grep "^$1=" | cut -d= -f2; }

cargo build --release --quiet -p runner
# submit.sh finds the runner it builds where cargo puts it, CARGO_TARGET_DIR included.
[[ $(CARGO_TARGET_DIR=/scratch/elsewhere scripts/slurm/target-dir.sh) == /scratch/elsewhere ]] ||
    fail "target-dir.sh does not follow CARGO_TARGET_DIR"
BUILT=$(scripts/slurm/target-dir.sh)
"$BUILT/release/runner" "$EXP" --out "$WORK/single" --no-progress

t0=$SECONDS
scripts/slurm/local-cluster.sh start >/dev/null
echo "slurm test: cluster up in $((SECONDS - t0)) s (packages included)"

t0=$SECONDS
# submit.sh builds the runner and finds it itself, with CARGO_TARGET_DIR a folder
# outside the checkout (a link to this build's folder, so nothing is rebuilt).
ln -s "$BUILT" "$WORK/scratch-target"
ids=$(env -u RUNNER_BIN CARGO_TARGET_DIR="$WORK/scratch-target" scripts/slurm/submit.sh "$EXP" "$N" "$WORK/array")
cmp -s "$BUILT/release/runner" "$WORK/array/bin/runner" ||
    fail "submit.sh did not copy the runner cargo built into CARGO_TARGET_DIR"
merge=$(id_of merge <<<"$ids")
wait_for "$(id_of array <<<"$ids")"
wait_for "$merge"
echo "slurm test: $N shards and the merge done in $((SECONDS - t0)) s"
same_outputs "$WORK/single" "$WORK/array"

# A task killed part-way: shard K runs again as a real array task and is cancelled
# with SIGKILL (scancel) once a batch of rows is on disk; if the task ends before the
# kill lands (a 1 s task on a fast machine), its runner is started by hand and
# SIGKILLed instead, as a node failure would kill it. Either way just that index is
# resubmitted with resume.sh and the merge must come out the same.
K=2
rm -rf "$WORK/array/shard-$K" "$WORK/array/episodes.csv" "$WORK/array/summary.csv"
partial=$WORK/array/shard-$K/.episodes.partial.csv
rows_on_disk() { [[ -f $partial ]] && echo $(($(wc -l <"$partial") - 1)) || echo 0; }
task=$(sbatch --parsable --array="$K" "$WORK/array/shard.sbatch")
task=${task%%;*}
killed=""
for _ in $(seq 3000); do
    state=$(job_state "$task")
    if [[ -z $state ]]; then break; fi # completed before the kill
    if [[ $state == RUNNING ]] && (($(rows_on_disk) > 10)); then
        scancel --signal=KILL --full "$task"
        killed="scancel"
        break
    fi
    sleep 0.01
done
if [[ -n $killed ]]; then
    for _ in $(seq 500); do
        scontrol -o show job "$task" 2>/dev/null | grep -q 'JobState=\(RUNNING\|COMPLETING\|PENDING\)' || break
        sleep 0.02
    done
    [[ ! -e $WORK/array/shard-$K/manifest.json ]] || killed="" # it finished first after all
fi
if [[ -z $killed ]]; then
    rm -rf "$WORK/array/shard-$K"
    "$WORK/array/bin/runner" "$WORK/array/experiment/$(basename "$EXP")" --shard "$K/$N" --threads 1 \
        --out "$WORK/array/shard-$K" --no-progress 2>/dev/null &
    pid=$!
    for _ in $(seq 3000); do
        (($(rows_on_disk) > 10)) && break
        kill -0 $pid 2>/dev/null || break
        sleep 0.01
    done
    kill -9 $pid 2>/dev/null || fail "shard $K finished before it could be killed"
    wait $pid 2>/dev/null || true
    killed="SIGKILL of its runner"
fi
rows=$(rows_on_disk)
[[ ! -e $WORK/array/shard-$K/manifest.json ]] || fail "a killed shard has a manifest"
ids=$(scripts/slurm/resume.sh "$WORK/array" "$K")
wait_for "$(id_of array <<<"$ids")"
wait_for "$(id_of merge <<<"$ids")"
grep -q "resuming after $rows " "$WORK/array/logs/shard-$K.log" || fail "shard $K did not resume after $rows episodes"
echo "slurm test: shard $K killed ($killed) after $rows episodes, resumed on Slurm"
same_outputs "$WORK/single" "$WORK/array"
echo "slurm test: passed"
