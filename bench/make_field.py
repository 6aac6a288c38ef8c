#!/usr/bin/env python3
"""Writes target/bench/field_N.glb: an N x N field of ONE Stanford dragon mesh
drawn by N*N nodes (issue 13's instancing benchmark), a ground plane, a sun
(directional) and a point light, and a camera over the field that sees all
of it.

Input: the dragon (871,414 triangles) at
../shared/assets/large/stanford-dragon/dragon_vrip.glb (override with
--dragon); read, scaled and given smooth normals by make_scene.py's code.

  python3 bench/make_field.py 100        # -> target/bench/field_100.glb

Every Phong value is given in `extras` (as in make_scene.py), so no mapping
rule is involved. The dragons are 2 units long, 3 units apart, each turned
about +Y by a different angle (so the BLAS is reached through real
rotations); the glTF has one mesh and N*N nodes that point at it, which
strahl loads as one object-space mesh and N*N instances.
"""
import argparse
import json
import math
import os
import struct
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_scene import DEFAULT_DRAGON, DRAGON_LENGTH, read_glb, smooth_normals  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WIDTH, HEIGHT = 1920, 1080
SPACING = 3.0
FLOAT, UINT = 5126, 5125


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("n", type=int, help="dragons per side (N*N in all)")
    ap.add_argument("--dragon", default=DEFAULT_DRAGON)
    ap.add_argument("--out", default=os.path.join(REPO, "target", "bench"))
    args = ap.parse_args()
    n = args.n
    p, tri = read_glb(args.dragon)
    lo, hi = p.astype(np.float64).min(axis=0), p.astype(np.float64).max(axis=0)
    s = DRAGON_LENGTH / (hi[0] - lo[0])
    shift = np.array([-(lo[0] + hi[0]) / 2, -lo[1], -(lo[2] + hi[2]) / 2])
    p = ((p.astype(np.float64) + shift) * s).astype(np.float32)
    nrm, _ = smooth_normals(p, tri)

    half = n * SPACING / 2 + 2.0
    gp = np.array([[-half, 0, -half], [half, 0, -half], [half, 0, half], [-half, 0, half]], dtype=np.float32)
    gn = np.tile(np.array([[0, 1, 0]], dtype=np.float32), (4, 1))
    gi = np.array([[0, 2, 1], [0, 3, 2]], dtype=np.uint32)

    parts, views, accessors = [], [], []

    def add(array, component, typ, minmax=False):
        offset = sum(len(b) for b in parts)
        raw = np.ascontiguousarray(array).tobytes()
        parts.append(raw + b"\0" * (-len(raw) % 4))
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(raw)})
        acc = {"bufferView": len(views) - 1, "componentType": component,
               "count": int(array.shape[0]) if typ != "SCALAR" else int(array.size), "type": typ}
        if minmax:
            acc["min"] = [float(v) for v in array.min(axis=0)]
            acc["max"] = [float(v) for v in array.max(axis=0)]
        accessors.append(acc)
        return len(accessors) - 1

    def material(name, rho):
        return {"name": name, "pbrMetallicRoughness": {"baseColorFactor": [*rho, 1.0], "metallicFactor": 0.0},
                "extras": {"ambient": [0.05, 0.05, 0.05], "diffuse": [c / math.pi for c in rho],
                           "specular": [0.0, 0.0, 0.0], "shininess": 1.0}}

    meshes = []
    for positions, normals, indices, m in [(p, nrm, tri, 0), (gp, gn, gi, 1)]:
        meshes.append({"primitives": [{"attributes": {"POSITION": add(positions, FLOAT, "VEC3", True),
                                                      "NORMAL": add(normals, FLOAT, "VEC3")},
                                       "indices": add(indices.reshape(-1), UINT, "SCALAR"), "material": m}]})
    nodes = [{"name": "ground", "mesh": 1}]
    for i in range(n):
        for j in range(n):
            a = 0.7 * (i * n + j)
            nodes.append({"mesh": 0, "translation": [(i - (n - 1) / 2) * SPACING, 0.0, (j - (n - 1) / 2) * SPACING],
                          "rotation": [0.0, math.sin(a / 2), 0.0, math.cos(a / 2)]})
    # Camera: above the field's front edge, looking at its centre.
    extent = n * SPACING
    eye = np.array([0.0, 0.6 * extent + 2.0, 0.9 * extent + 3.0])
    target = np.array([0.0, 0.5, 0.0])
    fwd = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(fwd, [0.0, 1.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    cam = np.eye(4)
    cam[:3, 0], cam[:3, 1], cam[:3, 2], cam[:3, 3] = right, up, -fwd, eye
    nodes.append({"name": "Camera", "camera": 0, "matrix": [float(v) for v in cam.T.reshape(-1)]})
    nodes.append({"name": "Sun", "rotation": [-0.4, 0.2, 0.1, 0.89],
                  "extensions": {"KHR_lights_punctual": {"light": 0}}})
    nodes.append({"name": "Lamp", "translation": [0.0, 0.3 * extent + 4.0, 0.0],
                  "extensions": {"KHR_lights_punctual": {"light": 1}}})
    i_point = (0.3 * extent + 4.0) ** 2
    gltf = {
        "asset": {"version": "2.0", "generator": "strahl bench/make_field.py"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}],
        "nodes": nodes, "meshes": meshes,
        "materials": [material("dragon", (0.8, 0.55, 0.3)), material("ground", (0.5, 0.5, 0.5))],
        "cameras": [{"type": "perspective", "perspective": {"yfov": math.radians(40), "aspectRatio": WIDTH / HEIGHT,
                                                            "znear": 0.01}}],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "Sun", "type": "directional", "intensity": 683.0,
             "extras": {"ambient": [0.0] * 3, "diffuse": [0.8] * 3, "specular": [0.0] * 3}},
            {"name": "Lamp", "type": "point", "intensity": 683.0 * i_point,
             "extras": {"ambient": [0.0] * 3, "diffuse": [i_point] * 3, "specular": [0.0] * 3,
                        "constAtt": 0.0, "linAtt": 0.0, "quadAtt": 1.0}}]}},
        "accessors": accessors, "bufferViews": views,
        "buffers": [{"byteLength": sum(len(b) for b in parts)}],
    }
    js = json.dumps(gltf, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    binary = b"".join(parts)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, f"field_{n}.glb")
    with open(path + ".tmp", "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(binary)))
        f.write(struct.pack("<II", len(js), 0x4E4F534A))
        f.write(js)
        f.write(struct.pack("<II", len(binary), 0x004E4942))
        f.write(binary)
    os.replace(path + ".tmp", path)
    print(f"wrote {path}: {n * n} dragons of {len(tri)} triangles ({n * n * len(tri):,} drawn)")


if __name__ == "__main__":
    main()
