"""Ctrl-F12: every frame renders through the same path and equals
`strahl render SCENE.glb --frame N` of the scene exported at that frame."""
import bpy
import numpy as np

import scenes
from conftest import bits, read_exr

FRAMES = (1, 12, 24)


def animate(obj):
    """Moves and turns `obj` over frames 1 to 24 (Blender's default Bézier keys)."""
    for frame, x, turn in ((1, -1.5, 0.0), (24, 1.5, 1.2)):
        obj.location.x = x
        obj.rotation_euler.z = turn
        obj.keyframe_insert("location", frame=frame)
        obj.keyframe_insert("rotation_euler", frame=frame)


def test_animation_frames_equal_cli_frames(scene, cli, tmp_path):
    cube = scenes.textured_cube()
    animate(cube)
    scene.frame_start, scene.frame_end = 1, 24
    scene.render.filepath = str(tmp_path / "anim" / "frame_####")
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode, settings.exr_codec = "OPEN_EXR", "32", "RGBA", "ZIP"
    assert bpy.ops.render.render(animation=True) == {"FINISHED"}
    written = sorted(p.name for p in (tmp_path / "anim").iterdir())
    assert written == [f"frame_{n:04d}.exr" for n in range(1, 25)]
    images = {}
    for n in FRAMES:
        images[n] = read_exr(tmp_path / "anim" / f"frame_{n:04d}.exr")
        glb = scenes.hand_export(tmp_path / f"frame{n}.glb", frame=n)
        reference = scenes.cli_render(cli, glb, tmp_path, "--spp", 4, "--frame", n, name=f"cli{n}")
        assert np.array_equal(bits(images[n]), bits(reference)), f"frame {n}"
    # The cube moved: the three frames differ.
    assert not np.array_equal(images[1], images[12]) and not np.array_equal(images[12], images[24])


def test_single_render_uses_the_current_frame(scene, cli, tmp_path):
    cube = scenes.textured_cube()
    animate(cube)
    scene.frame_set(12)
    engine = scenes.render(tmp_path)
    glb = scenes.hand_export(tmp_path / "f12.glb", frame=12)
    assert np.array_equal(bits(engine), bits(scenes.cli_render(cli, glb, tmp_path, "--spp", 4, "--frame", 12)))
    scene.frame_set(1)
    assert not np.array_equal(bits(engine), bits(scenes.render(tmp_path, "frame1")))
