#!/usr/bin/env python3
"""The path tracer (`eyelight reference`) against Mitsuba 3 on the same scene.

A benchmark, not a test: it needs `pip install mitsuba numpy` and a release
build. For each scene it converts the committed glTF file (triangles, diffuse
albedo, emission, punctual lights in their photometric units, the first
camera) into a Mitsuba 3 scene (variant scalar_rgb: linear Rec.709 RGB, the
project's working space; Lambertian `diffuse`, `area` emitters, `point` and
`directional` lights, whose intensity (cd) and irradiance (lx) map one to one
onto Mitsuba's radiometric quantities because both renderers are linear;
`path` integrator with max_depth 3 = direct light plus one indirect bounce,
the reference's `--bounces one`; box pixel filter, as the reference's
jittered samples). It renders both, twice for Mitsuba with two seeds (their
difference is Mitsuba's own noise), and prints per scene:

- the relative difference of the frames' mean luminance, with the two
  renderers' combined standard error of that mean;
- the mean relative error over pixels |Y_ours - Y_mitsuba| / Y_mitsuba
  (pixels with Y_mitsuba above 1 % of the frame mean), beside the same figure
  between Mitsuba's two seeds (the noise floor of the measure), and the same
  two figures over 8x8-pixel block means, where the path tracer's own noise
  (it finds area emitters only by hitting them) averages down.

Usage: python3 benches/mitsuba/compare.py [--spp N] [--size WxH] [--out DIR]
"""

import argparse
import base64
import json
import math
import os
import struct
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# (scene, emitters mode of the reference, what lights it in Mitsuba)
SCENES = [
    # The Cornell box's ceiling panel lights it as an area emitter (its
    # punctual stand-in is off in both renderers).
    ("cornell", "surfaces"),
    # The corridor: a sun, a sky fill (directional) and a point lamp.
    ("corridor", "stand-ins"),
]

Y = np.array([0.2126390059, 0.7151686788, 0.0721923154])


def quat_matrix(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def node_matrix(n):
    if "matrix" in n:
        return np.array(n["matrix"], dtype=np.float64).reshape(4, 4).T
    m = np.eye(4)
    s = np.diag(n.get("scale", [1, 1, 1]))
    r = quat_matrix(n.get("rotation", [0, 0, 0, 1]))
    m[:3, :3] = r @ s
    m[:3, 3] = n.get("translation", [0, 0, 0])
    return m


def load_gltf(path):
    doc = json.load(open(path))
    base = os.path.dirname(path)
    buffers = []
    for b in doc["buffers"]:
        uri = b["uri"]
        if uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            buffers.append(open(os.path.join(base, uri), "rb").read())

    def accessor(i):
        a = doc["accessors"][i]
        v = doc["bufferViews"][a["bufferView"]]
        comps = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[a["type"]]
        fmt = {5126: "f", 5125: "I", 5123: "H", 5121: "B"}[a["componentType"]]
        size = struct.calcsize(fmt)
        stride = v.get("byteStride", size * comps)
        start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        data = buffers[v["buffer"]]
        out = [struct.unpack_from("<" + fmt * comps, data, start + k * stride) for k in range(a["count"])]
        return np.array(out)

    return doc, accessor


def world_nodes(doc):
    """(node, world matrix) for every node of the default scene."""
    out = []
    scene = doc["scenes"][doc.get("scene", 0)]
    stack = [(i, np.eye(4)) for i in scene["nodes"]]
    while stack:
        i, parent = stack.pop()
        n = doc["nodes"][i]
        m = parent @ node_matrix(n)
        out.append((n, m))
        stack.extend((c, m) for c in n.get("children", []))
    return out


def write_ply(path, positions, faces):
    with open(path, "wb") as f:
        f.write(b"ply\nformat binary_little_endian 1.0\n")
        f.write(b"element vertex %d\nproperty float x\nproperty float y\nproperty float z\n" % len(positions))
        f.write(b"element face %d\nproperty list uchar int vertex_indices\nend_header\n" % len(faces))
        for p in positions:
            f.write(struct.pack("<3f", *p))
        for t in faces:
            f.write(struct.pack("<B3i", 3, *t))


def mitsuba_scene(name, emitters, width, height, spp, seed, tmp, path=None, max_depth=3):
    """The Mitsuba 3 scene of a glTF file (`assets/scenes/<name>.gltf` unless
    `path` is given), rendered by `path` with `max_depth` (2: direct light
    only, 3: one indirect bounce, -1: every bounce)."""
    import mitsuba as mi

    path = path or os.path.join(ROOT, "assets", "scenes", name + ".gltf")
    doc, accessor = load_gltf(path)
    lights = doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
    d = {"type": "scene", "integrator": {"type": "path", "max_depth": max_depth, "hide_emitters": False}}
    camera = None
    for k, (n, m) in enumerate(world_nodes(doc)):
        if "mesh" in n:
            for p, prim in enumerate(doc["meshes"][n["mesh"]]["primitives"]):
                pos = accessor(prim["attributes"]["POSITION"])
                pos = (m[:3, :3] @ pos.T).T + m[:3, 3]
                idx = accessor(prim["indices"]).reshape(-1, 3).astype(np.int64)
                if np.linalg.det(m[:3, :3]) < 0:
                    idx = idx[:, ::-1]
                ply = os.path.join(tmp, "%s_%d_%d.ply" % (name, k, p))
                write_ply(ply, pos, idx)
                mat = doc["materials"][prim.get("material", 0)] if "material" in prim else {}
                albedo = mat.get("pbrMetallicRoughness", {}).get("baseColorFactor", [1, 1, 1, 1])[:3]
                shape = {
                    "type": "ply",
                    "filename": ply,
                    "face_normals": True,
                    "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": albedo}}},
                }
                strength = mat.get("extensions", {}).get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
                emission = [strength * e for e in mat.get("emissiveFactor", [0, 0, 0])]
                if any(e > 0 for e in emission) and emitters == "surfaces":
                    shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": emission}}
                d["shape_%d_%d" % (k, p)] = shape
        if "camera" in n and camera is None:
            cam = doc["cameras"][n["camera"]]["perspective"]
            origin = m[:3, 3]
            fwd = m[:3, :3] @ np.array([0, 0, -1.0])
            up = m[:3, :3] @ np.array([0, 1.0, 0])
            camera = {
                "type": "perspective",
                "fov": math.degrees(cam["yfov"]),
                "fov_axis": "y",
                "near_clip": cam.get("znear", 0.01),
                "to_world": mi.ScalarTransform4f().look_at(origin=origin.tolist(), target=(origin + fwd).tolist(), up=up.tolist()),
                "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"}, "pixel_format": "rgb"},
                "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
            }
        if "extensions" in n and "KHR_lights_punctual" in n["extensions"]:
            l = lights[n["extensions"]["KHR_lights_punctual"]["light"]]
            stand_in = "stands_in_for" in l.get("extras", {}).get("eyelight", {})
            if stand_in and emitters == "surfaces":
                continue
            color = np.array(l.get("color", [1, 1, 1]), dtype=np.float64)
            rgb = (color / float(Y @ color) * l.get("intensity", 1.0)).tolist()
            if l["type"] == "directional":
                dirn = (m[:3, :3] @ np.array([0, 0, -1.0])).tolist()
                d["light_%d" % k] = {"type": "directional", "direction": dirn, "irradiance": {"type": "rgb", "value": rgb}}
            elif l["type"] == "point":
                d["light_%d" % k] = {"type": "point", "position": m[:3, 3].tolist(), "intensity": {"type": "rgb", "value": rgb}}
            elif l["type"] == "spot":
                # Mitsuba's falloff is linear in angle between beam_width and
                # cutoff_angle, glTF's is t² with t linear in cos: the two
                # agree outside that ring only (keep it narrow).
                cone = l.get("spot", {})
                pos = m[:3, 3]
                fwd = m[:3, :3] @ np.array([0, 0, -1.0])
                up = m[:3, :3] @ np.array([0, 1.0, 0])
                d["light_%d" % k] = {
                    "type": "spot",
                    "to_world": mi.ScalarTransform4f().look_at(origin=pos.tolist(), target=(pos + fwd).tolist(), up=up.tolist()),
                    "intensity": {"type": "rgb", "value": rgb},
                    "cutoff_angle": math.degrees(cone.get("outerConeAngle", math.pi / 4)),
                    "beam_width": math.degrees(cone.get("innerConeAngle", 0.0)),
                }
            else:
                sys.exit("%s: light type %s has no Mitsuba counterpart here" % (name, l["type"]))
    d["sensor"] = camera
    return d


def luminance(img):
    return img[..., :3] @ Y


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spp", type=int, default=1024)
    ap.add_argument("--size", default="96x72")
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "mitsuba"))
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    os.makedirs(a.out, exist_ok=True)
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    print("| scene | spp | mean luminance, ours / Mitsuba (cd/m²) | difference | combined standard error | pixel mean relative error, ours vs Mitsuba | Mitsuba seed 1 vs 2 | 8×8-block mean relative error, ours vs Mitsuba | Mitsuba seed 1 vs 2 |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, emitters in SCENES:
        ours = os.path.join(a.out, name + "_ours.exr")
        var = os.path.join(a.out, name + "_ours_variance.exr")
        subprocess.run(
            ["cargo", "run", "--release", "--quiet", "--", "reference",
             os.path.join(ROOT, "assets", "scenes", name + ".gltf"), ours,
             "--size", a.size, "--spp", str(a.spp), "--bounces", "one",
             "--emitters", emitters, "--variance", var],
            check=True, cwd=ROOT)
        o = np.array(mi.Bitmap(ours), dtype=np.float64)
        ov = np.array(mi.Bitmap(var), dtype=np.float64)
        renders = []
        for seed in (1, 2):
            scene = mi.load_dict(mitsuba_scene(name, emitters, w, h, a.spp, seed, a.out))
            img = np.array(mi.render(scene, spp=a.spp, seed=seed), dtype=np.float64)
            mi.Bitmap(img.astype(np.float32)).write(os.path.join(a.out, "%s_mitsuba_%d.exr" % (name, seed)))
            renders.append(img)
        m1, m2 = renders
        yo, y1, y2 = luminance(o), luminance(m1), luminance(m2)
        mean_o, mean_m = yo.mean(), y1.mean()
        # Standard errors of the frame means: ours from its variance image
        # (channels combined as in Reference::noise), Mitsuba's from the
        # difference of its two seeds.
        se_o = math.sqrt(((np.sqrt(ov[..., :3]) @ Y) ** 2).sum()) / yo.size
        se_m = (y1 - y2).std() / math.sqrt(2 * y1.size)
        mask = y1 > 0.01 * mean_m
        mre = (np.abs(yo - y1)[mask] / y1[mask]).mean()
        floor = (np.abs(y2 - y1)[mask] / y1[mask]).mean()
        def blocks(y):
            hh, ww = (y.shape[0] // 8) * 8, (y.shape[1] // 8) * 8
            return y[:hh, :ww].reshape(hh // 8, 8, ww // 8, 8).mean(axis=(1, 3))

        bo, b1, b2 = blocks(yo), blocks(y1), blocks(y2)
        bmask = b1 > 0.01 * mean_m
        bmre = (np.abs(bo - b1)[bmask] / b1[bmask]).mean()
        bfloor = (np.abs(b2 - b1)[bmask] / b1[bmask]).mean()
        print("| %s | %d | %.4f / %.4f | %+.2f %% | %.2f %% | %.3f | %.3f | %.3f | %.3f |" % (
            name, a.spp, mean_o, mean_m, 100 * (mean_o - mean_m) / mean_m,
            100 * math.hypot(se_o, se_m) / mean_m, mre, floor, bmre, bfloor), flush=True)


if __name__ == "__main__":
    main()
