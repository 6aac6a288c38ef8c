"""Esc stops a render and leaves nothing; a scene strahl refuses is one
error line in Blender's report, not a traceback."""
import time

import bpy
import pytest

import scenes


@pytest.fixture
def esc(extension, monkeypatch):
    """Presses Esc: the engine's stop check (Blender's test_break(), which
    Esc sets in the UI and nothing sets in background mode) also answers
    True once `when()` is true. Records strahl's progress reports."""
    engine_class = extension.engine.StrahlRenderEngine
    blender_stop = engine_class._stop_requested
    blender_progress = engine_class._on_progress
    state = {"when": lambda: False, "pressed_at": None, "progress": []}

    def stop_requested(self):
        if state["pressed_at"] is None and state["when"]():
            state["pressed_at"] = time.monotonic()
        return state["pressed_at"] is not None or blender_stop(self)

    def on_progress(self, fraction):
        state["progress"].append(fraction)
        return blender_progress(self, fraction)

    monkeypatch.setattr(engine_class, "_stop_requested", stop_requested)
    monkeypatch.setattr(engine_class, "_on_progress", on_progress)
    return state


def heavy(scene):
    """A render of seconds, in short rows (each row takes a small part of
    the second that Esc may take): 480 rows of 32 pixels at 1024 spp."""
    scenes.lit_sphere()
    scene.render.resolution_x, scene.render.resolution_y = 32, 480
    scene.strahl.spp = 1024
    scene.strahl.threads = 1


def test_progress_follows_strahl(scene, esc, tmp_path):
    scenes.lit_sphere()
    scenes.render(tmp_path)
    p = esc["progress"]
    assert p and p[-1] == 1.0 and p == sorted(p) and all(0.0 <= f <= 1.0 for f in p)
    assert scenes.has_result(tmp_path)


def test_esc_mid_render_stops_it_and_leaves_nothing(scene, esc, tmp_path):
    heavy(scene)
    before = scenes.temp_entries()
    esc["when"] = lambda: len(esc["progress"]) >= 1  # once strahl reported progress
    assert bpy.ops.render.render() == {"FINISHED"}
    stopped = time.monotonic()
    assert esc["pressed_at"] is not None
    assert stopped - esc["pressed_at"] < 1.0, "the render did not stop within a second of Esc"
    assert esc["progress"][-1] < 0.5  # it stopped early, and never reported 1.0
    assert scenes.temp_entries() == before  # the export folder is gone
    assert not scenes.has_result(tmp_path)


def test_esc_during_export_stops_before_strahl(scene, esc, tmp_path):
    heavy(scene)
    before = scenes.temp_entries()
    esc["when"] = lambda: True
    assert bpy.ops.render.render() == {"FINISHED"}
    assert esc["progress"] == []
    assert scenes.temp_entries() == before
    assert not scenes.has_result(tmp_path)


def render_error(capfd):
    """bpy.ops.render.render() of a scene the engine refuses: the error it
    reported, and everything Blender printed."""
    with pytest.raises(RuntimeError) as error:
        bpy.ops.render.render()
    out, err = capfd.readouterr()
    return str(error.value), out + err


def test_refused_scene_is_an_error_report(scene, cli, capfd, tmp_path):
    scenes.lit_sphere()
    bpy.ops.mesh.primitive_ico_sphere_add(subdivisions=7, location=(0, 0, 3))  # 81 920 triangles
    scene.strahl.max_memory = 1  # MiB
    before = scenes.temp_entries()
    capfd.readouterr()
    message, printed = render_error(capfd)
    assert "Traceback" not in printed
    assert scenes.temp_entries() == before
    assert not scenes.has_result(tmp_path)
    # strahl's own one-line message, as `strahl render --max-memory 1M`
    # prints it for the same scene ("strahl: FILE: what is wrong").
    glb = scenes.hand_export(tmp_path / "big.glb")
    refused = cli("render", glb, "--max-memory", "1M", "-o", tmp_path / "x.exr", check=False)
    assert refused.returncode == 1
    line = refused.stderr.strip().splitlines()[-1]
    prefix = f"strahl: {glb}: "
    assert line.startswith(prefix) and "memory limit of 1 MiB" in line, line
    what = line[len(prefix) :]
    assert message.strip() == f"Error: strahl: scene 'Scene', frame 1: {what}"


def test_hidden_camera_is_an_error_report(scene, capfd, tmp_path):
    scenes.lit_sphere()
    scene.camera.hide_set(True)
    before = scenes.temp_entries()
    capfd.readouterr()
    message, printed = render_error(capfd)
    assert "the scene's camera 'Camera' was not exported" in message
    assert "Traceback" not in printed
    assert scenes.temp_entries() == before
    assert not scenes.has_result(tmp_path)
