#!/usr/bin/env python3
"""One table from the outputs of tools/gpu_bench.sh (gi_passes.md, lpv.txt, visual.txt in the
folder given): adapter, date, load, per-pass GPU ms at 1920x1080, the whole frame, the LPV
propagation beside the CPU specification, and the visual system's whole frame per frame."""

import datetime
import re
import sys
from pathlib import Path


def criterion_median(text, name):
    """The middle of criterion's `time: [low median high]` after the line naming `name`."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if name in line:
            for l in lines[i : i + 3]:
                m = re.search(r"time:\s+\[([\d.]+) (\w+) ([\d.]+) (\w+)", l)
                if m:
                    scale = {"ns": 1e-6, "µs": 1e-3, "us": 1e-3, "ms": 1.0, "s": 1e3}[m.group(4)]
                    return float(m.group(3)) * scale
    return None


def main():
    d = Path(sys.argv[1] if len(sys.argv) > 1 else "out/gpu_bench")
    gi = (d / "gi_passes.md").read_text()
    lpv = (d / "lpv.txt").read_text() if (d / "lpv.txt").exists() else ""
    vis = (d / "visual.txt").read_text() if (d / "visual.txt").exists() else ""
    adapter = re.search(r"adapter (.*)", gi).group(1).strip()
    load = re.search(r"load average \(1, 5, 15 min\): (.*)", gi)
    rows = []
    for line in gi.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 3 and cells[0] != "pass" and not set(cells[0]) <= set("-: "):
            rows.append(cells)
    print(f"adapter: {adapter}")
    print(f"date: {datetime.date.today().isoformat()}; load average: {load.group(1) if load else '?'}")
    print()
    print("| 1920×1080 | wall (ms, submit + wait) | GPU (ms, timestamps) |")
    print("|---|---:|---:|")
    for name, wall, gpu in rows:
        print(f"| {name} | {wall} | {gpu} |")
    m = re.search(r"propagation: GPU ([\d.]+) ms .*CPU specification ([\d.]+) ms", lpv)
    if m:
        ratio = float(m.group(1)) / float(m.group(2))
        print(
            f"| LPV propagation alone (3 × 32³ × 8): CPU specification (wall) and GPU, "
            f"GPU / CPU = {ratio:.2f} | {m.group(2)} | {m.group(1)} |"
        )
    v = criterion_median(vis, "gpu whole frame (wb + stats + adaptation + reinhard)")
    if v is not None:
        print(f"| visual system per frame (wb + stats + adaptation + reinhard) | {v:.3f} | – |")


if __name__ == "__main__":
    main()
