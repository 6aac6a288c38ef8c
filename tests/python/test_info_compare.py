"""Scene.info() and strahl.compare() give what `strahl info --json` and `strahl compare --json` print."""
import json

import numpy as np
import pytest

import strahl
from conftest import SHOWCASE


def test_info_equals_cli_json(cli, showcase):
    from_cli = json.loads(cli("info", SHOWCASE, "--json").stdout)
    assert showcase.info() == from_cli
    assert showcase.info()["warnings"] == showcase.warnings


def test_info_with_load_options_equals_cli(cli):
    args = ["--light-units", "raw", "--no-headlight", "--camera", "0"]
    from_cli = json.loads(cli("info", SHOWCASE, "--json", *args).stdout)
    scene = strahl.load(SHOWCASE, light_units="raw", headlight=False, camera=0)
    assert scene.info() == from_cli


@pytest.fixture(scope="module")
def two_renders(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("compare")
    a, b = d / "a.exr", d / "b.exr"
    cli("render", SHOWCASE, "--width", 64, "-q", "-o", a)
    cli("render", SHOWCASE, "--width", 64, "--spp", 4, "--ambient", "0.1,0.1,0.1", "-q", "-o", b)
    return a, b


def test_compare_equals_cli_json(cli, two_renders):
    a, b = two_renders
    out = cli("compare", a, b, "--json", "--exposure", "1", "--ignore-edges", "1", "--fail-above", "rmse=0.5",
              "--fail-above", "scaled.max_abs=1e-9", check=False)
    assert out.returncode == 1  # the second bound is exceeded
    from_cli = json.loads(out.stdout)
    report = strahl.compare(a, b, exposure=1.0, ignore_edges=1, fail_above=["rmse=0.5", "scaled.max_abs=1e-9"])
    assert report == from_cli
    assert report["passed"] is False
    assert strahl.compare(str(a), str(b)) == json.loads(cli("compare", a, b, "--json").stdout)


def test_compare_images_in_memory(two_renders, showcase):
    a, b = two_renders
    from_files = strahl.compare(a, b, flip=False)
    image = strahl.render(SHOWCASE, width=64)
    in_memory = strahl.compare(image, b, flip=False)
    for key in ("all", "covered", "scale_fit", "coverage"):
        assert in_memory[key] == from_files[key]
    assert in_memory["test"]["path"] is None and in_memory["reference"]["path"] == str(b)
    same = strahl.compare(image.array, image, flip=False)
    assert same["all"]["max_abs"] == 0.0
    rgb = np.ascontiguousarray(image.array[..., :3])
    assert strahl.compare(rgb, rgb, flip=False)["all"]["mse"] == 0.0


def test_compare_writes_a_diff_png(two_renders, tmp_path):
    a, b = two_renders
    strahl.compare(a, b, diff=tmp_path / "diff.png")
    assert (tmp_path / "diff.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
