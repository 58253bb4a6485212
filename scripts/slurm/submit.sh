#!/usr/bin/env bash
# Submits a sweep to Slurm as a job array of N shards and one merge job that runs when every
# shard has succeeded; prints the two job IDs (ARRAY MERGE).
#
#   scripts/slurm/submit.sh N OUT SWEEP_ARGS...
#   scripts/slurm/submit.sh --tasks 2,5 N OUT SWEEP_ARGS...   # resubmit tasks 2 and 5
#
# Each task resumes its shard's folder (OUT/shard-K), so resubmitting a task that was killed or
# cancelled runs only what it had not finished; resubmit once the array has left the queue
# (squeue -j ARRAY). A merge job whose array failed cancels itself (--kill-on-invalid-dep); the
# resubmission brings a new one, which refuses to merge a shard that is not complete. Logs go to
# OUT/logs. Give sbatch options (partition, time limit, --cpus-per-task) in SBATCH_ARGS, or as
# #SBATCH lines in the .sbatch files; the sweep program is $COVPLAN_SWEEP (default: this
# repository's target/release/examples/sweep). A shard's planners disagreeing does not fail
# its task: the merge reports it, with exit code 1.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
tasks=""
if [ "${1:-}" = "--tasks" ]; then
    tasks=${2:?--tasks LIST}
    shift 2
fi
shards=${1:?usage: submit.sh [--tasks LIST] N OUT SWEEP_ARGS...}
out=${2:?usage: submit.sh [--tasks LIST] N OUT SWEEP_ARGS...}
shift 2
for arg in "$@"; do
    case "$arg" in
    --threads | --threads=* | --shard | --shard=* | --out | --out=* | --resume | --resume=*)
        echo "submit.sh: leave $arg out of the sweep's arguments: each task sets --shard," \
            "--resume and --threads itself (give sbatch --cpus-per-task for more threads)" >&2
        exit 2
        ;;
    esac
done
# Absolute paths, so that the jobs find them whatever folder they run in.
out=$(realpath -m "$out")
COVPLAN_SWEEP=$(realpath -m "${COVPLAN_SWEEP:-$here/../../target/release/examples/sweep}")
export COVPLAN_SWEEP
if [ ! -x "$COVPLAN_SWEEP" ]; then
    echo "submit.sh: no sweep program at $COVPLAN_SWEEP: run cargo build --release --example sweep" >&2
    exit 2
fi
mkdir -p "$out/logs"
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array="${tasks:-1-$shards}" \
    --output="$out/logs/shard-%a.out" "$here/shard.sbatch" "$shards" "$out" "$@")
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --output="$out/logs/merge.out" "$here/merge.sbatch" "$shards" "$out")
echo "$array $merge"
