#!/usr/bin/env bash
# Builds the Blender extension target/blender/strahl_blender.zip (Blender
# 4.2 or newer): the source in blender/strahl_blender/ and the strahl Python
# wheel it renders with (abi3, so Blender's Python 3.11 takes it), built
# with maturin from crates/python as scripts/suite-python.sh builds it.
#
#   bash scripts/blender-addon.sh        # prints the zip's path
#
# maturin: $MATURIN (a command) when set, else `$PYTHON -m maturin` (PYTHON:
# default python3, also the interpreter maturin builds for), else a virtual
# environment with maturin in target/venv-maturin (made once). cargo's
# target/ caches the build, shared with scripts/suite-python.sh's wheel: a
# second run only repacks.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
OUT=target/blender
SRC=blender/strahl_blender

if [ -n "${MATURIN:-}" ]; then
  read -r -a MATURIN <<<"$MATURIN"
elif "$PY" -m maturin --version >/dev/null 2>&1; then
  MATURIN=("$PY" -m maturin)
else
  venv=target/venv-maturin
  if ! "$venv/bin/python" -m maturin --version >/dev/null 2>&1; then
    echo "blender-addon: installing maturin into $venv (build-only) ..." >&2
    rm -rf "$venv"
    "$PY" -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "maturin>=1.9.4,<2"
  fi
  MATURIN=("$venv/bin/python" -m maturin)
fi

mkdir -p "$OUT/wheels"
rm -f "$OUT"/wheels/strahl-*.whl
"${MATURIN[@]}" build --release --quiet -m crates/python/Cargo.toml -i "$PY" -o "$OUT/wheels" >&2
wheels=("$OUT"/wheels/strahl-*.whl)
if [ ${#wheels[@]} -ne 1 ] || [ ! -f "${wheels[0]}" ]; then
  echo "blender-addon: expected one strahl wheel in $OUT/wheels, found: ${wheels[*]}" >&2
  exit 1
fi

# The zip: the manifest at its root (as `blender --command extension build`
# writes it), the add-on's modules, and the wheel under wheels/.
"$PY" - "$SRC" "${wheels[0]}" "$OUT/strahl_blender.zip" <<'PYEOF'
import os
import re
import sys
import zipfile

src, wheel, out = sys.argv[1:]
name = os.path.basename(wheel)
# strahl-VERSION-PYTAG-ABITAG-PLATFORM.whl (PEP 427)
version, _, _, platform_tags = name[: -len(".whl")].split("-")[1:]
platforms = set()
for tag in platform_tags.split("."):
    if tag.startswith(("manylinux", "musllinux", "linux")):
        platforms.add("linux-arm64" if tag.endswith("aarch64") else "linux-x64")
    elif tag.startswith("macosx"):
        platforms.add("macos-arm64" if tag.endswith("arm64") else "macos-x64")
    elif tag.startswith("win"):
        platforms.add("windows-arm64" if tag.endswith("arm64") else "windows-x64")
    else:
        sys.exit(f"blender-addon: no Blender platform for the wheel tag {tag!r}")

lines = open(os.path.join(src, "blender_manifest.toml"), encoding="utf-8").read().splitlines()
if sum(1 for l in lines if re.match(r'version\s*=', l)) != 1 or any(re.match(r"(wheels|platforms)\s*=", l) for l in lines):
    sys.exit("blender-addon: the source manifest needs one `version = ` line and no `wheels`/`platforms`")
manifest = []
added = False
for line in lines + ["[end]"]:
    if re.match(r"version\s*=", line):
        line = f'version = "{version}"'
    if line.startswith("[") and not added:  # top-level keys go before the first table
        added = True
        manifest += [
            "# Added by scripts/blender-addon.sh: the wheel bundled in this zip.",
            "platforms = [" + ", ".join(f'"{p}"' for p in sorted(platforms)) + "]",
            f'wheels = ["./wheels/{name}"]',
            "",
        ]
    manifest.append(line)
manifest.pop()  # [end]

tmp = out + ".tmp"
with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
    z.writestr("blender_manifest.toml", "\n".join(manifest) + "\n")
    for f in sorted(os.listdir(src)):
        if f.endswith(".py"):
            z.write(os.path.join(src, f), f)
    z.write(wheel, f"wheels/{name}")
os.replace(tmp, out)
print(out)
PYEOF
