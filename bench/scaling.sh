#!/usr/bin/env bash
# How each stage grows with triangle count and with resolution: runs the
# release strahl on scenes of 10k to 7.66M triangles at 1920×1080, and on
# the dragon at four resolutions, printing strahl's own summary line (load,
# BVH, render, write, Mrays/s) and the peak memory. Needs ../shared/assets
# and `cargo build --release`; prepare target/bench/dragon.glb with
# bench/make_scene.py.
set -euo pipefail
cd "$(dirname "$0")/.."
strahl=${STRAHL:-target/release/strahl}
assets=../shared/assets
threads=${THREADS:-2}
out=target/bench/scaling
mkdir -p "$out"
run() {
  local name=$1 scene=$2; shift 2
  /usr/bin/time -f "%M" -o "$out/rss" "$strahl" render "$scene" -o "$out/$name.exr" --threads "$threads" "$@" 2> "$out/log" || { echo "$name: failed: $(tail -1 "$out/log")"; return; }
  printf '%-28s %s, peak RSS %d MiB\n' "$name" "$(grep -o '[0-9]* triangles:.*Mrays/s), write [0-9.]* s' "$out/log")" "$(( $(cat "$out/rss") / 1024 ))"
}
echo "triangles (1920×1080, 1 spp, $threads threads):"
run bunny "$assets/large/stanford-bunny-glmark2/"*.glb --width 1920 --height 1080
run dragon target/bench/dragon.glb --width 1920 --height 1080
run MetalRoughSpheres "$assets/khronos/MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb" --width 1920 --height 1080
run gpu_instancing_7.66M "$assets/blender-found/blender-io-roundtrip-24_gpu_instancing/24_gpu_instancing.gltf" --width 1920 --height 1080
echo "resolution (dragon, 1 spp, $threads threads):"
for size in "480 270" "960 540" "1920 1080" "3840 2160"; do
  set -- $size
  run "dragon_${1}x$2" target/bench/dragon.glb --width "$1" --height "$2"
done
