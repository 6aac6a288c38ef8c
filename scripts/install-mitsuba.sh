#!/usr/bin/env bash
# Mitsuba 3 (PyPI's mitsuba; tests/mitsuba_render.py uses its scalar_rgb
# variant, which needs no LLVM or GPU): renders the scenes `strahl export
# --to mitsuba` writes, in tests/export.rs. Test-only.
set -euo pipefail
if ! python3 -c "import mitsuba; mitsuba.set_variant('scalar_rgb')" 2>/dev/null; then
  echo "installing Mitsuba 3 (test-only) ..." >&2
  python3 -m pip install --quiet --disable-pip-version-check mitsuba 2>/dev/null \
    || python3 -m pip install --quiet --disable-pip-version-check --user mitsuba \
    || python3 -m pip install --quiet --disable-pip-version-check --break-system-packages mitsuba
fi
