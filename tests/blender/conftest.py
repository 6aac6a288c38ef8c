"""Blender (the `bpy` module) with the strahl extension installed from its zip.

scripts/suite-blender.sh runs these tests: it sets STRAHL_BLENDER_ZIP (the
zip from scripts/blender-addon.sh), BLENDER_USER_RESOURCES (a temporary
user folder the extension is installed into) and TMPDIR (so that Blender's
session temp folder, where the engine exports, is one the test can watch).
"""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(ROOT / "tests"))
from exr_rgba import read_exr  # noqa: E402,F401  (the tests import it from here)

for var in ("STRAHL_BLENDER_ZIP", "BLENDER_USER_RESOURCES"):
    if not os.environ.get(var):
        raise RuntimeError(f"{var} is not set: run these tests with `bash scripts/suite-blender.sh`")

import bpy  # noqa: E402  (after the environment is checked)

W, H = 64, 48  # every test image


def cli_path() -> Path:
    """The `strahl` binary: $STRAHL_BIN, else the workspace's debug build."""
    return Path(os.environ.get("STRAHL_BIN", ROOT / "target" / "debug" / "strahl"))


MODULE = "bl_ext.user_default.strahl"


@pytest.fixture(scope="session")
def installed():
    """The extension, installed from the zip like Preferences → Install from Disk."""
    zip_path = os.environ["STRAHL_BLENDER_ZIP"]
    assert Path(zip_path).is_file(), zip_path
    result = bpy.ops.extensions.package_install_files(
        filepath=zip_path, repo="user_default", enable_on_install=True
    )
    assert result == {"FINISHED"}
    module = sys.modules.get(MODULE)
    assert module is not None, "the extension did not load"
    # Its wheel went into the user folder, not into the test's own venv.
    import strahl

    user = Path(os.environ["BLENDER_USER_RESOURCES"]).resolve()
    assert user in Path(strahl.__file__).resolve().parents, strahl.__file__
    assert any(getattr(e, "bl_idname", None) == "STRAHL" for e in bpy.types.RenderEngine.__subclasses__())
    return MODULE


@pytest.fixture
def extension(installed):
    """The extension's module as it is loaded now (disabling and enabling it loads it again)."""
    return sys.modules[installed]


@pytest.fixture(scope="session")
def cli():
    exe = cli_path()
    if not exe.is_file():
        pytest.fail(f"{exe} is missing: build it with `cargo build -p strahl` (scripts/suite-blender.sh does)")

    def run(*args, check=True):
        return subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, check=check)

    return run


@pytest.fixture
def scene(extension):
    """An empty scene rendered by strahl at 64×48, 4 spp, Film → Transparent."""
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    sc = bpy.context.scene
    sc.render.engine = "STRAHL"
    sc.render.resolution_x, sc.render.resolution_y, sc.render.resolution_percentage = W, H, 100
    sc.render.film_transparent = True
    sc.strahl.spp = 4
    return sc


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)
