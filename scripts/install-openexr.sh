#!/usr/bin/env bash
# OpenEXR's Python binding (with numpy): the independent reader that checks
# strahl's EXR files in tests/cli.rs. Test-only.
set -euo pipefail
if ! python3 -c "import OpenEXR, numpy" 2>/dev/null; then
  echo "installing OpenEXR's Python binding (test-only) ..." >&2
  python3 -m pip install --quiet --disable-pip-version-check OpenEXR numpy 2>/dev/null \
    || python3 -m pip install --quiet --disable-pip-version-check --user OpenEXR numpy \
    || python3 -m pip install --quiet --disable-pip-version-check --break-system-packages OpenEXR numpy
fi
