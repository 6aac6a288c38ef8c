"""Scenes authored with bpy, the hand export the README prescribes, and the
render result read back as float pixels."""
import math
import os
from pathlib import Path

import bpy
import numpy as np
from mathutils import Vector

from conftest import H, W, read_exr

# The README's "Render from Blender" export settings, written out here on
# their own (not imported from the extension): a hand export with them and
# `strahl render` must give the extension's image.
README_EXPORT = dict(
    export_format="GLB",
    export_cameras=True,
    export_lights=True,
    export_extras=True,
    use_visible=True,
    use_renderable=True,
    use_active_scene=True,
    export_yup=True,
    export_apply=True,
    export_current_frame=True,
    export_animations=False,
    export_import_convert_lighting_mode="SPEC",
)


def hand_export(path, frame=None, **overrides):
    """File → Export → glTF 2.0 with the README's settings (at `frame`)."""
    if frame is not None:
        bpy.context.scene.frame_set(frame)
    result = bpy.ops.export_scene.gltf(filepath=str(path), **{**README_EXPORT, **overrides})
    assert result == {"FINISHED"} and Path(path).is_file()
    return path


def look_at(obj, target):
    direction = Vector(target) - obj.location
    obj.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()


def add_camera(name="Camera", location=(0.0, -6.0, 2.0), target=(0.0, 0.0, 0.0), lens=40.0, data_name=None):
    cam = bpy.data.objects.new(name, bpy.data.cameras.new(data_name or name))
    cam.data.lens = lens
    bpy.context.scene.collection.objects.link(cam)
    cam.location = location
    look_at(cam, target)
    bpy.context.scene.camera = cam
    return cam


def add_light(kind="POINT", name="Light", location=(3.0, -4.0, 5.0), energy=1000.0, color=(1.0, 1.0, 1.0), target=None):
    light = bpy.data.objects.new(name, bpy.data.lights.new(name, kind))
    light.data.energy = energy
    light.data.color = color
    bpy.context.scene.collection.objects.link(light)
    light.location = location
    if target is not None:
        look_at(light, target)
    return light


def principled(name, color, roughness=0.4, metallic=0.0):
    mat = bpy.data.materials.new(name)
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    bsdf.inputs["Roughness"].default_value = roughness
    bsdf.inputs["Metallic"].default_value = metallic
    return mat


def checker_image(name, size=8):
    """A small generated RGBA checker image (packed into the .blend, exported as PNG)."""
    img = bpy.data.images.new(name, size, size, alpha=False)
    px = np.zeros((size, size, 4), np.float32)
    ij = np.add.outer(np.arange(size), np.arange(size))
    px[..., 0] = np.where(ij % 2 == 0, 0.9, 0.1)
    px[..., 1] = np.linspace(0.2, 0.8, size)[:, None]
    px[..., 2] = np.where(ij % 3 == 0, 0.7, 0.3)
    px[..., 3] = 1.0
    img.pixels.foreach_set(px.ravel())
    img.pack()
    return img


def textured(name, image):
    mat = principled(name, (1.0, 1.0, 1.0), roughness=0.6)
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    tex = nodes.new("ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = "Closest"
    links.new(tex.outputs["Color"], nodes["Principled BSDF"].inputs["Base Color"])
    return mat


def lit_sphere():
    bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.2, location=(0, 0, 0))
    sphere = bpy.context.object
    bpy.ops.object.shade_smooth()
    sphere.data.materials.append(principled("Red", (0.8, 0.1, 0.05), roughness=0.3))
    add_light()
    add_camera()
    return sphere


def textured_cube():
    bpy.ops.mesh.primitive_cube_add(size=1.6, location=(0, 0, 0), rotation=(0.3, 0.2, 0.6))
    cube = bpy.context.object
    cube.data.materials.append(textured("Checker", checker_image("checker")))
    add_light(location=(-3.0, -5.0, 4.0), energy=1500.0)
    add_camera()
    return cube


def suzanne():
    bpy.ops.mesh.primitive_monkey_add(size=2.0, location=(0, 0, 0), rotation=(0, 0, math.radians(20)))
    monkey = bpy.context.object
    monkey.modifiers.new("Subdivision", "SUBSURF").levels = 1
    bpy.ops.object.shade_smooth()
    monkey.data.materials.append(principled("Gold", (0.9, 0.6, 0.2), roughness=0.35, metallic=0.8))
    add_light("SUN", name="Sun", location=(0, 0, 5), energy=3.0, target=(0.5, 1.0, 0.0))
    add_camera(location=(0.0, -6.0, 1.0))
    return monkey


def spot_scene():
    bpy.ops.mesh.primitive_plane_add(size=8.0, location=(0, 0, -1))
    bpy.context.object.data.materials.append(principled("Floor", (0.6, 0.6, 0.6), roughness=0.8))
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=0.7, location=(0, 0, -0.3))
    bpy.context.object.data.materials.append(principled("Blue", (0.1, 0.2, 0.8), roughness=0.5))
    spot = add_light("SPOT", name="Spot", location=(1.5, -1.0, 3.0), energy=800.0, color=(1.0, 0.9, 0.7), target=(0, 0, -1))
    spot.data.spot_size = math.radians(50)
    spot.data.spot_blend = 0.3
    add_camera(location=(0.0, -7.0, 4.0), target=(0, 0, -0.8))
    return spot


def render(out_dir, name="engine"):
    """F12 in background mode; the Render Result saved as a 32-bit float
    EXR and read back: (H, W, 4). The scene's view transform (AgX, the
    factory default) is not applied to EXR: the bit-for-bit tests show it."""
    result = bpy.ops.render.render()
    assert result == {"FINISHED"}
    return save_result(out_dir, name)


def save_result(out_dir, name):
    scene = bpy.context.scene
    settings = scene.render.image_settings
    settings.file_format = "OPEN_EXR"
    settings.color_depth = "32"
    settings.color_mode = "RGBA"
    settings.exr_codec = "ZIP"
    path = Path(out_dir) / f"{name}.exr"
    bpy.data.images["Render Result"].save_render(str(path), scene=scene)
    return read_exr(path)


def has_result(out_dir):
    """Whether the Render Result holds an image (`has_data` only says so
    once something has read its pixels): can it be saved?"""
    try:
        bpy.data.images["Render Result"].save_render(str(Path(out_dir) / "probe.exr"), scene=bpy.context.scene)
    except (KeyError, RuntimeError):
        return False
    return True


def cli_render(cli, glb, out_dir, *flags, name="cli"):
    """`strahl render GLB` at the test size, read back: (H, W, 4)."""
    out = Path(out_dir) / f"{name}.exr"
    cli("render", glb, "--width", W, "--height", H, "-q", "-o", out, *flags)
    return read_exr(out)


def temp_entries():
    """What is in Blender's session temp folder, where the engine exports."""
    return sorted(os.listdir(bpy.app.tempdir))
