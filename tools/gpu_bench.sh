#!/usr/bin/env bash
# The real-GPU bench: builds, runs every per-pass and whole-frame measurement of the GPU
# renderer at 1920x1080 and the visual system's whole frame, and prints one table (adapter,
# per-pass GPU ms from timestamp queries, whole frame, visual system per frame).
#
#   tools/gpu_bench.sh [OUT_DIR]        (default out/gpu_bench)
#
# Run it on a machine with a GPU (wgpu picks the adapter; WGPU_ADAPTER_NAME selects another)
# and commit the table with its date and adapter to BENCHMARKS.md. On a machine without one
# it measures lavapipe. Raw outputs stay in OUT_DIR.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/gpu_bench}
mkdir -p "$out"
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
chmod 0700 "$XDG_RUNTIME_DIR"
cargo build --release --locked --example gi_passes
cargo run --release --locked --example gi_passes -- 1920x1080 | tee "$out/gi_passes.md"
cargo bench --locked -p eyelight-gpu --bench lpv 2>&1 | tee "$out/lpv.txt"
cargo bench --locked -p eyelight-gpu-visual --bench visual -- "whole frame" 2>&1 | tee "$out/visual.txt"
python3 tools/gpu_bench_table.py "$out" | tee "$out/table.md"
