#!/usr/bin/env bash
# Runs the fuzz targets (fuzz/fuzz_targets: load, render) for SECONDS each
# (default 600), seeded from the test corpora. Needs cargo-fuzz
# (`cargo install cargo-fuzz`); on a stable toolchain RUSTC_BOOTSTRAP=1 lets
# it use the sanitizer flags. Crashes land in fuzz/artifacts/<target>/; turn
# each into a regression case under tests/robustness/ (see make_corpus.py).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-600}
targets=${2:-"load render"}
export RUSTC_BOOTSTRAP=1
for t in $targets; do
  mkdir -p "fuzz/corpus/$t"
  cp -n tests/robustness/corpus/* tests/refcases/*/scene.gltf "fuzz/corpus/$t/" 2>/dev/null || true
  cargo fuzz run "$t" --fuzz-dir fuzz -- -max_total_time="$seconds" -max_len=262144 -timeout=10 -rss_limit_mb=4096 \
    -dict=fuzz/gltf.dict "fuzz/corpus/$t"
done
