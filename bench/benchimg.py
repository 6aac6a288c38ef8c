"""Small image helpers for the benchmark scripts: EXR reading through the
`OpenEXR` Python module (pip install OpenEXR), an 8-bit sRGB PNG preview
writer with only zlib, and the pixel-by-pixel comparison of two images."""
import struct
import zlib

import numpy as np


def read_exr(path):
    """Returns (rgb float32 (h, w, 3), alpha float32 (h, w) or None)."""
    import OpenEXR
    with OpenEXR.File(path) as f:
        channels = f.channels()
        if "RGB" in channels:
            rgb = np.asarray(channels["RGB"].pixels, dtype=np.float32)
        elif "RGBA" in channels:
            rgba = np.asarray(channels["RGBA"].pixels, dtype=np.float32)
            return rgba[..., :3].copy(), rgba[..., 3].copy()
        else:
            rgb = np.stack([np.asarray(channels[c].pixels, dtype=np.float32) for c in "RGB"], axis=-1)
        alpha = np.asarray(channels["A"].pixels, dtype=np.float32) if "A" in channels else None
        return rgb, alpha


def write_png(path, rgb, exposure=1.0):
    """Linear float RGB -> clamp -> sRGB -> 8-bit PNG (a preview only)."""
    x = np.clip(np.nan_to_num(rgb * exposure), 0.0, 1.0)
    x = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    img = np.round(x * 255).astype(np.uint8)
    h, w, _ = img.shape
    raw = b"".join(b"\0" + img[j].tobytes() for j in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 6)))
        f.write(chunk(b"IEND", b""))


def silhouette_border(covered):
    """Pixels within one pixel (8-neighbourhood) of a change of coverage."""
    c = covered.astype(bool)
    edge = np.zeros_like(c)
    h, w = c.shape
    for dj in (-1, 0, 1):
        for di in (-1, 0, 1):
            if dj == 0 and di == 0:
                continue
            shifted = np.zeros_like(c)
            shifted[max(dj, 0):h + min(dj, 0), max(di, 0):w + min(di, 0)] = \
                c[max(-dj, 0):h + min(-dj, 0), max(-di, 0):w + min(-di, 0)]
            edge |= shifted != c
    return edge


def compare(test, ref, mask=None, rel_tol=1e-3):
    """Pixel-by-pixel metrics of test against ref (both (h, w, 3)). A pixel
    is 'off' where any channel differs by more than rel_tol * (1 + |ref|).
    mask: pixels to include (default all)."""
    if mask is None:
        mask = np.ones(ref.shape[:2], dtype=bool)
    d = np.abs(test.astype(np.float64) - ref.astype(np.float64))
    off = (d > rel_tol * (1.0 + np.abs(ref))).any(axis=-1) & mask
    dm = d[mask]
    n = int(mask.sum())
    return {
        "pixels": n,
        "rmse": float(np.sqrt(np.mean(dm ** 2))) if n else 0.0,
        "max_abs": float(dm.max()) if n else 0.0,
        "mean_ref": float(np.mean(ref[mask])) if n else 0.0,
        "off": int(off.sum()),
        "off_fraction": float(off.sum() / n) if n else 0.0,
        "off_mask": off,
    }
