#!/bin/bash
# The merge step after a job array (submit it with
# --dependency=afterok:ARRAY_JOB_ID; deploy/slurm/submit.sh does):
#
#   sbatch deploy/slurm/merge.sbatch reference OUT.exr DIR   # eyelight merge OUT.exr DIR/part-*.part
#   sbatch deploy/slurm/merge.sbatch sweep OUT_DIR DIR       # eyelight sweep --merge DIR/shard-* --out OUT_DIR
#SBATCH --job-name=eyelight-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=eyelight-merge-%j.log
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: sbatch $0 reference|sweep OUT DIR [OPTIONS...]" >&2
    exit 2
fi
KIND=$1 OUT=$2 DIR=$3
shift 3
EYELIGHT=${EYELIGHT:-eyelight}
case "$KIND" in
    reference) exec "$EYELIGHT" merge "$OUT" "$DIR"/part-*.part "$@" ;;
    sweep) exec "$EYELIGHT" sweep --merge "$DIR"/shard-* --out "$OUT" "$@" ;;
    *) echo "$0: '$KIND' is neither reference nor sweep" >&2; exit 2 ;;
esac
