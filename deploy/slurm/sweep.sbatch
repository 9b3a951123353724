#!/bin/bash
# One task of a job array: shard I of N of a sweep (`eyelight sweep --shard
# I/N`), its rows written to DIR/shard-I/shard-I-of-N.csv.
#
#   sbatch --array=0-15 deploy/slurm/sweep.sbatch INPUT DIR [OPTIONS...]
#
# OPTIONS go to `eyelight sweep` (--ticks, --size, --spp, --configs, ...);
# every task must get the same. Each task needs a Vulkan device (a GPU or
# Mesa's lavapipe). Then deploy/slurm/merge.sbatch joins the shards.
#SBATCH --job-name=eyelight-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=eyelight-sweep-%A_%a.log
set -euo pipefail
if [ $# -lt 2 ]; then
    echo "usage: sbatch --array=0-(N-1) $0 INPUT DIR [OPTIONS...]" >&2
    exit 2
fi
INPUT=$1 DIR=$2
shift 2
EYELIGHT=${EYELIGHT:-eyelight}
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array: sbatch --array=0-(N-1)}
I=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "$EYELIGHT" sweep "$INPUT" --shard "$I/$N" --out "$DIR/shard-$I" "$@"
