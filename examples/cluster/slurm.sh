#!/bin/sh
# examples/cluster/slurm.sh RENDER-ARGS...: one task of a Slurm job array, submitted as
#
#   sbatch --array=0-99 --cpus-per-task=4 examples/cluster/slurm.sh --jobs jobs.jsonl
#
# Each task renders its shard (`--shard TASK/COUNT`) with as many threads as Slurm gave it
# (`--threads $SLURM_CPUS_PER_TASK`), skipping outputs that exist whole: a failed or preempted
# task is simply run again (`sbatch --requeue`, or the same line). $VKSHADE names the binary
# (default: vkshade on PATH).
set -eu
: "${SLURM_ARRAY_TASK_ID:?run me as a task of a Slurm job array (sbatch --array=...)}"
: "${SLURM_ARRAY_TASK_COUNT:?run me as a task of a Slurm job array (sbatch --array=...)}"
threads="${SLURM_CPUS_PER_TASK:-1}"
exec "${VKSHADE:-vkshade}" --threads "$threads" render "$@" \
  --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" --quiet
