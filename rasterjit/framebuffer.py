"""The framebuffer: a linear RGBA float32 colour buffer and a float32 window-depth buffer.

Owns clearing and the conversions out: ``to_array`` (8 bits, DESIGN.md's
``round(clamp(c, 0, 1)·255)``, optionally sRGB-encoded first), ``save`` (Pillow) and the
notebook PNG representation. The buffer itself stays linear (lighting and blending happen
in linear light); sRGB is only an output encoding.
Does not own drawing: the pipeline's kernels write ``color`` and ``depth`` in place.
"""
import io

import numba
import numpy as np

from . import _validate as v
from ._jit import default_threads, run_workers
from .kernels.parallel import clear_stage
from .errors import InputError, InputTypeError
from .io.images import save_image, srgb_encode, to_uint8

MAX_SIDE = 1 << 16
# Bytes per pixel a frame takes: RGBA float32 colour, float32 depth and the pipeline's
# int32 visible-face ids; checked against the memory budget before allocating.
BYTES_PER_PIXEL = 24


def check_threads(threads):
    """``threads`` as None or an int in 1..NUMBA_NUM_THREADS (InputError / InputTypeError
    otherwise): how many threads a draw or a clear uses, None for Numba's setting."""
    if threads is None:
        return None
    return v.integer(threads, "threads", minimum=1, maximum=numba.config.NUMBA_NUM_THREADS)


def check_size(width, height):
    """``(width, height)`` as ints in 1..MAX_SIDE whose frame fits the memory budget
    (InputError / InputTypeError / ResourceLimitError otherwise)."""
    width = v.integer(width, "width", minimum=1, maximum=MAX_SIDE)
    height = v.integer(height, "height", minimum=1, maximum=MAX_SIDE)
    v.check_memory(width * height * BYTES_PER_PIXEL,
                   f"a {width}x{height} framebuffer ({BYTES_PER_PIXEL} bytes per pixel: "
                   f"colour, depth and face ids)")
    return width, height


class Framebuffer:
    """``color`` (H, W, 4) float32 linear RGBA; ``depth`` (H, W) float32, ``clear_depth``
    (1.0 unless set: far) where nothing was drawn.

    ``width``, ``height``, ``color`` and ``depth`` are read-only properties (the arrays'
    contents are writable): the kernels write ``color`` and ``depth`` as H·W pixels without
    bounds checks, so the arrays may not be replaced. ``background`` and ``clear_depth``
    may be set (checked like the constructor's arguments; used by the next ``clear``)."""

    def __init__(self, width, height, background=(0.0, 0.0, 0.0), clear_depth=1.0):
        self._width, self._height = check_size(width, height)
        self.background = background
        self.clear_depth = clear_depth
        self._color = np.empty((self._height, self._width, 4), np.float32)
        self._depth = np.empty((self._height, self._width), np.float32)
        self.clear()

    width = property(lambda self: self._width, doc="W, pixels per row")
    height = property(lambda self: self._height, doc="H, rows")
    color = property(lambda self: self._color, doc="(H, W, 4) float32 linear RGBA")
    depth = property(lambda self: self._depth, doc="(H, W) float32 window depth")

    @property
    def background(self):
        """The clear colour as 4 float32 values (RGBA, linear)."""
        return self._background

    @background.setter
    def background(self, value):
        self._background = background_rgba(value)

    @property
    def clear_depth(self):
        """The depth ``clear`` writes (OpenGL's glClearDepth), a number in [0, 1] kept (and
        read back) as float32: 1.0 by default; 0.0 with ``depth_func`` "greater" or
        "gequal", where the larger window depth wins (the nearer surface with a reversed-Z
        projection, the farther with the usual one)."""
        return self._clear_depth

    @clear_depth.setter
    def clear_depth(self, value):
        self._clear_depth = np.float32(v.number(value, "clear_depth", 0.0, 1.0))

    def clear(self, color=True, depth=True, threads=None):
        """Reset colour to the background and depth to ``clear_depth``, on ``threads``
        threads (1 to ``NUMBA_NUM_THREADS``; None: Numba's setting, ``_jit.
        default_threads()``; a NumPy fill of a 1080p frame takes a single thread 12 ms and
        more)."""
        threads = check_threads(threads)
        empty = np.zeros(0, np.float32)
        run_workers(clear_stage, threads or default_threads(),
                    self.color.reshape(-1) if color else empty,
                    self._background,
                    self.depth.reshape(-1) if depth else empty, self._clear_depth, 16)

    def to_array(self, alpha=False, srgb=False):
        """(H, W, 3) uint8, or (H, W, 4) with ``alpha=True`` (straight alpha, never encoded).
        ``srgb=True`` encodes the linear colour with the sRGB transfer function (IEC
        61966-2-1) before quantizing."""
        if not isinstance(srgb, (bool, np.bool_)):
            raise InputTypeError(f"srgb must be True or False, got {srgb!r}")
        rgb = self.color[:, :, :3]
        if srgb:
            rgb = srgb_encode(rgb)
        if not alpha:
            return to_uint8(rgb)
        return to_uint8(np.concatenate([rgb, self.color[:, :, 3:]], axis=2))

    def save(self, path, alpha=False, srgb=False):
        """Write the image with Pillow (format from the extension); returns the path."""
        return save_image(path, self.to_array(alpha=alpha, srgb=srgb))

    def _repr_png_(self):
        from PIL import Image
        buffer = io.BytesIO()
        Image.fromarray(self.to_array()).save(buffer, format="PNG")
        return buffer.getvalue()


def background_rgba(background):
    """A background colour (scalar grey, RGB or RGBA in 0..1) as 4 float32 values."""
    values = np.asarray(v.numeric_array(background, "background"), np.float64).ravel()
    if values.size == 1:
        values = np.repeat(values, 3)
    if values.size == 3:
        values = np.append(values, 1.0)
    if values.size != 4 or not np.all(np.isfinite(values)):
        raise InputError(f"background must be a grey value, RGB or RGBA, finite; "
                         f"got {background!r}")
    return values.astype(np.float32)

