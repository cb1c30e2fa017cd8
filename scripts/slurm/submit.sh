#!/usr/bin/env bash
# Renders a picture on a Slurm cluster: an array job of N shards and a merge job that runs
# when all of them have succeeded.
#
#   scripts/slurm/submit.sh N PICTURE MODEL [FLAGS…]
#   scripts/slurm/submit.sh 16 out/poster.png palms --width 16384 --height 16384 --spp 16
#
# Prints the two job ids. Logs go to the folder it is run in. If a task fails, the merge job
# is cancelled (its dependency can never be met); submit the failed task again and a merge:
#   sbatch --array=3 scripts/slurm/render.sbatch 16 out/poster.png palms --width 16384 …
#   sbatch --dependency=afterok:<that job> scripts/slurm/merge.sbatch out/poster.png
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
n=${1:?the number of shards}
picture=${2:?the picture to write}
shift 2
[ $# -ge 1 ] || { echo "usage: $0 N PICTURE MODEL [FLAGS…]" >&2; exit 2; }
mkdir -p "$(dirname "$picture")"
render=$(sbatch --parsable --array="0-$((n - 1))" "$here/render.sbatch" "$n" "$picture" "$@")
render=${render%%;*}
merge=$(sbatch --parsable --dependency="afterok:$render" --kill-on-invalid-dep=yes \
    "$here/merge.sbatch" "$picture")
merge=${merge%%;*}
echo "render $render merge $merge"
