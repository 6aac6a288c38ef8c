#!/usr/bin/env bash
# The Blender extension (blender/strahl_blender): installs Blender as a
# Python module (PyPI `bpy`, the 5.0 series, which needs Python 3.11) with
# pytest, OpenEXR's binding and maturin into target/venv-blender (made once;
# the downloaded wheels are kept in target/blender-pip), builds the extension zip
# with scripts/blender-addon.sh and the CLI (target/debug/strahl), then runs
# tests/blender with pytest. The tests install the zip as an extension into
# a temporary Blender user folder; Blender's session temp folder is in it
# too, and the whole folder is removed at the end.
#
# Without Python 3.11 the suite is skipped, except under CI=true, where it
# fails. PYTHON311 names the interpreter (default: python3.11).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=target/venv-blender
WHEELS=target/blender-pip
BPY="bpy>=5.0,<5.1"
TOOLS=("$BPY" pytest OpenEXR "maturin>=1.9.4,<2")

missing() {
  if [ "${CI:-}" = true ]; then
    echo "suite-blender: FAILED: $1" >&2
    exit 1
  fi
  echo "suite-blender: SKIPPED: $1" >&2
  exit 0
}

PY311=${PYTHON311:-python3.11}
if ! "$PY311" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
  missing "Python 3.11 ($PY311) is needed for Blender's bpy module"
fi

venv_ok() {
  "$VENV/bin/python" - 2>/dev/null <<'EOF'
import bpy, maturin, numpy, OpenEXR, pytest
assert bpy.app.version[:2] == (5, 0), bpy.app.version_string
EOF
}
if ! venv_ok; then
  echo "suite-blender: installing $BPY (Blender as a Python module, ~400 MB), pytest, OpenEXR and maturin into $VENV (test-only) ..." >&2
  rm -rf "$VENV"
  "$PY311" -m venv "$VENV"
  # The downloaded wheels stay in $WHEELS: a new venv installs from there.
  pip=("$VENV/bin/python" -m pip --disable-pip-version-check)
  if ! "${pip[@]}" install --quiet --no-index --find-links "$WHEELS" "${TOOLS[@]}" 2>/dev/null; then
    "${pip[@]}" download --quiet -d "$WHEELS" "${TOOLS[@]}" || missing "pip could not download ${TOOLS[*]}"
    "${pip[@]}" install --quiet --no-index --find-links "$WHEELS" "${TOOLS[@]}" || missing "pip could not install ${TOOLS[*]}"
  fi
  venv_ok || missing "$VENV does not import bpy 5.0, pytest, OpenEXR and maturin"
fi

zip=$(MATURIN="$PWD/$VENV/bin/maturin" bash scripts/blender-addon.sh)
cargo build -p strahl --quiet   # the CLI the tests compare with

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$scratch/user" "$scratch/tmp"

# Arguments go to pytest (default: every test in tests/blender).
root=$PWD
set +e
(
  cd tests/blender \
    && STRAHL_BLENDER_ZIP="$root/$zip" BLENDER_USER_RESOURCES="$scratch/user" TMPDIR="$scratch/tmp" \
      "$root/$VENV/bin/python" -m pytest -q -p no:cacheprovider "${@:-.}"
)
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "suite-blender: pytest collected no tests" >&2
  exit 1
fi
exit "$rc"
