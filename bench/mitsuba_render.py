#!/usr/bin/env python3
"""One whole Mitsuba 3 render, as the benchmark times it: import, load the
XML scene, render (its JIT compilation included), write the EXR.

    python3 bench/mitsuba_render.py SCENE.xml OUT.exr --threads T [--spp N] [--variant llvm_ad_rgb]

Samples: N = 1 is the pixel center (stratified, jitter off); N > 1 is the
stratified sampler jittered (the XML's `spp` and `jitter` parameters), as
strahl samples a pixel. The render time is Mitsuba's own timing of
`mi.render` (with its JIT compilation and a final sync).

Thread count: Dr.Jit's thread pool (nanothread), which Mitsuba's LLVM
variants and its scene loading use, is set with drjit.set_thread_count(T)
before anything else runs (T counts the calling thread: 1 = no worker).
The EXR write of Mitsuba 3.9.1 was seen to hang with a single Dr.Jit
thread, so the pool is raised to 2 for the write when T = 1 (the write is
a small part of the time: this is said in the summary line).

Prints one summary line on stderr:
    mitsuba: import X s, load X s, render X s, write X s, total X s (threads T, write threads W)
"""
import argparse
import sys
import time

t0 = time.perf_counter()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("output")
    ap.add_argument("--threads", type=int, default=0, help="Dr.Jit threads (0: all cores)")
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--spp", type=int, default=1, help="samples per pixel (default 1)")
    args = ap.parse_args()

    import drjit as dr
    import mitsuba as mi
    if args.threads > 0:
        dr.set_thread_count(args.threads)
    mi.set_variant(args.variant)
    t1 = time.perf_counter()

    scene = mi.load_file(args.scene, spp=str(args.spp), jitter="true" if args.spp > 1 else "false")
    t2 = time.perf_counter()

    image = mi.render(scene, spp=args.spp)
    dr.eval(image)
    dr.sync_thread()
    t3 = time.perf_counter()

    write_threads = dr.thread_count()
    if write_threads < 2:
        dr.set_thread_count(2)
        write_threads = 2
    mi.Bitmap(image).write(args.output)
    t4 = time.perf_counter()

    print(f"mitsuba: import {t1 - t0:.3f} s, load {t2 - t1:.3f} s, render {t3 - t2:.3f} s, "
          f"write {t4 - t3:.3f} s, total {t4 - t0:.3f} s (threads {args.threads or 'all'}, "
          f"write threads {write_threads})", file=sys.stderr)


if __name__ == "__main__":
    main()
