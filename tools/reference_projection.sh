#!/bin/bash
# The projected wall time of a 1920×1080, 4096-spp reference (`eyelight
# reference`, its defaults: one indirect bounce, stand-in emitters, tick 0)
# of each committed scenario on NODES nodes (default 64) like this machine,
# from the samples per second measured here: each node renders 4096/NODES
# samples per pixel of the frame (deploy/slurm/reference.sbatch), then a
# tree of merges with fan-in 8 (`eyelight merge --partial` on 8 nodes at
# once, then one `eyelight merge` of their 8 results for 64 nodes) reads the
# parts (288 bytes per pixel each); a flat merge of all NODES parts in one
# process is shown too. The merge's rate is measured here, on parts of
# 960×540.
#
#   cargo build --locked --profile test --bin eyelight
#   tools/reference_projection.sh     # SIZE=160x90 SPP=16 NODES=64 EYELIGHT=target/debug/eyelight
#
# Prints a Markdown table (BENCHMARKS.md).
set -euo pipefail
cd "$(dirname "$0")/.."
EYELIGHT=${EYELIGHT:-target/debug/eyelight}
SIZE=${SIZE:-160x90}
SPP=${SPP:-16}
NODES=${NODES:-64}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
TOTAL=$((1920 * 1080 * 4096))
PART_BYTES=$((1920 * 1080 * 288))

# The merge's rate: two parts of 960×540, one sample each.
for r in 0..1 1..2; do
    "$EYELIGHT" reference assets/scenes/cornell.gltf "$TMP/m$r.part" --size 960x540 --spp 2 --samples "$r" >/dev/null
done
T0=$(date +%s.%N)
"$EYELIGHT" merge "$TMP/m.exr" "$TMP"/m*.part >/dev/null
T1=$(date +%s.%N)
MERGE_MBS=$(awk "BEGIN { printf \"%.1f\", 2 * 960 * 540 * 288 / 1e6 / ($T1 - $T0) }")

printf '| scenario | measured Msamples/s (%s, %s spp) | 1080p 4096 spp on 1 node | on %s nodes: render | + tree merge | total | (flat merge) |\n' "$SIZE" "$SPP" "$NODES"
printf '|---|---:|---:|---:|---:|---:|---:|\n'
for f in assets/scenarios/*.ron; do
    line=$("$EYELIGHT" reference "$f" "$TMP/p.part" --size "$SIZE" --spp "$SPP" --samples "0..$SPP")
    rate=$(echo "$line" | sed -n 's/.*(\([0-9.]*\) Msamples\/s).*/\1/p')
    awk -v name="$(basename "$f" .ron)" -v rate="$rate" -v total="$TOTAL" -v nodes="$NODES" \
        -v part="$PART_BYTES" -v mbs="$MERGE_MBS" 'BEGIN {
        one = total / (rate * 1e6);
        render = one / nodes;
        flat = nodes * part / 1e6 / mbs;
        levels = 0; for (n = nodes; n > 1; n = int((n + 7) / 8)) levels++;
        merge = levels * (nodes < 8 ? nodes : 8) * part / 1e6 / mbs;
        printf "| %s | %.3f | %.1f h | %.1f min | %.1f min | %.1f min | %.1f min |\n", name, rate, one / 3600, render / 60, merge / 60, (render + merge) / 60, flat / 60
    }'
done
echo
echo "merge: ${MERGE_MBS} MB/s of parts read and summed here; a ${NODES}-part 1080p merge reads $((NODES * PART_BYTES / 1000000)) MB"
echo "($(nproc) cores, $(date -u +%F), $EYELIGHT)"
