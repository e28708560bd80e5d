"""Texture sampling: wrap modes, nearest / bilinear / trilinear (mipmapped) filters.

Owns how a texture coordinate (u, v) becomes an RGBA value, following OpenGL: wrap modes
(OpenGL 2.1 §3.8.7, applied to texel indices as OpenGL 4.6 §8.14.2 states them),
magnification (§3.8.9) and minification with mipmaps (§3.8.8, GL_LINEAR_MIPMAP_LINEAR),
and the level of detail from texture-coordinate derivatives (§3.8.8).
Does not own texture storage, image decoding or mipmap building (``rasterjit/texture.py``,
once per texture, in NumPy), nor how shading combines the colour with lighting (shade.py).

``sample`` (and ``sample_at``, which interpolates uv and the level of detail first) is the
one sampler, an ``inline_kernel`` helper returning an (r, g, b, a) tuple of float64 for
every filter; ``sample_span`` samples a span of pixels of one row of a triangle with the
same results, for the shading loops (its in-range offsets and weights vectorize);
``sample_many`` is a batch driver for ``Texture.sample``, tests and benchmarks. Its cost is
kept down by (measured, see benchmarks/RESULTS.md): no per-filter branches around inlined
array arguments (each such branch made Numba keep atomic reference-count updates of the
arrays, per sample), unsigned texel offsets (no negative-index wraparound per read), and
wrap arithmetic only for indices outside the level.

Compile time: the helpers of scalars only are plain kernels, compiled once and inlined by
LLVM, except the wrap helpers and ``bilinear_taps``, which LLVM left as calls (one a tap)
and so are ``inline_kernel``s, as is ``weigh_taps`` (the texel tuples of ``sample_span``'s
loop; not tried). Numba types an inlined helper again at each call site, with its own
inlined helpers: ``sample_many`` compiled in 17 s with every helper inlined, 5-7 s so (the
same speed; the first textured draw 47 -> 27 s, cold).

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

from .._jit import fragment_kernel, inline_kernel, kernel

NEAREST, BILINEAR, TRILINEAR = 0, 1, 2
REPEAT, CLAMP, MIRROR = 0, 1, 2
# |texel coordinate| limit before conversion to int64: u·W may overflow to inf for huge u
# (far outside the texture; the texel picked there is arbitrary but always in range).
COORD_LIMIT = 2.0 ** 62
# texture samples per ``sample_span`` call: the size of its callers' scratch, and the pixels
# the forward path tests, colours and blends at a time. Each span's loops have a fixed cost
# (set-up, alias checks); 256 against 64 (same images): the fill case blended "over" unlit
# 76-84 -> 65-71 ms, Lambert 115 -> 79-92 ms, Blinn-Phong 241-247 -> 206-215 ms, textures
# the same.
SPAN = 256


@inline_kernel
def wrap_index(i, n, mode):
    """Texel index ``i`` (int64) wrapped into 0..n−1 for a level of size ``n`` (int64).

    OpenGL 4.6 §8.14.2 (the integer form of 2.1 §3.8.7): REPEAT ``i mod n``; MIRROR
    ``k = i mod 2n``, then ``k`` below n, else ``2n − 1 − k`` (the edge texel repeats at
    each turn); CLAMP (and any unknown code) clamp-to-edge ``clamp(i, 0, n − 1)``.
    Every mode is the identity inside the level, the common case, tested first.
    """
    if i >= 0 and i < n:
        return i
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


@kernel
def floor_mod(i, n):
    """``i mod n`` (n > 0, result in 0..n−1) without a 64-bit integer division in the
    common case: the quotient is estimated in floating point and corrected by one step,
    which is exact while |i| < 2**52; beyond that (texel coordinates far outside the
    texture) the integer ``%`` takes over. Integer ``%`` takes the sign of the divisor,
    so the result is never negative."""
    q = np.int64(math.floor(np.float64(i) / np.float64(n)))
    r = i - q * n
    if r < 0:
        r += n
    elif r >= n:
        r -= n
    if r < 0 or r >= n:
        return i % n
    return r


@kernel
def texel_coord(x):
    """A texel-space coordinate limited to ±COORD_LIMIT: finite, and its floor fits int64."""
    return min(max(x, -COORD_LIMIT), COORD_LIMIT)


@kernel
def finite_or_zero(u, v):
    """(u, v, 1.0) for a finite uv, else (0.0, 0.0, 0.0): the samplers then read a valid
    texel and scale it by the last value, so a non-finite uv samples as (0, 0, 0, 0)."""
    if u - u == 0.0 and v - v == 0.0:
        return u, v, 1.0
    return 0.0, 0.0, 0.0


@kernel
def level_coords(w, h, u, v, nearest):
    """(i, j, α, β) of a finite (u, v) in a level of ``w`` x ``h`` texels: bilinear's first
    tap i = floor(u·W − ½) and its weight α = frac(u·W − ½) (v likewise), or for
    ``nearest`` the texel (floor(u·W), floor(v·H)) with α = β = 0. Row ``j`` counts from
    the bottom of the level; the indices are not yet wrapped."""
    half = 0.0 if nearest else 0.5
    x = texel_coord(u * w - half)
    y = texel_coord(v * h - half)
    xf = math.floor(x)
    yf = math.floor(y)
    alpha = 0.0 if nearest else x - xf
    beta = 0.0 if nearest else y - yf
    return np.int64(xf), np.int64(yf), alpha, beta


@kernel
def tap_set(offset, h, stride, i0, i1, j0, j1, keep, alpha, beta):
    """The four texel offsets (into the packed ``texels``) of columns ``i0, i1`` and rows
    ``j0, j1`` (in range, counted from the bottom) of the level at ``offset``, and their
    weights (1−α)(1−β), α(1−β), (1−α)β, αβ scaled by ``keep``."""
    row0 = offset + (h - 1 - j0) * stride
    row1 = offset + (h - 1 - j1) * stride
    w00 = keep * (1.0 - alpha) * (1.0 - beta)
    w10 = keep * alpha * (1.0 - beta)
    w01 = keep * (1.0 - alpha) * beta
    w11 = keep * alpha * beta
    return (row0 + 4 * i0, row0 + 4 * i1, row1 + 4 * i0, row1 + 4 * i1,
            w00, w10, w01, w11)


@inline_kernel
def bilinear_taps(offset, w, h, stride, wrap_u, wrap_v, u, v, keep, nearest):
    """The four texel offsets and weights of one level's sample at a finite (u, v), scaled
    by ``keep``; scalars only (the level's ``table`` row), so it costs no reference counts.

    GL_LINEAR (OpenGL 2.1 §3.8.8; §3.8.9 for magnification): i0 = floor(u·W − ½),
    α = frac(u·W − ½), taps i0 and i0 + 1 each wrapped, the same in v, weights
    (1−α)(1−β), α(1−β), (1−α)β, αβ. GL_NEAREST (``nearest`` true): texel
    (floor(u·W), floor(v·H)), i.e. the same taps from u·W with α = β = 0, so its one texel
    has weight ``keep`` exactly and the other three weight 0. Offsets index the packed
    ``texels`` (module docstring).
    """
    i, j, alpha, beta = level_coords(w, h, u, v, nearest)
    i0, i1 = wrap_pair(i, w, wrap_u)
    j0, j1 = wrap_pair(j, h, wrap_v)
    return tap_set(offset, h, stride, i0, i1, j0, j1, keep, alpha, beta)


@inline_kernel
def texel_at(texels, p):
    """The RGBA texel at the in-range offset ``p`` of the packed ``texels``, as float64.
    Offsets are in range (the packed layout), so they index as unsigned integers: Numba
    then skips the wraparound of negative indices (a compare, select and add per read)."""
    q = np.uint64(p)
    return (np.float64(texels[q]), np.float64(texels[q + np.uint64(1)]),
            np.float64(texels[q + np.uint64(2)]), np.float64(texels[q + np.uint64(3)]))


@inline_kernel
def weigh_taps(t00, t10, t01, t11, w00, w10, w01, w11):
    """Σ w·texel over four texels (rgba tuples of :func:`texel_at`), per channel, summed
    in tap order."""
    return (w00 * t00[0] + w10 * t10[0] + w01 * t01[0] + w11 * t11[0],
            w00 * t00[1] + w10 * t10[1] + w01 * t01[1] + w11 * t11[1],
            w00 * t00[2] + w10 * t10[2] + w01 * t01[2] + w11 * t11[2],
            w00 * t00[3] + w10 * t10[3] + w01 * t01[3] + w11 * t11[3])


@inline_kernel
def gather(texels, o00, o10, o01, o11, w00, w10, w01, w11):
    """Σ w·texel over the four taps of ``bilinear_taps``, per channel, as float64."""
    return weigh_taps(texel_at(texels, o00), texel_at(texels, o10), texel_at(texels, o01),
                      texel_at(texels, o11), w00, w10, w01, w11)


@kernel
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


@kernel
def filter_levels(filter, lod, last):
    """:func:`mip_levels` for TRILINEAR, (0, 0, 0) for the filters that read level 0."""
    if filter == TRILINEAR:
        return mip_levels(lod, last)
    return np.int64(0), np.int64(0), 0.0


@inline_kernel
def sample(texels, table, filter, wrap_u, wrap_v, u, v, lod):
    """The texture's (r, g, b, a) float64 at (u, v), filtered as ``filter`` says;
    (0, 0, 0, 0) for a non-finite u or v. ``lod`` (λ) is read only by TRILINEAR:
    GL_LINEAR_MIPMAP_LINEAR with GL_LINEAR magnification (OpenGL 2.1 §3.8.8-3.8.9),
    (1 − f)·bilinear(level d1) + f·bilinear(level d2) with (d1, d2, f) from
    :func:`mip_levels` (λ <= 0: level 0; λ >= the last level q: level q); level d2 is read
    only when f > 0. NEAREST and BILINEAR sample level 0.

    One code path for every filter (the filter only picks levels and weights), and the
    last use of ``texels`` after the one branch: Numba keeps the reference-count updates
    of an inlined array argument whose last use sits in a branch (or after an
    out-of-line call), two atomic updates per sample, contended when threads share the
    texture. So the helpers that take arrays are ``inline_kernel``s; those of scalars only
    are plain kernels, which LLVM inlines after Numba has pruned the reference counts: a
    kernel with reference counting that calls them keeps its updates, so the callers are
    ``fragment_kernel``s (``sample_many`` took 1.3-1.6x the time as a plain kernel).
    """
    u, v, keep = finite_or_zero(u, v)
    d1, d2, f = filter_levels(filter, lod, table.shape[0] - 1)
    o00, o10, o01, o11, w00, w10, w01, w11 = bilinear_taps(
        table[d1, 0], table[d1, 1], table[d1, 2], table[d1, 3], wrap_u, wrap_v, u, v, keep,
        filter == NEAREST)
    offset2, width2, height2, stride2 = table[d2, 0], table[d2, 1], table[d2, 2], table[d2, 3]
    r2, g2, b2, a2 = 0.0, 0.0, 0.0, 0.0
    if f > 0.0:         # TRILINEAR between two levels: level d2
        q00, q10, q01, q11, v00, v10, v01, v11 = bilinear_taps(
            offset2, width2, height2, stride2, wrap_u, wrap_v, u, v, keep, False)
        r2, g2, b2, a2 = gather(texels, q00, q10, q01, q11, v00, v10, v01, v11)
    # level d1 last: ``texels`` is then used after the branch and Numba prunes the
    # reference counts of the inlined arguments (it keeps them when a branch holds the
    # last use: two atomic updates a sample, contended when threads share the texture)
    r, g, b, a = gather(texels, o00, o10, o01, o11, w00, w10, w01, w11)
    if f > 0.0:
        keep1 = 1.0 - f
        r, g, b, a = (keep1 * r + f * r2, keep1 * g + f * g2, keep1 * b + f * b2,
                      keep1 * a + f * a2)
    return r, g, b, a


@kernel
def lod_from_derivatives(dudx, dvdx, dudy, dvdy, width, height):
    """Level of detail λ = log2 ρ (OpenGL 2.1 §3.8.8, without LOD bias or clamps).

    The arguments are the screen-space derivatives of the normalized coordinates (u, v) and
    level 0's size; ρ = max(|(∂u/∂x·W, ∂v/∂x·H)|, |(∂u/∂y·W, ∂v/∂y·H)|) in texels per pixel.
    Returns −inf when ρ is 0 (or NaN): magnification.
    """
    rho2_x = (dudx * width) ** 2 + (dvdx * height) ** 2
    rho2_y = (dudy * width) ** 2 + (dvdy * height) ** 2
    rho2 = rho2_x if rho2_x >= rho2_y else rho2_y
    if rho2 > 0.0:
        return 0.5 * math.log2(rho2)      # log2 ρ from ρ²: one log, no hypot or sqrt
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


@fragment_kernel
def sample_many(texels, table, filter, wrap_u, wrap_v, uv, lod, out):
    """Sample the packed texture at ``uv`` (N, 2) float64 into ``out`` (N, 4) float32.

    ``lod`` (N,) float64 is λ per sample, read only by TRILINEAR. Returns the number of
    samples written (0 when the arrays or the packed layout do not fit together).
    """
    n = min(uv.shape[0], lod.shape[0], out.shape[0])
    if uv.shape[1] < 2 or out.shape[1] < 4 or not layout_ok(texels, table):
        return 0
    for k in range(n):
        r, g, b, a = sample(texels, table, filter, wrap_u, wrap_v, uv[k, 0], uv[k, 1], lod[k])
        out[k, 0] = r
        out[k, 1] = g
        out[k, 2] = b
        out[k, 3] = a
    return n


@kernel
def lod_at(filter, ux, uy, vx, vy, sx_, sy_, u, v, inv, width, height, w0, h0):
    """λ at a pixel for TRILINEAR (0.0 for the other filters, which do not read it): the
    closed-form screen derivatives of u = U·p / S·p, ∂u/∂x = (U_x − u·S_x) / S, times
    d(xn)/d(column) = 2 / width (rows likewise); ``ux, uy, vx, vy, sx_, sy_`` are the x and
    y coefficients of the planes U, V, S and ``inv`` = 1 / S·p."""
    if filter != TRILINEAR:
        return 0.0
    sx = inv * 2.0 / width             # d(xn)/d(column) = 2 / width
    sy = inv * 2.0 / height            # |d(yn)/d(row)| = 2 / height
    return lod_from_derivatives((ux - u * sx_) * sx, (vx - v * sx_) * sx,
                                (uy - u * sy_) * sy, (vy - v * sy_) * sy, w0, h0)


@inline_kernel
def plane_row(planes, yn):
    """The texture-coordinate planes ``planes`` (3, 3), rows U, V, S, on the row at NDC
    ``yn``, as scalars: per plane its x coefficient, its y term at ``yn`` and its constant
    (:func:`row_uv` takes them)."""
    return (planes[0, 0], planes[0, 1] * yn, planes[0, 2], planes[1, 0], planes[1, 1] * yn,
            planes[1, 2], planes[2, 0], planes[2, 1] * yn, planes[2, 2])


@kernel
def row_uv(ux, uy, u1, vx, vy, v1, sx, sy, s1, xn):
    """(u, v, 1 / S) at NDC x ``xn`` of a row's planes (:func:`plane_row`):
    u = U·(xn, yn, 1) / S·(xn, yn, 1), the perspective-correct interpolation
    (``shade.face_attribute_planes``), each dot product summed x, y, constant; 1 / S is 0
    where S is 0."""
    s = sx * xn + sy + s1
    inv = 1.0 / s if s != 0.0 else 0.0
    return (ux * xn + uy + u1) * inv, (vx * xn + vy + v1) * inv, inv


@inline_kernel
def plane_uv(planes, xn, yn):
    """(u, v, 1 / S) at NDC (xn, yn) of the texture-coordinate planes ``planes`` (3, 3)
    (:func:`row_uv`)."""
    ux, uy, u1, vx, vy, v1, sx, sy, s1 = plane_row(planes, yn)
    return row_uv(ux, uy, u1, vx, vy, v1, sx, sy, s1, xn)


@inline_kernel
def sample_at(texels, table, tex, planes, xn, yn, width, height):
    """The texture's rgba at NDC (xn, yn) of a face whose texture coordinates are the
    planes ``planes`` (:func:`plane_uv`), filtered as the codes ``tex`` (5,) say ([2]
    filter, [3] wrap u, [4] wrap v). Trilinear takes its level of detail (OpenGL 2.1
    §3.8.8) from the closed-form screen derivatives of (u, v): ∂u/∂x = (U_x − u·S_x) / S,
    times d(xn)/d(column) = 2 / width (rows likewise)."""
    u, v, inv = plane_uv(planes, xn, yn)
    lod = lod_at(tex[2], planes[0, 0], planes[0, 1], planes[1, 0], planes[1, 1],
                 planes[2, 0], planes[2, 1], u, v, inv, width, height, table[0, 1],
                 table[0, 2])
    return sample(texels, table, tex[2], tex[3], tex[4], u, v, lod)


@inline_kernel
def span_inside(table, planes, xa, xb, yn, nearest):
    """True when every tap of level 0 at the NDC x from ``xa`` to ``xb`` on the row at
    ``yn`` lies inside the level at least one texel from its edges, so no index needs
    wrapping. Where S > 0 at both ends it is positive between them (S is affine), and u
    and v, ratios of affine functions with a positive denominator, are monotone along the
    row: the two ends bound them. The margin covers their rounding."""
    w, h = table[0, 1], table[0, 2]
    ua, va, inva = plane_uv(planes, xa, yn)
    ub, vb, invb = plane_uv(planes, xb, yn)
    if not (inva > 0.0 and invb > 0.0):
        return False
    half = 0.0 if nearest else 0.5
    xa, xb = ua * w - half, ub * w - half
    ya, yb = va * h - half, vb * h - half
    return (min(xa, xb) >= 1.0 and max(xa, xb) <= w - 2.0
            and min(ya, yb) >= 1.0 and max(ya, yb) <= h - 2.0)


@fragment_kernel
def sample_each(texels, table, tex, planes, c0, n, sx, yn, width, height, out):
    """:func:`sample_span`'s general case, one :func:`sample_at` per pixel; a kernel of its
    own, called rather than inlined: inlined, its code made the fast loop 20% slower, and
    every kernel that samples compiled the whole sampler again (30-50 s each, cold). The
    call costs tens of ns, which trilinear pays per run of pixels."""
    for k in range(n):
        tr, tg, tb, ta = sample_at(texels, table, tex, planes, (c0 + k + 0.5) * sx - 1.0, yn,
                                   width, height)
        out[0, k], out[1, k], out[2, k], out[3, k] = tr, tg, tb, ta


@inline_kernel
def sample_span(texels, table, tex, planes, c0, n, sx, yn, width, height, taps, tap_w,
                out):
    """The texture's rgba at the centres of pixels ``c0 .. c0 + n − 1`` (n <= SPAN) of
    the row at NDC ``yn`` into ``out[:, :n]`` ((4, SPAN) float64: channel, then sample),
    exactly as :func:`sample_at` at xn = (c + 0.5)·``sx`` − 1 gives them; ``taps``
    (4, SPAN) int64 (two rows used) and ``tap_w`` (4, SPAN) float64 are scratch, laid out
    tap first so that consecutive samples' values are adjacent (unit-stride stores, which
    LLVM vectorizes; with (SPAN, 4) rows the loop ran 1.5x slower).

    Nearest and bilinear spans whose taps all lie inside the texture (:func:`span_inside`,
    most spans of a magnified or mildly minified texture) run in two loops: texel offsets
    and weights without wrap arithmetic, a loop LLVM vectorizes, then the texel reads,
    which keep the texels of the sample before when the 2x2 block is the same or one
    column on (a magnified texture's neighbours; the full-screen quad's frame 0.85-0.93x
    the time, benchmarks/RESULTS.md).
    Per sample, wrapping costs more than the rest of a bilinear sample (measured in
    benchmarks/RESULTS.md). The indices are still clamped into the level there, so no
    read can leave it whatever the rounding. Other spans (trilinear, or taps near or past
    the edges) are sampled one by one.
    """
    filter = tex[2]
    nearest = filter == NEAREST
    last = c0 + n - 1
    if filter == TRILINEAR or not span_inside(table, planes, (c0 + 0.5) * sx - 1.0,
                                              (last + 0.5) * sx - 1.0, yn, nearest):
        sample_each(texels, table, tex, planes, c0, n, sx, yn, width, height, out)
        return
    offset, w, h, stride = table[0, 0], table[0, 1], table[0, 2], table[0, 3]
    # the planes in scalars, read once: the stores below could alias ``planes``
    ux, uy, u1, vx, vy, v1, sx_, sy_, s1 = plane_row(planes, yn)
    for k in range(n):
        u, v, inv = row_uv(ux, uy, u1, vx, vy, v1, sx_, sy_, s1, (c0 + k + 0.5) * sx - 1.0)
        i, j, alpha, beta = level_coords(w, h, u, v, nearest)
        i = min(max(i, 0), w - 2)
        j = min(max(j, 0), h - 2)
        o00, _, o01, _, w00, w10, w01, w11 = tap_set(offset, h, stride, i, i + 1, j, j + 1,
                                                     1.0, alpha, beta)
        taps[0, k], taps[1, k] = o00, o01
        tap_w[0, k], tap_w[1, k], tap_w[2, k], tap_w[3, k] = w00, w10, w01, w11
    # Columns i and i + 1 are 4 floats apart, so the taps are o00, o00 + 4, o01, o01 + 4.
    # Neighbouring samples of a magnified texture often have the same 2x2 texels, or the 2x2
    # one column to the right (whose left column is this one's right column): those are kept
    # from the sample before, not read again; the sums are gather's (weigh_taps).
    prev = np.int64(-1)
    t00 = t10 = t01 = t11 = (0.0, 0.0, 0.0, 0.0)
    for k in range(n):
        o00, o01 = taps[0, k], taps[1, k]
        if o00 != prev:
            if o00 == prev + 4:
                t00, t01 = t10, t11
            else:
                t00, t01 = texel_at(texels, o00), texel_at(texels, o01)
            t10, t11 = texel_at(texels, o00 + 4), texel_at(texels, o01 + 4)
            prev = o00
        tr, tg, tb, ta = weigh_taps(t00, t10, t01, t11, tap_w[0, k], tap_w[1, k],
                                    tap_w[2, k], tap_w[3, k])
        out[0, k], out[1, k], out[2, k], out[3, k] = tr, tg, tb, ta
