"""The render engine: export the frame as glTF, render it with strahl in-process."""
import os
import shutil
import tempfile

import bpy
import numpy as np
import strahl  # the wheel bundled with the extension

from . import export
from .properties import ENGINE_PASSES

# Blender's own passes that strahl fills: (view layer flag, pass name,
# channels, channel ids, type, strahl AOV).
BUILTIN_PASSES = (
    ("use_pass_z", "Depth", 1, "Z", "VALUE", "depth"),
    ("use_pass_normal", "Normal", 3, "XYZ", "VECTOR", "normal"),
)


class Cancelled(Exception):
    """Raised from strahl's progress callback when Blender asks to stop."""


def image_size(scene):
    """The render size in pixels: resolution × percentage, as Blender computes it."""
    r = scene.render
    return r.resolution_x * r.resolution_percentage // 100, r.resolution_y * r.resolution_percentage // 100


def wanted_passes(view_layer):
    """[(Blender pass name, strahl AOV)] of the passes `view_layer` asks for."""
    wanted = [(name, aov) for flag, name, _c, _ids, _t, aov in BUILTIN_PASSES if getattr(view_layer, flag)]
    settings = view_layer.strahl
    wanted += [(name, aov) for prop, name, aov, _d in ENGINE_PASSES if getattr(settings, prop)]
    return wanted


def render_options(settings, width, height, progress):
    """strahl's `Scene.render` keywords for `scene.strahl`."""
    return {
        "width": width,
        "height": height,
        "spp": settings.spp,
        "ambient": tuple(settings.ambient),
        "background": tuple(settings.background),
        "texture_decode": settings.texture_decode.lower(),
        "threads": settings.threads or None,
        "progress": progress,
    }


def load_options(settings, camera):
    """strahl.load's keywords for `scene.strahl`."""
    return {
        "camera": camera,
        "light_units": settings.light_units.lower(),
        "headlight": settings.headlight,
        "texture_decode": settings.texture_decode.lower(),
        "max_memory": settings.max_memory * (1 << 20) if settings.max_memory else None,
    }


def flipped(array):
    """Rows bottom first (Blender's render result), as one flat float32 array."""
    return np.ascontiguousarray(array[::-1], dtype=np.float32).reshape(-1)


class StrahlRenderEngine(bpy.types.RenderEngine):
    bl_idname = "STRAHL"
    bl_label = "strahl"
    bl_use_preview = False
    # The materials are Blender's own node trees (what the glTF exporter
    # reads): keep their nodes in the editor, and EEVEE for Material Preview.
    bl_use_shading_nodes_custom = False
    bl_use_eevee_viewport = True
    bl_use_postprocess = True

    def update_render_passes(self, scene=None, renderlayer=None):
        self.register_pass(scene, renderlayer, "Combined", 4, "RGBA", "COLOR")
        for flag, name, channels, ids, kind, _aov in BUILTIN_PASSES:
            if getattr(renderlayer, flag):
                self.register_pass(scene, renderlayer, name, channels, ids, kind)
        settings = renderlayer.strahl
        for prop, name, _aov, _d in ENGINE_PASSES:
            if getattr(settings, prop):
                self.register_pass(scene, renderlayer, name, 3, "RGB", "COLOR")

    def render(self, depsgraph):
        scene = depsgraph.scene  # the original scene and view layer, for the exporter
        view_layer = depsgraph.view_layer
        width, height = image_size(scene)
        base = bpy.app.tempdir or None
        folder = tempfile.mkdtemp(prefix="strahl-", dir=base)
        path = os.path.join(folder, "scene.glb")
        try:
            image = self._render(scene, view_layer, width, height, path)
        except Cancelled:
            return
        except (export.ExportError, ValueError, MemoryError, OSError, RuntimeError) as e:
            # strahl.LoadError is a ValueError, strahl.RenderError a
            # RuntimeError: each carries strahl's one-line message, which
            # names the file: here the frame it was exported from.
            where = f"scene '{scene.name}', frame {scene.frame_current}"
            self.report({"ERROR"}, "strahl: " + str(e).strip().replace(path, where))
            return
        finally:
            shutil.rmtree(folder, ignore_errors=True)
        self._write_result(scene, view_layer, width, height, image)

    def _render(self, scene, view_layer, width, height, path):
        settings = scene.strahl
        self.update_stats("", f"strahl: exporting frame {scene.frame_current} as glTF")
        export.export_glb(path, scene, view_layer, settings.light_units)
        if self._stop_requested():
            raise Cancelled
        camera = export.camera_index(export.glb_json(path), scene.camera.name)
        self.update_stats("", "strahl: loading the scene")
        loaded = strahl.load(path, **load_options(settings, camera))
        if self._stop_requested():
            raise Cancelled
        self.update_stats("", f"strahl: rendering {width}×{height}, {settings.spp} spp")

        options = render_options(settings, width, height, self._on_progress)
        aovs = [aov for _name, aov in wanted_passes(view_layer)]
        if aovs:
            options["aovs"] = aovs
        return loaded.render(**options)

    def _stop_requested(self):
        """Esc (or the window closing): Blender's test_break."""
        return self.test_break()

    def _on_progress(self, fraction):
        """strahl's progress callback (about every 50 ms while rows finish):
        Blender's progress bar, and the cancel, raised into strahl."""
        self.update_progress(fraction)
        if self._stop_requested():
            raise Cancelled

    def _write_result(self, scene, view_layer, width, height, image):
        rgba = image.array
        if not scene.render.film_transparent:
            # Film → Transparent off: an opaque image, as Blender's engines
            # write it (the background colour stays in RGB).
            rgba = rgba.copy()
            rgba[..., 3] = 1.0
        result = self.begin_result(0, 0, width, height, layer=view_layer.name)
        try:
            layer = result.layers[0]
            layer.passes["Combined"].rect.foreach_set(flipped(rgba))
            for name, aov in wanted_passes(view_layer):
                layer.passes[name].rect.foreach_set(flipped(image.aov(aov)))
        finally:
            self.end_result(result)
