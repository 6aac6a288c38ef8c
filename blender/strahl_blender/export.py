"""The scene as strahl reads it: Blender's own glTF exporter, at the current frame.

The rule for time: every frame is exported as Blender shows it at that
frame (the exporter's "Use Current Frame", Animation off), so keyframes,
constraints, drivers and modifiers are all evaluated by Blender, and strahl
renders the file as stored (no `time`). `strahl render` of such a file,
with or without `--frame N` (the file has no animation), is the same image.
"""
import json
import os
import struct
import sys

import bpy

# bpy.ops.export_scene.gltf's settings, as the README's "Render from
# Blender" lists them (light_units picks the lighting mode).
EXPORT_SETTINGS = {
    "export_format": "GLB",
    "export_cameras": True,  # Include → Cameras
    "export_lights": True,  # Include → Punctual Lights
    "export_extras": True,  # Include → Custom Properties (strahl's Phong overrides)
    "use_visible": True,  # Include → Visible Objects
    "use_renderable": True,  # Include → Renderable Objects
    "use_active_scene": True,  # Include → Active Scene
    "export_yup": True,  # Transform → +Y Up
    "export_apply": True,  # Data → Mesh → Apply Modifiers
    "export_current_frame": True,  # Animation → Use Current Frame as Object Rest Transformations
    "export_animations": False,  # Animation off: the frame's pose is the file's
}

LIGHTING_MODE = {"PHOTOMETRIC": "SPEC", "RAW": "COMPAT"}  # Standard, Unitless


class ExportError(Exception):
    """The scene could not be exported or has no camera that strahl can use."""


def export_settings(light_units):
    """The exporter's keyword arguments for strahl's `light_units`."""
    return {**EXPORT_SETTINGS, "export_import_convert_lighting_mode": LIGHTING_MODE[light_units]}


def export_glb(path, scene, view_layer, light_units):
    """Writes `scene` as `view_layer` shows it at the current frame to `path` (GLB)."""
    try:
        with bpy.context.temp_override(scene=scene, view_layer=view_layer):
            # The exporter reads the objects Blender shows, which an edit
            # since the last frame change (a script setting a keyed value)
            # may have left off the animation: evaluate the frame again, as
            # the render's own depsgraph is.
            scene.frame_set(scene.frame_current, subframe=scene.frame_subframe)
            result = bpy.ops.export_scene.gltf(filepath=str(path), **export_settings(light_units))
    except RuntimeError as e:  # the operator's report; a Python error in it ends with its last line
        print(f"strahl: Blender's glTF exporter failed:\n{e}", file=sys.stderr)
        last = [line for line in str(e).splitlines() if line.strip()][-1:] or ["(no message)"]
        raise ExportError(f"Blender's glTF exporter failed: {last[0].strip()}") from None
    if "FINISHED" not in result or not os.path.isfile(path):
        raise ExportError(f"Blender's glTF exporter did not write {path}")


def glb_json(path):
    """The JSON chunk of a GLB file."""
    with open(path, "rb") as f:
        header = f.read(20)
        magic, _version, _length, chunk_length, chunk_type = struct.unpack("<4sIIII", header)
        if magic != b"glTF" or chunk_type != 0x4E4F534A:  # "JSON"
            raise ExportError(f"{path} is not a GLB file")
        return json.loads(f.read(chunk_length))


def camera_index(gltf, node_name):
    """The index of the camera node named `node_name` among the cameras of
    the file's default scene, in strahl's order: depth first, roots and
    children in file order (as `strahl render --camera INDEX` counts)."""
    nodes = gltf.get("nodes", [])
    scenes = gltf.get("scenes", [])
    roots = scenes[gltf.get("scene", 0)].get("nodes", []) if scenes else []
    found = None
    count = 0
    stack = list(reversed(roots))
    while stack:
        index = stack.pop()
        node = nodes[index]
        if "camera" in node:
            if node.get("name") == node_name and found is None:
                found = count
            count += 1
        stack.extend(reversed(node.get("children", [])))
    if found is None:
        raise ExportError(
            f"the scene's camera '{node_name}' was not exported: strahl exports only visible, "
            "renderable objects (check its eye and camera icons in the Outliner)"
        )
    return found
