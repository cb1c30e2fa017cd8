#!/bin/bash
# One shard of a picture per task of a Slurm array job. Submit it with submit.sh, or by hand:
#
#   sbatch --array=0-15 render.sbatch 16 out/poster.png palms --width 16384 --height 16384
#
# arguments: N (the shards), the picture's path (shards are written beside it, named
# poster.shard-03-of-16.exr), then the model and the flags of `nlcsg render`. The task id is
# the shard's index, so a failed task can be submitted again alone: --array=3.
#
#SBATCH --job-name=nlcsg-render
#SBATCH --cpus-per-task=2
#SBATCH --mem-per-cpu=2G
#SBATCH --time=04:00:00
# A task stopped by a node failure or a preemption starts again; its shard is written under a
# temporary name and renamed when whole, so a task killed halfway leaves nothing to merge.
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=nlcsg-render-%A_%a.log
set -euo pipefail
shards=${1:?the number of shards}
picture=${2:?the picture to be merged}
shift 2
# NLCSG names the binary where it is not on PATH.
exec "${NLCSG:-nlcsg}" render "$@" --shard auto --shards "$shards" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --no-progress -o "$picture"
