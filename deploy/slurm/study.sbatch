#!/usr/bin/env bash
# One task of a spacearm Monte-Carlo study on a Slurm job array.
#
# Task i of an array of N tasks runs the runs k of the study with k % N == i
# (`--shard i/N`, 0-based) into $OUT/shard-i. It always passes --resume: a
# task that is requeued (preempted, node failure; see --requeue below) keeps
# the rows it had written and runs only the missing ones, and a task that had
# finished does nothing. deploy/slurm/merge.sbatch combines the shards.
#
# Submit with deploy/slurm/submit.sh (array 0..TASKS-1, then the merge), or by hand:
#   sbatch --array=0-7 --export=ALL,SCENARIO=scenarios/capture_study.yaml,RUNS=1000,SEED=1,OUT=out/study \
#     deploy/slurm/study.sbatch
# The array must be one contiguous range (0-7, or 1-8; a step like 0-14:2 is refused);
# a throttle (0-99%10) is fine.
#
#SBATCH --job-name=spacearm-study
#SBATCH --cpus-per-task=4
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=spacearm-study-%A_%a.log
set -euo pipefail

# Parameters: environment variables, with these defaults. Paths are relative
# to the directory sbatch was called from (the job's working directory).
SPACEARM=${SPACEARM:-spacearm}                        # the spacearm binary
SCENARIO=${SCENARIO:-scenarios/capture_study.yaml}    # the study file
RUNS=${RUNS:-1000}                                    # runs of the whole study
SEED=${SEED:-1}                                       # the study's seed
OUT=${OUT:-out/study}                                 # shards go to $OUT/shard-<i>
THREADS=${THREADS:-${SLURM_CPUS_PER_TASK:-1}}         # worker threads of one task

: "${SLURM_ARRAY_TASK_ID:?not a Slurm array task: submit with sbatch --array=0-<TASKS-1> (or deploy/slurm/submit.sh)}"
: "${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT is not set}"
first=${SLURM_ARRAY_TASK_MIN:-0}
if [[ -n ${SLURM_ARRAY_TASK_MAX:-} ]] && (( SLURM_ARRAY_TASK_MAX - first + 1 != SLURM_ARRAY_TASK_COUNT )); then
    echo "error: the array ${first}-${SLURM_ARRAY_TASK_MAX} is not contiguous (${SLURM_ARRAY_TASK_COUNT} tasks): use --array=0-<TASKS-1>" >&2
    exit 2
fi
index=$((SLURM_ARRAY_TASK_ID - first))

exec "$SPACEARM" monte-carlo "$SCENARIO" --runs "$RUNS" --seed "$SEED" --threads "$THREADS" \
    --shard "$index/$SLURM_ARRAY_TASK_COUNT" --resume --out "$OUT/shard-$index"
