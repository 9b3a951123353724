#!/usr/bin/env python3
"""The outside GI bench's scenes: eight glTF 2.0 files written without the
renderer's scene builders, spanning scale (a 0.5 m box to a 50 m courtyard),
light kinds (point, spot, a sun through an opening, an emissive panel) and
geometry (zero-thickness double-sided walls, thick walls, inner corners, a
thin occluder, closed rooms lit only through a window or a door).

Units: metres, Y up; point and spot intensities in cd, the sun's
illuminance in lx, emission in cd/m² (KHR_materials_emissive_strength);
diffuse albedos only (metallic 0, roughness 1), every material double-sided.

Usage: python3 benches/outside_gi/scenes.py [--out DIR]
(default: benches/outside_gi/scenes, the committed files).
"""

import argparse
import base64
import json
import math
import os
import struct

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))

WHITE = (0.7, 0.7, 0.7)
RED = (0.63, 0.065, 0.05)
GREEN = (0.14, 0.45, 0.091)
STONE = (0.55, 0.5, 0.42)
GRASS = (0.12, 0.3, 0.06)
BLUE = (0.1, 0.2, 0.6)


class Scene:
    def __init__(self):
        self.tris = {}  # material name -> list of triangles (3 x vec3)
        self.materials = {}
        self.lights = []  # (gltf light dict, 4x4 matrix)
        self.camera = None

    def material(self, name, albedo, emission=None):
        self.materials[name] = (albedo, emission)
        self.tris.setdefault(name, [])

    def quad(self, mat, a, b, c, d):
        a, b, c, d = (np.asarray(v, dtype=np.float64) for v in (a, b, c, d))
        self.tris[mat] += [(a, b, c), (a, c, d)]

    def rect(self, mat, axis, at, lo, hi):
        """An axis-aligned rectangle at coordinate `at` of `axis` (0, 1, 2)
        spanning lo..hi on the other two axes (zero thickness)."""
        u, v = [k for k in range(3) if k != axis]
        corners = []
        for (su, sv) in ((lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])):
            p = [0.0, 0.0, 0.0]
            p[axis], p[u], p[v] = at, su, sv
            corners.append(p)
        self.quad(mat, *corners)

    def box(self, mat, lo, hi):
        lo, hi = np.asarray(lo, float), np.asarray(hi, float)
        for axis in range(3):
            u, v = [k for k in range(3) if k != axis]
            for at in (lo[axis], hi[axis]):
                self.rect(mat, axis, at, (lo[u], lo[v]), (hi[u], hi[v]))

    def wall_with_hole(self, mat, axis, at, lo, hi, hole_lo, hole_hi, thickness=0.0):
        """A wall (rectangle or, with thickness, a slab centred on `at`) with
        a rectangular opening; lo/hi/hole_* are on the other two axes."""
        u, v = [k for k in range(3) if k != axis]
        pieces = [
            ((lo[0], lo[1]), (hi[0], hole_lo[1])),
            ((lo[0], hole_hi[1]), (hi[0], hi[1])),
            ((lo[0], hole_lo[1]), (hole_lo[0], hole_hi[1])),
            ((hole_hi[0], hole_lo[1]), (hi[0], hole_hi[1])),
        ]
        for (a, b) in pieces:
            if a[0] >= b[0] or a[1] >= b[1]:
                continue
            if thickness == 0.0:
                self.rect(mat, axis, at, a, b)
            else:
                p, q = [0.0] * 3, [0.0] * 3
                p[axis], q[axis] = at - thickness / 2, at + thickness / 2
                p[u], p[v], q[u], q[v] = a[0], a[1], b[0], b[1]
                self.box(mat, p, q)

    def point(self, pos, cd, color=(1, 1, 1)):
        m = np.eye(4)
        m[:3, 3] = pos
        self.lights.append(({"type": "point", "intensity": cd, "color": list(color)}, m))

    def spot(self, pos, target, cd, inner_deg, outer_deg):
        m = look_matrix(pos, target)
        self.lights.append(({"type": "spot", "intensity": cd, "color": [1, 1, 1],
                             "spot": {"innerConeAngle": math.radians(inner_deg),
                                      "outerConeAngle": math.radians(outer_deg)}}, m))

    def sun(self, direction, lux):
        d = np.asarray(direction, float)
        m = look_matrix(-d * 100.0, np.zeros(3))
        m[:3, 3] = 0.0
        self.lights.append(({"type": "directional", "intensity": lux, "color": [1, 1, 1]}, m))

    def look(self, eye, target, yfov_deg=55.0):
        self.camera = (look_matrix(eye, target), math.radians(yfov_deg))


def look_matrix(eye, target, up=(0.0, 1.0, 0.0)):
    """A node matrix whose -Z looks from `eye` to `target` (glTF cameras and
    lights look down their local -Z)."""
    eye, target, up = (np.asarray(v, float) for v in (eye, target, up))
    z = eye - target
    z /= np.linalg.norm(z)
    if abs(z @ up) > 0.999:
        up = np.array([0.0, 0.0, 1.0])
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, eye
    return m


def write_gltf(scene, path):
    blob = bytearray()
    views, accessors, primitives, materials = [], [], [], []

    def add(data, target, comps, ctype, count, mins=None, maxs=None):
        while len(blob) % 4:
            blob.append(0)
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob.extend(data)
        acc = {"bufferView": len(views) - 1, "componentType": ctype, "count": count, "type": comps}
        if mins is not None:
            acc["min"], acc["max"] = mins, maxs
        accessors.append(acc)
        return len(accessors) - 1

    for name, tris in scene.tris.items():
        if not tris:
            continue
        albedo, emission = scene.materials[name]
        mat = {"name": name, "doubleSided": True,
               "pbrMetallicRoughness": {"baseColorFactor": list(albedo) + [1.0],
                                        "metallicFactor": 0.0, "roughnessFactor": 1.0}}
        if emission is not None:
            peak = max(emission)
            mat["emissiveFactor"] = [e / peak for e in emission]
            mat["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": peak}}
        materials.append(mat)
        pos = np.array([p for t in tris for p in t], dtype=np.float32)
        nrm = []
        for a, b, c in tris:
            n = np.cross(b - a, c - a)
            n /= np.linalg.norm(n)
            nrm += [n, n, n]
        nrm = np.array(nrm, dtype=np.float32)
        idx = np.arange(len(pos), dtype=np.uint32)
        pa = add(pos.tobytes(), 34962, "VEC3", 5126, len(pos), pos.min(0).tolist(), pos.max(0).tolist())
        na = add(nrm.tobytes(), 34962, "VEC3", 5126, len(nrm))
        ia = add(idx.tobytes(), 34963, "SCALAR", 5125, len(idx))
        primitives.append({"attributes": {"POSITION": pa, "NORMAL": na}, "indices": ia,
                           "material": len(materials) - 1})

    def col_major(m):
        return [float(v) for v in m.T.reshape(-1)]

    nodes = [{"name": "geometry", "mesh": 0}]
    cam, yfov = scene.camera
    nodes.append({"name": "camera", "camera": 0, "matrix": col_major(cam)})
    lights = []
    for k, (light, m) in enumerate(scene.lights):
        lights.append(light)
        nodes.append({"name": "light%d" % k, "matrix": col_major(m),
                      "extensions": {"KHR_lights_punctual": {"light": k}}})
    doc = {
        "asset": {"version": "2.0", "generator": "eyelight outside GI bench (benches/outside_gi/scenes.py)"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
        "extensions": {"KHR_lights_punctual": {"lights": lights}},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "cameras": [{"type": "perspective", "perspective": {"yfov": yfov, "znear": 0.01, "aspectRatio": 4 / 3}}],
        "meshes": [{"primitives": primitives}],
        "materials": materials,
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()}],
        "bufferViews": views,
        "accessors": accessors,
    }
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


def box_half_metre():
    """A 0.5 m box open at the front, red and green side walls, two blocks,
    a point light under the ceiling (contact shadows, faces turned away)."""
    s = Scene()
    for n, a in (("white", WHITE), ("red", RED), ("green", GREEN)):
        s.material(n, a)
    h = 0.25
    s.rect("white", 1, 0.0, (-h, -h), (h, h))        # floor
    s.rect("white", 1, 0.5, (-h, -h), (h, h))        # ceiling
    s.rect("white", 2, -h, (-h, 0.0), (h, 0.5))      # back
    s.rect("red", 0, -h, (0.0, -h), (0.5, h))        # left
    s.rect("green", 0, h, (0.0, -h), (0.5, h))       # right
    s.box("white", (-0.15, 0.0, -0.12), (-0.03, 0.28, 0.0))
    s.box("white", (0.04, 0.0, 0.0), (0.16, 0.13, 0.12))
    s.point((0.0, 0.46, 0.0), 12.0)
    s.look((0.0, 0.25, 0.95), (0.0, 0.24, 0.0), 40.0)
    return s


def window_room(thickness):
    """A closed 4 x 2.7 x 3 m room lit only by the sun through a window;
    a red rug in the sun patch; sunlit ground outside."""
    s = Scene()
    s.material("wall", WHITE)
    s.material("rug", RED)
    s.material("ground", GRASS)
    t = thickness
    x0, x1, y0, y1, z0, z1 = -2.0, 2.0, 0.0, 2.7, -1.5, 1.5
    s.rect("ground", 1, -0.02 - t / 2, (-30.0, -30.0), (30.0, 30.0))
    if t == 0.0:
        s.rect("wall", 1, y0, (x0, z0), (x1, z1))
        s.rect("wall", 1, y1, (x0, z0), (x1, z1))
        s.rect("wall", 0, x0, (y0, z0), (y1, z1))
        s.rect("wall", 2, z0, (x0, y0), (x1, y1))
        s.rect("wall", 2, z1, (x0, y0), (x1, y1))
    else:
        h = t / 2
        s.box("wall", (x0 - h, y0 - h, z0 - h), (x1 + h, y0 + h, z1 + h))
        s.box("wall", (x0 - h, y1 - h, z0 - h), (x1 + h, y1 + h, z1 + h))
        s.box("wall", (x0 - h, y0, z0 - h), (x0 + h, y1, z1 + h))
        s.box("wall", (x0 + h, y0, z0 - h), (x1 - h, y1, z0 + h))
        s.box("wall", (x0 + h, y0, z1 - h), (x1 - h, y1, z1 + h))
    # The window wall (x = x1): an opening 1.2 m wide, from 0.9 to 2.1 m.
    s.wall_with_hole("wall", 0, x1, (y0 + t / 2, z0 - t / 2), (y1 - t / 2, z1 + t / 2),
                     (0.9, -0.6), (2.1, 0.6), thickness=t)
    s.rect("rug", 1, y0 + t / 2 + 0.005, (-0.9, -0.8), (1.0, 0.8))
    s.sun((-1.0, -0.8, 0.15), 1000.0)
    s.look((-1.8, 1.6, 1.3), (0.6, 0.4, -0.4), 60.0)
    return s


def courtyard():
    """A 50 m courtyard: 8 m stone walls 0.5 m thick with a 4 m gate,
    pillars, a lawn; the sun high in the south-west."""
    s = Scene()
    s.material("stone", STONE)
    s.material("lawn", GRASS)
    s.material("paving", WHITE)
    s.rect("paving", 1, 0.0, (-40.0, -40.0), (40.0, 40.0))
    s.box("lawn", (-12.0, 0.0, -12.0), (12.0, 0.05, 12.0))
    for axis, at in ((0, -25.0), (0, 25.0), (2, -25.0)):
        p, q = [-25.25, 0.0, -25.25], [25.25, 8.0, 25.25]
        p[axis], q[axis] = at - 0.25, at + 0.25
        s.box("stone", p, q)
    s.box("stone", (-25.25, 0.0, 24.75), (-2.0, 8.0, 25.25))
    s.box("stone", (2.0, 0.0, 24.75), (25.25, 8.0, 25.25))
    for x in (-18.0, -6.0, 6.0, 18.0):
        s.box("stone", (x - 0.5, 0.0, -20.5), (x + 0.5, 6.0, -19.5))
    s.sun((0.45, -0.8, -0.4), 1000.0)
    s.look((-20.0, 1.7, 20.0), (5.0, 3.0, -15.0), 60.0)
    return s


def l_corridor():
    """An L-shaped corridor (2 m wide, 2.5 m high, thick walls): a spot
    light in one arm lights the floor before the corner; the camera in the
    other arm sees the corner lit only by bounced light."""
    s = Scene()
    s.material("wall", WHITE)
    s.material("floor", (0.5, 0.35, 0.2))
    t = 0.3
    # Arm A along -z from the corner (x in [-1, 1], z in [-9, 1]); arm B
    # along +x (z in [-1, 1], x in [-1, 9]); the corner square is shared.
    s.box("floor", (-1.0 - t, -t, -9.0 - t), (1.0 + t, 0.0, 1.0 + t))
    s.box("floor", (1.0, -t, -1.0 - t), (9.0 + t, 0.0, 1.0 + t))
    s.box("wall", (-1.0 - t, 2.5, -9.0 - t), (1.0 + t, 2.5 + t, 1.0 + t))
    s.box("wall", (1.0, 2.5, -1.0 - t), (9.0 + t, 2.5 + t, 1.0 + t))
    s.box("wall", (-1.0 - t, 0.0, -9.0 - t), (-1.0, 2.5, 1.0 + t))      # arm A outer wall
    s.box("wall", (1.0, 0.0, -9.0 - t), (1.0 + t, 2.5, -1.0))           # arm A inner wall
    s.box("wall", (-1.0, 0.0, 1.0), (9.0 + t, 2.5, 1.0 + t))            # arm B outer wall
    s.box("wall", (1.0 + t, 0.0, -1.0 - t), (9.0 + t, 2.5, -1.0))       # arm B inner wall
    s.box("wall", (-1.0, 0.0, -9.0 - t), (1.0, 2.5, -9.0))              # end of arm A
    s.box("wall", (9.0, 0.0, -1.0), (9.0 + t, 2.5, 1.0))                # end of arm B
    s.spot((0.0, 2.3, -6.0), (0.0, 0.0, -2.5), 400.0, 33.0, 35.0)
    s.look((8.0, 1.6, 0.0), (0.0, 1.0, -0.5), 55.0)
    return s


def thin_occluder():
    """A 3 m room with a zero-thickness table top 0.75 m above the floor
    under a point light: the floor under it sees only bounced light."""
    s = Scene()
    s.material("wall", WHITE)
    s.material("table", (0.6, 0.45, 0.3))
    s.material("cloth", BLUE)
    t = 0.2
    s.box("wall", (-1.5 - t, -t, -1.5 - t), (1.5 + t, 0.0, 1.5 + t))
    s.box("wall", (-1.5 - t, 2.5, -1.5 - t), (1.5 + t, 2.5 + t, 1.5 + t))
    s.box("wall", (-1.5 - t, 0.0, -1.5 - t), (-1.5, 2.5, 1.5 + t))
    s.box("wall", (1.5, 0.0, -1.5 - t), (1.5 + t, 2.5, 1.5 + t))
    s.box("wall", (-1.5, 0.0, -1.5 - t), (1.5, 2.5, -1.5))
    s.rect("table", 1, 0.75, (-0.7, -0.5), (0.7, 0.5))
    s.rect("cloth", 1, 0.001, (-0.5, -0.35), (0.5, 0.35))
    s.point((0.2, 2.2, -0.2), 60.0)
    s.look((-1.2, 1.0, 1.45), (0.1, 0.2, -0.3), 60.0)
    return s


def emissive_panel():
    """A 4 m room lit by an emissive ceiling panel (500 cd/m²), with a dim
    point light in a corner (the renderer refuses a scene without a
    punctual light)."""
    s = Scene()
    s.material("wall", WHITE)
    s.material("red", RED)
    s.material("panel", (0.8, 0.8, 0.8), emission=(500.0, 480.0, 440.0))
    t = 0.2
    s.box("wall", (-2 - t, -t, -2 - t), (2 + t, 0.0, 2 + t))
    s.box("wall", (-2 - t, 3.0, -2 - t), (2 + t, 3.0 + t, 2 + t))
    s.box("red", (-2 - t, 0.0, -2 - t), (-2.0, 3.0, 2 + t))
    s.box("wall", (2.0, 0.0, -2 - t), (2 + t, 3.0, 2 + t))
    s.box("wall", (-2.0, 0.0, -2 - t), (2.0, 3.0, -2.0))
    s.box("wall", (-2.0, 0.0, 2.0), (2.0, 3.0, 2 + t))
    s.rect("panel", 1, 2.99, (-0.5, -0.5), (0.5, 0.5))
    s.box("wall", (-0.4, 0.0, -0.4), (0.4, 0.9, 0.4))
    s.point((1.8, 2.8, -1.8), 2.0)
    s.look((1.6, 1.6, 1.8), (-0.5, 0.8, -1.0), 65.0)
    return s


def two_rooms():
    """Two 4 m rooms sharing a zero-thickness wall with a door; a point lamp
    in the far room; the camera in the near room, lit only through the door."""
    s = Scene()
    s.material("wall", WHITE)
    s.material("green", GREEN)
    t = 0.2
    s.box("wall", (-4 - t, -t, -2 - t), (4 + t, 0.0, 2 + t))
    s.box("wall", (-4 - t, 2.7, -2 - t), (4 + t, 2.7 + t, 2 + t))
    s.box("wall", (-4 - t, 0.0, -2 - t), (-4.0, 2.7, 2 + t))
    s.box("wall", (4.0, 0.0, -2 - t), (4 + t, 2.7, 2 + t))
    s.box("green", (-4.0, 0.0, -2 - t), (4.0, 2.7, -2.0))
    s.box("wall", (-4.0, 0.0, 2.0), (4.0, 2.7, 2 + t))
    s.wall_with_hole("wall", 0, 0.0, (0.0, -2.0), (2.7, 2.0), (0.0, -0.5), (2.1, 0.5))
    s.point((-2.5, 2.2, 0.8), 150.0)
    s.look((3.6, 1.6, 1.6), (0.0, 0.9, -0.3), 60.0)
    return s


SCENES = {
    "box_half_metre": box_half_metre,
    "window_room_thin": lambda: window_room(0.0),
    "window_room_thick": lambda: window_room(0.25),
    "courtyard_50m": courtyard,
    "l_corridor_spot": l_corridor,
    "thin_occluder": thin_occluder,
    "emissive_panel": emissive_panel,
    "two_rooms_door": two_rooms,
}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=os.path.join(HERE, "scenes"))
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    for name, build in SCENES.items():
        write_gltf(build(), os.path.join(a.out, name + ".gltf"))
        print(os.path.join(a.out, name + ".gltf"))


if __name__ == "__main__":
    main()
