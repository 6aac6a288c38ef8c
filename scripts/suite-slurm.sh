#!/usr/bin/env bash
# strahl on a real Slurm cluster (issue 17): installs Debian's slurm-wlm and
# munge when missing, starts a one-node cluster in a temporary directory
# (scripts/slurm-cluster.sh), submits through `strahl farm slurm … --submit
# --wait` with the release binary, checks the results, and stops exactly
# the daemons it started, however it exits. It fails (never skips) when
# Slurm cannot be installed or started. Checks:
#   1. an 8-tile job and its merge equal the single render, bit for bit;
#   2. a tile task cancelled mid-render (scancel JOB_1) leaves no partial
#      file, --wait names it, and resubmitting that index alone completes;
#   3. a 12-frame animated scene as an array job equals `--frames 1-12` in
#      one process, byte for byte per frame;
#   4. a frame task cancelled mid-render leaves no partial file, and a
#      resubmission with --skip-existing completes the set;
#   5. tasks past their limits (--sbatch-arg=--mem=32M: both tiles killed
#      by Slurm's memory polling; --sbatch-arg=--time=0:01: a tile and a
#      frame that hang, stopped with SIGSTOP as a stalled file system would
#      stop them) leave no partial, temporary or lock file, --wait exits 1
#      naming OUT_OF_MEMORY / TIMEOUT, and resubmitting completes the set
#      (tiles: those indices with sbatch --mem / --array; frames: farm again
#      with --skip-existing), equal byte for byte to single renders, each
#      frame written once. The hang is a SIGSTOP, not a render longer than
#      the limit, because Slurm kills 60 to 90 s after a 1-minute limit and
#      such a render would take as long again to resubmit and to compare.
# 3, 4 and 5 need `render --frames` / `--skip-existing`; each runs exactly
# when `strahl render --help` lists its flag.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
# shellcheck source=scripts/slurm-cluster.sh
source scripts/slurm-cluster.sh

fail() {
  echo "suite-slurm: FAIL: $*" >&2
  exit 1
}
note() { echo "suite-slurm: $*" >&2; }

slurm_install || fail "cannot install slurm-wlm and munge"
cargo build --release -q -p strahl || fail "cargo build --release failed"
STRAHL=$ROOT/target/release/strahl

SLURM_TEST_DIR=$(mktemp -d "${TMPDIR:-/tmp}/strahl-slurm.XXXXXX")
cleanup() {
  slurm_stop
  rm -rf "$SLURM_TEST_DIR"
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP
slurm_start || fail "the one-node Slurm cluster did not start"
note "cluster up ($(sinfo -h -o '%N %c CPUs %T'))"
W=$SLURM_TEST_DIR/work
mkdir -p "$W"

# Waits until file $1 has at least $2 lines (farm's stdout: scripts, then job ids).
wait_lines() {
  for _ in $(seq 1 600); do
    [ -f "$1" ] && [ "$(wc -l <"$1")" -ge "$2" ] && return 0
    sleep 0.1
  done
  fail "no job id from farm slurm in 60 s: $(cat "$1" "$1.err" 2>/dev/null)"
}

# Waits until array task $1 (JOB_INDEX) is RUNNING.
wait_running() {
  for _ in $(seq 1 600); do
    [ "$(squeue -h -j "$1" -o %T 2>/dev/null)" = RUNNING ] && return 0
    sleep 0.1
  done
  fail "task $1 did not start running in 60 s"
}

# No file of directory $1 is a temporary output or a frame's lock file.
no_temporaries() {
  local files
  files=$(ls -A "$1")
  if grep -q 'strahl-tmp\|strahl-lock' <<<"$files"; then
    fail "temporary or lock files left in $1: $files"
  fi
}

# Stops (SIGSTOP) every process of running array task $1 (JOB_INDEX): it
# hangs, holding its CPU, until Slurm ends it (SIGCONT, SIGTERM, SIGKILL).
stop_task() {
  local id pids
  id=$(squeue -h -j "$1" -o %A)
  pids=$(scontrol listpids "$id" 2>/dev/null | awk 'NR > 1 { print $1 }')
  [ -n "$pids" ] || fail "task $1 ended before it could be stopped"
  # shellcheck disable=SC2086
  kill -STOP $pids
}

# ---------------------------------------------------------------- 1. tiles
SPHERES=$ROOT/tests/refcases/spheres_flat_smooth/scene.gltf
SMALL=(--width 64 --height 48 --spp 4)
"$STRAHL" render "$SPHERES" "${SMALL[@]}" --quiet -o "$W/single.exr"
mkdir "$W/tiles"
timeout 300 "$STRAHL" farm slurm "$SPHERES" "${SMALL[@]}" -o "$W/tiles/poster.exr" --tiles 8 --max-parallel 4 \
  --sbatch-arg="--comment=strahl suite" --submit --wait >"$W/tiles.out" ||
  fail "8-tile job: farm slurm --submit --wait failed"
cmp "$W/single.exr" "$W/tiles/poster.exr" || fail "8 tiles merged differ from the single render"
array_job=$(sed -n 3p "$W/tiles.out")
# (Whole outputs into variables first: `grep -q` in a pipe can SIGPIPE its writer.)
records=$(scontrol -o show job "$array_job")
grep -q "Comment=strahl suite" <<<"$records" || fail "the --sbatch-arg with a blank did not reach Slurm intact"
[ "$(grep -c 'JobState=COMPLETED' <<<"$records")" -eq 8 ] || fail "not 8 completed tile tasks: $records"
left=$(ls "$W/tiles")
if grep -q '\.tile-' <<<"$left"; then fail "the merge job left its tiles: $left"; fi
note "ok: 8 tiles + merge = single render, bit for bit"

# Heavy enough that a task is still rendering a second after it starts.
HEAVY=(--width 320 --height 240 --spp 512 --threads 1 --quiet)

# ---------------------------------------- 2. a tile cancelled mid-render
mkdir "$W/kill_tile"
timeout 600 "$STRAHL" farm slurm "$SPHERES" "${HEAVY[@]}" -o "$W/kill_tile/big.exr" --tiles 2 --submit --wait \
  >"$W/kill_tile.out" 2>"$W/kill_tile.out.err" &
farm_pid=$!
wait_lines "$W/kill_tile.out" 4
job=$(sed -n 3p "$W/kill_tile.out")
wait_running "${job}_1"
sleep 0.3
scancel "${job}_1"
if wait "$farm_pid"; then fail "farm --wait succeeded although task 1 was cancelled"; fi
grep -q "1 of 2 tasks failed: 1 CANCELLED" "$W/kill_tile.out.err" ||
  fail "farm --wait did not name the cancelled task: $(cat "$W/kill_tile.out.err")"
[ ! -e "$W/kill_tile/big.tile-1-of-2.exr" ] || fail "the cancelled tile left its band file"
[ -e "$W/kill_tile/big.tile-0-of-2.exr" ] || fail "tile 0 is missing"
[ ! -e "$W/kill_tile/big.exr" ] || fail "the merge ran although a tile failed"
no_temporaries "$W/kill_tile"
note "farm --wait said: $(cat "$W/kill_tile.out.err")"
again=$(sbatch --parsable --array=1 "$W/kill_tile/big.sbatch")
sbatch --parsable --wait --dependency="afterok:$again" "$W/kill_tile/big.merge.sbatch" >/dev/null ||
  fail "resubmitting tile 1 and the merge failed"
[ -e "$W/kill_tile/big.exr" ] || fail "no merged image after resubmitting tile 1"
note "ok: a cancelled tile leaves nothing, is named by --wait, and resubmitting it alone completes the image"

# --------------------------------------------------- 3. frames (animated)
render_help=$("$STRAHL" render --help)
if ! grep -q -- '--frames' <<<"$render_help"; then
  note "render has no --frames yet: checks 3 and 4 not run"
  exit 0
fi
ANIM=$W/anim.gltf
python3 - "$ANIM" <<'PY'
# A quad that slides from x = -0.5 to 0.5 over 0.5 s (frames 0-12 at 24 fps)
# and turns, lit by a point light, seen by a fixed camera.
import base64, json, math, struct, sys
pos = [(-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0)]
nor = [(0, 0, 1)] * 4
idx = [0, 1, 2, 0, 2, 3]
times = [0.0, 0.25, 0.5]
moves = [(-0.5, 0, 0), (0, 0.2, 0), (0.5, 0, 0)]
turns = [(0, 0, math.sin(a / 2), math.cos(a / 2)) for a in (0.0, 0.6, 1.2)]
blob = b"".join(struct.pack("<3f", *v) for v in pos + nor)
blob += struct.pack("<6H", *idx) + b"\0\0"
t0 = len(blob)
blob += struct.pack("<3f", *times)
m0 = len(blob)
blob += b"".join(struct.pack("<3f", *v) for v in moves)
r0 = len(blob)
blob += b"".join(struct.pack("<4f", *q) for q in turns)
views = [(0, 48), (48, 48), (96, 12), (t0, 12), (m0, 36), (r0, 48)]
acc = [
    {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-0.5, -0.5, 0], "max": [0.5, 0.5, 0]},
    {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"},
    {"bufferView": 3, "componentType": 5126, "count": 3, "type": "SCALAR", "min": [0.0], "max": [0.5]},
    {"bufferView": 4, "componentType": 5126, "count": 3, "type": "VEC3"},
    {"bufferView": 5, "componentType": 5126, "count": 3, "type": "VEC4"},
]
gltf = {
    "asset": {"version": "2.0"},
    "extensionsUsed": ["KHR_lights_punctual"],
    "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 2000}]}},
    "scene": 0,
    "scenes": [{"nodes": [0, 1, 2]}],
    "nodes": [
        {"mesh": 0, "name": "quad"},
        {"camera": 0, "translation": [0, 0, 3]},
        {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [1, 1, 2]},
    ],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
    "animations": [{
        "name": "slide",
        "samplers": [{"input": 3, "output": 4}, {"input": 3, "output": 5}],
        "channels": [
            {"sampler": 0, "target": {"node": 0, "path": "translation"}},
            {"sampler": 1, "target": {"node": 0, "path": "rotation"}},
        ],
    }],
    "buffers": [{"byteLength": len(blob), "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
    "bufferViews": [{"buffer": 0, "byteOffset": o, "byteLength": n} for o, n in views],
    "accessors": acc,
}
json.dump(gltf, open(sys.argv[1], "w"))
PY
mkdir "$W/one" "$W/farm"
"$STRAHL" render "$ANIM" "${SMALL[@]}" --quiet --frames 1-12 -o "$W/one/f_####.exr"
timeout 300 "$STRAHL" farm slurm "$ANIM" "${SMALL[@]}" --frames 1-12 -o "$W/farm/f_####.exr" --max-parallel 4 \
  --submit --wait >"$W/frames.out" || fail "12-frame job: farm slurm --submit --wait failed"
for n in $(seq -f %04g 1 12); do
  [ -e "$W/one/f_$n.exr" ] || fail "--frames 1-12 did not write f_$n.exr"
  cmp "$W/one/f_$n.exr" "$W/farm/f_$n.exr" || fail "frame $n of the array job differs from --frames 1-12"
done
cmp -s "$W/one/f_0001.exr" "$W/one/f_0012.exr" && fail "frames 1 and 12 are the same: nothing moved"
note "ok: 12 frames as an array job = --frames 1-12 in one process, byte for byte"

# ------------------------------------ 4. a frame cancelled mid-render
if ! grep -q -- '--skip-existing' <<<"$render_help"; then
  note "render has no --skip-existing yet: check 4 not run"
  exit 0
fi
mkdir "$W/kill_frame"
timeout 600 "$STRAHL" farm slurm "$ANIM" "${HEAVY[@]}" --frames 1-2 -o "$W/kill_frame/k_####.exr" --submit --wait \
  >"$W/kill_frame.out" 2>"$W/kill_frame.out.err" &
farm_pid=$!
wait_lines "$W/kill_frame.out" 2
job=$(sed -n 2p "$W/kill_frame.out")
wait_running "${job}_2"
sleep 0.3
scancel "${job}_2"
if wait "$farm_pid"; then fail "farm --wait succeeded although frame 2 was cancelled"; fi
grep -q "1 of 2 tasks failed: 2 CANCELLED" "$W/kill_frame.out.err" ||
  fail "farm --wait did not name the cancelled frame: $(cat "$W/kill_frame.out.err")"
[ -e "$W/kill_frame/k_0001.exr" ] || fail "frame 1 is missing"
[ ! -e "$W/kill_frame/k_0002.exr" ] || fail "the cancelled frame left its file"
no_temporaries "$W/kill_frame"
before=$(stat -c %y "$W/kill_frame/k_0001.exr")
first_bytes=$(cksum <"$W/kill_frame/k_0001.exr")
timeout 600 "$STRAHL" farm slurm "$ANIM" "${HEAVY[@]}" --frames 1-2 -o "$W/kill_frame/k_####.exr" --skip-existing \
  --submit --wait >/dev/null || fail "the --skip-existing resubmission failed"
[ -e "$W/kill_frame/k_0002.exr" ] || fail "the resubmission did not render frame 2"
[ "$(cksum <"$W/kill_frame/k_0001.exr")" = "$first_bytes" ] || fail "frame 1 changed on resubmission"
[ "$(stat -c %y "$W/kill_frame/k_0001.exr")" = "$before" ] ||
  fail "frame 1 was rendered again despite --skip-existing"
no_temporaries "$W/kill_frame"
note "ok: a cancelled frame leaves nothing, and --skip-existing completes the set"

# ----------------------------------------- 5. tasks past their limits
mkdir "$W/oom" "$W/late_tile" "$W/late_frame" "$W/late_one"
# Memory: a 4000×3000 band's film alone is 96 MB, far above --mem=32M.
# Slurm polls memory once a second, so the kill lands up to a second after
# the film grows past the limit. A SIGKILL during the final write cannot be
# cleaned up (its hidden temporary stays), so the render gets work enough
# (16 spp: seconds per band) that the kill always lands mid-render, the case
# checked here; at 2 spp a band took about a second, and the race was lost.
OOM=(--width 4000 --height 3000 --spp 16 --threads 1 --quiet)
if timeout 300 "$STRAHL" farm slurm "$SPHERES" "${OOM[@]}" -o "$W/oom/big.exr" --tiles 2 --sbatch-arg=--mem=32M \
  --submit --wait >"$W/oom.out" 2>"$W/oom.out.err"; then
  fail "farm --wait succeeded although both tiles were over --mem=32M"
fi
said=$(cat "$W/oom.out.err")
grep -q "2 of 2 tasks failed: 0 OUT_OF_MEMORY.*, 1 OUT_OF_MEMORY" <<<"$said" ||
  fail "farm --wait did not name the tasks out of memory: $said"
grep -q "ran out of memory: give more with sbatch --mem=" <<<"$said" || fail "no hint to raise --mem: $said"
note "farm --wait said: $said"
left=$(ls -A "$W/oom")
if grep -q '\.tile-\|^big\.exr$' <<<"$left"; then fail "a task killed for its memory left an image: $left"; fi
no_temporaries "$W/oom"
"$STRAHL" render "$SPHERES" "${OOM[@]}" -o "$W/oom_single.exr"
again=$(sbatch --parsable --array=0,1 --mem=1G "$W/oom/big.sbatch")
# (The --sbatch-args are the merge script's too: it needs the memory as well.)
sbatch --parsable --wait --mem=1G --dependency="afterok:$again" "$W/oom/big.merge.sbatch" >/dev/null ||
  fail "resubmitting tiles 0,1 and the merge with --mem=1G failed"
cmp "$W/oom_single.exr" "$W/oom/big.exr" || fail "the resubmitted tiles, merged, differ from the single render"
no_temporaries "$W/oom"
rm -f "$W/oom_single.exr" "$W/oom/big.exr"
note "ok: tiles over --mem are named OUT_OF_MEMORY, leave nothing, and resubmitted with more memory equal the single render"

# Time: a tile and a frame hang past --time=0:01, at the same time (the
# node has as many task slots as CPUs: the hung tile holds one).
MEDIUM=(--width 320 --height 240 --spp 512 --threads 1 --quiet)
timeout 300 "$STRAHL" farm slurm "$SPHERES" "${MEDIUM[@]}" -o "$W/late_tile/t.exr" --tiles 2 --sbatch-arg=--time=0:01 \
  --submit --wait >"$W/late_tile.out" 2>"$W/late_tile.out.err" &
tile_pid=$!
wait_lines "$W/late_tile.out" 4
tile_job=$(sed -n 3p "$W/late_tile.out")
wait_running "${tile_job}_1"
stop_task "${tile_job}_1"
timeout 300 "$STRAHL" farm slurm "$ANIM" "${MEDIUM[@]}" --frames 1-2 -o "$W/late_frame/f_####.exr" --skip-existing \
  --sbatch-arg=--time=0:01 --submit --wait >"$W/late_frame.out" 2>"$W/late_frame.out.err" &
frame_pid=$!
wait_lines "$W/late_frame.out" 2
frame_job=$(sed -n 2p "$W/late_frame.out")
wait_running "${frame_job}_2"
stop_task "${frame_job}_2"
# The single renders to compare with, while the two hang (one CPU each).
"$STRAHL" render "$SPHERES" "${MEDIUM[@]}" -o "$W/late_one/t.exr"
"$STRAHL" render "$ANIM" "${MEDIUM[@]}" --frames 1-2 -o "$W/late_one/f_####.exr"
if wait "$tile_pid"; then fail "farm --wait succeeded although tile 1 ran past --time"; fi
if wait "$frame_pid"; then fail "farm --wait succeeded although frame 2 ran past --time"; fi
for what in late_tile:1 late_frame:2; do
  said=$(cat "$W/${what%:*}.out.err")
  grep -q "1 of 2 tasks failed: ${what#*:} TIMEOUT" <<<"$said" || fail "farm --wait did not name the timeout: $said"
  grep -q "ran out of time: give more with sbatch --time=" <<<"$said" || fail "no hint to raise --time: $said"
  note "farm --wait said: $said"
  no_temporaries "$W/${what%:*}"
done
[ -e "$W/late_tile/t.tile-0-of-2.exr" ] || fail "tile 0 is missing"
[ ! -e "$W/late_tile/t.tile-1-of-2.exr" ] || fail "the tile past its time left its band"
[ ! -e "$W/late_tile/t.exr" ] || fail "the merge ran although a tile ran out of time"
[ -e "$W/late_frame/f_0001.exr" ] || fail "frame 1 is missing"
[ ! -e "$W/late_frame/f_0002.exr" ] || fail "the frame past its time left its file"
again=$(sbatch --parsable --array=1 "$W/late_tile/t.sbatch")
sbatch --parsable --wait --dependency="afterok:$again" "$W/late_tile/t.merge.sbatch" >/dev/null ||
  fail "resubmitting tile 1 and the merge failed"
cmp "$W/late_one/t.exr" "$W/late_tile/t.exr" || fail "the tiles after resubmitting tile 1 differ from the single render"
before=$(stat -c %y "$W/late_frame/f_0001.exr")
timeout 300 "$STRAHL" farm slurm "$ANIM" "${MEDIUM[@]}" --frames 1-2 -o "$W/late_frame/f_####.exr" --skip-existing \
  --sbatch-arg=--time=0:01 --submit --wait >/dev/null || fail "the --skip-existing resubmission failed"
[ "$(stat -c %y "$W/late_frame/f_0001.exr")" = "$before" ] || fail "frame 1 was rendered again on resubmission"
for n in 0001 0002; do
  cmp "$W/late_one/f_$n.exr" "$W/late_frame/f_$n.exr" || fail "frame $n after resubmission differs from --frames 1-2"
done
frames=$(ls -A "$W/late_frame" | grep -c '\.exr$')
[ "$frames" -eq 2 ] || fail "not exactly 2 frames: $(ls -A "$W/late_frame")"
no_temporaries "$W/late_frame"
no_temporaries "$W/late_tile"
note "ok: a tile and a frame past --time are named TIMEOUT, leave nothing, and resubmitting completes the set, byte for byte"
