"""Rendering from Python: the same bits as the CLI, the array's layout, PNG previews."""
import struct
import zlib

import numpy as np
import OpenEXR
import pytest

import strahl
from conftest import SHOWCASE
from exr_rgba import read_exr


def assert_same_exr(py, cli):
    """Python's EXR is the CLI's: the same header attributes (the
    `strahlSettings` record of the render's settings included, so that
    `strahl merge` takes bands from either), the same channel bits, the same
    bytes."""
    with OpenEXR.File(str(py), separate_channels=True) as a, OpenEXR.File(str(cli), separate_channels=True) as b:
        ha, hb = dict(a.header()), dict(b.header())
        assert "strahlSettings" in ha and "strahlSettings" in hb
        assert ha.keys() == hb.keys()
        for key in ha:
            assert str(ha[key]) == str(hb[key]), key
        ca, cb = a.channels(), b.channels()
        assert sorted(ca) == sorted(cb) and {"A", "B", "G", "R"} <= set(ca)
        for c in ca:
            pa, pb = np.asarray(ca[c].pixels), np.asarray(cb[c].pixels)
            assert pa.dtype == pb.dtype and pa.tobytes() == pb.tobytes(), c
    assert py.read_bytes() == cli.read_bytes()


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def test_render_equals_cli_exr_bit_for_bit(cli, tmp_path):
    cli_exr = tmp_path / "cli.exr"
    cli_png = tmp_path / "cli.png"
    cli("render", SHOWCASE, "--width", 96, "--spp", 2, "--ambient", "0.05,0.05,0.05", "-q", "-o", cli_exr, "-o", cli_png)
    image = strahl.render(SHOWCASE, width=96, spp=2, ambient=(0.05, 0.05, 0.05))
    from_cli = read_exr(cli_exr)
    assert from_cli.shape == image.array.shape and image.array.shape[1:] == (96, 4)
    assert np.array_equal(bits(image.array), bits(from_cli))
    assert image.array[..., 3].max() == 1.0 and image.array[..., :3].max() > 0.1  # something was rendered
    # Saved by Python, the files are the CLI's: the PNG byte for byte, the
    # EXR bit for bit in every channel and header attribute.
    image.save(tmp_path / "py.exr")
    image.save(tmp_path / "py.png")
    assert_same_exr(tmp_path / "py.exr", cli_exr)
    assert (tmp_path / "py.png").read_bytes() == cli_png.read_bytes()


def test_same_bits_for_any_number_of_threads(showcase):
    one = showcase.render(width=64, spp=2, threads=1)
    three = showcase.render(width=64, spp=2, threads=3)
    assert np.array_equal(bits(one.array), bits(three.array))


def test_half_exr_and_linear_png_as_the_cli(cli, showcase, tmp_path):
    cli("render", SHOWCASE, "--width", 40, "--half", "--png-transform", "linear", "-q",
        "-o", tmp_path / "cli.exr", "-o", tmp_path / "cli.png")
    image = showcase.render(width=40)
    image.save(tmp_path / "py.exr", half=True)
    image.save(tmp_path / "py.png", png_transform="linear")
    assert_same_exr(tmp_path / "py.exr", tmp_path / "cli.exr")
    assert (tmp_path / "py.png").read_bytes() == (tmp_path / "cli.png").read_bytes()


def test_array_is_float32_c_contiguous_hw4_and_shared(showcase):
    image = showcase.render(width=50, height=30)
    a = image.array
    assert a.dtype == np.float32
    assert a.flags["C_CONTIGUOUS"]
    assert a.shape == (30, 50, 4)
    assert (image.width, image.height) == (50, 30)
    # Not a copy: every access is the same buffer.
    assert image.array is a or np.shares_memory(image.array, a)
    a[0, 0, 0] = 123.0
    assert image.array[0, 0, 0] == 123.0


def test_image_from_an_array_round_trips(tmp_path):
    pixels = np.random.default_rng(1).random((5, 7, 4), dtype=np.float32)
    image = strahl.Image(np.asfortranarray(pixels))
    assert image.array.flags["C_CONTIGUOUS"]
    assert np.array_equal(image.array, pixels)
    image.save(tmp_path / "x.exr")
    assert np.array_equal(read_exr(tmp_path / "x.exr"), pixels)
    assert image.aovs == []  # an image from an array has no passes
    with pytest.raises(ValueError):
        strahl.Image(np.zeros((5, 7, 3), dtype=np.float32))
    with pytest.raises(TypeError):
        strahl.Image([[1, 2, 3, 4]])


def png_size_and_pixels(data):
    """Decodes an 8-bit RGB, non-interlaced PNG by hand: (width, height, raw scanlines)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        assert zlib.crc32(kind + body) == struct.unpack(">I", data[pos + 8 + length:pos + 12 + length])[0]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    w, h, depth, color_type, _, _, interlace = ihdr
    assert (depth, color_type, interlace) == (8, 2, 0)
    return w, h, zlib.decompress(idat)


def test_repr_png_decodes_to_the_image_size(showcase):
    image = showcase.render(width=33, height=21)
    w, h, raw = png_size_and_pixels(image._repr_png_())
    assert (w, h) == (33, 21)
    assert len(raw) == h * (1 + 3 * w)


def test_progress_goes_up_to_one(showcase):
    seen = []
    showcase.render(width=64, progress=seen.append)
    assert seen and seen[-1] == 1.0
    assert all(0.0 <= f <= 1.0 for f in seen)
    assert seen == sorted(seen)


def test_an_exception_in_progress_stops_the_render(showcase):
    class Stop(Exception):
        pass

    def progress(fraction):
        raise Stop()

    with pytest.raises(Stop):
        showcase.render(width=1200, spp=16, progress=progress)
    # The scene is still usable.
    assert showcase.render(width=16).array.shape == (9, 16, 4)


@pytest.mark.parametrize(
    "flags, load_kw, render_kw",
    [
        (["--texture-decode", "raw"], {"texture_decode": "raw"}, {}),
        (["--light-units", "raw", "--background", "0.2,0.3,0.4"], {"light_units": "raw"}, {"background": "0.2,0.3,0.4"}),
        (["--camera", "0", "--height", "30"], {"camera": 0}, {"height": 30}),
    ],
)
def test_options_map_to_the_cli_flags(cli, tmp_path, flags, load_kw, render_kw):
    cli("render", SHOWCASE, "--width", 48, *flags, "-q", "-o", tmp_path / "cli.exr")
    kw = {"width": 48, **render_kw}
    strahl.render(SHOWCASE, **load_kw, **kw).save(tmp_path / "py.exr")
    assert_same_exr(tmp_path / "py.exr", tmp_path / "cli.exr")


ANIMATED = SHOWCASE.parent.parent / "tests" / "assets" / "06_parent-inverse-anim"


def test_time_poses_the_animation_as_the_cli(cli, tmp_path):
    scene_file = next(ANIMATED.glob("*.gl*"))
    cli("render", scene_file, "--width", 48, "--time", "0.75", "-q", "-o", tmp_path / "cli.exr")
    strahl.render(scene_file, width=48, time=0.75).save(tmp_path / "py.exr")
    assert_same_exr(tmp_path / "py.exr", tmp_path / "cli.exr")
    static = strahl.render(scene_file, width=48)
    posed = strahl.load(scene_file, time=0.75).render(width=48)
    assert not np.array_equal(static.array, posed.array)  # the time changed the picture
