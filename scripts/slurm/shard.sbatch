#!/usr/bin/env bash
# One shard of a sweep, as a task of a Slurm job array (submit.sh submits it):
#   sbatch --array=1-N shard.sbatch N OUT SWEEP_ARGS...
# Task K runs shard K/N into OUT/shard-K, resuming whatever an earlier attempt recorded there,
# so a task killed at its time limit, or cancelled, loses no finished run when resubmitted.
# The sweep program is $COVPLAN_SWEEP (default: target/release/examples/sweep, from the folder
# the job was submitted from).
#SBATCH --job-name=covplan-shard
#SBATCH --cpus-per-task=1
set -euo pipefail
shards=${1:?usage: shard.sbatch N OUT SWEEP_ARGS...}
out=${2:?usage: shard.sbatch N OUT SWEEP_ARGS...}
shift 2
task=${SLURM_ARRAY_TASK_ID:?not a task of a job array}
sweep=${COVPLAN_SWEEP:-target/release/examples/sweep}
# exec: the sweep itself receives Slurm's SIGTERM, stops, and writes what it finished.
exec "$sweep" "$@" --threads "${SLURM_CPUS_PER_TASK:-1}" --shard "$task/$shards" \
    --resume "$out/shard-$task"
