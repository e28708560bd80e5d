"""Texture sampling: wrap modes, nearest / bilinear / trilinear (mipmapped) filters.

Owns how a texture coordinate (u, v) becomes an RGBA value, following OpenGL: wrap modes
(OpenGL 2.1 §3.8.7, applied to texel indices as OpenGL 4.6 §8.14.2 states them),
magnification (§3.8.9) and minification with mipmaps (§3.8.8, GL_LINEAR_MIPMAP_LINEAR),
and the level of detail from texture-coordinate derivatives (§3.8.8).
Does not own texture storage, image decoding or mipmap building (``rasterjit/texture.py``,
once per texture, in NumPy), nor how shading combines the colour with lighting (shade.py).

The samplers are ``inline_kernel`` helpers returning an (r, g, b, a) tuple of float64, meant
to be inlined into per-pixel shading loops; ``sample_many`` is a batch driver for tests and
benchmarks.

Packed layout (``Texture.packed()``):

* ``texels``: 1-D float32, the RGBA texels of every mipmap level one after another. In level
  ``l`` the texel at image row ``r`` (row 0 is the TOP of the image) and column ``c`` has its
  channel ``k`` at ``texels[table[l, 0] + r * table[l, 3] + 4 * c + k]``.
* ``table``: (levels, 4) int64 rows ``(offset, width, height, row_stride)``, offset and
  row stride counted in float32 elements (``row_stride == 4 * width``).
* filter code ``NEAREST`` / ``BILINEAR`` / ``TRILINEAR``; wrap codes ``REPEAT`` / ``CLAMP``
  (clamp-to-edge) / ``MIRROR`` (mirrored repeat), one for u and one for v.

Conventions (OpenGL's): u runs along the columns, v = 0 is the bottom row of the image (image
row ``height - 1``) and v = 1 its top; texel i's centre is at (i + 0.5) / size. Nearest takes
texel ``floor(u·W)``; bilinear blends the 2x2 texels around ``u·W − 0.5`` with weights from
its fractional part; the wrap mode maps every texel index (each of bilinear's 4 taps) into
0..size−1. Any finite uv is safe: texel coordinates are limited to ±2**62 before they
become int64 indices and wrapping is exact integer arithmetic, so no index ever leaves its
level. A non-finite u or v samples as (0, 0, 0, 0).
"""
import math

import numpy as np

from .._jit import inline_kernel, kernel

NEAREST, BILINEAR, TRILINEAR = 0, 1, 2
REPEAT, CLAMP, MIRROR = 0, 1, 2
# |texel coordinate| limit before conversion to int64: u·W may overflow to inf for huge u
# (far outside the texture; the texel picked there is arbitrary but always in range).
COORD_LIMIT = 2.0 ** 62


@inline_kernel
def wrap_index(i, n, mode):
    """Texel index ``i`` (int64) wrapped into 0..n−1 for a level of size ``n`` (int64).

    OpenGL 4.6 §8.14.2 (the integer form of 2.1 §3.8.7): REPEAT ``i mod n``; MIRROR
    ``k = i mod 2n``, then ``k`` below n, else ``2n − 1 − k`` (the edge texel repeats at
    each turn); CLAMP (and any unknown code) clamp-to-edge ``clamp(i, 0, n − 1)``.
    Integer ``%`` takes the sign of the divisor, so the result is never negative.
    """
    if mode == REPEAT:
        return floor_mod(i, n)
    if mode == MIRROR:
        k = floor_mod(i, 2 * n)
        return k if k < n else 2 * n - 1 - k
    return min(max(i, 0), n - 1)


@inline_kernel
def wrap_pair(i, n, mode):
    """The wrapped indices of texels ``i`` and ``i + 1`` (bilinear's two taps on one axis);
    for REPEAT the second follows from the first without another modulo."""
    i0 = wrap_index(i, n, mode)
    if mode == REPEAT:
        return i0, (i0 + 1 if i0 + 1 < n else i0 + 1 - n)
    return i0, wrap_index(i + 1, n, mode)


@inline_kernel
def floor_mod(i, n):
    """``i mod n`` (n > 0, result in 0..n−1) without a 64-bit integer division in the
    common case: the quotient is estimated in floating point and corrected by one step,
    which is exact while |i| < 2**52; beyond that (texel coordinates far outside the
    texture) the integer ``%`` takes over."""
    q = np.int64(math.floor(np.float64(i) / np.float64(n)))
    r = i - q * n
    if r < 0:
        r += n
    elif r >= n:
        r -= n
    if r < 0 or r >= n:
        return i % n
    return r


@inline_kernel
def texel_coord(x):
    """A texel-space coordinate limited to ±COORD_LIMIT: finite, and its floor fits int64."""
    return min(max(x, -COORD_LIMIT), COORD_LIMIT)


@inline_kernel
def texel_offset(table, level, i, j):
    """Float index of texel column ``i``, row ``j`` counted from the BOTTOM, of ``level``."""
    return table[level, 0] + (table[level, 2] - 1 - j) * table[level, 3] + 4 * i


@inline_kernel
def finite_or_zero(u, v):
    """(u, v, 1.0) for a finite uv, else (0.0, 0.0, 0.0): the samplers then read a valid
    texel and scale it by the last value, so a non-finite uv samples as (0, 0, 0, 0)."""
    if u - u == 0.0 and v - v == 0.0:
        return u, v, 1.0
    return 0.0, 0.0, 0.0


@inline_kernel
def sample_nearest(texels, table, level, wrap_u, wrap_v, u, v):
    """GL_NEAREST on ``level`` (OpenGL 2.1 §3.8.8): texel (floor(u·W), floor(v·H)) after
    wrapping. Returns (r, g, b, a) float64; (0, 0, 0, 0) for non-finite u or v.

    Branch-free around the texel reads on purpose: Numba keeps reference-count updates of
    the inlined array arguments inside conditional blocks, which costs ~50 ns a sample.
    """
    u, v, keep = finite_or_zero(u, v)
    w = table[level, 1]
    h = table[level, 2]
    i = wrap_index(np.int64(math.floor(texel_coord(u * w))), w, wrap_u)
    j = wrap_index(np.int64(math.floor(texel_coord(v * h))), h, wrap_v)
    o = texel_offset(table, level, i, j)
    return (keep * texels[o], keep * texels[o + 1], keep * texels[o + 2],
            keep * texels[o + 3])


@inline_kernel
def sample_bilinear(texels, table, level, wrap_u, wrap_v, u, v):
    """GL_LINEAR on ``level`` (OpenGL 2.1 §3.8.8; §3.8.9 for magnification):
    i0 = floor(u·W − ½), α = frac(u·W − ½), taps i0 and i0 + 1 each wrapped, the same in v,
    τ = (1−α)(1−β)τ00 + α(1−β)τ10 + (1−α)βτ01 + αβτ11. Returns (r, g, b, a) float64;
    (0, 0, 0, 0) for non-finite u or v. Branch-free around the reads (see sample_nearest).
    """
    u, v, keep = finite_or_zero(u, v)
    w = table[level, 1]
    h = table[level, 2]
    x = texel_coord(u * w - 0.5)
    y = texel_coord(v * h - 0.5)
    xf = math.floor(x)
    yf = math.floor(y)
    alpha = x - xf
    beta = y - yf
    x0 = np.int64(xf)
    y0 = np.int64(yf)
    i0, i1 = wrap_pair(x0, w, wrap_u)
    j0, j1 = wrap_pair(y0, h, wrap_v)
    o00 = texel_offset(table, level, i0, j0)
    o10 = texel_offset(table, level, i1, j0)
    o01 = texel_offset(table, level, i0, j1)
    o11 = texel_offset(table, level, i1, j1)
    w00 = keep * (1.0 - alpha) * (1.0 - beta)
    w10 = keep * alpha * (1.0 - beta)
    w01 = keep * (1.0 - alpha) * beta
    w11 = keep * alpha * beta
    r = w00 * texels[o00] + w10 * texels[o10] + w01 * texels[o01] + w11 * texels[o11]
    g = (w00 * texels[o00 + 1] + w10 * texels[o10 + 1]
         + w01 * texels[o01 + 1] + w11 * texels[o11 + 1])
    b = (w00 * texels[o00 + 2] + w10 * texels[o10 + 2]
         + w01 * texels[o01 + 2] + w11 * texels[o11 + 2])
    a = (w00 * texels[o00 + 3] + w10 * texels[o10 + 3]
         + w01 * texels[o01 + 3] + w11 * texels[o11 + 3])
    return np.float64(r), np.float64(g), np.float64(b), np.float64(a)


@inline_kernel
def mip_levels(lod, last):
    """(d1, d2, f) of GL_LINEAR_MIPMAP_LINEAR (OpenGL 2.1 §3.8.8) for λ = ``lod`` and last
    level ``last``: λ <= 0 (or NaN) is magnification, (0, 0, 0); λ >= last gives
    (last, last, 0); otherwise (floor λ, floor λ + 1, frac λ)."""
    if not lod > 0.0:
        return np.int64(0), np.int64(0), 0.0
    if lod >= last:
        return np.int64(last), np.int64(last), 0.0
    d = math.floor(lod)
    return np.int64(d), np.int64(d) + 1, lod - d


@inline_kernel
def sample_trilinear(texels, table, wrap_u, wrap_v, u, v, lod):
    """GL_LINEAR_MIPMAP_LINEAR with GL_LINEAR magnification (OpenGL 2.1 §3.8.8-3.8.9):
    (1 − f)·bilinear(level d1) + f·bilinear(level d2), (d1, d2, f) from :func:`mip_levels`
    (λ <= 0: bilinear on level 0; λ >= last level q: bilinear on level q). Both levels
    are always read (branch-free, see sample_nearest); f = 0 returns level d1 exactly.
    """
    d1, d2, f = mip_levels(lod, table.shape[0] - 1)
    r0, g0, b0, a0 = sample_bilinear(texels, table, d1, wrap_u, wrap_v, u, v)
    r1, g1, b1, a1 = sample_bilinear(texels, table, d2, wrap_u, wrap_v, u, v)
    keep = 1.0 - f
    return keep * r0 + f * r1, keep * g0 + f * g1, keep * b0 + f * b1, keep * a0 + f * a1


@inline_kernel
def lod_from_derivatives(dudx, dvdx, dudy, dvdy, width, height):
    """Level of detail λ = log2 ρ (OpenGL 2.1 §3.8.8, without LOD bias or clamps).

    The arguments are the screen-space derivatives of the normalized coordinates (u, v) and
    level 0's size; ρ = max(|(∂u/∂x·W, ∂v/∂x·H)|, |(∂u/∂y·W, ∂v/∂y·H)|) in texels per pixel.
    Returns −inf when ρ is 0 (or NaN): magnification.
    """
    rho_x = math.hypot(dudx * width, dvdx * height)
    rho_y = math.hypot(dudy * width, dvdy * height)
    rho = rho_x if rho_x >= rho_y else rho_y
    if rho > 0.0:
        return math.log2(rho)
    return -math.inf


@inline_kernel
def layout_ok(texels, table):
    """True when every level of ``table`` lies inside ``texels`` (the packed invariant)."""
    if table.shape[0] < 1 or table.shape[1] < 4:
        return False
    for level in range(table.shape[0]):
        offset, w, h, stride = table[level, 0], table[level, 1], table[level, 2], table[level, 3]
        if offset < 0 or w < 1 or h < 1 or stride != 4 * w:
            return False
        if offset + stride * h > texels.shape[0]:
            return False
    return True


@kernel
def sample_many(texels, table, filter, wrap_u, wrap_v, uv, lod, out):
    """Sample the packed texture at ``uv`` (N, 2) float64 into ``out`` (N, 4) float32.

    ``lod`` (N,) float64 is λ per sample, read only by TRILINEAR. Returns the number of
    samples written (0 when the arrays or the packed layout do not fit together).
    """
    n = min(uv.shape[0], lod.shape[0], out.shape[0])
    if uv.shape[1] < 2 or out.shape[1] < 4 or not layout_ok(texels, table):
        return 0
    if filter == NEAREST:
        for k in range(n):
            r, g, b, a = sample_nearest(texels, table, 0, wrap_u, wrap_v, uv[k, 0], uv[k, 1])
            out[k, 0] = r
            out[k, 1] = g
            out[k, 2] = b
            out[k, 3] = a
    elif filter == BILINEAR:
        for k in range(n):
            r, g, b, a = sample_bilinear(texels, table, 0, wrap_u, wrap_v, uv[k, 0], uv[k, 1])
            out[k, 0] = r
            out[k, 1] = g
            out[k, 2] = b
            out[k, 3] = a
    else:
        for k in range(n):
            r, g, b, a = sample_trilinear(texels, table, wrap_u, wrap_v,
                                          uv[k, 0], uv[k, 1], lod[k])
            out[k, 0] = r
            out[k, 1] = g
            out[k, 2] = b
            out[k, 3] = a
    return n


@inline_kernel
def sample_at(texels, table, tex, planes, xn, yn, width, height):
    """The texture's rgba at NDC (xn, yn) of a face whose texture coordinates are the
    planes ``planes`` (3, 3) — rows U, V, S with u = U·(xn, yn, 1) / S·(xn, yn, 1), the
    perspective-correct interpolation (``shade.face_attribute_planes``) — filtered as the
    codes ``tex`` (5,) say ([2] filter, [3] wrap u, [4] wrap v). Trilinear takes its level
    of detail (OpenGL 2.1 §3.8.8) from the closed-form screen derivatives of (u, v):
    ∂u/∂x = (U_x − u·S_x) / S, times d(xn)/d(column) = 2 / width (rows likewise)."""
    s = planes[2, 0] * xn + planes[2, 1] * yn + planes[2, 2]
    inv = 1.0 / s if s != 0.0 else 0.0
    u = (planes[0, 0] * xn + planes[0, 1] * yn + planes[0, 2]) * inv
    v = (planes[1, 0] * xn + planes[1, 1] * yn + planes[1, 2]) * inv
    if tex[2] == NEAREST:
        return sample_nearest(texels, table, 0, tex[3], tex[4], u, v)
    if tex[2] == BILINEAR:
        return sample_bilinear(texels, table, 0, tex[3], tex[4], u, v)
    sx = inv * 2.0 / width             # d(xn)/d(column) = 2 / width
    sy = inv * 2.0 / height            # |d(yn)/d(row)| = 2 / height
    dudx = (planes[0, 0] - u * planes[2, 0]) * sx
    dvdx = (planes[1, 0] - v * planes[2, 0]) * sx
    dudy = (planes[0, 1] - u * planes[2, 1]) * sy
    dvdy = (planes[1, 1] - v * planes[2, 1]) * sy
    lod = lod_from_derivatives(dudx, dvdx, dudy, dvdy, table[0, 1], table[0, 2])
    return sample_trilinear(texels, table, tex[3], tex[4], u, v, lod)
