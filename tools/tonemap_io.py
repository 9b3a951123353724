#!/usr/bin/env python3
"""The still-image command against its I/O floor and against pfstmo, in one run.

For each photograph (default: Desk, MtTamWest, StillLife, Tree of assets/hdr) and a
global operator (reinhard) this measures, interleaved so that the machine's load falls on
every column alike:

- eyelight whole: the wall time of `eyelight tonemap IN OUT.exr --op reinhard` as a
  process (median of --runs);
- its parts, from the same processes' `--timing 1` lines: read, operator (statistics +
  map), write, and the process's own whole time;
- eyelight floor: read + write, the same library reading the file and writing the
  output with nothing between (the I/O floor of the command);
- eyelight --half: the same command writing f16 colour (`--half`), as pfsout writes it;
- pfs floor: `pfsin IN | pfsout OUT.exr` (pfstools' read + write of the same file; pfsout
  writes f16 colour, PIZ);
- pfstmo whole: `pfsin IN | pfstmo_reinhard02 | pfsout OUT.exr`.

Prints a Markdown table and the ratios: whole / (floor + operator) (1.0 means the command
costs its operator plus its I/O and nothing else), pfstmo whole / eyelight whole, and
pfs floor / eyelight floor.

Needs the release binary (`cargo build --release`, honours CARGO_TARGET_DIR; `--bin`
names another) and Debian's pfstools + pfstmo (`apt-get install pfstools pfstmo`).
"""

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


def wall(cmd, shell=False):
    """Wall time (ms) and stderr of one process."""
    t = time.perf_counter()
    r = subprocess.run(cmd, shell=shell, executable="/bin/bash" if shell else None,
                       capture_output=True, text=True)
    ms = (time.perf_counter() - t) * 1e3
    if r.returncode != 0:
        sys.exit(f"{cmd}: exit {r.returncode}: {r.stderr.strip()}")
    return ms, r.stderr


def field(text, key):
    m = re.search(rf"\b{key} ([0-9.]+)", text)
    if not m:
        sys.exit(f"no {key} in: {text}")
    return float(m.group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("images", nargs="*", default=["Desk", "MtTamWest", "StillLife", "Tree"])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--bin", default=str(TARGET / "release" / "eyelight"))
    a = ap.parse_args()
    if not Path(a.bin).exists():
        sys.exit(f"{a.bin} missing: run `cargo build --release` (or pass --bin)")
    for tool in ["pfsin", "pfsout", "pfstmo_reinhard02"]:
        if subprocess.run(["which", tool], capture_output=True).returncode != 0:
            sys.exit(f"{tool} missing: apt-get install pfstools pfstmo")
    out = Path(tempfile.mkdtemp(prefix="tonemap_io-"))
    rows = []
    for name in a.images:
        src = ROOT / "assets" / "hdr" / f"{name}.exr"
        cols = {k: [] for k in ["whole", "read", "op", "write", "inproc", "half", "pfs_floor", "pfstmo"]}
        for _ in range(a.runs):
            ms, err = wall([a.bin, "tonemap", str(src), str(out / "e.exr"), "--op", "reinhard", "--timing", "1"])
            cols["whole"].append(ms)
            cols["read"].append(field(err, "read_ms"))
            cols["op"].append(field(err, "median_ms"))
            cols["write"].append(field(err, "write_ms"))
            cols["inproc"].append(field(err, "whole_ms"))
            ms, _ = wall([a.bin, "tonemap", str(src), str(out / "h.exr"), "--op", "reinhard", "--half"])
            cols["half"].append(ms)
            ms, _ = wall(f"pfsin '{src}' | pfsout '{out / 'p.exr'}'", shell=True)
            cols["pfs_floor"].append(ms)
            ms, _ = wall(f"pfsin '{src}' | pfstmo_reinhard02 | pfsout '{out / 't.exr'}'", shell=True)
            cols["pfstmo"].append(ms)
        med = {k: statistics.median(v) for k, v in cols.items()}
        floor = med["read"] + med["write"]
        rows.append((name, med, floor))
    print(f"| image | eyelight whole ms | read | operator | write | in process | eyelight floor (read + write) | "
          f"whole / (floor + operator) | eyelight --half ms | pfs floor ms | pfstmo whole ms | pfstmo / eyelight whole | "
          f"pfstmo / eyelight --half | pfs floor / eyelight floor |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, m, floor in rows:
        print(f"| {name} | {m['whole']:.0f} | {m['read']:.0f} | {m['op']:.1f} | {m['write']:.0f} | {m['inproc']:.0f} | "
              f"{floor:.0f} | {m['whole'] / (floor + m['op']):.2f} | {m['half']:.0f} | {m['pfs_floor']:.0f} | "
              f"{m['pfstmo']:.0f} | {m['pfstmo'] / m['whole']:.2f} | {m['pfstmo'] / m['half']:.2f} | "
              f"{m['pfs_floor'] / floor:.2f} |")
    load = os.getloadavg()[0]
    print(f"\nmedians of {a.runs} interleaved runs; binary {a.bin}; load average {load:.1f} at the end")


if __name__ == "__main__":
    main()
