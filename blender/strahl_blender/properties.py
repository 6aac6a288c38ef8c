"""The render settings (`scene.strahl`) and the pass toggles (`view_layer.strahl`).

The tooltips say what each setting does in the words of strahl's scene
contract (docs/SCENE_CONTRACT.md) and of `strahl render`'s flags.
"""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatVectorProperty, IntProperty, PointerProperty


class StrahlRenderSettings(bpy.types.PropertyGroup):
    """`scene.strahl`: what `strahl render` takes as flags."""

    spp: IntProperty(
        name="Samples",
        description=(
            "Samples per pixel (--spp): 1 traces each pixel's center; N > 1 averages N "
            "stratified, jittered samples in the pixel (box filter)"
        ),
        default=16,
        min=1,
        max=65536,
        soft_max=1024,
    )
    light_units: EnumProperty(
        name="Light Units",
        description="How the KHR_lights_punctual intensities are read (--light-units)",
        items=(
            (
                "PHOTOMETRIC",
                "Photometric",
                "Lights are exported in glTF's units (Lighting Mode Standard: 683 · P / (4π) candela for a "
                "point or spot light of P watts, 683 · S lux for a sun) and strahl divides by 683: "
                "diffuse = specular = color × intensity / 683, Cycles' brightness",
            ),
            (
                "RAW",
                "Raw",
                "Lights are exported Unitless (P / (4π) for a point or spot light of P watts, S for a sun) "
                "and strahl uses color × intensity as it is",
            ),
        ),
        default="PHOTOMETRIC",
    )
    headlight: BoolProperty(
        name="Headlight",
        description=(
            "A scene with no light at all gets one headlight: a point light at the camera's position "
            "with diffuse = specular = (1, 1, 1), ambient = 0 and no attenuation (off: --no-headlight)"
        ),
        default=True,
    )
    ambient: FloatVectorProperty(
        name="Ambient",
        description=(
            "Global ambient intensity (--ambient), linear RGB: added to the lights' ambient in "
            "Σ I_a·O_a, so every surface gets ambient × its material's ambient (its base color)"
        ),
        subtype="COLOR",
        size=3,
        min=0.0,
        soft_max=1.0,
        default=(0.0, 0.0, 0.0),
    )
    background: FloatVectorProperty(
        name="Background",
        description="Color of rays that hit nothing (--background), linear RGB",
        subtype="COLOR",
        size=3,
        min=0.0,
        soft_max=1.0,
        default=(0.0, 0.0, 0.0),
    )
    texture_decode: EnumProperty(
        name="Texture Decode",
        description="How base color texels become linear values (--texture-decode)",
        items=(
            ("SRGB", "sRGB", "Texels are decoded from sRGB to linear (glTF's rule for base color textures)"),
            ("RAW", "Raw", "Texels are the plain value / 255"),
        ),
        default="SRGB",
    )
    threads: IntProperty(
        name="Threads",
        description="Render threads (--threads); 0: one per core. The image is the same bits for any number",
        default=0,
        min=0,
        max=65535,
        soft_max=256,
    )
    max_memory: IntProperty(
        name="Memory Limit",
        description=(
            "Refuse, before allocating, a scene or image that would need more than this many MiB "
            "(--max-memory); 0: three quarters of the machine's memory"
        ),
        default=0,
        min=0,
        soft_max=1 << 20,
    )


# Engine passes: (property, Blender pass name, strahl AOV, description).
ENGINE_PASSES = (
    ("use_pass_ambient", "Ambient", "ambient", "strahl's ambient term: Σ over all lights I_a·O_a plus the global ambient"),
    ("use_pass_diffuse", "Diffuse", "diffuse", "strahl's diffuse term: Σ over visible lights f_att · I_d·O_d·(n · l)"),
    ("use_pass_specular", "Specular", "specular", "strahl's specular term: Σ over visible lights f_att · I_s·O_s·max(0, r · a)^s"),
    ("use_pass_emission", "Emission", "emission", "strahl's emission E, added last (not modulated, not shadowed)"),
    ("use_pass_shadowed", "Shadowed", "shadowed", "strahl's shadowed AOV (strahl's `shadowed`)"),
)


def _pass_toggle(name, description):
    return BoolProperty(name=name, description=description + " (a render pass)", default=False)


class StrahlViewLayerSettings(bpy.types.PropertyGroup):
    """`view_layer.strahl`: which of strahl's own passes this view layer renders."""

    __annotations__ = {prop: _pass_toggle(name, desc) for prop, name, _aov, desc in ENGINE_PASSES}


classes = (StrahlRenderSettings, StrahlViewLayerSettings)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.strahl = PointerProperty(type=StrahlRenderSettings, name="strahl")
    bpy.types.ViewLayer.strahl = PointerProperty(type=StrahlViewLayerSettings, name="strahl")


def unregister():
    del bpy.types.ViewLayer.strahl
    del bpy.types.Scene.strahl
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
