#!/usr/bin/env python3
"""Writes scenes/turntable.gltf (+ turntable.bin): a small animated scene laid
out as Blender's glTF exporter writes one (Y up, one animation per action,
keyframe times = frame / 24 fps, frames 1 to 48). Standard library only:

    python3 scenes/make_turntable.py

What moves (render it with `strahl render scenes/turntable.gltf --frames 1-48
-o target/turntable/frame_####.png`):
- the camera, on a turntable pivot that turns once about +Y (LINEAR
  rotation keys every 90 degrees);
- a warm point light that circles overhead (CUBICSPLINE translation);
- a cube with one shape key that swells it (morph weights 0 -> 1 -> 0);
- a two-bone column (a skinned cylinder) that bends to 60 degrees and back;
- a STEP-keyed bouncing marker sphere.
A sun light and a ground plane stay put.
"""
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
FPS = 24
FRAMES = range(1, 49)


class Buffer:
    def __init__(self):
        self.data = bytearray()
        self.views = []
        self.accessors = []

    def add(self, values, fmt, gl_type, kind, count, minmax=False, normalized=False):
        while len(self.data) % 4:
            self.data.append(0)
        raw = struct.pack("<" + fmt * len(values), *values)
        self.views.append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)})
        self.data += raw
        acc = {"bufferView": len(self.views) - 1, "componentType": gl_type, "count": count, "type": kind}
        if normalized:
            acc["normalized"] = True
        if minmax:
            n = {"VEC3": 3, "SCALAR": 1}[kind]
            acc["min"] = [min(values[i::n]) for i in range(n)]
            acc["max"] = [max(values[i::n]) for i in range(n)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def floats(self, rows, kind, minmax=False):
        flat = [c for r in rows for c in (r if isinstance(r, (list, tuple)) else [r])]
        return self.add(flat, "f", 5126, kind, len(rows), minmax)


def quat(axis, degrees):
    h = math.radians(degrees) / 2
    s = math.sin(h)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(h)]


def box(half):
    pos, nrm, idx = [], [], []
    for axis in range(3):
        for sign in (1, -1):
            n = [0, 0, 0]
            n[axis] = sign
            u, v = [(1, 2), (2, 0), (0, 1)][axis]
            base = len(pos)
            for a, b in [(-1, -1), (1, -1), (1, 1), (-1, 1)]:
                p = [0, 0, 0]
                p[axis] = sign * half
                p[u] = a * half * sign
                p[v] = b * half
                pos.append(p)
                nrm.append(n)
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, nrm, idx


def sphere(radius, segments=16, rings=8):
    pos, nrm, idx = [], [], []
    for r in range(rings + 1):
        t = math.pi * r / rings
        for s in range(segments + 1):
            p = 2 * math.pi * s / segments
            n = [math.sin(t) * math.cos(p), math.cos(t), -math.sin(t) * math.sin(p)]
            nrm.append(n)
            pos.append([radius * c for c in n])
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s
            b = a + segments + 1
            if r > 0:
                idx += [a, b, a + 1]
            if r < rings - 1:
                idx += [a + 1, b, b + 1]
    return pos, nrm, idx


def column(radius=0.25, height=2.0, rings=9, segments=12):
    """A capped-less cylinder on +Y, weighted to two joints that meet at y = 1."""
    pos, nrm, joints, weights, idx = [], [], [], [], []
    for r in range(rings):
        y = height * r / (rings - 1)
        w1 = min(max((y - 0.75) / 0.5, 0.0), 1.0)  # a soft blend around the joint
        for s in range(segments):
            a = 2 * math.pi * s / segments
            pos.append([radius * math.cos(a), y, radius * math.sin(a)])
            nrm.append([math.cos(a), 0.0, math.sin(a)])
            joints += [0, 1, 0, 0]
            weights.append([1.0 - w1, w1, 0.0, 0.0])
    for r in range(rings - 1):
        for s in range(segments):
            a, b = r * segments + s, r * segments + (s + 1) % segments
            idx += [a, a + segments, b, b, a + segments, b + segments]
    return pos, nrm, joints, weights, idx


def main():
    buf = Buffer()
    materials = [
        {"name": "Ground", "pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.62, 1], "metallicFactor": 0, "roughnessFactor": 0.9}},
        {"name": "Clay", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.35, 0.2, 1], "metallicFactor": 0, "roughnessFactor": 0.4}},
        {"name": "Teal", "pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.55, 0.6, 1], "metallicFactor": 0, "roughnessFactor": 0.3}},
        {"name": "Gold", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.7, 0.2, 1], "metallicFactor": 0.8, "roughnessFactor": 0.35}},
    ]

    def prim(pos, nrm, idx, material, extra=None):
        attrs = {"POSITION": buf.floats(pos, "VEC3", minmax=True), "NORMAL": buf.floats(nrm, "VEC3")}
        attrs.update(extra or {})
        return {"attributes": attrs, "indices": buf.add(idx, "H", 5123, "SCALAR", len(idx)), "material": material}

    meshes = []
    g = 6.0
    meshes.append({"name": "Ground", "primitives": [prim([[-g, 0, -g], [g, 0, -g], [g, 0, g], [-g, 0, g]], [[0, 1, 0]] * 4, [0, 2, 1, 0, 3, 2], 0)]})
    pos, nrm, idx = box(0.5)
    swell = buf.floats([[c * 0.6 for c in p] for p in pos], "VEC3", minmax=True)
    cube = prim(pos, nrm, idx, 1)
    cube["targets"] = [{"POSITION": swell}]
    meshes.append({"name": "Cube", "primitives": [cube], "weights": [0.0], "extras": {"targetNames": ["Swell"]}})
    pos, nrm, joints, weights, idx = column()
    extra = {"JOINTS_0": buf.add(joints, "B", 5121, "VEC4", len(pos)), "WEIGHTS_0": buf.floats(weights, "VEC4")}
    meshes.append({"name": "Column", "primitives": [prim(pos, nrm, idx, 2, extra)]})
    pos, nrm, idx = sphere(0.25)
    meshes.append({"name": "Marker", "primitives": [prim(pos, nrm, idx, 3)]})

    nodes = [
        {"name": "Ground", "mesh": 0},
        {"name": "Cube", "mesh": 1, "translation": [-1.6, 0.5, 0.3]},
        {"name": "Column", "mesh": 2, "skin": 0},
        {"name": "Armature", "children": [4], "translation": [1.4, 0, -0.2]},
        {"name": "Bone", "children": [5]},
        {"name": "Bone.001", "translation": [0, 1, 0]},
        {"name": "Marker", "mesh": 3, "translation": [0, 0.25, 1.4]},
        {"name": "Turntable", "children": [8]},
        {"name": "Camera", "camera": 0, "translation": [0, 2.2, 6.5], "rotation": quat([1, 0, 0], -14)},
        {"name": "Light", "translation": [2, 3.5, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "Sun", "rotation": quat([1, 0, 0], -60), "extensions": {"KHR_lights_punctual": {"light": 1}}},
    ]
    # The column is modelled in the armature's space: the joints' bind
    # transforms relative to it are the identity and a 1 m lift.
    ibm = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,
           1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1]
    skins = [{"name": "Armature", "joints": [4, 5], "skeleton": 4,
              "inverseBindMatrices": buf.add(ibm, "f", 5126, "MAT4", 2)}]

    def times(frames):
        return buf.floats([f / FPS for f in frames], "SCALAR", minmax=True)

    animations = []

    def action(name, node, path, frames, values, kind, interpolation="LINEAR"):
        animations.append({"name": name,
                           "samplers": [{"input": times(frames), "output": buf.floats(values, kind), "interpolation": interpolation}],
                           "channels": [{"sampler": 0, "target": {"node": node, "path": path}}]})

    turn = [1, 13, 25, 37, 49]
    action("TurntableAction", 7, "rotation", turn, [quat([0, 1, 0], 90 * k) for k in range(5)], "VEC4")
    # CUBICSPLINE: in-tangent, value, out-tangent per key (units per second).
    circle = [1, 17, 33, 49]
    keys = []
    for k, _ in enumerate(circle):
        a = 2 * math.pi * k / 3
        p = [2.2 * math.cos(a), 3.5, 2.2 * math.sin(a)]
        speed = 2.2 * 2 * math.pi / 2.0  # one circle in 2 s
        tangent = [-speed * math.sin(a), 0, speed * math.cos(a)]
        keys += [tangent, p, tangent]
    action("LightAction", 9, "translation", circle, keys, "VEC3", "CUBICSPLINE")
    action("CubeAction", 1, "weights", [1, 25, 49], [0.0, 1.0, 0.0], "SCALAR")
    action("BoneAction", 5, "rotation", [1, 25, 49], [quat([0, 0, 1], 0), quat([0, 0, 1], 60), quat([0, 0, 1], 0)], "VEC4")
    bounce = list(range(1, 49, 6))
    action("MarkerAction", 6, "translation", bounce, [[0, 0.25 + (0.6 if i % 2 else 0), 1.4] for i in range(len(bounce))], "VEC3", "STEP")

    gltf = {
        "asset": {"version": "2.0", "generator": "strahl scenes/make_turntable.py (Blender-style layout)"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "Light", "type": "point", "color": [1, 0.85, 0.7], "intensity": 683 * 400 / (4 * math.pi)},
            {"name": "Sun", "type": "directional", "color": [0.8, 0.85, 1], "intensity": 683 * 0.6},
        ]}},
        "scene": 0,
        "scenes": [{"name": "Scene", "nodes": [0, 1, 2, 3, 6, 7, 9, 10]}],
        "nodes": nodes,
        "cameras": [{"name": "Camera", "type": "perspective", "perspective": {"yfov": 0.6, "aspectRatio": 16 / 9, "znear": 0.1, "zfar": 100}}],
        "meshes": meshes,
        "materials": materials,
        "skins": skins,
        "animations": animations,
        "buffers": [{"uri": "turntable.bin", "byteLength": len(buf.data)}],
        "bufferViews": buf.views,
        "accessors": buf.accessors,
    }
    with open(os.path.join(HERE, "turntable.bin"), "wb") as f:
        f.write(buf.data)
    with open(os.path.join(HERE, "turntable.gltf"), "w") as f:
        json.dump(gltf, f, indent=1)


if __name__ == "__main__":
    main()
