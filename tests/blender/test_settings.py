"""scene.strahl's settings reach the render: each one equals `strahl render`
with the matching flag, and differs from the render without it."""
import bpy
import numpy as np

import scenes
from conftest import bits


def flag(values):
    return ",".join(repr(v) for v in values)


def same(a, b):
    return np.array_equal(bits(a), bits(b))


def test_spp_ambient_background_texture_decode_threads(scene, cli, tmp_path):
    scenes.textured_cube()
    s = scene.strahl
    s.spp, s.ambient, s.background, s.texture_decode, s.threads = 3, (0.1, 0.2, 0.05), (0.02, 0.03, 0.04), "RAW", 1
    engine = scenes.render(tmp_path)
    glb = scenes.hand_export(tmp_path / "cube.glb")
    flags = ["--spp", 3, "--ambient", flag(s.ambient), "--background", flag(s.background), "--texture-decode", "raw"]
    assert same(engine, scenes.cli_render(cli, glb, tmp_path, *flags, "--threads", 1))
    # Each flag changes the image, so none of them was dropped on the way.
    for i in range(0, len(flags), 2):
        without = flags[:i] + flags[i + 2 :]
        assert not same(engine, scenes.cli_render(cli, glb, tmp_path, *without, name=f"without{i}")), flags[i]


def test_default_spp_is_16(scene, cli, tmp_path):
    scenes.lit_sphere()
    scene.strahl.property_unset("spp")
    assert scene.strahl.spp == 16
    engine = scenes.render(tmp_path)
    glb = scenes.hand_export(tmp_path / "s.glb")
    assert same(engine, scenes.cli_render(cli, glb, tmp_path, "--spp", 16))
    assert not same(engine, scenes.cli_render(cli, glb, tmp_path, "--spp", 4, name="spp4"))


def test_raw_light_units_export_unitless(scene, cli, tmp_path):
    scenes.lit_sphere()
    scene.strahl.light_units = "RAW"
    engine = scenes.render(tmp_path)
    glb = scenes.hand_export(tmp_path / "unitless.glb", export_import_convert_lighting_mode="COMPAT")
    assert same(engine, scenes.cli_render(cli, glb, tmp_path, "--spp", 4, "--light-units", "raw"))
    photometric = scenes.cli_render(cli, glb, tmp_path, "--spp", 4, name="photometric")
    assert engine[..., :3].max() > 100 * photometric[..., :3].max()  # no division by 683


def test_headlight(scene, cli, tmp_path):
    bpy.ops.mesh.primitive_uv_sphere_add(radius=1.2)
    scenes.add_camera()
    lit = scenes.render(tmp_path, "lit")
    scene.strahl.headlight = False
    dark = scenes.render(tmp_path, "dark")
    glb = scenes.hand_export(tmp_path / "nolight.glb")
    assert same(lit, scenes.cli_render(cli, glb, tmp_path, "--spp", 4))
    assert same(dark, scenes.cli_render(cli, glb, tmp_path, "--spp", 4, "--no-headlight", name="nohead"))
    assert lit[..., :3].max() > 0.05 and dark[..., :3].max() == 0.0


def test_settings_panel_is_registered(scene, extension):
    engine = extension.engine.StrahlRenderEngine
    assert (engine.bl_idname, engine.bl_label) == ("STRAHL", "strahl")
    assert engine.bl_use_shading_nodes_custom is False  # Blender's shader nodes stay in the editor
    panels = {p.__name__: p for p in bpy.types.Panel.__subclasses__()}
    assert "STRAHL" in panels["RENDER_PT_strahl"].COMPAT_ENGINES
    assert "STRAHL" in panels["RENDER_PT_format"].COMPAT_ENGINES  # Blender's own output panels
    for prop in ("spp", "light_units", "headlight", "ambient", "background", "texture_decode", "threads"):
        assert bpy.types.Scene.bl_rna.properties["strahl"].fixed_type.properties[prop].description


def test_disable_and_enable_again(extension, installed):
    from bl_ui.properties_output import RENDER_PT_format

    assert bpy.ops.preferences.addon_disable(module=installed) == {"FINISHED"}
    assert not hasattr(bpy.types.Scene, "strahl") and "STRAHL" not in RENDER_PT_format.COMPAT_ENGINES
    assert bpy.ops.preferences.addon_enable(module=installed) == {"FINISHED"}
    assert hasattr(bpy.types.Scene, "strahl") and "STRAHL" in RENDER_PT_format.COMPAT_ENGINES
