"""Every error is an exception of the right type, with the CLI's message."""
import numpy as np
import pytest

import strahl
from conftest import SHOWCASE


def cli_message(result):
    assert result.returncode != 0
    return result.stderr.strip().removeprefix("strahl: ")


def test_missing_file_is_a_load_error_with_the_cli_message(cli, tmp_path):
    missing = tmp_path / "nope.gltf"
    with pytest.raises(strahl.LoadError) as e:
        strahl.load(missing)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_message(cli("info", missing, check=False))


def test_broken_file_is_a_load_error_naming_it(cli, tmp_path):
    bad = tmp_path / "bad.gltf"
    bad.write_text('{"asset": {"version": "2.0"}, "scenes": [{"nodes": [7]}]}')
    with pytest.raises(strahl.LoadError) as e:
        strahl.render(bad, width=8)
    assert str(bad) in str(e.value)
    assert str(e.value) == cli_message(cli("render", bad, "-o", tmp_path / "x.exr", check=False))


def test_scene_over_max_memory_is_a_memory_error(cli, tmp_path):
    with pytest.raises(MemoryError) as e:
        strahl.load(SHOWCASE, max_memory=1000)
    assert str(e.value) == cli_message(cli("info", SHOWCASE, "--max-memory", "1000", check=False))


def test_image_over_max_memory_is_a_memory_error(cli, tmp_path):
    scene = strahl.load(SHOWCASE, max_memory="16M")
    with pytest.raises(MemoryError) as e:
        scene.render(width=2000, height=2000)
    out = cli("render", SHOWCASE, "--max-memory", "16M", "--width", 2000, "--height", 2000,
              "-o", tmp_path / "x.exr", check=False)
    assert str(e.value) == cli_message(out)
    assert not (tmp_path / "x.exr").exists()


@pytest.mark.parametrize(
    "kwargs",
    [
        {"spp": 0},
        {"spp": 70000},
        {"width": 0},
        {"width": -5},
        {"height": 70000},
        {"threads": 0},
        {"ambient": "red"},
        {"ambient": (1, 2)},
        {"background": (0, -1, 0)},
        {"background": (0, float("nan"), 0)},
        {"texture_decode": "linear"},
        {"time": 0.5},
    ],
)
def test_bad_render_values_are_value_errors(showcase, kwargs):
    with pytest.raises(ValueError):
        showcase.render(**kwargs)


@pytest.mark.parametrize(
    "kwargs",
    [{"width": "big"}, {"spp": 1.5}, {"ambient": 5}, {"progress": 3}, {"threads": "all"}],
)
def test_wrong_types_are_type_errors(showcase, kwargs):
    with pytest.raises(TypeError):
        showcase.render(**kwargs)


@pytest.mark.parametrize(
    "kwargs",
    [{"light_units": "watts"}, {"max_memory": "lots"}, {"max_memory": 0}, {"scene": -1}, {"camera": -2}],
)
def test_bad_load_values_are_value_errors(kwargs):
    with pytest.raises(ValueError):
        strahl.load(SHOWCASE, **kwargs)


def test_bad_load_types_are_type_errors():
    with pytest.raises(TypeError):
        strahl.load(SHOWCASE, max_memory=[1])
    with pytest.raises(TypeError):
        strahl.load(12)


def test_unknown_camera_is_a_load_error_as_the_cli(cli):
    with pytest.raises(strahl.LoadError) as e:
        strahl.load(SHOWCASE, camera="no such camera")
    assert str(e.value) == cli_message(cli("info", SHOWCASE, "--camera", "no such camera", check=False))


def test_save_errors(showcase, tmp_path):
    image = showcase.render(width=8)
    with pytest.raises(ValueError, match="unknown output format"):
        image.save(tmp_path / "x.jpg")
    with pytest.raises(ValueError):
        image.save(tmp_path / "x.png", png_transform="gamma")
    with pytest.raises(strahl.RenderError):
        image.save(tmp_path / "no-such-dir" / "x.exr")
    assert list(tmp_path.iterdir()) == []  # nothing half-written


def test_compare_errors(tmp_path):
    image = strahl.Image(np.zeros((4, 4, 4), dtype=np.float32))
    with pytest.raises(OSError):
        strahl.compare(tmp_path / "missing.exr", image)
    with pytest.raises(ValueError, match="sizes differ"):
        strahl.compare(image, strahl.Image(np.zeros((4, 5, 4), dtype=np.float32)))
    with pytest.raises(ValueError, match="threshold"):
        strahl.compare(image, image, threshold=-1)
    with pytest.raises(ValueError, match="bad bound"):
        strahl.compare(image, image, fail_above="psnr=3")
    with pytest.raises(TypeError):
        strahl.compare(image, 42)
