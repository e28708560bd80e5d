"""Rasterization of screen triangles into depth and triangle-id buffers (visibility).

Owns the depth test and the per-pixel loops. For one band of rows it walks the band's
records in order. Coverage is decided by the integer edge functions of the snapped
vertices (Pineda 1988) with the left/bottom rule of DESIGN.md folded into a per-edge bias:
a centre is inside when ``E_i − bias_i ≥ 0`` for all three edges. Paths by box size
(DESIGN.md, measured lessons):

* small triangles (box at most 2x2, visibility words): setup already found which
  centres they cover (``rec_mask``, from ``setup.setup_lanes``), so only those centres are
  depth tested;
* tiny triangles (bounding box at most ``TINY_COLUMNS`` wide): every centre of the box is
  tested branch-free, the three biased edge values stepped by their x increments and
  or-ed together (a negative value sets the sign bit);
* larger triangles: per row the exact run of covered columns is solved from the edge
  functions (``span_bound``: an estimate and an exact correction per edge and row; the
  visibility-word kernels walk each edge's bound from row to row instead, ``edge_walk``),
  and the inner loop over the run is straight line code (depth ``z = z_row + zx·c``,
  compare, select) that LLVM vectorizes;
* wide triangles (box at least ``WIDE_COLUMNS`` wide, visibility words only): the runs of
  the larger ones, 64-column segment by segment, skipping occluded segments (below).

Window depth is clamped to [0, 1] and compared in float32, as the depth buffer holds it.
The shading pass (``shade``) later colours every pixel whose id this draw wrote.

Depth functions use OpenGL's order (glDepthFunc): 0 never, 1 less, 2 equal, 3 lequal,
4 greater, 5 notequal, 6 gequal, 7 always. "less" with depth writes, the common state, and
"lequal", "greater" and "gequal" with depth writes have their own kernels (llvmpipe-style
variant selection) working on visibility words (a word ``mode`` each: ``WORD_MODES``);
every other state runs the generic kernel on the depth and id buffers directly.

Visibility words (DESIGN.md, measured lessons): for "less" with depth writes a band is
first copied into a per-worker buffer of 64-bit words ``depth key << 32 | (id + 1)``, where
the key is the float32 bit pattern of the stored depth (non-negative floats order like
their bits; a stored depth no fragment can pass — zero, negative, NaN — gets key 0) and
id + 1 is 0 for "not drawn by this draw". A fragment is then one unsigned ``min``: it wins
exactly when its depth is less, and a tie keeps the earlier fragment because records come
in submission order (a later face has a larger id; a tie with an earlier draw keeps id 0).
No branch and no select on the store, so the loops compile to SIMD code; the tiny path
tests its rows in fixed groups of 4 lanes (the buffer has ``VIS_PAD`` spare words).
Afterwards the words go back to the depth buffer (where this draw won) and the id buffer.
A draw in one batch packs and unpacks only the columns its band's records can touch
(``band_columns``; the shading then looks at those columns only): a small object in a wide
frame costs its own columns, not the rows'.
The values are those of the generic kernel bit for bit: the same depth arithmetic, the
same comparison.

"lequal" with depth writes uses the same words with the low half turned round: a face's
is ``LEQUAL_TOP − id`` (a later face is lower: it wins a tie) and a stored depth's is all
ones (any fragment of this draw at that depth is lower: it passes, as z <= stored says),
so the one unsigned ``min`` is "lequal"'s test. A stored depth no fragment can pass
(negative, NaN) is the word 0 there; −0.0 and +0.0 are key 0, which a fragment at depth
0 passes. Unpacking knows a drawn pixel by a low half that is neither 0 nor the stored
one's.

"greater" and "gequal" (a reversed depth range: the buffer cleared to 0, the larger depth
wins) use the same words with the key turned round: 1.0's bits minus the depth's bits, so
a larger depth in [0, 1] has a smaller key, exactly (integers, no rounding). A stored
depth below 0 is passed by every fragment (the key one above 1.0's bits), one above 1 or
NaN by none (the word 0); ±0 are key 1.0's bits, which a fragment at depth 0 passes only
with "gequal". "gequal" turns the low half round as "lequal" does.

Wide triangles (box at least ``WIDE_COLUMNS`` wide) also keep, per 64-column segment of
each row, an upper bound of the words there (one level of a hierarchical z-buffer, Greene,
Kass & Miller 1993): unknown (``NO_WORD``) after packing, the exact maximum once a run has
covered the whole segment, and only ever too large afterwards (words only decrease). A
run's part in a segment whose smallest word is not below the bound cannot pass anywhere
there and is skipped: the occluded parts of large triangles cost one compare per segment.
The smallest word of a run's part is at its nearest end: the end of least depth, or of
greatest depth for "greater" and "gequal".

The band kernels (``raster_band_words``, ``raster_band_generic``, ``wide_words``) are
compiled without reference counting (``_jit.fragment_kernel``): they take a view of a row
per row of a triangle, and with reference counting every view cost two atomic updates of
the buffer's count (the 100k sphere's raster stage on one thread: 17.6 -> 15.3 ms).
"""
import math

import numpy as np

from .._jit import fragment_kernel, inline_kernel, kernel, prefetch
from .interp import HALF, SUBPIXEL, edge_bias

DEPTH_FUNCS = ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always")
DEPTH_LESS = 1
DEPTH_LEQUAL = 3
DEPTH_GREATER = 4
DEPTH_GEQUAL = 6
WORDS_TIES = 1                              # word modes: bit 0, a tie passes ("lequal",
WORDS_REVERSED = 2                          # "gequal"); bit 1, the larger depth wins
WORD_MODES = {DEPTH_LESS: 0, DEPTH_LEQUAL: WORDS_TIES, DEPTH_GREATER: WORDS_REVERSED,
              DEPTH_GEQUAL: WORDS_REVERSED | WORDS_TIES}
TINY_COLUMNS = 8
VIS_PAD = 8                                 # words past a band buffer's rows (tiny lanes)
SEGMENT_SHIFT = 6                           # row segments of 64 columns carry a word bound
SEGMENT = 1 << SEGMENT_SHIFT
WIDE_COLUMNS = 2 * SEGMENT                  # boxes at least this wide test the bounds
NO_WORD = np.uint64(0xFFFFFFFFFFFFFFFF)     # a lane that covers nothing
ONE_BITS = np.int32(0x3F800000)             # float32 1.0
INF_BITS = np.int32(0x7F800000)             # float32 +inf
WORD_SHIFT = np.uint64(32)
LOW_MASK = np.uint64(0xFFFFFFFF)
LEQUAL_TOP = np.int64(0xFFFFFFFE)           # "lequal", "gequal": a face's low word is this − id
NEG_ZERO_BITS = np.int32(-0x80000000)       # float32 −0.0
ABS_MASK = np.int32(0x7FFFFFFF)
RECORD_AHEAD = 16                           # records prefetched this far ahead in a band


@inline_kernel
def depth_passes(func, z, stored):
    """OpenGL's depth comparison of incoming ``z`` against the ``stored`` value, branch-free
    (so loops around it vectorize whatever ``func``): the codes' bits are GL's, bit 0 "less",
    bit 1 "equal", bit 2 "greater"; where a NaN makes the pair unordered only "notequal"
    and "always" pass, as the comparisons themselves say."""
    lt = z < stored
    gt = z > stored
    eq = z == stored
    unordered = not (lt | gt | eq)
    return (((func & 1) != 0) & lt | ((func & 2) != 0) & eq | ((func & 4) != 0) & gt
            | ((func == 5) | (func == 7)) & unordered)


@inline_kernel
def edge_coefficients(xi, yi, xj, yj):
    """The directed edge i → j as ``E − bias = a·px + b·py + k`` (fixed point, y down):
    returns (a, b, k). ``bias`` is 0 for a left or bottom edge of a positive-area
    triangle (its centres belong to the triangle), else 1."""
    a = yj - yi
    b = xi - xj
    return a, b, -xi * a - yi * b - edge_bias(xi, yi, xj, yj)


@inline_kernel
def depth_fragment(p, z, covered, face, depth, ids, depth_func, depth_write):
    """Depth-test fragment ``p`` at window depth ``z`` (float64, unclamped) when ``covered``;
    returns 1 when it passed (depth and id written), else 0. Stores are unconditional
    selects, so the loops around this stay branch-free."""
    z = z if z > 0.0 else 0.0               # compares, not min/max: those stop vectorizing
    zf = np.float32(z if z < 1.0 else 1.0)
    stored = depth[p]
    ok = covered & depth_passes(depth_func, zf, stored)
    if depth_write:
        depth[p] = zf if ok else stored
    ids[p] = face if ok else ids[p]
    return 1 if ok else 0


@inline_kernel
def raster_tiny(row0, row1, c0, c1, e, za, zx, zy, face, depth, ids, width, depth_func,
                depth_write):
    """Test every centre of columns ``c0..c1`` (at most ``TINY_COLUMNS``) of rows
    ``row0..row1``; ``e`` = the nine edge coefficients. Returns fragments that passed."""
    passed = 0
    step0 = e[0] * SUBPIXEL
    step1 = e[3] * SUBPIXEL
    step2 = e[6] * SUBPIXEL
    px0 = np.int64(c0) * SUBPIXEL + HALF
    for r in range(row0, row1 + 1):
        py = np.int64(r) * SUBPIXEL + HALF
        e0 = e[0] * px0 + e[1] * py + e[2]
        e1 = e[3] * px0 + e[4] * py + e[5]
        e2 = e[6] * px0 + e[7] * py + e[8]
        zrow = za + zx * (c0 + 0.5) + zy * (r + 0.5)
        base = r * width + c0
        for i in range(c1 - c0 + 1):
            passed += depth_fragment(np.uint64(base + i), zrow + zx * i, (e0 | e1 | e2) >= 0,
                                     face, depth, ids, depth_func, depth_write)
            e0 += step0
            e1 += step1
            e2 += step2
    return passed


@inline_kernel
def span_bound(a, kr, lo, hi):
    """Narrow ``lo..hi`` to the columns c with ``a·(256c + 128) + kr ≥ 0`` (the exact integer
    solution of one edge inequality on a row); returns (lo, hi), empty when lo > hi.

    The bound is estimated in floating point and then corrected by testing the integer
    inequality itself, so it is exact: a 64-bit integer division per edge and row cost more
    than rasterizing a 25-pixel span.
    """
    if a == 0:
        return (lo, hi) if kr >= 0 else (np.int64(1), np.int64(0))
    q = np.int64(math.floor((-kr - HALF * a) / (SUBPIXEL * a)))
    q = min(max(q, lo - 1), hi + 1)
    if a > 0:                               # smallest c that passes
        while q <= hi and a * (SUBPIXEL * q + HALF) + kr < 0:
            q += 1
        while q > lo and a * (SUBPIXEL * (q - 1) + HALF) + kr >= 0:
            q -= 1
        return max(lo, q), hi
    while q >= lo and a * (SUBPIXEL * q + HALF) + kr < 0:       # a < 0: largest c that passes
        q -= 1
    while q < hi and a * (SUBPIXEL * (q + 1) + HALF) + kr >= 0:
        q += 1
    return lo, min(hi, q)


@inline_kernel
def raster_spans(row0, row1, c0, c1, e, za, zx, zy, face, depth, ids, width, depth_func,
                 depth_write):
    """Rows ``row0..row1`` of a larger triangle: the covered run of each row from the edge
    functions, then a straight inner loop over it. Returns fragments that passed."""
    passed = 0
    for r in range(row0, row1 + 1):
        py = np.int64(r) * SUBPIXEL + HALF
        lo, hi = span_bound(e[0], e[1] * py + e[2], np.int64(c0), np.int64(c1))
        lo, hi = span_bound(e[3], e[4] * py + e[5], lo, hi)
        lo, hi = span_bound(e[6], e[7] * py + e[8], lo, hi)
        if lo > hi:
            continue
        zrow = za + zx * (lo + 0.5) + zy * (r + 0.5)
        base = r * width + lo
        n = hi - lo + 1
        row_depth = depth[base:base + n]        # views indexed from 0: no wraparound checks,
        row_ids = ids[base:base + n]            # so LLVM vectorizes the loop
        for i in range(n):
            passed += depth_fragment(i, zrow + zx * i, True, face, row_depth, row_ids,
                                     depth_func, depth_write)
    return passed


@inline_kernel
def record_edges(k, rec_fx, rec_fy):
    """The nine edge coefficients (a, b, k per edge, ``edge_coefficients``) of record ``k``:
    edges 0 → 1, 1 → 2, 2 → 0."""
    x0 = np.int64(rec_fx[k, 0])
    x1 = np.int64(rec_fx[k, 1])
    x2 = np.int64(rec_fx[k, 2])
    y0 = np.int64(rec_fy[k, 0])
    y1 = np.int64(rec_fy[k, 1])
    y2 = np.int64(rec_fy[k, 2])
    a0, b0, k0 = edge_coefficients(x0, y0, x1, y1)
    a1, b1, k1 = edge_coefficients(x1, y1, x2, y2)
    a2, b2, k2 = edge_coefficients(x2, y2, x0, y0)
    return a0, b0, k0, a1, b1, k1, a2, b2, k2


@inline_kernel
def raster_band_impl(row_min, row_max, items, i0, i1, rec_face, rec_fx, rec_fy, rec_z,
                     rec_box, depth, ids, width, depth_func, depth_write, e):
    """Rasterize records ``items[i0:i1]`` into rows ``row_min..row_max``; ``e`` (9,) int64
    scratch for the edge coefficients. Returns fragments that passed."""
    passed = 0
    for i in range(i0, i1):
        k = items[i]
        e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8] = record_edges(k, rec_fx, rec_fy)
        c0 = rec_box[k, 0]
        c1 = rec_box[k, 1]
        r0 = max(row_min, rec_box[k, 2])
        r1 = min(row_max, rec_box[k, 3])
        face = rec_face[k]
        za = rec_z[k, 0]
        zx = rec_z[k, 1]
        zy = rec_z[k, 2]
        if c1 - c0 < TINY_COLUMNS:
            passed += raster_tiny(r0, r1, c0, c1, e, za, zx, zy, face, depth, ids, width,
                                  depth_func, depth_write)
        else:
            passed += raster_spans(r0, r1, c0, c1, e, za, zx, zy, face, depth, ids, width,
                                   depth_func, depth_write)
    return passed


@fragment_kernel
def raster_band_generic(row_min, row_max, items, i0, i1, rec_face, rec_fx, rec_fy, rec_z,
                        rec_box, depth, ids, width, depth_func, depth_write, e):
    """Rasterize records ``items[i0:i1]`` into rows ``row_min..row_max`` of the flat
    ``depth`` (float32) and ``ids`` (int32) buffers with any depth function and depth-write
    state. ``e`` (9,) int64 is scratch. Returns fragments that passed."""
    return raster_band_impl(row_min, row_max, items, i0, i1, rec_face, rec_fx, rec_fy, rec_z,
                            rec_box, depth, ids, width, depth_func, depth_write, e)


# --- "less", "lequal", "greater", "gequal" with depth writes: visibility words ----------
@kernel
def depth_word(z, idp1, reverse):
    """The visibility word of a fragment at window depth ``z`` (float64, unclamped) whose
    low half is ``idp1``: the key, float32 bits of z clamped to [0, 1] (``reverse``: 1.0's
    bits minus those, so a larger depth has the smaller key), shifted up, or-ed with idp1.
    Rounding to float32 first and clamping the bits is the same as clamping first
    (rounding is monotonic; 0 and 1 are exact), and integer min/max are branch-free."""
    bits = np.float32(z).view(np.int32)
    bits = min(max(bits, np.int32(0)), ONE_BITS)
    key = ONE_BITS - bits if reverse else bits
    return (np.uint64(key) << WORD_SHIFT) | idp1


@inline_kernel
def tiny_words(row0, row1, c0, c1, a0, b0, k0, a1, b1, k1, a2, b2, k2, za, zx, zy, idp1,
               reverse, vis, width, row_min):
    """``raster_tiny`` on visibility words: each row of the box as lanes c0..c0 + n - 1 with
    n the box width rounded up to 4 (the lanes past c1 cover nothing: they rewrite their
    word unchanged), so every row is whole vector steps. Returns fragments that passed."""
    passed = 0
    w = c1 - c0 + 1
    n = (w + 3) & ~3
    step0 = a0 * SUBPIXEL
    step1 = a1 * SUBPIXEL
    step2 = a2 * SUBPIXEL
    px0 = np.int64(c0) * SUBPIXEL + HALF
    for r in range(row0, row1 + 1):
        py = np.int64(r) * SUBPIXEL + HALF
        e0 = a0 * px0 + b0 * py + k0
        e1 = a1 * px0 + b1 * py + k1
        e2 = a2 * px0 + b2 * py + k2
        zrow = za + zx * (c0 + 0.5) + zy * (r + 0.5)
        base = np.uint64((r - row_min) * width + c0)    # unsigned, and no view: no index
        for i in range(n):                              # fix-ups in the row's set-up
            inside = ((e0 + step0 * i) | (e1 + step1 * i) | (e2 + step2 * i)) >= 0
            word = depth_word(zrow + zx * i, idp1, reverse)
            new = word if inside & (i < w) else NO_WORD
            old = vis[base + np.uint64(i)]
            passed += new < old
            vis[base + np.uint64(i)] = min(new, old)
    return passed


@inline_kernel
def small_words(row0, row1, box_r0, c0, mask, za, zx, zy, idp1, reverse, vis, width,
                row_min):
    """Rows ``row0..row1`` of a box of at most 2x2 (first row ``box_r0``, first column
    ``c0``) whose covered centres are the bits of ``mask`` (``setup.setup_lanes``): the
    depth steps of ``tiny_words`` (``zrow + zx·i``), two lanes a row (a lane outside the box
    has no bit: it rewrites its word, which is in the buffer: ``VIS_PAD``). Returns
    fragments that passed."""
    passed = 0
    for r in range(row0, row1 + 1):
        bits = mask >> (2 * (r - box_r0))
        zrow = za + zx * (c0 + 0.5) + zy * (r + 0.5)
        base = np.uint64((r - row_min) * width + c0)
        new0 = depth_word(zrow, idp1, reverse) if bits & 1 else NO_WORD
        new1 = depth_word(zrow + zx, idp1, reverse) if bits & 2 else NO_WORD
        old0 = vis[base]
        old1 = vis[base + np.uint64(1)]
        passed += (new0 < old0) + (new1 < old1)
        vis[base] = min(new0, old0)
        vis[base + np.uint64(1)] = min(new1, old1)
    return passed


@kernel
def edge_walk(a, b, kr):
    """Where the edge ``a·(256c + 128) + kr ≥ 0`` (``kr`` its row constant, ``b`` its y
    coefficient) bounds the columns c of a row, and how that bound moves from row to row,
    exactly, in integers (Bresenham's stepping: no division per row). Returns
    (q, e, dq, rem, s, turn): for a > 0, q is the smallest column inside, for a < 0 the
    largest, and e = the edge value at q, in [0, s) with s = 256|a|; one row down,
    ``e += rem; q += dq`` and then, where e >= s, ``e -= s; q += turn``. For a = 0 the edge
    does not depend on c: e = kr (the row is inside when e >= 0) and rem = 256b; s = 2**62
    is never reached."""
    if a == 0:
        return np.int64(0), kr, np.int64(0), SUBPIXEL * b, np.int64(1) << 62, np.int64(0)
    s = SUBPIXEL * abs(a)
    q = np.int64(math.floor((-kr - HALF * a) / (SUBPIXEL * a)))     # then made exact
    step = SUBPIXEL * b
    if a > 0:
        while a * (SUBPIXEL * q + HALF) + kr < 0:
            q += 1
        while a * (SUBPIXEL * (q - 1) + HALF) + kr >= 0:
            q -= 1
        d = step // s                              # 256b = s·d + rem, rem in [0, s)
        return q, a * (SUBPIXEL * q + HALF) + kr, -d, step - s * d, s, np.int64(-1)
    while a * (SUBPIXEL * q + HALF) + kr < 0:
        q -= 1
    while a * (SUBPIXEL * (q + 1) + HALF) + kr >= 0:
        q += 1
    d = step // s
    return q, a * (SUBPIXEL * q + HALF) + kr, d, step - s * d, s, np.int64(1)


@kernel
def edge_step(q, e, dq, rem, s, turn):
    """``edge_walk``'s bound one row down: returns (q, e)."""
    e += rem
    q += dq
    over = e >= s
    return (q + turn if over else q), (e - s if over else e)


@inline_kernel
def span_words(row0, row1, c0, c1, a0, b0, k0, a1, b1, k1, a2, b2, k2, za, zx, zy, idp1,
               reverse, vis, width, row_min):
    """``raster_spans`` on visibility words: the same covered run [lo, hi] of each row (the
    columns of [c0, c1] that the three ``span_bound`` calls would leave, found by walking
    each edge's bound from row to row: ``edge_walk``), the same depth steps from lo, and the
    run done in whole steps of 4 lanes (lanes past hi cover nothing). Returns fragments that
    passed."""
    passed = 0
    py = np.int64(row0) * SUBPIXEL + HALF
    q0, e0, d0, m0, s0, t0 = edge_walk(a0, b0, b0 * py + k0)
    q1, e1, d1, m1, s1, t1 = edge_walk(a1, b1, b1 * py + k1)
    q2, e2, d2, m2, s2, t2 = edge_walk(a2, b2, b2 * py + k2)
    first = np.int64(c0)
    last = np.int64(c1)
    for r in range(row0, row1 + 1):
        lo = max(first, q0 if a0 > 0 else first, q1 if a1 > 0 else first,
                 q2 if a2 > 0 else first)
        hi = min(last, q0 if a0 < 0 else last, q1 if a1 < 0 else last, q2 if a2 < 0 else last)
        flat_out = (a0 == 0) & (e0 < 0) | (a1 == 0) & (e1 < 0) | (a2 == 0) & (e2 < 0)
        if lo <= hi and not flat_out:
            zrow = za + zx * (lo + 0.5) + zy * (r + 0.5)
            n = hi - lo + 1
            lanes = (n + 3) & ~3
            base = np.uint64((r - row_min) * width + lo)
            for i in range(lanes):
                new = depth_word(zrow + zx * i, idp1, reverse) if i < n else NO_WORD
                old = vis[base + np.uint64(i)]
                passed += new < old
                vis[base + np.uint64(i)] = min(new, old)
        q0, e0 = edge_step(q0, e0, d0, m0, s0, t0)
        q1, e1 = edge_step(q1, e1, d1, m1, s1, t1)
        q2, e2 = edge_step(q2, e2, d2, m2, s2, t2)
    return passed


@inline_kernel
def run_words(row, i0, n, zrow, zx, idp1, reverse):
    """Lanes ``i0..i0+n-1`` of a run starting at ``row[0]`` (depth ``zrow + zx·i`` at lane i),
    in whole steps of 4 lanes. Returns (fragments that passed, largest word left there)."""
    passed = 0
    top = np.uint64(0)
    lanes = (n + 3) & ~3
    run = row[i0:i0 + lanes]
    for i in range(lanes):
        new = depth_word(zrow + zx * (i0 + i), idp1, reverse) if i < n else NO_WORD
        old = run[i]
        passed += new < old
        word = min(new, old)
        run[i] = word
        top = max(top, word)
    return passed, top


@fragment_kernel
def wide_words(row0, row1, c0, c1, a0, b0, k0, a1, b1, k1, a2, b2, k2, za, zx, zy, idp1,
               reverse, vis, width, row_min, bounds, n_segments):
    """``span_words`` for a wide triangle, segment by segment of each run, skipping the
    segments its words cannot pass (``bounds``: the segment bounds of the band's rows, row
    by row, ``n_segments`` a row). Returns fragments that passed."""
    passed = 0
    py = np.int64(row0) * SUBPIXEL + HALF
    q0, e0, d0, m0, s0, t0 = edge_walk(a0, b0, b0 * py + k0)
    q1, e1, d1, m1, s1, t1 = edge_walk(a1, b1, b1 * py + k1)
    q2, e2, d2, m2, s2, t2 = edge_walk(a2, b2, b2 * py + k2)
    first = np.int64(c0)
    last = np.int64(c1)
    for r in range(row0, row1 + 1):
        lo = max(first, q0 if a0 > 0 else first, q1 if a1 > 0 else first,
                 q2 if a2 > 0 else first)
        hi = min(last, q0 if a0 < 0 else last, q1 if a1 < 0 else last, q2 if a2 < 0 else last)
        flat_out = (a0 == 0) & (e0 < 0) | (a1 == 0) & (e1 < 0) | (a2 == 0) & (e2 < 0)
        if lo <= hi and not flat_out:
            zrow = za + zx * (lo + 0.5) + zy * (r + 0.5)
            base = (r - row_min) * width + lo
            row = vis[base:base + hi - lo + 4]
            row_bounds = bounds[(r - row_min) * n_segments:(r - row_min + 1) * n_segments]
            for seg in range(lo >> SEGMENT_SHIFT, (hi >> SEGMENT_SHIFT) + 1):
                start = max(lo, seg << SEGMENT_SHIFT)
                end = min(hi, ((seg + 1) << SEGMENT_SHIFT) - 1)
                first_nearest = (zx >= 0.0) != reverse          # z is monotonic
                nearest = zrow + zx * ((start if first_nearest else end) - lo)
                if depth_word(nearest, idp1, reverse) >= row_bounds[seg]:
                    continue
                p, top = run_words(row, start - lo, end - start + 1, zrow, zx, idp1, reverse)
                passed += p
                if end - start == SEGMENT - 1:
                    row_bounds[seg] = top
        q0, e0 = edge_step(q0, e0, d0, m0, s0, t0)
        q1, e1 = edge_step(q1, e1, d1, m1, s1, t1)
        q2, e2 = edge_step(q2, e2, d2, m2, s2, t2)
    return passed


@fragment_kernel
def raster_band_words(row_min, row_max, items, i0, i1, rec_face, rec_fx, rec_fy, rec_z,
                      rec_box, rec_mask, vis, width, bounds, n_segments, mode):
    """Rasterize records ``items[i0:i1]`` into the visibility words ``vis`` of rows
    ``row_min..row_max`` (row-major from ``row_min``; ``pack_words`` filled them and their
    segment ``bounds``) with depth writes on and the depth test of word ``mode``
    (``WORD_MODES``). Returns fragments that passed."""
    passed = 0
    ties = (mode & WORDS_TIES) != 0
    reverse = (mode & WORDS_REVERSED) != 0
    for i in range(i0, i1):
        k = np.uint64(items[i])             # unsigned: no negative-index checks
        ahead = np.uint64(items[min(i + RECORD_AHEAD, i1 - 1)])
        prefetch(rec_box, ahead)
        prefetch(rec_z, ahead)
        prefetch(rec_fx, ahead)
        prefetch(rec_fy, ahead)
        prefetch(rec_face, ahead)
        prefetch(rec_mask, ahead)
        c0 = rec_box[k, 0]
        c1 = rec_box[k, 1]
        box_r0 = rec_box[k, 2]
        box_r1 = rec_box[k, 3]
        r0 = max(row_min, box_r0)
        r1 = min(row_max, box_r1)
        face = np.int64(rec_face[k])
        idp1 = np.uint64(LEQUAL_TOP - face if ties else face + 1)       # the low word
        za = rec_z[k, 0]
        zx = rec_z[k, 1]
        zy = rec_z[k, 2]
        if c1 - c0 <= 1 and box_r1 - box_r0 <= 1:
            passed += small_words(r0, r1, box_r0, c0, rec_mask[k], za, zx, zy, idp1,
                                  reverse, vis, width, row_min)
            continue
        a0, b0, k0, a1, b1, k1, a2, b2, k2 = record_edges(k, rec_fx, rec_fy)
        if c1 - c0 < TINY_COLUMNS:
            passed += tiny_words(r0, r1, c0, c1, a0, b0, k0, a1, b1, k1, a2, b2, k2, za, zx,
                                 zy, idp1, reverse, vis, width, row_min)
        elif c1 - c0 < WIDE_COLUMNS:
            passed += span_words(r0, r1, c0, c1, a0, b0, k0, a1, b1, k1, a2, b2, k2, za, zx,
                                 zy, idp1, reverse, vis, width, row_min)
        else:
            passed += wide_words(r0, r1, c0, c1, a0, b0, k0, a1, b1, k1, a2, b2, k2, za, zx,
                                 zy, idp1, reverse, vis, width, row_min, bounds, n_segments)
    return passed


@kernel
def band_columns(items, i0, i1, rec_box):
    """The columns the records ``items[i0:i1]`` can touch: (smallest c0, largest c1)."""
    lo = np.int64(1) << 40
    hi = np.int64(-1)
    for i in range(i0, i1):
        k = np.uint64(items[i])
        lo = min(lo, np.int64(rec_box[k, 0]))
        hi = max(hi, np.int64(rec_box[k, 1]))
    return lo, hi


@kernel
def pack_columns(depth_bits, row_min, row_max, width, c0, c1, vis, bounds, mode):
    """``pack_words`` for columns ``c0..c1`` of rows ``row_min..row_max`` only (the words of
    the other columns are left as they are: no record of the band reaches them)."""
    for r in range(row_min, row_max + 1):
        pack_words(depth_bits, r * width + c0, c1 - c0 + 1, vis[(r - row_min) * width + c0:],
                   bounds[:0], mode)
    for s in range(bounds.shape[0]):
        bounds[s] = NO_WORD


@kernel
def unpack_columns(vis, row_min, row_max, width, c0, c1, depth_bits, ids, mode):
    """``unpack_words`` for columns ``c0..c1`` of rows ``row_min..row_max`` (the ids of the
    rows' other columns are left as they are: the shading does not look at them)."""
    for r in range(row_min, row_max + 1):
        p0 = r * width + c0
        unpack_words(vis[(r - row_min) * width + c0:], p0, c1 - c0 + 1, depth_bits, ids,
                     mode)


@kernel
def pack_words(depth_bits, p0, n, vis, bounds, mode):
    """Visibility words of the depth buffer's pixels ``p0..p0+n-1`` (``depth_bits``: the
    float32 depth buffer viewed as int32) into ``vis[:n]`` for word ``mode``: key << 32
    with the stored low half (all ones when a tie passes, else 0), or the word 0 where no
    fragment can pass the stored depth. "less", "lequal": the key is the depth's bit
    pattern where 0 < depth <= inf (and 0 for ±0 with "lequal"). "greater", "gequal": it
    is 1.0's bits minus the depth's where −0 <= depth <= 1 (±0: 1.0's bits; a depth of 1
    with "greater" is the word 0 all the same), and one more than 1.0's bits where every
    fragment passes (depth < 0); NaN is the word 0. Every segment bound in ``bounds``
    becomes unknown (``NO_WORD``)."""
    src = depth_bits[p0:p0 + n]
    ties = (mode & WORDS_TIES) != 0
    reverse = (mode & WORDS_REVERSED) != 0
    low = LOW_MASK if ties else np.uint64(0)
    for p in range(n):
        bits = src[p]
        zero = (bits == 0) | (bits == NEG_ZERO_BITS)
        positive = (bits > 0) & (bits <= INF_BITS)
        below = (bits < 0) & (bits != NEG_ZERO_BITS) & ((bits & ABS_MASK) <= INF_BITS)
        unit = ((bits >= 0) & (bits <= ONE_BITS)) | zero     # below: negative, not NaN
        if reverse:
            key = ONE_BITS + 1 if below else ONE_BITS - (bits & ABS_MASK if unit else 0)
            passable = below | unit
        else:
            key = bits if positive else 0
            passable = positive | (ties & zero)
        vis[p] = ((np.uint64(key) << WORD_SHIFT) | low) if passable else np.uint64(0)
    for s in range(bounds.shape[0]):
        bounds[s] = NO_WORD


@kernel
def unpack_words(vis, p0, n, depth_bits, ids, mode):
    """Back from ``vis[:n]`` (packed with the same ``mode``) to pixels ``p0..p0+n-1``: the
    id (-1 where this draw drew nothing: the low half 0 or the stored one's) and, where it
    drew, the depth."""
    dst = depth_bits[p0:p0 + n]
    out = ids[p0:p0 + n]
    ties = (mode & WORDS_TIES) != 0
    reverse = (mode & WORDS_REVERSED) != 0
    stored = LOW_MASK if ties else np.uint64(0)
    for p in range(n):
        word = vis[p]
        low = word & LOW_MASK
        drawn = (low != 0) & (low != stored)
        face = np.int64(LEQUAL_TOP - np.int64(low)) if ties else np.int64(low) - 1
        out[p] = np.int32(face) if drawn else np.int32(-1)
        key = np.int32(word >> WORD_SHIFT)
        dst[p] = (ONE_BITS - key if reverse else key) if drawn else dst[p]
