"""strahl for Blender: a render engine that renders the scene with strahl.

Each frame goes through Blender's own glTF exporter (the settings are in
export.py and the README's "Render from Blender") into a temporary folder,
and strahl, the bundled Python package, renders that file in-process. The
Combined pass is strahl's linear RGB with A = coverage; Depth, Normal and
strahl's Ambient, Diffuse, Specular, Emission and Shadowed are passes.
"""
import bpy

from . import engine, panel, properties


def register():
    properties.register()
    bpy.utils.register_class(engine.StrahlRenderEngine)
    panel.register()


def unregister():
    panel.unregister()
    bpy.utils.unregister_class(engine.StrahlRenderEngine)
    properties.unregister()
