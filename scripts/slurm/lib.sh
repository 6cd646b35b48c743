# Shared by submit.sh and resume.sh (sourced, not run).

# submit_with_merge OUT ARRAY LABEL SHARD_ARGS [sbatch options...]: submits
# OUT/shard.sbatch as --array=ARRAY (with SHARD_ARGS, a possibly empty word, passed
# to each task's runner), then OUT/merge.sbatch depending on the whole array; prints
# a line for people on standard error and `array=<id>` and `merge=<id>` on standard
# output.
submit_with_merge() {
    local out=$1 array=$2 label=$3 shard_args=$4
    shift 4
    local array_id merge_id
    # shellcheck disable=SC2086 # shard_args is one word or none
    array_id=$(sbatch --parsable --array="$array" "$@" "$out/shard.sbatch" $shard_args)
    array_id=${array_id%%;*}
    merge_id=$(sbatch --parsable --dependency="afterok:$array_id" --kill-on-invalid-dep=yes "$@" "$out/merge.sbatch")
    merge_id=${merge_id%%;*}
    echo "$label: array job $array_id, merge job $merge_id -> $out" >&2
    echo "array=$array_id"
    echo "merge=$merge_id"
}
