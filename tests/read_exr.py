"""Independent EXR reader for tests/cli.rs: OpenEXR's own Python binding.

usage: read_exr.py IN.exr OUT.raw
Writes width, height (two little-endian uint32) then, for each channel of
R, G, B, A present, its name letter and width*height float32 values, rows top
first. Prints the channel names and pixel types on stdout.
"""
import struct
import sys

import numpy as np
import OpenEXR

with OpenEXR.File(sys.argv[1], separate_channels=True) as f:
    header = f.header()
    channels = f.channels()
    (x0, y0), (x1, y1) = header["dataWindow"]
    w, h = x1 - x0 + 1, y1 - y0 + 1
    with open(sys.argv[2], "wb") as out:
        out.write(struct.pack("<II", w, h))
        names = []
        for name in "RGBA":
            if name in channels:
                px = np.asarray(channels[name].pixels, dtype=np.float32).reshape(h, w)
                out.write(name.encode())
                out.write(px.astype("<f4").tobytes())
                names.append(f"{name}:{channels[name].pixels.dtype}")
    print(" ".join(names))
