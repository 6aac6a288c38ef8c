#!/usr/bin/env python3
"""Writes the benchmark scene of issue 7, once for strahl and once for Mitsuba 3.

Input: the Stanford dragon (871,414 triangles, positions + uint32 indices
only) at ../shared/assets/large/stanford-dragon/dragon_vrip.glb relative to
the repository root (override with --dragon).

Output (under target/bench/ by default, git-ignored; nothing is written into
bench/):
  dragon.glb            strahl's scene: dragon + ground plane, a perspective
                        camera, one KHR point light; every Phong value is
                        given in `extras` so that the mapping is unambiguous.
  dragon_mitsuba.xml    Mitsuba 3's scene: the same camera, light, meshes.
  dragon.ply            the dragon for Mitsuba (binary PLY with normals).
  ground.ply            the ground plane for Mitsuba.
  scene.json            the numbers below, for embree_rays.py and run.py.

What makes the two images comparable pixel by pixel:
  * The vertices are the SAME float32 values in both files (the dragon is
    scaled and moved here, once, and written in world space; both mesh
    nodes have the identity transform). The vertex normals are the same
    float32 values too (smooth, area-weighted, unit length).
  * Camera: glTF looks down its local -Z with +Y up and x to the right.
    Mitsuba's `perspective` sensor looks down its local +Z with +Y up and
    its local +X to the LEFT of the image (lookat() builds the columns
    left = up x dir, up, dir). So Mitsuba's to_world = glTF world matrix
    times diag(-1, 1, -1): same position, same up, forward = -Z column,
    and a proper rotation (two axes flipped). fov_axis="y" with
    fov = degrees(yfov), the film 16:9 like the glTF aspectRatio.
  * One sample per pixel at its center: `stratified` sampler, sample_count
    1, jitter false (the XML parameters `spp` and `jitter`, which
    mitsuba_render.py sets for N > 1 samples: stratified and jittered, as
    strahl's are); box reconstruction filter (radius 0.5) so that sample
    goes to exactly one pixel. strahl's --spp 1 traces the pixel center too.
  * Light: Mitsuba's `point` emitter of intensity I (W/sr) gives radiance
    f * I * cos / d^2 with the BSDF value f. strahl's light has diffuse = I
    and c0 = c1 = 0, c2 = 1 (f_att = 1/d^2), so I_d * O_d * (n.l) / d^2.
  * Material: Mitsuba `diffuse` of reflectance rho has f = rho / pi; so
    strahl's Phong diffuse O_d = rho / pi, specular 0, ambient 0 (and the
    light's ambient 0). Mitsuba's BSDF is wrapped in `twosided` because
    strahl shades both sides (it flips n toward the viewer, step 2 of the
    contract).
  * Integrator `direct` with emitter_samples 1, bsdf_samples 0: one shadow
    ray per camera hit toward the (only) light, no BSDF sampling.

Only Python 3.11 and numpy are needed.
"""
import argparse
import json
import math
import os
import struct
import sys

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_DRAGON = os.path.join(REPO, "..", "shared", "assets", "large", "stanford-dragon", "dragon_vrip.glb")
DEFAULT_OUT = os.path.join(REPO, "target", "bench")

WIDTH, HEIGHT = 1920, 1080

# Scene layout (world units: the dragon is scaled to about 2 units long).
DRAGON_LENGTH = 2.0                 # its x extent after scaling
CAM_POS = np.array([1.6, 1.9, 4.6])
CAM_TARGET = np.array([0.0, 0.55, 0.0])
CAM_UP = np.array([0.0, 1.0, 0.0])
YFOV_DEG = 30.0
LIGHT_POS = np.array([-2.5, 4.0, 2.0])
LIGHT_I = 30.0                      # W/sr, grey
GROUND_HALF = 20.0                  # the ground is a 40 x 40 square at y = 0
RHO_DRAGON = (0.80, 0.55, 0.30)     # Mitsuba diffuse reflectance
RHO_GROUND = (0.50, 0.50, 0.50)

# glTF constants
FLOAT, UINT = 5126, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


# --------------------------------------------------------------------------
# reading the dragon
def read_glb(path):
    """Returns (positions float32 (n,3), indices uint32 (m,3)) of the first
    primitive of the first mesh of a GLB file (mode TRIANGLES, indexed)."""
    with open(path, "rb") as f:
        data = f.read()
    magic, version, length = struct.unpack_from("<III", data, 0)
    if magic != 0x46546C67 or version != 2:
        sys.exit(f"{path}: not a glTF 2.0 GLB file")
    if length > len(data):
        sys.exit(f"{path}: truncated ({len(data)} of {length} bytes)")
    pos = 12
    gltf, bin_chunk = None, None
    while pos + 8 <= length:
        clen, ctype = struct.unpack_from("<II", data, pos)
        body = data[pos + 8:pos + 8 + clen]
        if ctype == 0x4E4F534A:      # JSON
            gltf = json.loads(body.decode("utf-8"))
        elif ctype == 0x004E4942:    # BIN
            bin_chunk = body
        pos += 8 + clen
    if gltf is None or bin_chunk is None:
        sys.exit(f"{path}: needs a JSON and a BIN chunk")

    def accessor(index, components):
        acc = gltf["accessors"][index]
        view = gltf["bufferViews"][acc["bufferView"]]
        if view.get("buffer", 0) != 0:
            sys.exit(f"{path}: accessor {index} is not in the GLB's BIN chunk")
        dtype = {FLOAT: np.float32, UINT: np.uint32, 5123: np.uint16, 5121: np.uint8}[acc["componentType"]]
        itemsize = np.dtype(dtype).itemsize * components
        stride = view.get("byteStride", itemsize)
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        count = acc["count"]
        raw = np.frombuffer(bin_chunk, dtype=np.uint8, count=(count - 1) * stride + itemsize, offset=start)
        rows = np.lib.stride_tricks.as_strided(raw, shape=(count, itemsize), strides=(stride, 1))
        return np.ascontiguousarray(rows).view(dtype).reshape(count, components)

    prim = gltf["meshes"][0]["primitives"][0]
    if prim.get("mode", 4) != 4 or "indices" not in prim:
        sys.exit(f"{path}: expected an indexed TRIANGLES primitive")
    positions = accessor(prim["attributes"]["POSITION"], 3).astype(np.float32)
    indices = accessor(prim["indices"], 1).astype(np.uint32).reshape(-1, 3)
    return positions, indices


def smooth_normals(p, tri):
    """Area-weighted vertex normals: the sum of the (unnormalised) face
    cross products over the faces around each vertex, normalised. Computed
    in float64; a vertex with no (or only degenerate) faces gets +Y."""
    p64 = p.astype(np.float64)
    a, b, c = p64[tri[:, 0]], p64[tri[:, 1]], p64[tri[:, 2]]
    face = np.cross(b - a, c - a)           # |face| = 2 * area
    idx = tri.reshape(-1)
    face3 = np.repeat(face, 3, axis=0)      # one row per (face, corner)
    n = np.stack([np.bincount(idx, weights=face3[:, c], minlength=len(p)) for c in range(3)], axis=1)
    length = np.linalg.norm(n, axis=1)
    bad = ~(length > 0)
    n[~bad] /= length[~bad, None]
    n[bad] = (0.0, 1.0, 0.0)
    return n.astype(np.float32), int(bad.sum())


# --------------------------------------------------------------------------
# the camera
def camera_matrix():
    """glTF camera world matrix (4x4, float64, column vectors): x = right,
    y = up, z = back (the camera looks down -z)."""
    fwd = CAM_TARGET - CAM_POS
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, CAM_UP)
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = right, up, -fwd, CAM_POS
    return m


def mitsuba_to_world(gltf_world):
    """Mitsuba sensor to_world for the same view: +Z forward, +Y up, +X left."""
    return gltf_world @ np.diag([-1.0, 1.0, -1.0, 1.0])


# --------------------------------------------------------------------------
# writing
def write_glb(path, meshes, cam_world, yfov, light):
    """meshes: list of dicts {name, positions, normals, indices, material}."""
    bin_parts, views, accessors = [], [], []

    def add(array, target, component, typ, minmax=False):
        offset = sum(len(b) for b in bin_parts)
        raw = np.ascontiguousarray(array).tobytes()
        bin_parts.append(raw + b"\0" * (-len(raw) % 4))
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(raw), "target": target})
        acc = {"bufferView": len(views) - 1, "componentType": component,
               "count": int(array.shape[0]) if typ != "SCALAR" else int(array.size), "type": typ}
        if minmax:
            acc["min"] = [float(v) for v in array.min(axis=0)]
            acc["max"] = [float(v) for v in array.max(axis=0)]
        accessors.append(acc)
        return len(accessors) - 1

    gl_meshes, materials, nodes = [], [], []
    for m in meshes:
        pos = add(m["positions"], ARRAY_BUFFER, FLOAT, "VEC3", minmax=True)
        nrm = add(m["normals"], ARRAY_BUFFER, FLOAT, "VEC3")
        idx = add(m["indices"].reshape(-1), ELEMENT_ARRAY_BUFFER, UINT, "SCALAR")
        rho = m["rho"]
        materials.append({
            "name": m["name"],
            # what a viewer without our extras shows: the same colour, matte
            "pbrMetallicRoughness": {"baseColorFactor": [*rho, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
            "extras": {"ambient": [0.0, 0.0, 0.0], "diffuse": [c / math.pi for c in rho],
                       "specular": [0.0, 0.0, 0.0], "shininess": 1.0},
        })
        gl_meshes.append({"name": m["name"], "primitives": [{
            "attributes": {"POSITION": pos, "NORMAL": nrm}, "indices": idx,
            "material": len(materials) - 1, "mode": 4}]})
        nodes.append({"name": m["name"], "mesh": len(gl_meshes) - 1})

    nodes.append({"name": "Camera", "camera": 0,
                  "matrix": [float(v) for v in cam_world.T.reshape(-1)]})   # column-major
    nodes.append({"name": "Light", "translation": [float(v) for v in light["position"]],
                  "extensions": {"KHR_lights_punctual": {"light": 0}}})
    i = light["intensity"]
    gltf = {
        "asset": {"version": "2.0", "generator": "strahl bench/make_scene.py"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "scene": 0,
        "scenes": [{"name": "bench", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": gl_meshes,
        "materials": materials,
        "cameras": [{"type": "perspective", "name": "Camera",
                     "perspective": {"yfov": yfov, "aspectRatio": WIDTH / HEIGHT, "znear": 0.01}}],
        "extensions": {"KHR_lights_punctual": {"lights": [{
            "name": "Light", "type": "point", "color": [1.0, 1.0, 1.0],
            # photometric: 683 * I cd maps to diffuse = I by the contract's
            # /683; the extras below say the same without any mapping.
            "intensity": 683.0 * i,
            "extras": {"ambient": [0.0, 0.0, 0.0], "diffuse": [i, i, i], "specular": [i, i, i],
                       "constAtt": 0.0, "linAtt": 0.0, "quadAtt": 1.0},
        }]}},
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": sum(len(b) for b in bin_parts)}],
    }
    js = json.dumps(gltf, separators=(",", ":")).encode("utf-8")
    js += b" " * (-len(js) % 4)
    binary = b"".join(bin_parts)
    total = 12 + 8 + len(js) + 8 + len(binary)
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, total))
        f.write(struct.pack("<II", len(js), 0x4E4F534A))
        f.write(js)
        f.write(struct.pack("<II", len(binary), 0x004E4942))
        f.write(binary)
    os.replace(tmp, path)


def write_ply(path, positions, normals, indices):
    """Binary little-endian PLY: float x y z nx ny nz, uchar/uint faces."""
    n, m = len(positions), len(indices)
    header = ("ply\nformat binary_little_endian 1.0\ncomment strahl bench/make_scene.py\n"
              f"element vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
              "property float nx\nproperty float ny\nproperty float nz\n"
              f"element face {m}\nproperty list uchar uint vertex_indices\nend_header\n").encode("ascii")
    verts = np.concatenate([positions, normals], axis=1).astype("<f4")
    faces = np.zeros(m, dtype=[("n", "u1"), ("i", "<u4", 3)])
    faces["n"] = 3
    faces["i"] = indices
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(header)
        f.write(verts.tobytes())
        f.write(faces.tobytes())
    os.replace(tmp, path)


def write_mitsuba_xml(path, to_world, yfov_deg, light):
    mat = " ".join(f"{v:.17g}" for v in to_world.reshape(-1))   # row-major, as Mitsuba reads it
    lx, ly, lz = light["position"]
    i = light["intensity"]

    def bsdf(rho):
        return ('<bsdf type="twosided"><bsdf type="diffuse">'
                f'<rgb name="reflectance" value="{rho[0]:.9g}, {rho[1]:.9g}, {rho[2]:.9g}"/>'
                '</bsdf></bsdf>')

    xml = f"""<?xml version="1.0" encoding="utf-8"?>
<!-- Written by strahl's bench/make_scene.py: the same scene as dragon.glb. -->
<scene version="3.0.0">
    <default name="spp" value="1"/>
    <default name="jitter" value="false"/>
    <integrator type="direct">
        <integer name="emitter_samples" value="1"/>
        <integer name="bsdf_samples" value="0"/>
    </integrator>
    <sensor type="perspective">
        <string name="fov_axis" value="y"/>
        <float name="fov" value="{yfov_deg:.17g}"/>
        <float name="near_clip" value="0.01"/>
        <float name="far_clip" value="1000"/>
        <transform name="to_world">
            <matrix value="{mat}"/>
        </transform>
        <sampler type="stratified">
            <integer name="sample_count" value="$spp"/>
            <boolean name="jitter" value="$jitter"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="{WIDTH}"/>
            <integer name="height" value="{HEIGHT}"/>
            <string name="pixel_format" value="rgb"/>
            <string name="component_format" value="float32"/>
            <rfilter type="box"/>
        </film>
    </sensor>
    <emitter type="point">
        <point name="position" x="{lx:.17g}" y="{ly:.17g}" z="{lz:.17g}"/>
        <rgb name="intensity" value="{i:.9g}, {i:.9g}, {i:.9g}"/>
    </emitter>
    <shape type="ply">
        <string name="filename" value="dragon.ply"/>
        {bsdf(RHO_DRAGON)}
    </shape>
    <shape type="ply">
        <string name="filename" value="ground.ply"/>
        {bsdf(RHO_GROUND)}
    </shape>
</scene>
"""
    with open(path, "w") as f:
        f.write(xml)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dragon", default=DEFAULT_DRAGON, help="dragon_vrip.glb (default: %(default)s)")
    ap.add_argument("--out", default=DEFAULT_OUT, help="output folder (default: %(default)s)")
    args = ap.parse_args()
    if not os.path.exists(args.dragon):
        sys.exit(f"missing {args.dragon}: the dragon comes from shared/assets/large/stanford-dragon/")
    os.makedirs(args.out, exist_ok=True)

    p, tri = read_glb(args.dragon)
    # scale to DRAGON_LENGTH along x, centre in x and z, stand it on y = 0
    lo, hi = p.astype(np.float64).min(axis=0), p.astype(np.float64).max(axis=0)
    s = DRAGON_LENGTH / (hi[0] - lo[0])
    shift = np.array([-(lo[0] + hi[0]) / 2, -lo[1], -(lo[2] + hi[2]) / 2])
    p = ((p.astype(np.float64) + shift) * s).astype(np.float32)
    n, bad = smooth_normals(p, tri)

    g = GROUND_HALF
    gp = np.array([[-g, 0, -g], [g, 0, -g], [g, 0, g], [-g, 0, g]], dtype=np.float32)
    gn = np.tile(np.array([[0, 1, 0]], dtype=np.float32), (4, 1))
    gi = np.array([[0, 2, 1], [0, 3, 2]], dtype=np.uint32)   # counter-clockwise seen from +y

    cam = camera_matrix()
    yfov = math.radians(YFOV_DEG)
    light = {"position": LIGHT_POS, "intensity": LIGHT_I}
    write_glb(os.path.join(args.out, "dragon.glb"),
              [{"name": "dragon", "positions": p, "normals": n, "indices": tri, "rho": RHO_DRAGON},
               {"name": "ground", "positions": gp, "normals": gn, "indices": gi, "rho": RHO_GROUND}],
              cam, yfov, light)
    write_ply(os.path.join(args.out, "dragon.ply"), p, n, tri)
    write_ply(os.path.join(args.out, "ground.ply"), gp, gn, gi)
    write_mitsuba_xml(os.path.join(args.out, "dragon_mitsuba.xml"), mitsuba_to_world(cam), YFOV_DEG, light)
    with open(os.path.join(args.out, "scene.json"), "w") as f:
        json.dump({"width": WIDTH, "height": HEIGHT, "yfov": yfov, "camera_world": cam.tolist(),
                   "light_position": LIGHT_POS.tolist(), "light_intensity": LIGHT_I,
                   "dragon_triangles": int(len(tri)), "triangles": int(len(tri) + len(gi)),
                   "dragon_vertices": int(len(p))}, f, indent=1)
    print(f"dragon: {len(p)} vertices, {len(tri)} triangles ({bad} vertices without a normal got +Y); "
          f"bounds {p.min(axis=0).round(3).tolist()} .. {p.max(axis=0).round(3).tolist()}")
    print(f"wrote dragon.glb, dragon_mitsuba.xml, dragon.ply, ground.ply, scene.json in {args.out}")


if __name__ == "__main__":
    main()
