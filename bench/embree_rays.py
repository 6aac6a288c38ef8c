#!/usr/bin/env python3
"""Embree 4 ray throughput on the benchmark's rays (issue 7), through PyPI
`embreex` (pip install embreex).

The rays are those strahl traces for `--spp 1`: one camera ray through each
pixel center of the 1920x1080 image, by the camera model of
SCENE_CONTRACT.md, then one shadow ray per hit toward the point light
(offset along the geometric normal, to the light's distance).

Which Embree API: embreex 4.4.0 (the version this was written against)
wraps only the single-ray calls: EmbreeScene.run() loops in Cython over the
rays and calls rtcIntersect1 (query INTERSECT/DISTANCE) or rtcOccluded1
(query OCCLUDED) once per ray, on the calling thread: so the numbers below
are Embree's single-ray throughput on ONE thread, plus the small per-ray
cost of that loop (copying each ray in and its hit out of numpy arrays).
The scene is committed with RTC_SCENE_FLAG_NONE (Embree's fast default)
unless --robust.

Needs make_scene.py's output (target/bench/dragon.ply, ground.ply,
scene.json). With --shade it also shades the hits by the contract
(Phong diffuse only, as in the benchmark scene) and writes
target/bench/embree.exr, an image built from Embree's hits that can be put
beside strahl's and Mitsuba's (run.py compares it with Mitsuba's).
"""
import argparse
import json
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.dont_write_bytecode = True   # no bench/__pycache__ in the work tree
sys.path.insert(0, HERE)
import make_scene  # noqa: E402  (the scene's numbers: materials)

BENCH = os.path.join(REPO, "target", "bench")


def read_ply(path):
    """Reads the binary PLY that make_scene.py writes."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").split("\n")
    nv = int(next(l for l in header if l.startswith("element vertex")).split()[2])
    nf = int(next(l for l in header if l.startswith("element face")).split()[2])
    verts = np.frombuffer(data, dtype="<f4", count=nv * 6, offset=end).reshape(nv, 6)
    faces = np.frombuffer(data, dtype=[("n", "u1"), ("i", "<u4", 3)], count=nf, offset=end + nv * 24)
    if (faces["n"] != 3).any():
        sys.exit(f"{path}: only triangles expected")
    return verts[:, :3].copy(), verts[:, 3:].copy(), faces["i"].astype(np.uint32)


def camera_rays(scene):
    """Origins and directions (float32) of the pixel-center camera rays,
    row by row from the top, by the contract's perspective model."""
    w, h = scene["width"], scene["height"]
    t = math.tan(scene["yfov"] / 2)
    i = np.arange(w, dtype=np.float64)
    j = np.arange(h, dtype=np.float64)
    x = (2 * (i + 0.5) / w - 1) * t * w / h
    y = (1 - 2 * (j + 0.5) / h) * t
    d = np.empty((h, w, 3))
    d[..., 0] = x[None, :]
    d[..., 1] = y[:, None]
    d[..., 2] = -1.0
    m = np.asarray(scene["camera_world"])
    d = d.reshape(-1, 3) @ m[:3, :3].T
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    o = np.broadcast_to(m[:3, 3], d.shape)
    return np.ascontiguousarray(o, dtype=np.float32), np.ascontiguousarray(d, dtype=np.float32)


def offset_origin(p, n):
    """Moves points p off their surface along the normals n (any length),
    as strahl's accel::offset_ray_origin does (Waechter & Binder, Ray Tracing
    Gems ch. 6: 256 ulps per unit normal, 1/65536 near the origin)."""
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    near = np.abs(p) < 1.0 / 32.0
    of_i = (256.0 * n).astype(np.int32)
    bits = p.astype(np.float32).view(np.int32)
    moved = np.where(p < 0, bits - of_i, bits + of_i).view(np.float32)
    return np.where(near, p + np.float32(1.0 / 65536.0) * n, moved).astype(np.float32)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench-dir", default=BENCH, help="make_scene.py's output folder (default: %(default)s)")
    ap.add_argument("--repeat", type=int, default=3, help="time each ray batch this many times, report the median")
    ap.add_argument("--robust", action="store_true", help="commit with RTC_SCENE_FLAG_ROBUST")
    ap.add_argument("--shade", action="store_true", help="also write embree.exr (the contract's shading of Embree's hits)")
    ap.add_argument("--json", help="write the numbers to this JSON file")
    args = ap.parse_args()

    try:
        from embreex import rtcore_scene, mesh_construction
    except ImportError as e:
        sys.exit(f"embreex is missing ({e}): pip install embreex")
    try:
        from importlib.metadata import version
        embreex_version = version("embreex")
    except Exception:
        embreex_version = "?"

    with open(os.path.join(args.bench_dir, "scene.json")) as f:
        scene = json.load(f)
    meshes = [read_ply(os.path.join(args.bench_dir, name)) for name in ("dragon.ply", "ground.ply")]
    ntri = sum(len(m[2]) for m in meshes)

    t0 = time.perf_counter()
    es = rtcore_scene.EmbreeScene(robust=args.robust)
    for p, _, tri in meshes:          # geomID 0: dragon, 1: ground
        mesh_construction.TriangleMesh(es, p, tri)
    # run() commits the scene (builds the BVH) on its first call.
    es.run(np.zeros((1, 3), np.float32), np.array([[0, 0, 1]], np.float32))
    t_build = time.perf_counter() - t0

    org, dirs = camera_rays(scene)
    n_primary = len(org)

    def timed(fn):
        times, out = [], None
        for _ in range(max(1, args.repeat)):
            t = time.perf_counter()
            out = fn()
            times.append(time.perf_counter() - t)
        return out, float(np.median(times)), times

    hit, t_primary, tp_all = timed(lambda: es.run(org, dirs, output=True))
    prim = hit["primID"]
    hits = prim >= 0
    n_hits = int(hits.sum())

    # shadow rays from every hit toward the light
    o_h, d_h = org[hits].astype(np.float64), dirs[hits].astype(np.float64)
    p = (o_h + hit["tfar"][hits, None].astype(np.float64) * d_h).astype(np.float32)
    ng = hit["Ng"][hits].astype(np.float64)
    ng = np.where((np.sum(ng * d_h, axis=1) > 0)[:, None], -ng, ng)     # toward the viewer
    light = np.asarray(scene["light_position"], dtype=np.float64)
    s_org = offset_origin(p, ng)
    to_light = light - s_org.astype(np.float64)
    dist = np.linalg.norm(to_light, axis=1)
    s_dir = (to_light / dist[:, None]).astype(np.float32)
    s_far = dist.astype(np.float32)
    occ, t_shadow, ts_all = timed(lambda: es.run(s_org, s_dir, dists=s_far.copy(), query="OCCLUDED"))
    occluded = occ == 0             # embreex: 0 where occluded, -1 where not
    n_shadow = len(s_org)

    total = n_primary + n_shadow
    res = {
        "embreex": embreex_version,
        "robust": bool(args.robust),
        "threads": 1,
        "triangles": ntri,
        "build_s": t_build,
        "primary_rays": n_primary,
        "primary_s": t_primary,
        "primary_mrays_s": n_primary / t_primary / 1e6,
        "hits": n_hits,
        "hits_dragon": int((hit["geomID"] == 0).sum()),
        "hits_ground": int((hit["geomID"] == 1).sum()),
        "shadow_rays": n_shadow,
        "shadow_s": t_shadow,
        "shadow_mrays_s": n_shadow / t_shadow / 1e6,
        "occluded": int(occluded.sum()),
        "total_rays": total,
        "total_s": t_primary + t_shadow,
        "total_mrays_s": total / (t_primary + t_shadow) / 1e6,
        "primary_times": tp_all,
        "shadow_times": ts_all,
    }
    print(f"Embree {embreex_version and 'via embreex ' + embreex_version}, single-ray API "
          f"(rtcIntersect1 / rtcOccluded1), 1 thread, scene flags {'ROBUST' if args.robust else 'NONE'}")
    print(f"  scene: {ntri} triangles, BVH build (commit) {t_build:.3f} s")
    print(f"  primary: {n_primary} rays in {t_primary:.3f} s = {res['primary_mrays_s']:.2f} Mrays/s; "
          f"hits {n_hits} (dragon {res['hits_dragon']}, ground {res['hits_ground']})")
    print(f"  shadow:  {n_shadow} rays in {t_shadow:.3f} s = {res['shadow_mrays_s']:.2f} Mrays/s; "
          f"occluded {res['occluded']}")
    print(f"  total:   {total} rays in {res['total_s']:.3f} s = {res['total_mrays_s']:.2f} Mrays/s "
          f"(median of {max(1, args.repeat)} runs each)")

    if args.shade:
        # The contract's shading for the benchmark scene: O_d * I_d * (n.l) / d^2
        # where the light is visible, n the interpolated vertex normal
        # flipped toward the viewer. (specular and ambient are 0 there.)
        idx = np.nonzero(hits)[0]
        geom = hit["geomID"][hits]
        u, v = hit["u"][hits].astype(np.float64), hit["v"][hits].astype(np.float64)
        n = np.zeros((len(idx), 3))
        albedo = np.zeros((len(idx), 3))
        for g, ((_, nrm, tri), rho) in enumerate(zip(meshes, (make_scene.RHO_DRAGON, make_scene.RHO_GROUND))):
            sel = geom == g
            t = tri[prim[hits][sel]]
            nn = nrm.astype(np.float64)
            n[sel] = ((1 - u[sel] - v[sel])[:, None] * nn[t[:, 0]] + u[sel, None] * nn[t[:, 1]]
                      + v[sel, None] * nn[t[:, 2]])
            albedo[sel] = np.asarray(rho, dtype=np.float32) / np.float32(math.pi)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        n = np.where((np.sum(n * d_h, axis=1) > 0)[:, None], -n, n)
        l_vec = light - p.astype(np.float64)
        d2 = np.sum(l_vec * l_vec, axis=1)
        ndl = np.sum(n * l_vec, axis=1) / np.sqrt(d2)
        lit = (ndl > 0) & ~occluded
        color = np.where(lit[:, None], albedo * scene["light_intensity"] * ndl[:, None] / d2[:, None], 0.0)
        img = np.zeros((n_primary, 3), dtype=np.float32)
        img[idx] = color
        img = img.reshape(scene["height"], scene["width"], 3)
        alpha = hits.reshape(scene["height"], scene["width"]).astype(np.float32)
        import OpenEXR
        header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
        out = os.path.join(args.bench_dir, "embree.exr")
        with OpenEXR.File(header, {"RGB": img, "A": alpha}) as f:
            f.write(out)
        print(f"  wrote {out} (the contract's shading of Embree's hits)")

    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
