"""Shared fixtures: the repository, the showcase scene and the CLI to compare with."""
import os
import sys
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))
SHOWCASE = ROOT / "scenes" / "showcase.gltf"


def cli_path() -> Path:
    """The `strahl` binary: $STRAHL_BIN, else the workspace's debug build."""
    return Path(os.environ.get("STRAHL_BIN", ROOT / "target" / "debug" / "strahl"))


@pytest.fixture(scope="session")
def cli():
    exe = cli_path()
    if not exe.is_file():
        pytest.fail(f"{exe} is missing: build it with `cargo build -p strahl` (scripts/suite-python.sh does)")

    def run(*args, check=True):
        return subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True, check=check)

    return run


@pytest.fixture(scope="session")
def showcase():
    import strahl

    return strahl.load(SHOWCASE)
