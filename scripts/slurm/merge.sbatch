#!/usr/bin/env bash
# The merge job of a sweep's job array (submit.sh submits it after the array):
#   sbatch --dependency=afterok:ARRAY merge.sbatch N OUT
# merges OUT/shard-1 … OUT/shard-N into OUT/merged: records, OMPL logs, summary and plots. It
# fails if a shard holds fewer runs than its manifest promises.
#SBATCH --job-name=covplan-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
shards=${1:?usage: merge.sbatch N OUT}
out=${2:?usage: merge.sbatch N OUT}
sweep=${COVPLAN_SWEEP:-target/release/examples/sweep}
folders=()
for k in $(seq "$shards"); do folders+=("$out/shard-$k"); done
exec "$sweep" --merge "${folders[@]}" --require-complete --out "$out/merged"
