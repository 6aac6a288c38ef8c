#!/usr/bin/env python3
"""Embree 4 (PyPI `embreex`, single-ray queries, 1 thread) on the rays the
Rust benchmark fires, for a throughput reference.

    BENCH_DUMP=/tmp/rays cargo bench -p strahl-accel --bench rays
    pip install embreex
    python3 crates/accel/benches/embree_rays.py /tmp/rays [runs]

Reads <scene>.tris.f32 (9 floats per triangle) and <scene>.primary.f32 /
<scene>.shadow.f32 (origin, direction: 6 floats per ray; shadow rays end
at t = 1) as written by the Rust benchmark, and prints medians.
"""
import glob
import os
import statistics
import sys
import time

import numpy as np
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh


def median_time(runs, f):
    ts = []
    for _ in range(runs):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts)


def main():
    folder = sys.argv[1]
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    print(f"Embree (embreex) single-ray, 1 thread, medians of {runs} runs")
    for tri_file in sorted(glob.glob(os.path.join(folder, "*.tris.f32"))):
        tag = os.path.basename(tri_file).split(".")[0]
        tris = np.fromfile(tri_file, dtype=np.float32).reshape(-1, 3, 3)
        prim = np.fromfile(os.path.join(folder, f"{tag}.primary.f32"), dtype=np.float32).reshape(-1, 6)
        shad = np.fromfile(os.path.join(folder, f"{tag}.shadow.f32"), dtype=np.float32).reshape(-1, 6)
        po, pd = np.ascontiguousarray(prim[:, :3]), np.ascontiguousarray(prim[:, 3:])
        so, sd = np.ascontiguousarray(shad[:, :3]), np.ascontiguousarray(shad[:, 3:])
        ones = np.ones(len(shad), dtype=np.float32)

        def build():
            scene = rtcs.EmbreeScene()
            TriangleMesh(scene, tris)
            # Embree builds lazily, on the first query.
            scene.run(po[:1], pd[:1])
            return scene

        build_s = median_time(min(runs, 3), build)
        scene = build()
        hits = int((scene.run(po, pd) >= 0).sum())
        blocked = int((scene.run(so, sd, query="OCCLUDED", dists=ones) >= 0).sum())
        tp = median_time(runs, lambda: scene.run(po, pd))
        ts = median_time(runs, lambda: scene.run(so, sd, query="OCCLUDED", dists=ones))
        mix = (len(prim) + len(shad)) / (tp + ts) / 1e6
        print(
            f"{tag:<12} {len(tris)} triangles: build {build_s:.3f} s, "
            f"primary {len(prim) / tp / 1e6:.2f} Mrays/s ({hits} hits), "
            f"shadow {len(shad) / ts / 1e6:.2f} Mrays/s ({blocked} blocked), mix {mix:.2f} Mrays/s"
        )


if __name__ == "__main__":
    main()
