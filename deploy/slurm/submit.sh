#!/usr/bin/env bash
# Submits a spacearm study to Slurm: a job array of TASKS tasks
# (deploy/slurm/study.sbatch, task i runs --shard i/TASKS) and the merge
# (deploy/slurm/merge.sbatch), which starts once every task has succeeded
# (--dependency=afterok). The result is $OUT/merged.
#
# Usage, from the directory the paths are relative to (the repository, say):
#   SCENARIO=scenarios/capture_study.yaml RUNS=1000 SEED=1 TASKS=8 OUT=out/study \
#     deploy/slurm/submit.sh [more sbatch options, e.g. --partition=cpu --account=me]
set -euo pipefail

# Parameters: environment variables, with these defaults.
export SPACEARM=${SPACEARM:-spacearm}                      # the spacearm binary (on the compute nodes)
export SCENARIO=${SCENARIO:-scenarios/capture_study.yaml}  # the study file
export RUNS=${RUNS:-1000}                                  # runs of the whole study
export SEED=${SEED:-1}                                     # the study's seed
export TASKS=${TASKS:-8}                                   # array tasks (shards)
export OUT=${OUT:-out/study}                               # shards in $OUT/shard-<i>, the result in $OUT/merged
SBATCH=${SBATCH:-sbatch}

if ! (( TASKS >= 1 && TASKS <= RUNS )); then
    echo "error: TASKS=$TASKS: must be between 1 and RUNS=$RUNS (a shard without runs is refused)" >&2
    exit 2
fi
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
array=$("$SBATCH" --parsable --array="0-$((TASKS - 1))" --export=ALL "$@" "$here/study.sbatch")
array=${array%%;*}  # --parsable prints "id" or "id;cluster"
merge=$("$SBATCH" --parsable --dependency="afterok:$array" --export=ALL "$@" "$here/merge.sbatch")
merge=${merge%%;*}
echo "submitted: job array $array (tasks 0-$((TASKS - 1)) of $RUNS runs, seed $SEED, study $SCENARIO) and merge job $merge -> $OUT/merged"
