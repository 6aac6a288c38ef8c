#!/usr/bin/env python3
"""Alternating whole-process runs of several strahl binaries on the bench
scene (A B C A B C ...), medians of wall time and of the render stage.

    python3 bench/ab.py OLD,NEW SPP THREADS RUNS [extra render flags]
    python3 bench/ab.py /tmp/strahl-old,target/release/strahl 16 2 5

Needs target/bench/dragon.glb (python3 bench/make_scene.py). Run it only
on a quiet machine (load under 0.3, nothing compiling).
"""
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

root = Path(__file__).resolve().parent.parent
bins = sys.argv[1].split(",")
spp, threads, runs = sys.argv[2], sys.argv[3], int(sys.argv[4])
extra = sys.argv[5:]
scene = root / "target/bench/dragon.glb"
out = root / "target/bench/ab.exr"
wall = {b: [] for b in bins}
stage = {b: [] for b in bins}
for _ in range(runs):
    for b in bins:
        cmd = [b, "render", str(scene), "-o", str(out), "--width", "1920", "--height", "1080",
               "--spp", spp, "--threads", threads] + extra
        t = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True, check=True)
        wall[b].append(time.perf_counter() - t)
        m = re.search(r"render ([0-9.]+) s", p.stderr)
        stage[b].append(float(m.group(1)) if m else float("nan"))
for b in bins:
    w = wall[b]
    print(f"{b}: spp {spp}, T {threads}: wall median {statistics.median(w):.3f} s "
          f"(min {min(w):.3f}, max {max(w):.3f}); render stage median {statistics.median(stage[b]):.3f} s")
