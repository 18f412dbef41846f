#!/bin/bash
# One shard of `partialbigrasp-data generate` per Slurm array task; every task
# writes its own objects and shard file into OUT (a shared file system).
#
#   sbatch --array=0-31 tools/data/cluster/slurm-generate.sh /shared/partialbigrasp-v2 --recipe v2
#   bash tools/data/cluster/slurm-submit.sh 32 /shared/partialbigrasp-v2 --recipe v2   # array + merge
#
# Resources per task (tools/data/README.md, "Many machines"): the --cpus-per-task
# below are the generator's threads; memory stays well under 1 GB a task.
#SBATCH --job-name=pbg-data
#SBATCH --cpus-per-task=8
#SBATCH --mem=2G
#SBATCH --time=01:00:00
#SBATCH --output=pbg-data-%A_%a.out
set -euo pipefail
OUT=${1:?usage: slurm-generate.sh OUT [generate options, e.g. --recipe v2]}
shift
I=${SLURM_ARRAY_TASK_ID:?run as a Slurm array task (sbatch --array=0-N-1)}
N=${SLURM_ARRAY_TASK_COUNT:?run as a Slurm array task (sbatch --array=0-N-1)}
BIN=${PBG_DATA_BIN:-partialbigrasp-data}
exec "$BIN" generate --out "$OUT" --threads "${SLURM_CPUS_PER_TASK:-1}" --shard "$I/$N" "$@"
