"""The Render Properties panel (scene.strahl) and the View Layer passes panel."""
import bpy

from .properties import ENGINE_PASSES

ENGINE = "STRAHL"

# Blender's own panels that work for any engine (output, format, frame
# range, color management, camera, light and material editing): strahl
# shows them too. Every panel made for 'BLENDER_RENDER' (the generic list
# external engines join), less those below, plus the EEVEE panels that edit
# what the glTF exporter writes (light color and power, the material's
# surface nodes).
EXCLUDED_PANELS = {"DATA_PT_light"}  # DATA_PT_EEVEE_light draws the type and more
EXTRA_PANELS = {
    "DATA_PT_EEVEE_light",
    "NODE_DATA_PT_EEVEE_light",
    "EEVEE_MATERIAL_PT_context_material",
    "EEVEE_MATERIAL_PT_surface",
}


def _all_panels():
    stack = list(bpy.types.Panel.__subclasses__())
    seen = set()
    while stack:
        panel = stack.pop()
        if panel not in seen:
            seen.add(panel)
            stack.extend(panel.__subclasses__())
            yield panel


def compatible_panels():
    for panel in _all_panels():
        engines = getattr(panel, "COMPAT_ENGINES", None)
        if not isinstance(engines, set) or panel.__name__ in EXCLUDED_PANELS:
            continue
        if "BLENDER_RENDER" in engines or panel.__name__ in EXTRA_PANELS:
            yield panel


class StrahlPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    COMPAT_ENGINES = {ENGINE}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


class RENDER_PT_strahl(StrahlPanel, bpy.types.Panel):
    bl_label = "strahl"
    bl_context = "render"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.scene.strahl
        col = layout.column()
        col.prop(settings, "spp")
        col.prop(settings, "light_units")
        col.prop(settings, "headlight")
        col.prop(settings, "texture_decode")
        col = layout.column()
        col.prop(settings, "ambient")
        col.prop(settings, "background")
        col.prop(context.scene.render, "film_transparent", text="Transparent")
        col = layout.column()
        col.prop(settings, "threads")
        col.prop(settings, "max_memory")
        col.prop(context.scene.render, "use_lock_interface")


class VIEWLAYER_PT_strahl_passes(StrahlPanel, bpy.types.Panel):
    bl_label = "Passes"
    bl_context = "view_layer"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        view_layer = context.view_layer
        col = layout.column(heading="Data", align=True)
        col.prop(view_layer, "use_pass_combined")
        col.prop(view_layer, "use_pass_z")
        col.prop(view_layer, "use_pass_normal")
        col = layout.column(heading="strahl", align=True)
        for prop, _name, _aov, _d in ENGINE_PASSES:
            col.prop(view_layer.strahl, prop)


classes = (RENDER_PT_strahl, VIEWLAYER_PT_strahl_passes)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    for panel in compatible_panels():
        panel.COMPAT_ENGINES.add(ENGINE)


def unregister():
    for panel in compatible_panels():
        panel.COMPAT_ENGINES.discard(ENGINE)
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
