#!/bin/bash
# The Slurm path for real, on one machine: installs Debian's slurm-wlm and
# munge (apt-get; root), starts a one-node cluster on localhost (munged,
# slurmctld, slurmd; its own configuration and state under $WORK), submits
# the job arrays of deploy/slurm/ with their merge steps, waits, and
# compares the merged results with one process's:
#
# - a reference frame in N parts: `cmp` of the merged EXR against the EXR of
#   one `eyelight reference` run (must be equal, byte for byte);
# - a sweep in N shards: `cmp` of the merged sweep.csv against one process's
#   with the three columns of wall-clock times and the front (which follows
#   from the times) cut out — the times of two runs differ whatever the
#   split; tests/shards.rs checks the whole files under a fixed clock.
#
# It prints the wall times and the speed-up of the N-task array over one
# process. Not part of `cargo test` (it installs packages and starts
# daemons); run by hand, as root, from the repository root:
#
#   cargo build --locked --profile test --bin eyelight
#   tools/slurm_check.sh            # N=4 tasks; EYELIGHT=path/to/eyelight N=8 ... to change
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
EYELIGHT=$(realpath "${EYELIGHT:-target/debug/eyelight}")
N=${N:-4}
SCENE=${SCENE:-assets/scenes/cornell.gltf}
SIZE=${SIZE:-160x120}
SPP=${SPP:-256}
WORK=${WORK:-/tmp/eyelight-slurm-check}
[ -x "$EYELIGHT" ] || { echo "no eyelight binary at $EYELIGHT (cargo build --locked --profile test --bin eyelight)" >&2; exit 1; }

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get install -y slurm-wlm munge
fi

# A previous run's daemons may still be writing their state: retry.
rm -rf "$WORK" 2>/dev/null || { sleep 3; rm -rf "$WORK"; }
mkdir -p "$WORK/state/ctld" "$WORK/state/d" "$WORK/out"
HOST=$(hostname -s)
export SLURM_CONF="$WORK/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=eyelight-check
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$WORK/state/ctld
SlurmdSpoolDir=$WORK/state/d
SlurmctldPidFile=$WORK/state/slurmctld.pid
SlurmdPidFile=$WORK/state/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
SlurmctldPort=16817
SlurmdPort=16818
NodeName=$HOST CPUs=$(nproc) State=UNKNOWN
PartitionName=check Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

# munge: a key if the package made none, the daemon if none runs.
if [ ! -s /etc/munge/munge.key ]; then
    mungekey --create --keyfile=/etc/munge/munge.key 2>/dev/null ||
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
fi
chown munge:munge /etc/munge/munge.key 2>/dev/null || true
chmod 400 /etc/munge/munge.key
mkdir -p /run/munge && chown munge:munge /run/munge 2>/dev/null || true
if ! munge -n >/dev/null 2>&1; then
    runuser -u munge -- munged || munged --force
    sleep 1
fi
munge -n | unmunge >/dev/null

PIDS=()
cleanup() {
    for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
    for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
}
trap cleanup EXIT
slurmctld -D -i -f "$SLURM_CONF" >"$WORK/slurmctld.out" 2>&1 &
PIDS+=($!)
sleep 2
slurmd -D -f "$SLURM_CONF" >"$WORK/slurmd.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 60); do
    if sinfo -h -o %T 2>/dev/null | grep -q idle; then break; fi
    sleep 1
done
sinfo

# Wait until the merge job has left the queue; fail if it never can run
# (a task of its array failed).
wait_merge() {
    while [ -n "$(squeue -h -j "$1" 2>/dev/null)" ]; do
        if squeue -h -j "$1" -o %r | grep -q DependencyNeverSatisfied; then
            echo "a task of the array failed:" >&2
            tail -n 5 eyelight-*.log >&2
            exit 1
        fi
        sleep 1
    done
}
now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.3f\", $1 }"; }

cd "$WORK/out"
export EYELIGHT
echo "== reference: $SCENE, $SIZE, $SPP spp, full bounces, $N tasks"
T0=$(now)
RAYON_NUM_THREADS=$(nproc) "$EYELIGHT" reference "$ROOT/$SCENE" one.exr --spp "$SPP" --size "$SIZE" --bounces full
T1=$(now)
MERGE=$("$ROOT/deploy/slurm/submit.sh" reference "$N" "$ROOT/$SCENE" "$SPP" "$SIZE" "$WORK/out/parts" \
    "$WORK/out/merged.exr" --bounces full)
wait_merge "$MERGE"
T2=$(now)
cat eyelight-merge-*.log
ls -l parts
cmp one.exr merged.exr
echo "reference: merged.exr and one.exr are equal, byte for byte"
REF_ONE=$(calc "$T1 - $T0")
REF_N=$(calc "$T2 - $T1")

echo "== sweep: $SCENE, configurations off,g16c1i4,g32c3i8, $N tasks"
SWEEP=(--configs off,g16c1i4,g32c3i8 --size 48x32 --spp 16 --repeats 1)
T3=$(now)
"$EYELIGHT" sweep "$ROOT/$SCENE" --out sweep-one "${SWEEP[@]}" >/dev/null
T4=$(now)
MERGE=$("$ROOT/deploy/slurm/submit.sh" sweep "$N" "$ROOT/$SCENE" "$WORK/out/shards" "$WORK/out/sweep-merged" \
    "${SWEEP[@]}")
wait_merge "$MERGE"
T5=$(now)
# config,tick and the measured errors (columns 1-2, 6-12); not the times
# (3-5) nor the front (13).
cmp <(cut -d, -f1,2,6-12 sweep-one/sweep.csv) <(cut -d, -f1,2,6-12 sweep-merged/sweep.csv)
echo "sweep: the merged sweep.csv and one process's hold the same rows and errors"
SW_ONE=$(calc "$T4 - $T3")
SW_N=$(calc "$T5 - $T4")

printf '\n| work | one process, s | %d-task array + merge, s | speed-up |\n|---|---:|---:|---:|\n' "$N"
printf '| reference %s %s spp | %.1f | %.1f | %.2f |\n' "$SIZE" "$SPP" "$REF_ONE" "$REF_N" "$(calc "$REF_ONE / $REF_N")"
printf '| sweep 3 configurations | %.1f | %.1f | %.2f |\n' "$SW_ONE" "$SW_N" "$(calc "$SW_ONE / $SW_N")"
echo "($(nproc) cores, $(date -u +%F); slurm $(sinfo -V))"
