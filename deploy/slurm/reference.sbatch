#!/bin/bash
# One task of a job array: samples [I·SPP/N, (I+1)·SPP/N) of one reference
# frame, as a partial render DIR/part-I.part (`eyelight reference --samples`).
#
#   sbatch --array=0-63 deploy/slurm/reference.sbatch INPUT SPP WxH DIR [OPTIONS...]
#
# OPTIONS go to `eyelight reference` (--tick, --bounces, --seed, ...); every
# task of one render must get the same. Then deploy/slurm/merge.sbatch (or
# deploy/slurm/submit.sh, which submits both) joins the parts.
#SBATCH --job-name=eyelight-reference
#SBATCH --cpus-per-task=1
#SBATCH --output=eyelight-reference-%A_%a.log
set -euo pipefail
if [ $# -lt 4 ]; then
    echo "usage: sbatch --array=0-(N-1) $0 INPUT SPP WxH DIR [OPTIONS...]" >&2
    exit 2
fi
INPUT=$1 SPP=$2 SIZE=$3 DIR=$4
shift 4
EYELIGHT=${EYELIGHT:-eyelight}
# Array indices 0..N-1 (--array=0-(N-1)).
N=${SLURM_ARRAY_TASK_COUNT:?run as a job array: sbatch --array=0-(N-1)}
I=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
A=$((I * SPP / N))
B=$(((I + 1) * SPP / N))
if [ "$A" -ge "$B" ]; then
    echo "task $I of $N: no samples (SPP $SPP < N)"
    exit 0
fi
# The path tracer's threads: the cores Slurm gave the task.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
mkdir -p "$DIR"
exec "$EYELIGHT" reference "$INPUT" "$DIR/part-$I.part" --spp "$SPP" --size "$SIZE" \
    --samples "$A..$B" "$@"
