"""Materials: the reflectance of a surface, packed into the array the shading kernels read.

Owns ``Material`` and its packed layout (documented in ``kernels/shade.py``). Colours may be
a scalar (grey), RGB or RGBA, linear, usually in 0..1 (values above 1 are allowed for
emission and light-like effects). The diffuse alpha is the surface's opacity.
"""

import numpy as np

from . import _validate as v
from .kernels.fragment import TEXTURE_MODES
from .errors import InputError, InputTypeError
from .kernels.shade import REFLECTANCE_MODELS
from .texture import Texture


def color4(value, name, alpha=1.0):
    """A colour given as grey, RGB or RGBA as 4 float64 values (alpha defaults to ``alpha``)."""
    arr = np.asarray(v.numeric_array(value, name), np.float64).ravel()
    if arr.size == 1:
        arr = np.array([arr[0]] * 3 + [alpha])
    elif arr.size == 3:
        arr = np.append(arr, alpha)
    elif arr.size != 4:
        raise InputError(f"{name} must be a grey value, RGB or RGBA, got {arr.size} values")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite, got {value!r}")
    if arr.min() < 0:
        raise InputError(f"{name} must not be negative, got {value!r}")
    return arr


def _diffuse(value, name):
    rgba = color4(value, name)
    if not 0.0 <= rgba[3] <= 1.0:
        raise InputError(f"{name} alpha must lie in 0..1, got {rgba[3]}")
    return rgba


def _optional_color(value, name):
    return None if value is None else color4(value, name)


def _shininess(value, name):
    value = v.number(value, name, 0.0, np.inf)
    if not np.isfinite(value):
        raise InputError(f"{name} must be a finite number >= 0, got {value!r}")
    return value


def _texture(value, name):
    if value is not None and not isinstance(value, Texture):
        raise InputTypeError(f"{name} must be a rasterjit.Texture or None, got "
                             f"{type(value).__name__}")
    return value


class Material(v.Checked):
    """Surface reflectance for OpenGL-style lighting.

    ``diffuse`` (default 0.8 grey) with alpha as opacity; ``ambient`` None means "the same as
    the diffuse colour" (and then follows per-vertex colours, as GL_COLOR_MATERIAL with
    GL_AMBIENT_AND_DIFFUSE does); ``specular`` (default black) with ``shininess`` in 0..128
    (Blinn-Phong exponent, values above 128 allowed); ``emission`` (default black).
    Per-vertex colours of a mesh replace the diffuse colour where present.

    ``model`` is the reflectance model: "blinn-phong" (default, OpenGL's), "phong"
    (specular ``max(r·v, 0)^shininess`` with the mirror direction r of the light), "oren-nayar"
    (rough diffuse with slope deviation ``roughness``, Blinn-Phong specular) or
    "cook-torrance" (GGX microfacet specular with GGX α = ``roughness``², Fresnel from the
    specular colour as F0; Lambert diffuse). ``roughness`` in 0..1 (default 0.5) is used by
    the last two only.

    ``texture`` (a :class:`rasterjit.Texture`, or None) is sampled at the mesh's uvs;
    ``texture_mode`` "modulate" (default: the texture multiplies the diffuse colour, and the
    ambient colour when that follows the diffuse; alpha too) or "replace" (the texture's
    rgba is the colour, unlit; OpenGL's GL_REPLACE). Details in ``kernels/fragment.py``.

    Every field may be changed after construction and is checked as the constructor checks
    it (``v.Checked``).
    """

    _CHECKS = {
        "diffuse": _diffuse, "ambient": _optional_color, "specular": color4, "emission": color4,
        "shininess": _shininess, "model": lambda x, n: v.choice(x, n, REFLECTANCE_MODELS),
        "roughness": lambda x, n: v.number(x, n, 0.0, 1.0), "texture": _texture,
        "texture_mode": lambda x, n: v.choice(x, n, TEXTURE_MODES),
    }

    def __init__(self, diffuse=(0.8, 0.8, 0.8), ambient=None, specular=(0.0, 0.0, 0.0),
                 shininess=32.0, emission=(0.0, 0.0, 0.0), model="blinn-phong",
                 roughness=0.5, texture=None, texture_mode="modulate"):
        self.diffuse = diffuse
        self.ambient = ambient
        self.specular = specular
        self.emission = emission
        self.shininess = shininess
        self.model = model
        self.roughness = roughness
        self.texture = texture
        self.texture_mode = texture_mode

    def packed(self):
        """The (17,) float64 array ``kernels/shade.py`` documents."""
        out = np.zeros(17)
        out[0:3] = (self.diffuse if self.ambient is None else self.ambient)[:3]
        out[3:7] = self.diffuse
        out[7:10] = self.specular[:3]
        out[10] = self.shininess
        out[11:14] = self.emission[:3]
        out[14] = 1.0 if self.ambient is None else 0.0
        out[15] = REFLECTANCE_MODELS.index(self.model)
        out[16] = self.roughness
        return out

    def __repr__(self):
        def fmt(c):
            return "None" if c is None else "(" + ", ".join(f"{x:g}" for x in c) + ")"
        return (f"Material(diffuse={fmt(self.diffuse)}, ambient={fmt(self.ambient)}, "
                f"specular={fmt(self.specular)}, shininess={self.shininess:g}, "
                f"emission={fmt(self.emission)}, model={self.model!r}, "
                f"roughness={self.roughness:g}, texture={self.texture!r}, "
                f"texture_mode={self.texture_mode!r})")
