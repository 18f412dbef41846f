#!/bin/bash
# Submits N shard tasks (slurm-generate.sh) and a merge that runs when all of
# them succeeded. Extra arguments go to `generate` (the same in every task).
#
#   bash tools/data/cluster/slurm-submit.sh 32 /shared/partialbigrasp-v2 --recipe v2
set -euo pipefail
N=${1:?usage: slurm-submit.sh N OUT [generate options]}
OUT=${2:?usage: slurm-submit.sh N OUT [generate options]}
shift 2
HERE=$(cd "$(dirname "$0")" && pwd)
BIN=${PBG_DATA_BIN:-partialbigrasp-data}
JID=$(sbatch --parsable --array=0-$((N - 1)) "$HERE/slurm-generate.sh" "$OUT" "$@")
sbatch --parsable --job-name=pbg-merge --dependency=afterok:"$JID" --cpus-per-task=1 --mem=2G --time=00:20:00 \
    --wrap "$BIN merge --out '$OUT'"
echo "array job $JID ($N shards), then the merge"
