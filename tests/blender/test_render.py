"""Scenes authored in Blender render with engine STRAHL to exactly the image
`strahl render` makes of the same scene exported by hand with the README's
settings: every channel, bit for bit."""
import bpy
import numpy as np
import pytest

import scenes
from conftest import H, W, bits

SCENES = {
    "lit_sphere": scenes.lit_sphere,
    "textured_cube": scenes.textured_cube,
    "suzanne": scenes.suzanne,
    "spot_light": scenes.spot_scene,
}


@pytest.mark.parametrize("name", SCENES)
def test_engine_equals_cli_of_the_hand_export(scene, cli, tmp_path, name):
    SCENES[name]()
    assert scene.view_settings.view_transform == "AgX"  # not applied to the EXR read back
    engine = scenes.render(tmp_path)
    glb = scenes.hand_export(tmp_path / f"{name}.glb")
    reference = scenes.cli_render(cli, glb, tmp_path, "--spp", 4)
    assert engine.shape == reference.shape == (H, W, 4)
    assert np.array_equal(bits(engine), bits(reference))
    # Something was drawn: lit surfaces, coverage, and uncovered background.
    assert engine[..., :3].max() > 0.05
    assert engine[..., 3].max() == 1.0
    if name != "spot_light":
        assert engine[..., 3].min() == 0.0


def test_texture_is_used(scene, tmp_path):
    """The textured cube's texels reach the render (not a flat colour)."""
    cube = scenes.textured_cube()
    textured = scenes.render(tmp_path, "textured")
    cube.data.materials[0] = scenes.principled("Plain", (1.0, 1.0, 1.0), roughness=0.6)
    plain = scenes.render(tmp_path, "plain")
    covered = textured[..., 3] == 1.0
    assert covered.sum() > 100
    ratio = textured[covered][:, 0] / np.maximum(plain[covered][:, 0], 1e-6)
    assert ratio.min() < 0.3 and ratio.max() > 0.7  # dark and light checker texels


def test_render_size_is_resolution_times_percentage(scene, cli, tmp_path):
    scenes.lit_sphere()
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 2 * W, 2 * H, 50
    engine = scenes.render(tmp_path)
    reference = scenes.cli_render(cli, scenes.hand_export(tmp_path / "s.glb"), tmp_path, "--spp", 4)
    assert engine.shape == (H, W, 4)
    assert np.array_equal(bits(engine), bits(reference))


def test_rows_are_top_first(scene, tmp_path):
    """A light above the sphere lights its top: the image's top rows (row 0
    at the top, as in the EXR) are the bright ones."""
    scenes.lit_sphere()
    bpy.data.objects["Light"].location = (0.0, -1.0, 6.0)
    image = scenes.render(tmp_path)
    lum = image[..., :3].sum(axis=-1)
    assert lum[: H // 2].sum() > 3 * lum[H // 2 :].sum()


def test_film_not_transparent_is_opaque(scene, cli, tmp_path):
    scenes.lit_sphere()
    scene.render.film_transparent = False
    scene.strahl.background = (0.2, 0.3, 0.4)
    engine = scenes.render(tmp_path)
    reference = scenes.cli_render(
        cli, scenes.hand_export(tmp_path / "s.glb"), tmp_path, "--spp", 4, "--background", background_flag(scene)
    )
    assert np.all(engine[..., 3] == 1.0)
    assert reference[..., 3].min() == 0.0  # strahl's coverage, which Film → Transparent keeps
    assert np.array_equal(bits(engine[..., :3]), bits(reference[..., :3]))


def test_renders_the_scenes_active_camera(scene, cli, tmp_path):
    """The active camera, not the file's first: here the second camera,
    whose camera data carries the first camera object's name."""
    scenes.lit_sphere()  # camera "Camera"
    bpy.data.objects["Camera"].data.name = "Side"
    side = scenes.add_camera("Side", location=(6.0, -1.0, 1.0), data_name="Camera")
    assert scene.camera == side
    engine = scenes.render(tmp_path)
    # By hand: only the active camera in the file.
    bpy.data.objects["Camera"].hide_set(True)
    reference = scenes.cli_render(cli, scenes.hand_export(tmp_path / "side.glb"), tmp_path, "--spp", 4)
    assert np.array_equal(bits(engine), bits(reference))
    bpy.data.objects["Camera"].hide_set(False)
    scene.camera = bpy.data.objects["Camera"]
    front = scenes.render(tmp_path, "front")
    assert not np.array_equal(bits(front), bits(engine))


def test_hidden_objects_are_not_rendered(scene, tmp_path):
    sphere = scenes.lit_sphere()
    sphere.hide_render = True
    image = scenes.render(tmp_path)
    assert image[..., 3].max() == 0.0


def background_flag(scene):
    return ",".join(repr(v) for v in scene.strahl.background)
