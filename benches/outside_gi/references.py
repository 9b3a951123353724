#!/usr/bin/env python3
"""Mitsuba 3 references of the outside GI bench's scenes: direct light
(path, max_depth 2), one indirect bounce (max_depth 3) and every bounce
(max_depth -1, Russian roulette from depth 5), through the glTF -> Mitsuba
conversion of benches/mitsuba/compare.py (variant scalar_rgb, Lambertian
two-sided `diffuse`, emissive materials as `area` emitters, point, spot and
directional lights in their glTF units, box pixel filter).

A benchmark step, not a test: `pip install mitsuba numpy`. Writes
benches/outside_gi/reference/<scene>_<direct|one|full>.exr (the committed
files; linear Rec.709 RGB, f32).

Usage: python3 benches/outside_gi/references.py [--size WxH] [--spp N] [--only NAME]
"""

import argparse
import os
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "mitsuba"))
import compare  # noqa: E402  (the glTF -> Mitsuba conversion)
import scenes  # noqa: E402

DEPTHS = {"direct": 2, "one": 3, "full": -1}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="160x120")
    ap.add_argument("--spp", type=int, default=512)
    ap.add_argument("--only", default=None)
    ap.add_argument("--out", default=os.path.join(HERE, "reference"))
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    os.makedirs(a.out, exist_ok=True)
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    with tempfile.TemporaryDirectory() as tmp:
        for name in scenes.SCENES:
            if a.only and name != a.only:
                continue
            path = os.path.join(HERE, "scenes", name + ".gltf")
            for kind, depth in DEPTHS.items():
                t0 = time.time()
                d = compare.mitsuba_scene(name, "surfaces", w, h, a.spp, 1, tmp, path=path, max_depth=depth)
                img = np.array(mi.render(mi.load_dict(d), spp=a.spp, seed=1), dtype=np.float32)
                out = os.path.join(a.out, "%s_%s.exr" % (name, kind))
                tmp_out = out + ".tmp.exr"
                mi.Bitmap(img).write(tmp_out)
                os.replace(tmp_out, out)
                print("%s %s: %.1f s, mean %.4g" % (name, kind, time.time() - t0, float(img.mean())), flush=True)


if __name__ == "__main__":
    main()
