#!/usr/bin/env bash
# Runs every test of the workspace (the README's test command; .ci/run runs
# it too). Order:
#   1. scripts/install-*.sh: each installs, when missing, one test-only tool
#      that cargo does not bring (OpenEXR's Python binding, the reference
#      renderers, ...). Each is idempotent and says what it installs.
#   2. the Rust tests (cargo nextest, else cargo test) and the crates'
#      documentation examples.
#   3. scripts/suite-*.sh: suites outside cargo (Python package, Slurm); each
#      starts what it needs and stops exactly what it started.
# Extra arguments go to the Rust test runner.
set -euo pipefail
cd "$(dirname "$0")/.."

for install in scripts/install-*.sh; do
  [ -e "$install" ] && bash "$install"
done

if cargo nextest --version >/dev/null 2>&1; then
  cargo nextest run --workspace --no-fail-fast "$@"
  # nextest does not run documentation examples.
  cargo test --workspace --doc "$@"
else
  cargo test --workspace --no-fail-fast "$@"
fi

# The fuzz targets' kept corpora, replayed without cargo-fuzz (seconds).
bash scripts/fuzz.sh --smoke

for suite in scripts/suite-*.sh; do
  [ -e "$suite" ] || continue
  echo "== $suite" >&2
  bash "$suite"
done
