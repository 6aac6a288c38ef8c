"""strahl: a Phong ray tracer for glTF 2.0 scenes, rendering into NumPy arrays.

    import strahl
    scene = strahl.load("scenes/showcase.gltf")
    image = scene.render(width=640, spp=4)
    image.array          # (360, 640, 4) float32, linear RGBA
    image.save("out.exr")

Images have the same bits as `strahl render` with the same options. All
colors are linear RGB; positions are world space.
"""

import os
from typing import Any, Callable, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "os.PathLike[str]"]
_Color = Union[Sequence[float], str]
_Size = Union[int, str]

class LoadError(ValueError):
    """A scene file could not be read or is not a valid glTF 2.0 scene.

    The message names the file and what is wrong (as the CLI prints it)."""

class RenderError(RuntimeError):
    """A render or the writing of its image failed (e.g. the image file could not be written)."""

class Image:
    """A rendered image: linear RGB and coverage (alpha), row 0 at the top."""

    def __init__(self, array: npt.NDArray[np.float32]) -> None:
        """An image from an (H, W, 4) float32 array of linear RGBA (copied)."""
    @property
    def array(self) -> npt.NDArray[np.float32]:
        """(H, W, 4) float32, C-contiguous, shared with the image (not a copy)."""
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def aovs(self) -> List[str]:
        """The pass layers rendered (render(aovs=...)), in layer order: "diffuse", "light0", "depth", ..."""
    def aov(self, name: str) -> npt.NDArray[np.float32]:
        """Pass layer `name`: (H, W, C) float32 (C = 3 for colours, normal and position, 1 for
        depth, 2 for uv), shared with the image. KeyError for a pass that was not rendered."""
    def save(self, path: _Path, *, half: bool = False, png_transform: Literal["srgb", "linear"] = "srgb") -> None:
        """Write `.exr` (linear RGBA float, or half with half=True, with the passes as LAYER.CHANNEL
        channels, a tile band's data window and the render's strahlSettings record: the CLI's file)
        or `.png` (8-bit RGB, the beauty only).

        png_transform="srgb": clamp, then the sRGB curve; "linear": round(clamp(I)*255).
        Written to a temporary file and renamed: a failed write leaves nothing.
        Raises ValueError for an unknown extension, RenderError when writing fails."""
    def _repr_png_(self) -> bytes:
        """PNG bytes (sRGB) for notebooks."""

class Scene:
    """A loaded scene and its BVH; render it any number of times, from any thread."""

    @property
    def warnings(self) -> List[str]:
        """What loading noticed but did not stop for."""
    @property
    def triangle_count(self) -> int: ...
    def info(self) -> Dict[str, Any]:
        """Counts, lights, materials, cameras and warnings: the content of `strahl info --json`."""
    def render(
        self,
        *,
        width: Optional[int] = None,
        height: Optional[int] = None,
        spp: int = 1,
        ambient: Optional[_Color] = None,
        background: Optional[_Color] = None,
        texture_decode: Optional[Literal["srgb", "raw"]] = None,
        threads: Optional[int] = None,
        time: None = None,
        progress: Optional[Callable[[float], object]] = None,
        aovs: Optional[Union[str, Sequence[str]]] = None,
        tile: Optional[Union[str, Tuple[int, int]]] = None,
    ) -> Image:
        """Render through the scene's camera (chosen by load(camera=...)).

        width/height: pixels (default 800 wide; the other side from the camera's
        aspectRatio, else 4:3). spp: samples per pixel (1..65536). ambient and
        background: linear RGB (default black). texture_decode: default the one
        given to load(). threads: worker threads (default one per core; the image
        is the same for any number). time: only None here (the time is a load() option).
        progress(fraction) is called from the calling thread about every 50 ms; an
        exception it raises cancels the render and is raised here.
        aovs: passes to compute beside the beauty ("ambient", "diffuse", "specular",
        "emission", "shadowed", "lights", "normal", "depth", "position", "uv", or "all"),
        read with Image.aov(name). tile: only band K of N ("K/N" or (K, N)), saved as a
        band EXR that `strahl merge` joins with the CLI's bands.

        The GIL is released while rendering; KeyboardInterrupt stops the render.
        Raises ValueError/TypeError for bad arguments, MemoryError when the image
        would exceed load()'s max_memory."""

def load(
    path: _Path,
    *,
    scene: Optional[int] = None,
    camera: Optional[Union[int, str]] = None,
    light_units: Literal["photometric", "raw"] = "photometric",
    headlight: bool = True,
    texture_decode: Literal["srgb", "raw"] = "srgb",
    max_memory: Optional[_Size] = None,
    time: Optional[float] = None,
    animation: Optional[Union[int, str]] = None,
    allow_paths: Sequence[_Path] = (),
) -> Scene:
    """Load a glTF 2.0 file (.gltf or .glb) and build its BVH (the GIL is released).

    scene: index of the file's scene (default: its default scene). camera: index or
    node/camera name (default: the first camera node). light_units: how
    KHR_lights_punctual intensities are read. headlight: add a light at the camera
    to a scene without lights. max_memory: bytes (int) or a size such as "512M";
    default three quarters of the machine's memory; also bounds render images.
    time: apply the file's animations at this many seconds (default: nothing
    animated); animation: only this one (index or name; needs time). allow_paths:
    directories besides the file's own tree that buffers and images may come from.

    Raises LoadError (a ValueError) for a bad file, MemoryError when the scene would
    exceed max_memory, ValueError/TypeError for bad arguments."""

def render(
    path: _Path,
    *,
    scene: Optional[int] = None,
    camera: Optional[Union[int, str]] = None,
    light_units: Literal["photometric", "raw"] = "photometric",
    headlight: bool = True,
    texture_decode: Literal["srgb", "raw"] = "srgb",
    max_memory: Optional[_Size] = None,
    time: Optional[float] = None,
    animation: Optional[Union[int, str]] = None,
    allow_paths: Sequence[_Path] = (),
    width: Optional[int] = None,
    height: Optional[int] = None,
    spp: int = 1,
    ambient: Optional[_Color] = None,
    background: Optional[_Color] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[float], object]] = None,
    aovs: Optional[Union[str, Sequence[str]]] = None,
    tile: Optional[Union[str, Tuple[int, int]]] = None,
) -> Image:
    """load(path, ...) then Scene.render(...) in one call."""

_ImageLike = Union[_Path, Image, npt.NDArray[np.float32]]

def compare(
    test: _ImageLike,
    reference: _ImageLike,
    *,
    threshold: float = 0.01,
    ignore_edges: int = 0,
    exposure: Optional[float] = None,
    flip: bool = True,
    fail_above: Optional[Union[str, Sequence[str], Mapping[str, float]]] = None,
    test_layer: Optional[str] = None,
    reference_layer: Optional[str] = None,
    diff: Optional[_Path] = None,
) -> Dict[str, Any]:
    """Compare TEST with REFERENCE: the report of `strahl compare --json` as a dict.

    Each side is a path (EXR or PNG), an Image, or an (H, W, 3|4) float32 array of
    linear RGB[A]. fail_above: bounds "METRIC=VALUE" (report["passed"] says whether
    all hold). diff: also write the false-colour error image to this PNG.
    Raises OSError when a file cannot be read, ValueError for anything else wrong."""
