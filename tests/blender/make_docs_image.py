"""Makes docs/blender.png: a scene authored with bpy, rendered through the
extension (installed from its zip into a temporary Blender user folder).

    bash scripts/blender-addon.sh
    target/venv-blender/bin/python tests/blender/make_docs_image.py \
        target/blender/strahl_blender.zip docs/blender.png

(target/venv-blender is the venv scripts/suite-blender.sh makes.)
"""
import math
import os
import shutil
import sys
import tempfile

zip_path, out = (os.path.abspath(a) for a in sys.argv[1:3])
user = tempfile.mkdtemp(prefix="strahl-docs-")
os.environ["BLENDER_USER_RESOURCES"] = user
try:
    import bpy  # after BLENDER_USER_RESOURCES

    assert bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True) == {"FINISHED"}
    bpy.ops.wm.read_homefile(use_empty=True, use_factory_startup=True)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    os.environ.setdefault("STRAHL_BLENDER_ZIP", zip_path)
    import scenes  # the tests' scene helpers

    scene = bpy.context.scene
    scene.render.engine = "STRAHL"
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 480, 300, 100
    scene.strahl.spp = 16
    scene.strahl.ambient = (0.03, 0.03, 0.04)
    scene.strahl.background = (0.05, 0.06, 0.08)

    bpy.ops.mesh.primitive_plane_add(size=14.0, location=(0, 0, -1))
    bpy.context.object.data.materials.append(scenes.principled("Floor", (0.55, 0.55, 0.5), roughness=0.7))
    bpy.ops.mesh.primitive_monkey_add(size=1.6, location=(0, 0, -0.05), rotation=(0, 0, math.radians(-15)))
    monkey = bpy.context.object
    monkey.modifiers.new("Subdivision", "SUBSURF").levels = 2
    bpy.ops.object.shade_smooth()
    monkey.data.materials.append(scenes.principled("Gold", (0.9, 0.62, 0.25), roughness=0.3, metallic=0.4))
    bpy.ops.mesh.primitive_cube_add(size=1.1, location=(2.1, 0.6, -0.45), rotation=(0, 0, 0.5))
    bpy.context.object.data.materials.append(scenes.textured("Checker", scenes.checker_image("checker", 8)))
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=0.6, location=(-2.0, 0.4, -0.4))
    bpy.ops.object.shade_smooth()
    bpy.context.object.data.materials.append(scenes.principled("Red", (0.8, 0.08, 0.05), roughness=0.25))

    spot = scenes.add_light("SPOT", name="Spot", location=(-1.5, -3.0, 4.0), energy=2500.0, color=(1.0, 0.92, 0.8), target=(0, 0, -0.5))
    spot.data.spot_size = math.radians(60)
    spot.data.spot_blend = 0.4
    scenes.add_light("POINT", name="Fill", location=(4.0, -3.0, 2.0), energy=400.0, color=(0.6, 0.7, 1.0))
    scenes.add_camera(location=(0.0, -7.5, 2.6), target=(0.0, 0.3, -0.4), lens=42.0)

    assert bpy.ops.render.render() == {"FINISHED"}
    scene.view_settings.view_transform = "Standard"  # PNG: sRGB, like `strahl render -o x.png`
    settings = scene.render.image_settings
    settings.file_format, settings.color_mode, settings.compression = "PNG", "RGB", 100
    bpy.data.images["Render Result"].save_render(out, scene=scene)
    print(out)
finally:
    shutil.rmtree(user, ignore_errors=True)
