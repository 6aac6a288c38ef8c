#!/usr/bin/env bash
# Runs every test of the workspace. Installs the one test-only tool that
# cargo does not bring: OpenEXR's Python binding, the independent reader
# that checks strahl's EXR files.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! python3 -c "import OpenEXR, numpy" 2>/dev/null; then
  echo "installing OpenEXR's Python binding (test-only) ..." >&2
  python3 -m pip install --quiet --disable-pip-version-check OpenEXR numpy 2>/dev/null \
    || python3 -m pip install --quiet --disable-pip-version-check --user OpenEXR numpy \
    || python3 -m pip install --quiet --disable-pip-version-check --break-system-packages OpenEXR numpy
fi

if cargo nextest --version >/dev/null 2>&1; then
  cargo nextest run --workspace --no-fail-fast "$@"
else
  cargo test --workspace --no-fail-fast "$@"
fi
