#!/bin/bash
# Merges the shards of a picture (render.sbatch's) into it, after the array job: submit.sh
# submits it with --dependency=afterok on the array, so it runs only once every task has
# succeeded. By hand:
#
#   sbatch --dependency=afterok:1234 merge.sbatch out/poster.png
#
# It refuses, naming them and the command that renders each, if shards are missing or of
# another render; then nothing is written.
#
#SBATCH --job-name=nlcsg-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=nlcsg-merge-%j.log
set -euo pipefail
picture=${1:?the picture to write}
dir=$(dirname "$picture")
stem=$(basename "${picture%.*}")
shopt -s nullglob
shards=()
for f in "$dir/$stem".shard-*-of-*.exr; do
    if [ -f "$f" ]; then shards+=("$f"); fi
done
if [ ${#shards[@]} -eq 0 ]; then
    echo "no shards of $picture in $dir ($stem.shard-*-of-*.exr)" >&2
    exit 1
fi
exec "${NLCSG:-nlcsg}" merge -o "$picture" "${shards[@]}"
