#!/usr/bin/env bash
# The Python package (crates/python): builds the wheel with maturin into
# target/wheels, installs it (replacing any installed strahl) and runs
# tests/python with pytest against the CLI (target/debug/strahl). Installs
# maturin, pytest and numpy with pip when missing (test/build-only).
# OpenEXR's binding comes from scripts/install-openexr.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}

pip_install() {
  "$PY" -m pip install --quiet --disable-pip-version-check "$@" 2>/dev/null \
    || "$PY" -m pip install --quiet --disable-pip-version-check --break-system-packages "$@"
}

missing=()
"$PY" -c "import maturin" 2>/dev/null || missing+=(maturin)
"$PY" -c "import pytest" 2>/dev/null || missing+=(pytest)
"$PY" -c "import numpy" 2>/dev/null || missing+=(numpy)
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing ${missing[*]} (test-only) ..." >&2
  pip_install "${missing[@]}"
fi

cargo build -p strahl --quiet   # the CLI the tests compare with
rm -f target/wheels/strahl-*.whl
"$PY" -m maturin build --release --quiet -m crates/python/Cargo.toml -i "$PY" -o target/wheels
pip_install --force-reinstall --no-deps target/wheels/strahl-*.whl

# Run from the test folder, so that `import strahl` is the installed wheel.
set +e
(cd tests/python && "$PY" -m pytest -q -p no:cacheprovider .)
rc=$?
set -e
if [ "$rc" -eq 5 ]; then
  echo "suite-python: pytest collected no tests" >&2
  exit 1
fi
exit "$rc"
