"""Textures: an image as linear RGBA float32 texels, its mipmap chain and packed arrays.

Owns the Python side of texturing: reading and validating the image (a numpy array, or a
file Pillow can open), converting it to float32 RGBA, building the mipmap chain once for
trilinear filtering, and packing it into the plain arrays the sampling kernels take (layout
documented in ``kernels/texture.py``, which owns the sampling). Does not own how shading
combines the sampled colour with lighting (``material.py``, ``kernels/shade.py``).

Texels keep the image's orientation: ``texels[0]`` is the image's top row, while the texture
coordinate v = 0 is its bottom row (OpenGL's convention; the kernels do the flip).
"""
import os

import numpy as np

from . import _validate as v
from .io.images import srgb_decode
from .errors import InputError, InputTypeError, ResourceLimitError
from .kernels import texture as _k

FILTERS = ("nearest", "bilinear", "trilinear")
# Bytes per texel while a texture is built and kept: the float32 RGBA level 0, a float32
# working copy and the packed flat copy; the mipmap chain adds a float64 working level
# and a third more texels. Checked against the memory budget before converting.
TEXEL_BYTES = {"nearest": 48, "bilinear": 48, "trilinear": 104}
WRAPS = ("repeat", "clamp", "mirror")
FILTER_CODES = {"nearest": _k.NEAREST, "bilinear": _k.BILINEAR, "trilinear": _k.TRILINEAR}
WRAP_CODES = {"repeat": _k.REPEAT, "clamp": _k.CLAMP, "mirror": _k.MIRROR}
# Pillow modes taken as they are (np.asarray gives the channels and dtype we accept) and
# the conversions for the rest; anything else goes to RGBA when it has alpha, else RGB.
PIL_DIRECT = ("L", "LA", "RGB", "RGBA", "I;16", "I;16L", "I;16B", "F")
PIL_CONVERT = {"1": "L", "P": "RGBA", "PA": "RGBA", "La": "LA", "RGBa": "RGBA",
               "RGBX": "RGB", "CMYK": "RGB", "YCbCr": "RGB", "LAB": "RGB", "HSV": "RGB"}


class Texture:
    """An image to sample with OpenGL's filters and wrap modes.

    ``image``: a numpy array (H, W) or (H, W, C), C in 1..4, of dtype uint8 (/255), uint16
    (/65535), float32 or float64 (finite, taken as linear values as they are); or a path to
    an image file (Pillow; palette images become RGBA, 16-bit greys are scaled /65535).
    Grey becomes r = g = b, a missing alpha is 1. ``filter``: "nearest", "bilinear" or
    "trilinear" (mipmapped, GL_LINEAR_MIPMAP_LINEAR). ``wrap``: "repeat", "clamp"
    (clamp-to-edge) or "mirror" (mirrored repeat), or a (wrap_u, wrap_v) pair.
    ``srgb=True``: the image's colour channels are sRGB-encoded (as most 8-bit photos and
    paintings are) and are decoded to linear once, before mipmapping (GL_SRGB8_ALPHA8).
    Texture coordinate (0, 0) is the bottom-left corner of the image, (1, 1) the top-right.

    Attributes, all read-only (the texels and mipmaps are built for them once: make a new
    Texture to change one): ``texels`` (H, W, 4) float32, level 0 in image orientation (row
    0 at the top); ``channels`` (the source's channel count); ``width``, ``height``;
    ``filter``; ``wrap`` as a (wrap_u, wrap_v) pair of names; ``srgb``.
    """

    def __init__(self, image, filter="bilinear", wrap="repeat", srgb=False):
        self._filter = v.choice(filter, "filter", FILTERS)
        self._wrap = _wrap_pair(wrap)
        if not isinstance(srgb, (bool, np.bool_)):
            raise InputTypeError(f"srgb must be True or False, got {srgb!r}")
        self._srgb = bool(srgb)
        rgba, self._channels = _load(image, TEXEL_BYTES[self._filter])
        if self._srgb:                  # decode once, so filtering and mipmaps are linear
            rgba[:, :, :3] = srgb_decode(np.clip(rgba[:, :, :3], 0.0, 1.0))
        levels = mipmap_chain(rgba) if self._filter == "trilinear" else [rgba]
        self._flat, self._table = _pack(levels)
        self._height, self._width = rgba.shape[:2]
        self._texels = self.level(0)

    filter = property(lambda self: self._filter, doc='"nearest", "bilinear" or "trilinear"')
    wrap = property(lambda self: self._wrap, doc="(wrap_u, wrap_v) names")
    srgb = property(lambda self: self._srgb, doc="whether the image was decoded from sRGB")
    channels = property(lambda self: self._channels, doc="the source image's channel count")
    width = property(lambda self: self._width, doc="W, texels per row of level 0")
    height = property(lambda self: self._height, doc="H, rows of level 0")
    texels = property(lambda self: self._texels, doc="(H, W, 4) float32 level 0, read-only")

    @classmethod
    def checker(cls, cells=8, size=256, colors=((1.0, 1.0, 1.0), (0.0, 0.0, 0.0)), **kwargs):
        """A ``size`` x ``size`` checkerboard of ``cells`` x ``cells`` squares alternating
        between the two ``colors`` (grey, RGB or RGBA each; the square at uv (0, 0) has the
        first); other keyword arguments go to :class:`Texture`."""
        from .material import color4
        cells = v.integer(cells, "cells", 1, 1 << 14)
        size = v.integer(size, "size", cells, 1 << 14)
        if not isinstance(colors, (tuple, list)) or len(colors) != 2:
            raise InputError(f"colors must be two colours, got {colors!r}"[:200])
        pair = np.array([color4(c, f"colors[{i}]") for i, c in enumerate(colors)], np.float32)
        idx = np.arange(size) * cells // size
        parity = (idx[::-1, None] + idx[None, :]) % 2       # row 0 is the top: v = 1
        return cls(pair[parity], **kwargs)

    @property
    def levels(self):
        """Number of mipmap levels stored: 1 unless the filter is "trilinear"."""
        return self._table.shape[0]

    def level(self, index):
        """Mipmap level ``index`` as a read-only (h, w, 4) float32 view, image orientation."""
        index = v.integer(index, "index", 0, self.levels - 1)
        offset, w, h, _ = (int(x) for x in self._table[index])
        return self._flat[offset:offset + 4 * w * h].reshape(h, w, 4)

    def packed(self):
        """What the sampling kernels take: ``(texels, table, filter, wrap_u, wrap_v)``.

        ``texels`` 1-D read-only float32 (every level's RGBA texels), ``table`` (levels, 4)
        int64 rows (offset, width, height, row stride) in float32 elements, and the int
        codes of ``kernels/texture.py``.
        """
        return (self._flat, self._table, FILTER_CODES[self.filter],
                WRAP_CODES[self.wrap[0]], WRAP_CODES[self.wrap[1]])

    def sample(self, uv, lod=0.0):
        """Sample at ``uv`` (N, 2) finite texture coordinates; ``lod`` λ, a number or (N,)
        values, used by "trilinear" only. Returns (N, 4) float32 RGBA."""
        uv = v.float_points(uv, "uv", min_points=0)
        lod_arr = np.asarray(v.numeric_array(lod, "lod"), np.float64)
        if lod_arr.ndim == 0:
            lod_arr = np.full(uv.shape[0], float(lod_arr))
        elif lod_arr.shape != (uv.shape[0],):
            raise InputError(f"lod must be a number or {uv.shape[0]} values, "
                             f"got shape {lod_arr.shape}")
        if np.isnan(lod_arr).any():
            raise InputError("lod must not be NaN")
        out = np.zeros((uv.shape[0], 4), np.float32)
        _k.sample_many(*self.packed(), uv, np.ascontiguousarray(lod_arr), out)
        return out

    def __repr__(self):
        return (f"Texture({self.width}x{self.height}, channels={self.channels}, "
                f"filter={self.filter!r}, wrap={self.wrap!r}, srgb={self.srgb}, "
                f"levels={self.levels})")


def _wrap_pair(wrap):
    """``wrap`` as a (wrap_u, wrap_v) pair of valid names."""
    if isinstance(wrap, str):
        wrap = v.choice(wrap, "wrap", WRAPS)
        return (wrap, wrap)
    if isinstance(wrap, (tuple, list)) and len(wrap) == 2:
        return (v.choice(wrap[0], "wrap_u (wrap[0])", WRAPS),
                v.choice(wrap[1], "wrap_v (wrap[1])", WRAPS))
    raise InputError(f"wrap must be one of {', '.join(repr(w) for w in WRAPS)} or a "
                     f"(wrap_u, wrap_v) pair of them, got {wrap!r}"[:200])


def _load(image, texel_bytes):
    """``image`` (array or path) as C-contiguous (H, W, 4) float32 RGBA and its channels,
    refused before converting when ``texel_bytes`` per texel exceed the memory budget."""
    if isinstance(image, (str, os.PathLike)):
        image = _read_file(os.fspath(image), texel_bytes)
    elif not isinstance(image, np.ndarray):
        raise InputTypeError(f"image must be a numpy array or a path to an image file, "
                             f"got {type(image).__name__}")
    elif image.ndim in (2, 3):
        _check_texels(image.shape[1], image.shape[0], texel_bytes)
    return _to_rgba(image)


def _check_texels(width, height, texel_bytes):
    v.check_memory(width * height * texel_bytes,
                   f"a {width}x{height} texture ({texel_bytes} bytes per texel as built)")


def _read_file(path, texel_bytes):
    """The pixels of the image file at ``path`` as a numpy array of an accepted dtype; its
    header's size is checked against the memory budget before the pixels are decoded."""
    from PIL import Image, UnidentifiedImageError
    if not os.path.isfile(path):
        raise FileNotFoundError(f"image: no such file {path!r}")
    try:
        with Image.open(path) as im:
            _check_texels(im.width, im.height, texel_bytes)
            im.load()
            mode = im.mode
            if mode == "I":             # 32-bit integer grey: how 16-bit PNGs may open
                arr = np.asarray(im)
                if arr.size and (arr.min() < 0 or arr.max() > 65535):
                    raise InputError(f"image {path!r}: 32-bit integer pixels outside "
                                     f"0..65535 are not supported")
                return arr.astype(np.uint16)
            if mode not in PIL_DIRECT:
                target = PIL_CONVERT.get(mode)
                if target is None:
                    target = "RGBA" if "A" in im.getbands() else "RGB"
                im = im.convert(target)
            return np.array(im)
    except Image.DecompressionBombError as exc:      # Pillow's own pixel limit
        raise ResourceLimitError(f"image {path!r}: {exc}") from None
    except (UnidentifiedImageError, OSError) as exc:
        raise InputError(f"image {path!r} could not be read as an image: {exc}") from None


def _to_rgba(arr):
    """Validate an image array and expand it to (H, W, 4) float32 RGBA; returns it and C."""
    kind, size = arr.dtype.kind, arr.dtype.itemsize
    if kind == "u" and size == 1:
        scale = 255.0
    elif kind == "u" and size == 2:
        scale = 65535.0
    elif kind == "f" and size in (4, 8):
        scale = None
    else:
        raise InputTypeError(f"image must have dtype uint8, uint16, float32 or float64, got "
                             f"{arr.dtype} (convert with image.astype(np.float32))")
    if arr.ndim not in (2, 3):
        raise InputError(f"image must have shape (H, W) or (H, W, C), got {arr.shape}")
    channels = 1 if arr.ndim == 2 else arr.shape[2]
    if not 1 <= channels <= 4:
        raise InputError(f"image must have 1 to 4 channels, got {channels}")
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise InputError(f"image must not be empty, got shape {arr.shape}")
    with np.errstate(over="ignore"):       # float64 beyond float32's range -> inf, refused
        values = arr.reshape(arr.shape[0], arr.shape[1], channels).astype(np.float32)
    if scale is None:
        if not np.all(np.isfinite(values)):
            bad = tuple(int(i) for i in np.argwhere(~np.isfinite(values))[0])
            raise InputError(f"image values must be finite (and within float32 range); "
                             f"image{list(bad[:arr.ndim])} is {arr[bad[:arr.ndim]]}")
    else:
        values /= np.float32(scale)
    rgba = np.ones((arr.shape[0], arr.shape[1], 4), np.float32)
    if channels <= 2:
        rgba[:, :, :3] = values[:, :, :1]
        if channels == 2:
            rgba[:, :, 3] = values[:, :, 1]
    else:
        rgba[:, :, :channels] = values
    return rgba, channels


def mipmap_chain(level0):
    """The mipmap levels of ``level0`` (H, W, 4) float32, level 0 first, down to 1x1.

    Sizes follow OpenGL: level l+1 is max(1, floor(w/2)) x max(1, floor(h/2)). Each texel
    is the box-filter mean of the 2x2 texels below it, indices clamped to the level (a
    dimension already at 1 averages its one texel twice; for an odd size the last column,
    or the top row, is left out, as Mesa's box filter does). Blocks are counted from the
    bottom-left, where texture coordinate (0, 0) lies, so level l+1's texel at (s, t) covers
    level l's texels (2s, 2t)..(2s+1, 2t+1) in the same texture coordinates.
    """
    levels = [level0]
    gl = level0[::-1].astype(np.float64)        # rows bottom-first, as OpenGL counts them
    while gl.shape[0] > 1 or gl.shape[1] > 1:
        h, w = gl.shape[:2]
        rows0 = np.minimum(2 * np.arange(max(1, h // 2)), h - 1)
        cols0 = np.minimum(2 * np.arange(max(1, w // 2)), w - 1)
        rows1 = np.minimum(rows0 + 1, h - 1)
        cols1 = np.minimum(cols0 + 1, w - 1)
        gl = 0.25 * (gl[rows0][:, cols0] + gl[rows0][:, cols1]
                     + gl[rows1][:, cols0] + gl[rows1][:, cols1])
        levels.append(np.ascontiguousarray(gl[::-1], dtype=np.float32))
    return levels


def _pack(levels):
    """One read-only flat float32 array of every level's texels and its level table."""
    table = np.zeros((len(levels), 4), np.int64)
    offset = 0
    for i, level in enumerate(levels):
        h, w = level.shape[:2]
        table[i] = (offset, w, h, 4 * w)
        offset += 4 * w * h
    flat = np.empty(offset, np.float32)
    for i, level in enumerate(levels):
        flat[table[i, 0]:table[i, 0] + level.size] = level.ravel()
    flat.setflags(write=False)
    table.setflags(write=False)
    return flat, table
