#!/usr/bin/env python3
"""The outside GI bench: `eyelight render` on eight scenes it was not tuned
on (benches/outside_gi/scenes.py) against Mitsuba 3's direct, one-bounce
and full renders of the same files (benches/outside_gi/references.py; the
EXRs are committed under benches/outside_gi/reference/).

Per scene it renders, at the references' size, `--gi off` and the LPV at its
defaults (`--indirect` beside it), then prints:

- scale: the unit scale, fitted once per scene on the direct frames
  (sum of Mitsuba's direct luminance / sum of eyelight's `--gi off`), and
  applied to every eyelight frame of the scene;
- direct: the block error of `--gi off` against Mitsuba's direct frame over
  lit blocks (blocks above 1 % of the frame mean);
- block errors against one bounce and against every bounce, of no GI and of
  the LPV: luminance averaged over 4x4 blocks, mean relative error
  |A - R| / (R + eps) with eps = 1 % of the reference's mean block;
- lit-dark: pixels lit (above 1 % of the reference's mean) where the
  reference is dark (below 0.01 % of its mean): in the direct term against
  Mitsuba's direct frame, and in the whole frame against the full one, as a
  count and a fraction of the reference's dark pixels;
- the LPV frame time `eyelight render` reports (GPU, lavapipe here).

`--lpv auto` needs a measured front of the scene (`eyelight sweep`, path
traced references per configuration), which these scenes do not have: it
is not run here.

With `--motion`, a second table instead: per scene, the mean relative change
of the indirect term's luminance, sum |I1 - I0| / sum I0 over the pixels, when
the camera moves 1 mm and 1 cm sideways (along its own x axis; the scene is
rewritten with the moved camera node): the stability the LPV promises while
the camera walks (1 mm is far below a pixel, so each pixel keeps its surface
point, but for the pixels on edges), beside the same change of the direct term
(`--gi off`): the part that is the picture's own shift, not the LPV's.

With `--montage FILE.png`, one row per scene: Mitsuba full, eyelight LPV,
Mitsuba's one-bounce indirect (one - direct), eyelight's indirect term, one
exposure per row (the 95th percentile of Mitsuba full), sRGB.

Usage: python3 benches/outside_gi/bench.py [--bin PATH] [--only NAME] [--montage FILE.png] [--motion]
       [--lpv-args "--lpv-cell-size 0.125 ..."]
(PATH: an eyelight binary, default target/release/eyelight, else
target/debug/eyelight). Needs `pip install mitsuba numpy` to read EXRs.
"""

import argparse
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import scenes  # noqa: E402

Y = np.array([0.2126390059, 0.7151686788, 0.0721923154])
BLOCK = 4


def read_rgb(path):
    import mitsuba as mi

    return np.array(mi.Bitmap(path), dtype=np.float64)[..., :3]


def read(path):
    return read_rgb(path) @ Y


def srgb(x):
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def blocks(y):
    h, w = (y.shape[0] // BLOCK) * BLOCK, (y.shape[1] // BLOCK) * BLOCK
    return y[:h, :w].reshape(h // BLOCK, BLOCK, w // BLOCK, BLOCK).mean(axis=(1, 3))


def block_error(a, r, mask=None):
    ba, br = blocks(a), blocks(r)
    eps = 0.01 * br.mean()
    e = np.abs(ba - br) / (br + eps)
    if mask is not None:
        e = e[mask(br)]
    return float(e.mean()) if e.size else float("nan")


def lit_dark(a, r):
    dark = r < 1e-4 * r.mean()
    lit = a > 0.01 * r.mean()
    n = int((dark & lit).sum())
    return n, n / max(int(dark.sum()), 1)


def render(binary, scene, out, size, extra):
    cmd = [binary, "render", scene, out, "--size", size] + extra
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("bench: %s failed: %s" % (" ".join(cmd), p.stderr.strip()))
    m = re.search(r"frame (\d+) ms", p.stdout)
    vpl = re.search(r"(\d+) VPLs", p.stdout)
    cell = re.search(r"finest LPV cell ([0-9.e-]+) m", p.stdout)
    return (int(m.group(1)) if m else float("nan"),
            int(vpl.group(1)) if vpl else 0,
            float(cell.group(1)) if cell else float("nan"))


def moved_scene(scene, out, metres):
    """`scene` (a .gltf with embedded buffers) with its camera node moved `metres` along the
    camera's own x axis, written to `out`."""
    import json

    with open(scene) as f:
        g = json.load(f)
    for node in g["nodes"]:
        if "camera" in node:
            m = node["matrix"]
            for i in range(3):
                m[12 + i] += metres * m[i]
    with open(out, "w") as f:
        json.dump(g, f)


def motion(binary, a):
    print("| scene | indirect, 1 mm | indirect, 1 cm | direct (image shift), 1 mm | direct (image shift), 1 cm |")
    print("|---|---:|---:|---:|---:|")
    ref = os.path.join(HERE, "reference")
    with tempfile.TemporaryDirectory() as tmp:
        for name in scenes.SCENES:
            if a.only and name != a.only:
                continue
            scene = os.path.join(HERE, "scenes", name + ".gltf")
            rd = read(os.path.join(ref, "%s_direct.exr" % name))
            size = "%dx%d" % (rd.shape[1], rd.shape[0])
            frames, direct = [], []
            for d in (0.0, 0.001, 0.01):
                moved = os.path.join(tmp, "%s_%g.gltf" % (name, d))
                moved_scene(scene, moved, d)
                out, ind = os.path.join(tmp, "f.exr"), os.path.join(tmp, "%s_%g_ind.exr" % (name, d))
                render(binary, moved, out, size, ["--indirect", ind] + a.lpv_args.split())
                frames.append(read(ind))
                render(binary, moved, out, size, ["--gi", "off"])
                direct.append(read(out))

            def change(f, k):
                return 100 * np.abs(f[k] - f[0]).sum() / max(f[0].sum(), 1e-30)

            print("| %s | %.2f %% | %.2f %% | %.2f %% | %.2f %% |" % (
                name, change(frames, 1), change(frames, 2), change(direct, 1), change(direct, 2)), flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default=None)
    ap.add_argument("--only", default=None)
    ap.add_argument("--montage", default=None)
    ap.add_argument("--lpv-args", default="", help="extra `eyelight render` options for the LPV frame")
    ap.add_argument("--motion", action="store_true", help="the camera-move stability table instead")
    a = ap.parse_args()
    rows = []
    binary = a.bin
    if binary is None:
        for cand in ("release", "debug"):
            p = os.path.join(ROOT, "target", cand, "eyelight")
            if os.path.exists(p):
                binary = p
                break
    if binary is None:
        sys.exit("bench: no eyelight binary: cargo build --release first, or --bin PATH")
    if a.motion:
        motion(binary, a)
        return
    print("| scene | scale | direct (lit blocks) | no GI vs one | LPV vs one | no GI vs full | LPV vs full "
          "| lit-dark, direct | lit-dark, LPV vs full | finest cell (m) | VPLs | LPV frame (ms) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    ref = os.path.join(HERE, "reference")
    with tempfile.TemporaryDirectory() as tmp:
        for name in scenes.SCENES:
            if a.only and name != a.only:
                continue
            scene = os.path.join(HERE, "scenes", name + ".gltf")
            rd, r1, rf = (read(os.path.join(ref, "%s_%s.exr" % (name, k))) for k in ("direct", "one", "full"))
            size = "%dx%d" % (rd.shape[1], rd.shape[0])
            off, lpv = os.path.join(tmp, name + "_off.exr"), os.path.join(tmp, name + "_lpv.exr")
            ind = os.path.join(tmp, name + "_ind.exr")
            render(binary, scene, off, size, ["--gi", "off"])
            ms, vpls, cell = render(binary, scene, lpv, size, ["--indirect", ind] + a.lpv_args.split())
            eo, el = read(off), read(lpv)
            s = rd.sum() / max(eo.sum(), 1e-30)
            eo, el = eo * s, el * s
            lit = lambda br: br > 0.01 * br.mean()  # noqa: E731
            nd, fd = lit_dark(eo, rd)
            nf, ff = lit_dark(el, rf)
            if a.montage:
                mf = read_rgb(os.path.join(ref, name + "_full.exr"))
                m1 = read_rgb(os.path.join(ref, name + "_one.exr")) - read_rgb(os.path.join(ref, name + "_direct.exr"))
                k = 1.0 / max(np.percentile(mf @ Y, 95), 1e-30)
                tiles = [mf, read_rgb(lpv) * s, m1, read_rgb(ind) * s]
                rows.append(np.concatenate([srgb(t * k) for t in tiles], axis=1))
            print("| %s | %.3g | %.3f | %.3f | %.3f | %.3f | %.3f | %d (%.2f %%) | %d (%.2f %%) | %.3g | %d | %d |" % (
                name, s, block_error(eo, rd, lit), block_error(eo, r1), block_error(el, r1),
                block_error(eo, rf), block_error(el, rf), nd, 100 * fd, nf, 100 * ff, cell, vpls, ms), flush=True)
    if a.montage and rows:
        import mitsuba as mi

        img = (np.concatenate(rows, axis=0) * 255 + 0.5).astype(np.uint8)
        tmp_out = a.montage + ".tmp.png"
        mi.Bitmap(img).write(tmp_out)
        os.replace(tmp_out, a.montage)


if __name__ == "__main__":
    main()
