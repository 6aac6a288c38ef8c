#!/usr/bin/env bash
# Fuzzing (fuzz/: cargo-fuzz targets; their bodies are fuzz/harness.rs).
#
#   bash scripts/fuzz.sh [SECONDS [TARGETS]]   # each target SECONDS (default 600)
#   bash scripts/fuzz.sh --smoke               # CI: replay the kept corpora, no cargo-fuzz
#
# Targets: load, render (glTF bytes → loader, → tiny render), animation,
# skin, morph, alpha (structured: the bytes fill a fixed small glTF's
# keyframes, joints, weights, sparse accessors, texels and counts) and
# exr_band (merge's band reader on any bytes).
#
# --smoke runs tests/fuzz_corpus.rs: every input kept under
# fuzz/kept/<target>/ (minimized corpora and every finding) through the
# same harness functions, in the workspace's ordinary test build (seconds).
#
# A full run needs cargo-fuzz: installed when missing into target/tools
# (`cargo install cargo-fuzz --locked --root target/tools`, a few minutes);
# on a stable toolchain RUSTC_BOOTSTRAP=1 lets it use the sanitizer flags.
# Each target starts from fuzz/kept/<target> (load and render also from
# tests/robustness/corpus and the reference scenes) into fuzz/corpus/<target>
# (not kept in git). Crashes land in fuzz/artifacts/<target>/: fix them and
# copy the input into fuzz/kept/<target>/ as a regression case. Runs at
# nice 19, one target at a time.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = "--smoke" ]; then
  if cargo nextest --version >/dev/null 2>&1; then
    exec cargo nextest run --workspace -E 'binary(fuzz_corpus)'
  fi
  exec cargo test --workspace --test fuzz_corpus
fi

seconds=${1:-600}
targets=${2:-"animation skin morph alpha exr_band load render"}
export RUSTC_BOOTSTRAP=1
export PATH="$PWD/target/tools/bin:$PATH"
if ! cargo fuzz --version >/dev/null 2>&1; then
  echo "fuzz.sh: installing cargo-fuzz into target/tools" >&2
  cargo install cargo-fuzz --locked --root target/tools
fi
for t in $targets; do
  mkdir -p "fuzz/corpus/$t"
  cp -n fuzz/kept/"$t"/* "fuzz/corpus/$t/" 2>/dev/null || true
  case $t in
    load|render) cp -n tests/robustness/corpus/* tests/refcases/*/scene.gltf "fuzz/corpus/$t/" 2>/dev/null || true ;;
  esac
  dict=()
  case $t in load|render) dict=(-dict=fuzz/gltf.dict) ;; esac
  echo "== fuzz $t for ${seconds}s" >&2
  nice -n 19 cargo fuzz run "$t" --fuzz-dir fuzz -- -max_total_time="$seconds" -max_len=262144 -timeout=10 \
    -rss_limit_mb=4096 "${dict[@]}" "fuzz/corpus/$t"
done
