"""Renders a Mitsuba 3 scene with the scalar_rgb variant (no LLVM, no GPU)
to a float32 RGBA EXR: python3 tests/mitsuba_render.py SCENE.xml OUT.exr.
Used by tests/export.rs; the scene's own sampler, film and integrator
decide everything."""
import sys

import mitsuba as mi

mi.set_variant("scalar_rgb")
scene = mi.load_file(sys.argv[1])
image = mi.render(scene)
mi.Bitmap(image, channel_names=["R", "G", "B", "A"]).write(sys.argv[2])
