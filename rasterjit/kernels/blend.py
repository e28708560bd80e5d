"""Blending: how a fragment's colour combines with the colour already in the framebuffer.

Owns the blend equations. The colour buffer holds straight (non-premultiplied) linear RGBA,
as the background and opaque draws leave it, so each equation is the Porter–Duff
composition of the source fragment s = (rgb, a) onto the stored d, written back straight:

* ``BLEND_NONE``: the fragment replaces the stored colour (OpenGL with blending disabled).
* ``BLEND_OVER``: src over dst (Porter & Duff 1984): a = a_s + a_d(1 − a_s),
  rgb = (rgb_s·a_s + rgb_d·a_d(1 − a_s)) / a. Over an opaque dst this is exactly OpenGL's
  glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE, ONE_MINUS_SRC_ALPHA).
* ``BLEND_PREMULTIPLIED``: the same with a source whose rgb is already multiplied by its
  alpha: rgb = (rgb_s + rgb_d·a_d(1 − a_s)) / a; over an opaque dst, OpenGL's
  (ONE, ONE_MINUS_SRC_ALPHA).
* ``BLEND_ADD``: rgb = (rgb_s·a_s + rgb_d·a_d) / a with a = a_s + a_d(1 − a_s); over an
  opaque dst, OpenGL's (SRC_ALPHA, ONE) — light added, weighted by the source's opacity.
* ``BLEND_MULTIPLY``: rgb = rgb_d·((1 − a_s) + a_s·rgb_s), a = a_d; for an opaque source,
  OpenGL's (DST_COLOR, ZERO).

Where the result's alpha is 0 nothing is there and rgb is 0. Values are not clamped (the
buffer is float; ``to_array`` clamps on the way out).

The equations are computed in float32, the colour buffer's precision: the stored colour is
float32 after every blend anyway, and float32 lanes are twice as many a vector as float64
ones (a blended fragment of the fill case: 2.7 -> 0.7 ns in float32 on colour planes,
``forward.finish_span``). Over an opaque destination the result's alpha is exactly 1
(a + (1 − a) rounds to 1 for every a in [0, 1]), so an opaque stays opaque.
"""
import numpy as np

from .._jit import inline_kernel, kernel

BLEND_MODES = ("none", "over", "premultiplied", "add", "multiply")
BLEND_NONE, BLEND_OVER, BLEND_PREMULTIPLIED, BLEND_ADD, BLEND_MULTIPLY = 0, 1, 2, 3, 4
ONE = np.float32(1.0)
ZERO = np.float32(0.0)


@inline_kernel
def blend_values(mode, r, g, b, a, dr, dg, db, da):
    """The source (r, g, b, a) blended onto the stored (dr, dg, db, da), all float32: the
    (r, g, b, a) to store."""
    if mode == BLEND_NONE:
        return r, g, b, a
    if mode == BLEND_MULTIPLY:
        keep = ONE - a
        return dr * (keep + a * r), dg * (keep + a * g), db * (keep + a * b), da
    rest = da * (ONE - a)               # weight of the stored colour
    alpha = a + rest
    if mode == BLEND_PREMULTIPLIED:
        sr, sg, sb = r, g, b
    else:
        sr, sg, sb = r * a, g * a, b * a
    if mode == BLEND_ADD:
        rest = da
    if alpha > ZERO:                    # divided, not times 1 / alpha: that overflows for
        return (sr + dr * rest) / alpha, (sg + dg * rest) / alpha, (sb + db * rest) / alpha, \
            alpha                       # an alpha below float32's smallest normal
    return ZERO, ZERO, ZERO, alpha


@kernel
def blend_many(mode, src, dst):
    """Blend each row of ``src`` (N, 4) float64, rounded to float32 as a fragment's colour
    is, into ``dst`` (N, 4) float32 in place, in order (a testing aid for
    ``blend_values``). Returns N."""
    n = min(src.shape[0], dst.shape[0])
    for i in range(n):
        r, g, b, a = blend_values(mode, np.float32(src[i, 0]), np.float32(src[i, 1]),
                                  np.float32(src[i, 2]), np.float32(src[i, 3]),
                                  dst[i, 0], dst[i, 1], dst[i, 2], dst[i, 3])
        dst[i, 0] = r
        dst[i, 1] = g
        dst[i, 2] = b
        dst[i, 3] = a
    return n
