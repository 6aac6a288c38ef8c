"""Render passes: Blender's Depth and Normal, and strahl's Ambient, Diffuse,
Specular, Emission and Shadowed, each equal to strahl's AOV of the same
name (`Scene.render(aovs=[...])`, `Image.aov(name)`) for the hand export."""
from pathlib import Path

import bpy
import numpy as np
import OpenEXR

import scenes
from conftest import H, W, bits

# Blender pass → (strahl AOV, EXR channel letters).
PASSES = {
    "Depth": ("depth", "Z"),
    "Normal": ("normal", "XYZ"),
    "Ambient": ("ambient", "RGB"),
    "Diffuse": ("diffuse", "RGB"),
    "Specular": ("specular", "RGB"),
    "Emission": ("emission", "RGB"),
    "Shadowed": ("shadowed", "RGB"),
}


def enable_all(view_layer):
    view_layer.use_pass_z = True
    view_layer.use_pass_normal = True
    for name in ("ambient", "diffuse", "specular", "emission", "shadowed"):
        setattr(view_layer.strahl, f"use_pass_{name}", True)


def read_layers(path, layer="ViewLayer"):
    """{pass: (H·W, C) float32} of a Blender multilayer EXR (one part per pass)."""
    channels = {}
    with OpenEXR.File(str(path), separate_channels=True) as f:
        for part in f.parts:
            channels.update({name: np.asarray(c.pixels, dtype=np.float32) for name, c in part.channels.items()})
    out = {}
    for name, (_aov, letters) in {**PASSES, "Combined": (None, "RGBA")}.items():
        keys = [f"{layer}.{name}.{c}" for c in letters]
        if all(k in channels for k in keys):
            out[name] = np.stack([channels[k].reshape(-1) for k in keys], axis=-1)
    return out


def test_passes_are_registered_per_view_layer(scene, extension):
    scenes.lit_sphere()
    view_layer = scene.view_layers[0]
    enable_all(view_layer)
    view_layer.strahl.use_pass_shadowed = False
    names = []

    class Recorder:
        def register_pass(self, scene, layer, name, channels, chanid, kind):
            names.append((name, channels, chanid, kind))

    extension.engine.StrahlRenderEngine.update_render_passes(Recorder(), scene, view_layer)
    assert names == [
        ("Combined", 4, "RGBA", "COLOR"),
        ("Depth", 1, "Z", "VALUE"),
        ("Normal", 3, "XYZ", "VECTOR"),
        ("Ambient", 3, "RGB", "COLOR"),
        ("Diffuse", 3, "RGB", "COLOR"),
        ("Specular", 3, "RGB", "COLOR"),
        ("Emission", 3, "RGB", "COLOR"),
    ]


def test_passes_equal_strahls_aovs(scene, tmp_path):
    import strahl

    scenes.spot_scene()
    glow = scenes.principled("Glow", (0.2, 0.2, 0.2))
    glow.node_tree.nodes["Principled BSDF"].inputs["Emission Color"].default_value = (0.3, 0.1, 0.0, 1.0)
    glow.node_tree.nodes["Principled BSDF"].inputs["Emission Strength"].default_value = 1.0
    bpy.data.objects["Sphere"].data.materials[0] = glow
    enable_all(scene.view_layers[0])
    assert bpy.ops.render.render() == {"FINISHED"}
    assert scenes.has_result(tmp_path), "the engine wrote no render result"
    # Every pass, as a 32-bit float multilayer EXR (one part per pass).
    settings = scene.render.image_settings
    settings.media_type = "MULTI_LAYER_IMAGE"  # Blender 5.0
    settings.file_format, settings.color_depth, settings.exr_codec = "OPEN_EXR_MULTILAYER", "32", "ZIP"
    path = Path(tmp_path) / "passes.exr"
    bpy.data.images["Render Result"].save_render(str(path), scene=scene)
    layers = read_layers(path)

    glb = scenes.hand_export(tmp_path / "spot.glb")
    aovs = [aov for aov, _ in PASSES.values()]
    image = strahl.load(glb).render(width=W, height=H, spp=4, aovs=aovs)
    assert np.array_equal(bits(layers["Combined"].reshape(H, W, 4)), bits(image.array))
    for name, (aov, letters) in PASSES.items():
        expected = image.aov(aov)
        assert expected.shape == (H, W, len(letters)), name
        assert np.array_equal(bits(layers[name].reshape(H, W, len(letters))), bits(expected)), name
    assert layers["Emission"].max() > 0.0 and layers["Diffuse"].max() > 0.0

