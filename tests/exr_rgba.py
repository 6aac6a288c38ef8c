"""RGBA of an EXR with OpenEXR's own Python binding: the independent reader
the Python and Blender suites check strahl's files with."""
import numpy as np
import OpenEXR


def read_exr(path):
    """RGBA float32 (H, W, 4) of a single-part EXR (its data window)."""
    with OpenEXR.File(str(path), separate_channels=True) as f:
        (x0, y0), (x1, y1) = f.header()["dataWindow"]
        w, h = x1 - x0 + 1, y1 - y0 + 1
        ch = f.channels()
        return np.stack([np.asarray(ch[c].pixels, dtype=np.float32).reshape(h, w) for c in "RGBA"], axis=-1)
