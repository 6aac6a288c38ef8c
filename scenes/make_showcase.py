#!/usr/bin/env python3
"""Writes scenes/showcase.gltf: one scene that shows every part of strahl's
scene contract at once. Standard library only; run it from anywhere:

    python3 scenes/make_showcase.py

What is in it (left to right, on a grey ground plane):
- a flat-shaded icosphere (no NORMAL attribute: the geometric normal),
- a smooth UV sphere (vertex normals interpolated with the barycentrics),
  glossy (roughness 0.25 -> shininess 1022),
- a textured cube (baseColorTexture, a checker, GL_MODULATE), rotated,
- a row of three small smooth spheres whose shininess is set directly with
  the custom property "shininess" (8, 64, 512),
- two coloured point lights (warm and cool, inverse-square attenuation) and
  a spot light with a soft edge; the warm light also carries Phong custom
  properties in `extras`: a little "ambient" and a linear attenuation term,
- hard shadows from all three lights on the ground,
- a perspective camera.
"""
import base64
import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


class Buffer:
    """One binary buffer with views and accessors appended as we go."""

    def __init__(self):
        self.data = bytearray()
        self.views = []
        self.accessors = []

    def add(self, values, fmt, gl_type, count, kind, target=None, minmax=False):
        while len(self.data) % 4:
            self.data.append(0)
        raw = struct.pack("<" + fmt * (len(values) // len(fmt)), *values) if fmt else b""
        view = {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(raw)}
        if target:
            view["target"] = target
        self.data += raw
        self.views.append(view)
        acc = {"bufferView": len(self.views) - 1, "componentType": gl_type, "count": count, "type": kind}
        if minmax:
            n = {"VEC3": 3, "VEC2": 2}[kind]
            acc["min"] = [min(values[i::n]) for i in range(n)]
            acc["max"] = [max(values[i::n]) for i in range(n)]
        self.accessors.append(acc)
        return len(self.accessors) - 1

    def mesh_primitive(self, positions, indices, normals=None, uvs=None, material=0):
        flat = [c for p in positions for c in p]
        attrs = {"POSITION": self.add(flat, "fff", 5126, len(positions), "VEC3", 34962, minmax=True)}
        if normals:
            attrs["NORMAL"] = self.add([c for n in normals for c in n], "fff", 5126, len(normals), "VEC3", 34962)
        if uvs:
            attrs["TEXCOORD_0"] = self.add([c for t in uvs for c in t], "ff", 5126, len(uvs), "VEC2", 34962)
        idx = self.add(indices, "I", 5125, len(indices), "SCALAR", 34963)
        return {"attributes": attrs, "indices": idx, "material": material}


def uv_sphere(radius, segments=48, rings=24):
    pos, nrm, idx = [], [], []
    for r in range(rings + 1):
        theta = math.pi * r / rings
        for s in range(segments + 1):
            phi = 2 * math.pi * s / segments
            n = (math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi))
            nrm.append(n)
            pos.append(tuple(radius * c for c in n))
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s
            b = a + segments + 1
            # The first and last rings meet at a pole: skip their zero-area halves.
            if r > 0:
                idx += [a, b, a + 1]
            if r < rings - 1:
                idx += [a + 1, b, b + 1]
    return pos, nrm, idx


def icosphere(radius, subdivisions=1):
    t = (1 + 5 ** 0.5) / 2
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
             (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [normalize(v) for v in verts]
    for _ in range(subdivisions):
        cache, new_faces = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                verts.append(normalize(tuple((verts[a][i] + verts[b][i]) / 2 for i in range(3))))
                cache[key] = len(verts) - 1
            return cache[key]

        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new_faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new_faces
    return [tuple(radius * c for c in v) for v in verts], [i for f in faces for i in f]


def cube(half):
    pos, nrm, uvs, idx = [], [], [], []
    for axis in range(3):
        for sign in (1, -1):
            n = [0, 0, 0]
            n[axis] = sign
            u_axis, v_axis = [(1, 2), (2, 0), (0, 1)][axis]
            base = len(pos)
            for (a, b) in [(-1, -1), (1, -1), (1, 1), (-1, 1)]:
                p = [0, 0, 0]
                p[axis] = sign * half
                p[u_axis] = a * half * sign
                p[v_axis] = b * half
                pos.append(tuple(p))
                nrm.append(tuple(n))
                uvs.append(((a + 1) / 2, (1 - b) / 2))
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, nrm, uvs, idx


def normalize(v):
    length = math.sqrt(sum(c * c for c in v))
    return tuple(c / length for c in v)


def checker_png(size=64, cells=8):
    """An RGB checker (orange / cream) as PNG bytes."""
    rows = b""
    for y in range(size):
        row = bytearray([0])
        for x in range(size):
            odd = ((x * cells // size) + (y * cells // size)) % 2
            row += bytes((230, 120, 30) if odd else (245, 235, 210))
        rows += bytes(row)

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", size, size, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")


def quat_axis_angle(axis, degrees):
    axis = normalize(axis)
    h = math.radians(degrees) / 2
    return [axis[0] * math.sin(h), axis[1] * math.sin(h), axis[2] * math.sin(h), math.cos(h)]


def look_rotation(eye, target):
    """Quaternion turning the camera's -Z toward target (with +Y up)."""
    f = normalize(tuple(t - e for t, e in zip(target, eye)))
    z = tuple(-c for c in f)
    x = normalize((z[2], 0.0, -z[0]))  # up × z
    y = (z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0])
    m00, m11, m22 = x[0], y[1], z[2]
    w = math.sqrt(max(0.0, 1 + m00 + m11 + m22)) / 2
    return [(y[2] - z[1]) / (4 * w), (z[0] - x[2]) / (4 * w), (x[1] - y[0]) / (4 * w), w]


def main():
    buf = Buffer()
    materials = [
        {"name": "ground", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1], "metallicFactor": 0.0, "roughnessFactor": 0.9}},
        {"name": "flat_red", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.15, 0.1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.45}},
        {"name": "glossy_blue", "pbrMetallicRoughness": {"baseColorFactor": [0.15, 0.3, 0.9, 1], "metallicFactor": 0.0, "roughnessFactor": 0.25}},
        {"name": "checker", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.6,
                                                      "baseColorTexture": {"index": 0}}},
    ]
    for s in (8, 64, 512):
        materials.append({"name": f"phong_s{s}", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.85, 0.3, 1], "metallicFactor": 0.0},
                          "extras": {"diffuse": [0.28, 0.25, 0.06], "specular": [0.6, 0.6, 0.6], "shininess": s}})

    meshes, nodes = [], []

    def add_mesh(name, prim, translation, rotation=None):
        meshes.append({"name": name, "primitives": [prim]})
        node = {"name": name, "mesh": len(meshes) - 1, "translation": translation}
        if rotation:
            node["rotation"] = rotation
        nodes.append(node)

    g = 40.0
    add_mesh("ground", buf.mesh_primitive([(-g, 0, -g), (g, 0, -g), (g, 0, g), (-g, 0, g)], [0, 2, 1, 0, 3, 2],
                                          normals=[(0, 1, 0)] * 4, material=0), [0, 0, 0])
    ico_pos, ico_idx = icosphere(0.9, 1)
    add_mesh("flat_icosphere", buf.mesh_primitive(ico_pos, ico_idx, material=1), [-2.6, 0.9, 0.0])
    sp, sn, si = uv_sphere(1.0)
    add_mesh("smooth_sphere", buf.mesh_primitive(sp, si, normals=sn, material=2), [0.0, 1.0, 0.2])
    cp, cn, cu, ci = cube(0.75)
    add_mesh("textured_cube", buf.mesh_primitive(cp, ci, normals=cn, uvs=cu, material=3), [2.6, 0.75, 0.3], quat_axis_angle((0, 1, 0), 30))
    small_p, small_n, small_i = uv_sphere(0.38, 32, 16)
    for k, x in enumerate((-1.1, 0.0, 1.1)):
        add_mesh(f"shininess_{(8, 64, 512)[k]}", buf.mesh_primitive(small_p, small_i, normals=small_n, material=4 + k), [x, 0.38, 2.3])

    lights = [
        {"name": "warm", "type": "point", "color": [1.0, 0.75, 0.5], "intensity": 30000.0,
         "extras": {"ambient": [0.04, 0.04, 0.045], "constAtt": 0.0, "linAtt": 0.15, "quadAtt": 1.0}},
        {"name": "cool", "type": "point", "color": [0.45, 0.6, 1.0], "intensity": 16000.0},
        {"name": "spot", "type": "spot", "color": [1.0, 1.0, 0.9], "intensity": 30000.0,
         "spot": {"innerConeAngle": 0.3, "outerConeAngle": 0.4}},
    ]
    spot_pos = (3.6, 5.0, 4.2)
    spot_target = (2.4, 0.0, 0.9)
    nodes += [
        {"name": "warm_light", "translation": [-4.0, 5.0, 4.0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "cool_light", "translation": [4.5, 3.5, -1.5], "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"name": "spot_light", "translation": list(spot_pos), "rotation": look_rotation(spot_pos, spot_target),
         "extensions": {"KHR_lights_punctual": {"light": 2}}},
    ]
    eye, target = (0.0, 3.6, 8.5), (0.2, 0.5, 0.8)
    nodes.append({"name": "camera", "camera": 0, "translation": list(eye), "rotation": look_rotation(eye, target)})

    png = checker_png()
    gltf = {
        "asset": {"version": "2.0", "generator": "strahl scenes/make_showcase.py"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensionsRequired": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": lights}},
        "scene": 0,
        "scenes": [{"name": "showcase", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "cameras": [{"name": "camera", "type": "perspective", "perspective": {"yfov": math.radians(40), "aspectRatio": 16 / 9, "znear": 0.05}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 10497, "wrapT": 10497}],
        "images": [{"name": "checker", "mimeType": "image/png", "uri": "data:image/png;base64," + base64.b64encode(png).decode()}],
        "buffers": [{"byteLength": len(buf.data), "uri": "showcase.bin"}],
        "bufferViews": buf.views,
        "accessors": buf.accessors,
    }
    with open(os.path.join(HERE, "showcase.bin"), "wb") as f:
        f.write(buf.data)
    with open(os.path.join(HERE, "showcase.gltf"), "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")
    print(f"wrote {os.path.join(HERE, 'showcase.gltf')} and showcase.bin ({len(buf.data)} bytes)")


if __name__ == "__main__":
    main()
