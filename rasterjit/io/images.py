"""Images to and from files: linear float colour to 8 bits, and PNG (any Pillow format) out.

Owns the one conversion rule of DESIGN.md, ``round(clamp(c, 0, 1) · 255)``, and the sRGB
transfer functions (IEC 61966-2-1) for sRGB output and sRGB textures; no other colour
management.
"""
import os

import numpy as np

from ..errors import InputError, InputTypeError


def to_uint8(image):
    """A float image in 0..1 as uint8, ``round(clamp(c, 0, 1) · 255)``; uint8 passes through."""
    if image.dtype == np.uint8:
        return image
    return np.rint(np.clip(image, 0.0, 1.0) * 255.0).astype(np.uint8)


def save_image(path, image):
    """Save an (H, W), (H, W, 3) or (H, W, 4) image (uint8, or float in 0..1) with Pillow; the
    format follows the file extension (InputError for one Pillow cannot write, naming the
    path and the extensions it can). Returns the path."""
    if not isinstance(path, (str, os.PathLike)):
        raise InputTypeError(f"path must be a file name (str or path), got "
                             f"{type(path).__name__}")
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in writable_extensions():
        raise InputError(f"cannot save {os.fspath(path)!r}: "
                         + (f"unknown image extension {ext!r}" if ext else "no extension")
                         + "; use .png (or .jpg, .bmp, .tif, .webp, .gif; every extension "
                         f"Pillow writes: {' '.join(writable_extensions())})")
    pixels = to_uint8(np.asarray(image))
    if pixels.ndim == 3 and pixels.shape[2] == 1:
        pixels = pixels[:, :, 0]
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise FileNotFoundError(f"cannot write {path}: folder {folder} does not exist")
    from PIL import Image            # here: Pillow's import is 10-15 ms, not needed to draw
    Image.fromarray(np.ascontiguousarray(pixels)).save(path)
    return path


def writable_extensions():
    """The file extensions (lower case, with the dot) of the formats Pillow can write."""
    from PIL import Image
    Image.init()
    return sorted(ext for ext, fmt in Image.registered_extensions().items() if fmt in Image.SAVE)


def srgb_encode(linear):
    """Linear values to sRGB-encoded ones (IEC 61966-2-1): 12.92·c up to 0.0031308, then
    1.055·c^(1/2.4) − 0.055; clamped to 0..1 first."""
    c = np.clip(np.asarray(linear, np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def srgb_decode(encoded):
    """sRGB-encoded values in 0..1 to linear ones, the inverse of :func:`srgb_encode`."""
    c = np.asarray(encoded, np.float64)
    return np.where(c <= 0.04045, c / 12.92, np.power((c + 0.055) / 1.055, 2.4))
