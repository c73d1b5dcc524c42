#!/usr/bin/env bash
# The merge of a spacearm study run by deploy/slurm/study.sbatch: combines
# $OUT/shard-0 ... $OUT/shard-<TASKS-1> into $OUT/merged (runs.csv, summary.json,
# plots), identical to the same study run on one machine. It refuses shards
# that are missing or incomplete, or that belong to another study.
#
# Submit it after the array (deploy/slurm/submit.sh does both):
#   sbatch --dependency=afterok:<array job id> --export=ALL,OUT=out/study,TASKS=8 deploy/slurm/merge.sbatch
#
#SBATCH --job-name=spacearm-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=spacearm-merge-%j.log
set -euo pipefail

# Parameters: environment variables, with these defaults (OUT and TASKS as for the array).
SPACEARM=${SPACEARM:-spacearm}   # the spacearm binary
OUT=${OUT:-out/study}            # the shards are $OUT/shard-<i>; the result is $OUT/merged
TASKS=${TASKS:-8}                # tasks of the array

shards=()
for ((i = 0; i < TASKS; i++)); do
    shards+=("$OUT/shard-$i")
done
exec "$SPACEARM" merge "${shards[@]}" --out "$OUT/merged"
