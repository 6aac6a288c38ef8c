"""Passes and tiles from Python: `render(aovs=...)` gives `Image.aov(name)`
arrays equal to the CLI's EXR channels, `Image.save` writes them, and a
band rendered with `tile=` and saved from Python merges with the CLI's."""
import numpy as np
import OpenEXR
import pytest

import strahl
from conftest import SHOWCASE
from test_render import assert_same_exr, bits


def exr_channels(path):
    with OpenEXR.File(str(path), separate_channels=True) as f:
        return {name: np.asarray(c.pixels, dtype=np.float32) for name, c in f.channels().items()}


def test_aovs_are_the_cli_channels(cli, showcase, tmp_path):
    cli("render", SHOWCASE, "--width", 64, "--spp", 2, "--aov", "diffuse,lights,depth,uv", "-q", "-o", tmp_path / "cli.exr")
    image = showcase.render(width=64, spp=2, aovs=["depth", "uv", "lights", "diffuse"])
    lights = [f"light{i}" for i in range(len(showcase.info()["lights"]))]
    assert image.aovs == ["diffuse", *lights, "depth", "uv"]
    channels = exr_channels(tmp_path / "cli.exr")
    h, w = image.height, image.width
    for layer, names in [("diffuse", "RGB"), ("depth", "Z"), ("uv", "UV"), ("light0", "RGB")]:
        a = image.aov(layer)
        assert a.dtype == np.float32 and a.shape == (h, w, len(names)) and a.flags["C_CONTIGUOUS"]
        for k, c in enumerate(names):
            assert np.array_equal(bits(a[..., k]), bits(channels[f"{layer}.{c}"])), f"{layer}.{c}"
    assert image.aov("diffuse").max() > 0.01  # lit
    # Saved from Python, the file is the CLI's, passes and all.
    image.save(tmp_path / "py.exr")
    assert_same_exr(tmp_path / "py.exr", tmp_path / "cli.exr")


def test_the_beauty_does_not_change_with_passes(showcase):
    plain = showcase.render(width=48)
    every = showcase.render(width=48, aovs="all")
    assert np.array_equal(bits(plain.array), bits(every.array))
    terms = sum(every.aov(n) for n in ("ambient", "diffuse", "specular", "emission"))
    assert np.allclose(terms, every.array[..., :3], rtol=1e-5, atol=1e-6)


def test_bad_aovs_and_tiles(showcase):
    with pytest.raises(ValueError, match="glossy"):
        showcase.render(width=8, aovs=["glossy"])
    with pytest.raises(ValueError, match="twice"):
        showcase.render(width=8, aovs=["depth", "depth"])
    with pytest.raises(TypeError):
        showcase.render(width=8, aovs=[1, 2])
    with pytest.raises(ValueError, match="K must be less than N"):
        showcase.render(width=8, tile="4/4")
    with pytest.raises(ValueError, match="has no rows"):
        showcase.render(width=8, height=5, tile=(0, 6))  # rows ⌊0·5/6⌋ .. ⌊1·5/6⌋ − 1: none
    with pytest.raises(KeyError, match="no such pass"):
        showcase.render(width=8).aov("diffuse")
    with pytest.raises(ValueError, match="band"):
        showcase.render(width=8, tile="0/2").save("x.png")


def test_a_python_band_merges_with_cli_bands(cli, showcase, tmp_path):
    common = ["--width", 60, "--spp", 2, "--aov", "diffuse", "-q"]
    cli("render", SHOWCASE, *common, "-o", tmp_path / "whole.exr")
    cli("render", SHOWCASE, *common, "--tile", "0/3", "-o", tmp_path / "b0.exr")
    cli("render", SHOWCASE, *common, "--tile", "2/3", "-o", tmp_path / "b2.exr")
    band = showcase.render(width=60, spp=2, aovs=["diffuse"], tile="1/3")
    height = exr_channels(tmp_path / "whole.exr")["R"].shape[0]
    assert band.array.shape[0] == 2 * height // 3 - height // 3  # rows ⌊H/3⌋ .. ⌊2H/3⌋ − 1
    band.save(tmp_path / "b1.exr")
    cli("merge", tmp_path / "b0.exr", tmp_path / "b1.exr", tmp_path / "b2.exr", "-o", tmp_path / "merged.exr")
    assert (tmp_path / "merged.exr").read_bytes() == (tmp_path / "whole.exr").read_bytes()
