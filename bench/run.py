#!/usr/bin/env python3
"""strahl vs Mitsuba 3 (llvm_ad_rgb) on the dragon scene, whole process
each, run alternately A B A B ... in one run (issue 7).

    cargo build --release            # run.py builds nothing
    python3 bench/run.py [--runs 5] [--spp 1,16] [--threads 1,2] [--strahl target/release/strahl]

Steps:
  1. checks what is needed and says what is missing (installs nothing);
  2. writes the scene with make_scene.py if target/bench/ lacks it (or it
     is older than make_scene.py);
  3. one untimed warm-up run of each (file cache; Dr.Jit's on-disk kernel
     cache ~/.drjit, which any Mitsuba user also has warm after one render);
  4. for each sample count S (1: the pixel center; 16: stratified and
     jittered in both) and thread count T, N times: strahl render ...
     --spp S --threads T, then python3 bench/mitsuba_render.py ... --spp S
     --threads T; the wall time of each
     whole process (start to exit), its CPU time and peak RSS (on a shared
     machine, --wait-idle S waits up to S s before each pair for idle CPUs);
  5. prints medians, min/max, the ratio strahl/Mitsuba of the medians, the
     stage breakdown from strahl's summary line and Mitsuba's, and each
     program's render-stage rays per second (the rays strahl traced, camera
     + shadow, over each program's own render time: Mitsuba's direct
     integrator traces the same camera rays and one shadow ray per hit);
  6. unless --no-embree, runs embree_rays.py --shade for the ray-throughput
     ratio (and embree.exr, the contract's shading of Embree's hits);
  7. compares strahl.exr with mitsuba.exr pixel by pixel for each S (at
     16 spp the two sample patterns differ: edges and shadow borders differ
     by noise; the median ratio on lit pixels shows the converged images
     agree), and both with embree.exr at 1 spp.
Results also go to target/bench/results.json.
"""
import argparse
import importlib.util
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
BENCH = os.path.join(REPO, "target", "bench")
sys.dont_write_bytecode = True   # no bench/__pycache__ in the work tree
sys.path.insert(0, HERE)

STRAHL_LINE = re.compile(
    r"load ([\d.]+) s, BVH ([\d.]+) s, render ([\d.]+) s \(([\d.]+) Mrays/s\), write ([\d.]+) s")
MITSUBA_LINE = re.compile(
    r"mitsuba: import ([\d.]+) s, load ([\d.]+) s, render ([\d.]+) s, write ([\d.]+) s, total ([\d.]+) s")


def check(args):
    """Returns a list of what is missing, each with how to get it."""
    missing = []
    for module, how in (("numpy", "pip install numpy"), ("OpenEXR", "pip install OpenEXR")):
        if importlib.util.find_spec(module) is None:
            missing.append(f"Python module {module}: {how}")
    if not args.no_mitsuba:
        if importlib.util.find_spec("mitsuba") is None:
            missing.append("Python module mitsuba: pip install mitsuba")
        else:
            probe = subprocess.run(
                [sys.executable, "-c", f"import mitsuba as mi; mi.set_variant({args.variant!r})"],
                capture_output=True, text=True)
            if probe.returncode != 0:
                tail = (probe.stderr.strip().splitlines() or ["?"])[-1]
                missing.append(f"Mitsuba variant {args.variant} does not start ({tail}): "
                               "its LLVM backend needs libLLVM: apt-get install libllvm19")
    if not args.no_embree and importlib.util.find_spec("embreex") is None:
        missing.append("Python module embreex (Embree 4): pip install embreex  (or pass --no-embree)")
    if not (os.path.isfile(args.strahl) and os.access(args.strahl, os.X_OK)):
        missing.append(f"strahl binary {args.strahl}: run `cargo build --release` first (or pass --strahl PATH)")
    if not os.path.exists(args.dragon):
        missing.append(f"the dragon {args.dragon} (shared/assets/large/stanford-dragon/)")
    return missing


def ensure_scene(args):
    need = ["dragon.glb", "dragon_mitsuba.xml", "dragon.ply", "ground.ply", "scene.json"]
    script = os.path.join(HERE, "make_scene.py")
    stale = any(not os.path.exists(os.path.join(BENCH, f)) or
                os.path.getmtime(os.path.join(BENCH, f)) < os.path.getmtime(script) for f in need)
    if stale or args.make_scene:
        print("writing the scene: bench/make_scene.py", flush=True)
        subprocess.run([sys.executable, script, "--dragon", args.dragon, "--out", BENCH], check=True)


def run_process(cmd, timeout):
    """Runs cmd to its end; returns (wall s, cpu s, peak RSS MiB, rc, stderr)."""
    with tempfile.TemporaryFile(mode="w+") as err:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, cwd=REPO)
        deadline = t0 + timeout
        while True:
            pid, status, ru = os.wait4(p.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() > deadline:
                p.kill()
                pid, status, ru = os.wait4(p.pid, 0)
                break
            time.sleep(0.002)
        wall = time.perf_counter() - t0
        p.returncode = os.waitstatus_to_exitcode(status)
        err.seek(0)
        text = err.read()
    return wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024.0, p.returncode, text


def cpu_idle(seconds=1.0):
    """Fraction of CPU time idle over the next `seconds` (Linux /proc/stat;
    None elsewhere)."""
    def read():
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:8]]
        return v[3] + v[4], sum(v)          # idle + iowait, total
    try:
        i0, t0 = read()
        time.sleep(seconds)
        i1, t1 = read()
    except OSError:
        return None
    return (i1 - i0) / max(1, t1 - t0)


def wait_for_idle(limit_s, want=0.8):
    """Waits up to limit_s for a second in which the CPUs are >= want idle.
    Returns the idle fraction last seen."""
    end = time.perf_counter() + limit_s
    idle = cpu_idle()
    while idle is not None and idle < want and time.perf_counter() < end:
        idle = cpu_idle()
    return idle


def stats(xs):
    return {"median": statistics.median(xs), "min": min(xs), "max": max(xs), "all": xs}


def fmt(s):
    return f"{s['median']:.3f} s (min {s['min']:.3f}, max {s['max']:.3f})"


def compare_images(report, spp=1):
    import numpy as np
    import benchimg as bi
    files = {k: os.path.join(BENCH, f"{k}.exr") for k in ("strahl", "mitsuba", "embree")}
    if spp != 1:
        files = {k: os.path.join(BENCH, f"{k}_spp{spp}.exr") for k in ("strahl", "mitsuba")}
    imgs = {k: bi.read_exr(p) for k, p in files.items() if os.path.exists(p)}
    for k, (rgb, _) in imgs.items():
        bi.write_png(os.path.join(BENCH, f"{k}.png"), rgb)
    if "strahl" in imgs and imgs["strahl"][1] is not None:
        covered = imgs["strahl"][1] > 0
    elif "embree" in imgs:
        covered = imgs["embree"][1] > 0
    else:
        covered = None
    border = bi.silhouette_border(covered) if covered is not None else None
    print(f"\nimage comparison at {spp} spp (a pixel is 'off' where a channel differs by > 1e-3 * (1 + |ref|)):")
    pairs = [("strahl", "mitsuba"), ("strahl", "embree"), ("embree", "mitsuba")]
    out = {}
    for test, ref in pairs:
        if test not in imgs or ref not in imgs:
            continue
        a, b = imgs[test][0], imgs[ref][0]
        if a.shape != b.shape:
            print(f"  {test} vs {ref}: different sizes {a.shape} vs {b.shape}")
            continue
        res_all = bi.compare(a, b)
        res = bi.compare(a, b, mask=None if border is None else ~border)
        sa, sb = a.sum(-1), b.sum(-1)
        off = res["off_mask"]
        shadow = off & ((sa == 0) != (sb == 0))       # lit in one, black in the other
        lit = (sa > 1e-3) & (sb > 1e-3)
        ratio = float(np.median(sa[lit] / sb[lit])) if lit.any() else float("nan")
        entry = {k: v for k, v in res.items() if k != "off_mask"}
        entry.update({"off_with_border": res_all["off"], "off_shadow_decisions": int(shadow.sum()),
                      "off_other": int((off & ~shadow).sum()), "median_ratio_lit": ratio,
                      "border_pixels_excluded": int(border.sum()) if border is not None else 0})
        out[f"{test}_vs_{ref}_spp{spp}"] = entry
        print(f"  {test} vs {ref}: RMSE {entry['rmse']:.3g}, max |err| {entry['max_abs']:.3g} "
              f"(mean of {ref} {entry['mean_ref']:.3g}), median ratio on lit pixels {ratio:.6f}")
        print(f"    off: {entry['off']} of {entry['pixels']} pixels ({100 * entry['off_fraction']:.3f} %) "
              f"outside a 1-pixel silhouette border ({entry['off_with_border']} with it); "
              f"of these {entry['off_shadow_decisions']} are shadow decisions (lit in one, black in the other), "
              f"{entry['off_other']} other")
        diff = np.abs(a - b).max(-1)
        bi.write_png(os.path.join(BENCH, f"diff_{test}_{ref}_spp{spp}.png"), np.repeat((diff * 10)[..., None], 3, -1))
    report.setdefault("images", {}).update(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--strahl", default=os.path.join(REPO, "target", "release", "strahl"),
                    help="the strahl binary (default: %(default)s)")
    ap.add_argument("--runs", type=int, default=5, help="timed runs of each per thread count (default 5)")
    ap.add_argument("--threads", default="1,2", help="thread counts, comma-separated (default 1,2)")
    ap.add_argument("--spp", default="1,16", help="samples per pixel, comma-separated (default 1,16)")
    ap.add_argument("--variant", default="llvm_ad_rgb", help="Mitsuba variant (default llvm_ad_rgb)")
    ap.add_argument("--dragon", default=os.path.join(REPO, "..", "shared", "assets", "large",
                                                     "stanford-dragon", "dragon_vrip.glb"))
    ap.add_argument("--make-scene", action="store_true", help="rewrite the scene even if it is there")
    ap.add_argument("--no-mitsuba", action="store_true", help="time strahl only")
    ap.add_argument("--no-embree", action="store_true", help="skip embree_rays.py")
    ap.add_argument("--timeout", type=float, default=300, help="seconds allowed per process")
    ap.add_argument("--wait-idle", type=float, default=0, metavar="S",
                    help="before each A B pair, wait up to S seconds for a second in which the CPUs are "
                         ">= 80%% idle (for a shared machine; default 0: don't wait)")
    args = ap.parse_args()
    args.strahl = os.path.abspath(args.strahl)
    threads = [int(t) for t in args.threads.split(",") if t.strip()]
    spps = [int(t) for t in args.spp.split(",") if t.strip()]

    missing = check(args)
    if missing:
        print("missing:\n  " + "\n  ".join(missing), file=sys.stderr)
        print("see bench/README.md for the setup", file=sys.stderr)
        return 2
    ensure_scene(args)

    glb = os.path.join(BENCH, "dragon.glb")
    xml = os.path.join(BENCH, "dragon_mitsuba.xml")
    def out(name, spp):
        return os.path.join(BENCH, f"{name}.exr" if spp == 1 else f"{name}_spp{spp}.exr")

    def strahl_cmd(t, spp):
        return [args.strahl, "render", glb, "-o", out("strahl", spp), "--width", "1920", "--height", "1080",
                "--spp", str(spp), "--threads", str(t)]

    def mitsuba_cmd(t, spp):
        return [sys.executable, os.path.join(HERE, "mitsuba_render.py"), xml, out("mitsuba", spp),
                "--threads", str(t), "--spp", str(spp), "--variant", args.variant]

    ncpu = os.cpu_count()
    report = {"machine": {"cpus": ncpu, "load_before": os.getloadavg()}, "runs": args.runs, "threads": {}}
    print(f"machine: {ncpu} CPUs, load average {os.getloadavg()[0]:.2f} (noisy above {ncpu})")
    print(f"strahl: {args.strahl}\nMitsuba {args.variant} via bench/mitsuba_render.py\n")

    def one(name, cmd):
        wall, cpu, rss, rc, err = run_process(cmd, args.timeout)
        if rc != 0:
            print(f"{name} failed (exit {rc}): {' '.join(cmd)}\n{err.strip()[-2000:]}", file=sys.stderr)
            sys.exit(1)
        return wall, cpu, rss, err

    print("warm-up (untimed) ...", flush=True)
    for spp in spps:
        one("strahl", strahl_cmd(max(threads), spp))
        if not args.no_mitsuba:
            one("mitsuba", mitsuba_cmd(max(threads), spp))

    for spp, t in [(spp, t) for spp in spps for t in threads]:
        rows = {"strahl": [], "mitsuba": []}
        for k in range(args.runs):
            idle = wait_for_idle(args.wait_idle) if args.wait_idle > 0 else None
            wall, cpu, rss, err = one("strahl", strahl_cmd(t, spp))
            m = STRAHL_LINE.search(err)
            rows["strahl"].append({"wall": wall, "cpu": cpu, "rss_mib": rss,
                                   "stages": [float(x) for x in m.groups()] if m else None})
            line = f"  {spp} spp T={t} run {k + 1}/{args.runs}: strahl {wall:.3f} s (CPU/wall {cpu / wall:.2f})"
            if not args.no_mitsuba:
                wall, cpu, rss, err = one("mitsuba", mitsuba_cmd(t, spp))
                m = MITSUBA_LINE.search(err)
                rows["mitsuba"].append({"wall": wall, "cpu": cpu, "rss_mib": rss,
                                        "stages": [float(x) for x in m.groups()] if m else None})
                line += f", mitsuba {wall:.3f} s (CPU/wall {cpu / wall:.2f})"
            load = os.getloadavg()[0]
            report["machine"].setdefault("load_during", []).append(load)
            idle_note = f", CPUs {100 * idle:.0f} % idle before" if idle is not None else ""
            print(f"{line}, load {load:.2f}{idle_note}", flush=True)
        report["threads"][f"{spp} spp, T={t}"] = rows

    with open(os.path.join(BENCH, "scene.json")) as f:
        mtri = json.load(f)["triangles"] / 1e6
    print(f"\nwhole-process wall time, {args.runs} alternating runs each (median, min, max):")
    loads = report["machine"].get("load_during", [])
    if loads and max(loads) > ncpu:
        print(f"NOTE: the load average reached {max(loads):.2f} on {ncpu} CPUs during the runs: other work shared "
              f"the CPUs, so the times (above all those of T > 1; see CPU/wall) are noisy")
    for key, rows in report["threads"].items():
        t = int(key.split("T=")[1])
        s = stats([r["wall"] for r in rows["strahl"]])
        rays = None
        print(f"{key}: strahl  {fmt(s)}, CPU/wall {statistics.median(r['cpu'] / r['wall'] for r in rows['strahl']):.2f}, "
              f"peak RSS {max(r['rss_mib'] for r in rows['strahl']):.0f} MiB "
              f"({max(r['rss_mib'] for r in rows['strahl']) / mtri:.0f} MiB per million triangles)")
        st = [r["stages"] for r in rows["strahl"] if r["stages"]]
        if st:
            med = [statistics.median(x[i] for x in st) for i in range(5)]
            rays = statistics.median(x[2] * x[3] * 1e6 for x in st)   # render s × Mrays/s
            print(f"       stages (medians): load {med[0]:.3f} s, BVH {med[1]:.3f} s, render {med[2]:.3f} s "
                  f"({med[3]:.1f} Mrays/s), write {med[4]:.3f} s; "
                  f"outside the stages (start, exit) {s['median'] - sum(med[i] for i in (0, 1, 2, 4)):.3f} s")
        else:
            print("       (no summary line from strahl)")
        rows_summary = {"strahl": s}
        if rows["mitsuba"]:
            ms = stats([r["wall"] for r in rows["mitsuba"]])
            print(f"       mitsuba {fmt(ms)}, CPU/wall {statistics.median(r['cpu'] / r['wall'] for r in rows['mitsuba']):.2f}, "
                  f"peak RSS {max(r['rss_mib'] for r in rows['mitsuba']):.0f} MiB "
                  f"({max(r['rss_mib'] for r in rows['mitsuba']) / mtri:.0f} MiB per million triangles)")
            mt = [r["stages"] for r in rows["mitsuba"] if r["stages"]]
            if mt:
                med = [statistics.median(x[i] for x in mt) for i in range(5)]
                print(f"       stages (medians): import {med[0]:.3f} s, load {med[1]:.3f} s, render {med[2]:.3f} s, "
                      f"write {med[3]:.3f} s (write on {max(t, 2)} threads)")
                if rays and st:
                    s_rate = rays / statistics.median(x[2] for x in st) / 1e6
                    m_rate = rays / med[2] / 1e6
                    rows_summary.update({"strahl_mrays_s": s_rate, "mitsuba_mrays_s": m_rate})
                    print(f"       render-stage rays ({rays / 1e6:.2f} M camera + shadow): strahl {s_rate:.2f} Mrays/s, "
                          f"mitsuba {m_rate:.2f} Mrays/s, ratio {s_rate / m_rate:.2f} (goal >= 2 at 16 spp)")
            ratio = s["median"] / ms["median"]
            rows_summary.update({"mitsuba": ms, "ratio": ratio})
            print(f"       ratio strahl/mitsuba = {ratio:.3f} (goal <= 0.5: {'met' if ratio <= 0.5 else 'not met'})")
        report.setdefault("summary", {})[key] = rows_summary

    if not args.no_embree:
        print("\nEmbree (embreex) on the same rays:", flush=True)
        ej = os.path.join(BENCH, "embree.json")
        subprocess.run([sys.executable, os.path.join(HERE, "embree_rays.py"), "--json", ej, "--shade"], check=True)
        with open(ej) as f:
            emb = json.load(f)
        report["embree"] = emb
        st = [r["stages"] for r in report["threads"].get("1 spp, T=1", {}).get("strahl", []) if r["stages"]]
        if st:
            mr = statistics.median(x[3] for x in st)
            print(f"strahl render stage on 1 thread: {mr:.2f} Mrays/s (camera + shadow rays over the whole render "
                  f"stage, shading included) vs Embree single-ray {emb['total_mrays_s']:.2f} Mrays/s (rays only): "
                  f"ratio {mr / emb['total_mrays_s']:.2f} (goal >= 1)")
        if os.path.exists(os.path.join(BENCH, "strahl.exr")):
            import numpy as np
            import benchimg as bi
            _, alpha = bi.read_exr(os.path.join(BENCH, "strahl.exr"))
            if alpha is not None:
                print(f"coverage: strahl alpha > 0 in {int((alpha > 0).sum())} pixels, Embree hits {emb['hits']}")

    for spp in spps:
        compare_images(report, spp)

    report["machine"]["load_after"] = os.getloadavg()
    with open(os.path.join(BENCH, "results.json"), "w") as f:
        json.dump(report, f, indent=1, default=str)
    print(f"\nload average after: {os.getloadavg()[0]:.2f}; results in {os.path.join(BENCH, 'results.json')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
