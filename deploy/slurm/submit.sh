#!/bin/bash
# Submit a job array and its merge step, which runs when every task of the
# array has succeeded. Prints the merge job's id.
#
#   deploy/slurm/submit.sh reference N INPUT SPP WxH DIR OUT.exr [OPTIONS...]
#   deploy/slurm/submit.sh sweep N INPUT DIR OUT_DIR [OPTIONS...]
#
# EYELIGHT (the binary, default `eyelight` on PATH) and DIR must be the same
# path on every node (a shared file system).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
KIND=${1:?reference or sweep}
N=${2:?the number of tasks}
shift 2
case "$KIND" in
    reference)
        INPUT=$1 SPP=$2 SIZE=$3 DIR=$4 OUT=$5
        shift 5
        ARRAY=$(sbatch --parsable --array=0-$((N - 1)) "$HERE/reference.sbatch" \
            "$INPUT" "$SPP" "$SIZE" "$DIR" "$@")
        ;;
    sweep)
        INPUT=$1 DIR=$2 OUT=$3
        shift 3
        ARRAY=$(sbatch --parsable --array=0-$((N - 1)) "$HERE/sweep.sbatch" "$INPUT" "$DIR" "$@")
        ;;
    *) echo "$0: '$KIND' is neither reference nor sweep" >&2; exit 2 ;;
esac
sbatch --parsable --dependency="afterok:${ARRAY%%;*}" "$HERE/merge.sbatch" "$KIND" "$OUT" "$DIR"
