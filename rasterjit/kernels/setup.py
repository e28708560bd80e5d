"""Triangle setup: clip-space faces to screen triangles ready to rasterize.

Owns, per face: trivial reject/accept from the vertex outcodes, clipping of the faces that
need it (``clip.clip_polygon``, then a fan), the perspective divide and viewport transform
(DESIGN.md: x = (x_ndc + 1)/2·W, y = (1 − y_ndc)/2·H, z_w = (z_ndc + 1)/2), snapping to 1/256
pixel, face culling, dropping degenerate triangles, the pixel bounding box and the plane of
window depth. Coverage itself (edge functions, the left/bottom rule) is ``interp``'s.

A screen triangle is a record at index k of these arrays (the "records"):
``rec_face[k]`` the face it came from (-2: a clipped face whose pieces are the
``rec_box[k, 1]`` records from ``rec_box[k, 0]`` on), ``rec_fx[k]``, ``rec_fy[k]``
its snapped vertices (int32: the guard band keeps them below 2**27 in magnitude), oriented
to positive doubled area, ``rec_z[k]`` = (za, zx, zy) with window depth
``z = za + zx·px + zy·py`` at pixel position (px, py), ``rec_box[k]`` = (c0, c1, r0, r1),
the inclusive pixel columns and rows its centres can touch, clipped to the viewport, and
``rec_mask[k]``, for a box of at most 2x2, which of its centres the triangle covers (bit
2·dr + dc for the centre (c0 + dc, r0 + dr)), so the visibility-word rasterizer need not
evaluate its edges.

A draw may set up its faces in batches (consecutive runs of faces, each set up, binned and
rasterized before the next, so the records only need room for one batch); ``rec_face`` holds
the mesh's face id.

Setup is one pass over the faces for the common case. The faces are split into chunks;
chunk ``[f0, f1)`` writes its records compacted from slot f0 on, in submission order: a
triangle that survives rejection, culling, the empty-box test and the small-primitive test
(a box of at most 2x2 with no centre covered: in a mesh of many triangles per pixel many
triangles with a non-empty box still cover no centre — 935k of the 4M sphere's 2.6M, 1.67M
of the 14M dragon's 2.64M) takes the chunk's next free slot, so rejected triangles leave no holes
for binning and rasterization to skip. The faces go through in lanes of ``SETUP_LANES``
(below): gathered, set up in one vectorized loop, then written out. After lanes that kept
at most half their faces, the next lanes' pixel boxes are tested first, alone (a shorter
vectorized loop), and when at most half of them hold a pixel centre only those faces (and
faces to clip) are moved down the lanes and set up: in a mesh of many triangles per pixel
most boxes hold none (11.3M of the 14M dragon's faces; its setup 184 -> 147 ms), and a
dense mesh seldom pays for the test. The band counts of the binning stage are added on the
way. A face that needs clipping takes a slot marked -2 (``rec_box[k, 2]`` = its face
within the batch) and its pieces are counted; only when there are any does a second pass
(``setup_clipped``) clip those faces again and write their fans, compacted too, into slots
after the faces. Binning expands a -2 slot into its pieces where it stands, so the records
are visited in submission order whatever the chunking.
"""
import math

import numpy as np

from .._jit import fragment_kernel, inline_kernel, kernel
from .bin import BAND_SHIFT
from .clip import clip_polygon
from .interp import HALF, SUBPIXEL, SUBPIXEL_BITS, edge_bias, snap

CULL_NONE = 0
CULL_BACK = 1
CULL_FRONT = 2
CLIPPED = -2


@kernel
def window_point(x, y, z, w, width, height):
    """Perspective divide and viewport transform of clip point (x, y, z, w): (x, y, z_w)
    in pixels and window depth."""
    inv_w = 1.0 / w
    return ((x * inv_w + 1.0) * 0.5 * width,
            (1.0 - y * inv_w) * 0.5 * height,
            (z * inv_w + 1.0) * 0.5)


# --- lanes: triangles set up side by side ----------------------------------------------
# Setup works on up to SETUP_LANES triangles at a time, held as rows of two scratch arrays
# (``lanes_i`` int64, ``lanes_f`` float64; one column a triangle): the vertices go in
# (``X0``..``Y2``, ``Z0``..``Z2``), ``setup_lanes`` computes every triangle's record in one
# branch-free loop that LLVM vectorizes, and ``store_lane`` writes them out in order. The
# scalar version (one triangle at a time, a branch per outcome) took 26 ns a face on the 4M
# sphere, 37 ns with the small-primitive test. ``ORDER``: the face (within the lanes) each
# lane holds once faces are moved down; ``TAKEN``: the lanes that take a record slot.
SETUP_LANES = 64
LANE_ROWS = 15          # where each row starts in the flat lane arrays: constant offsets, so
LANE_FLOAT_ROWS = 6     # LLVM sees that the rows do not overlap and vectorizes
(X0, Y0, X1, Y1, X2, Y2, C0, C1, R0, R1, KEEP, MASK, CODES, ORDER,
 TAKEN) = range(0, LANE_ROWS * SETUP_LANES, SETUP_LANES)
Z0, Z1, Z2, ZA, ZX, ZY = range(0, 6 * SETUP_LANES, SETUP_LANES)


@inline_kernel
def corner_values(xi, yi, xj, yj, px, py, right_on, down_on):
    """The biased edge value ``E − bias`` of the directed edge i → j (``raster.
    edge_coefficients``, evaluated relative to vertex i: the same integers) at the centre
    (px, py), one column right, one row down and both (a step is taken where ``right_on``
    / ``down_on`` is −1, not where it is 0): returns the four values."""
    a = yj - yi
    b = xi - xj
    e00 = a * (px - xi) + b * (py - yi) - edge_bias(xi, yi, xj, yj)
    right = (a << SUBPIXEL_BITS) & right_on          # a·SUBPIXEL: shifts, not products
    down = (b << SUBPIXEL_BITS) & down_on
    return e00, e00 + right, e00 + down, e00 + right + down


@kernel
def pixel_span(v0, v1, v2, size):
    """The pixel centres (columns, or rows) in 0..size-1 that the snapped coordinates
    v0, v1, v2 (1/256 pixel) span: (first, last), first > last when there are none."""
    first = max(0, -((HALF - min(v0, v1, v2)) >> SUBPIXEL_BITS))   # ceil((min − 128)/256)
    return first, min(size - 1, (max(v0, v1, v2) - HALF) >> SUBPIXEL_BITS)


@inline_kernel
def setup_lanes(lanes_i, lanes_f, n, width, height, cull_back, cull_front, flip):
    """Set up triangles ``0..n-1`` of the lanes from their snapped window vertices (rows
    ``X0``..``Y2``: int64, 1/256 pixel) and window depths (``Z0``..``Z2``): oriented to
    positive doubled area (the vertex rows rewritten), the pixel box (``C0``..``R1``),
    the covered centres of the box's first 2x2 (``MASK``: bit 2·dr + dc for the centre
    (c0 + dc, r0 + dr), 0 outside the box), the depth plane (``ZA``, ``ZX``, ``ZY``) and
    whether to keep it (``KEEP``: 0 when degenerate, culled — ``cull_back``,
    ``cull_front`` 0/1; ``flip`` 1 when clockwise is front — empty, or a box of at most
    2x2 with no centre covered: small-primitive discard). Selects, no branches."""
    for j in range(min(n, SETUP_LANES)):
        x0 = lanes_i[X0 + j]
        y0 = lanes_i[Y0 + j]
        x1 = lanes_i[X1 + j]
        y1 = lanes_i[Y1 + j]
        x2 = lanes_i[X2 + j]
        y2 = lanes_i[Y2 + j]
        z0 = lanes_f[Z0 + j]
        z1 = lanes_f[Z1 + j]
        z2 = lanes_f[Z2 + j]
        area2 = (x2 - x0) * (y1 - y0) - (y2 - y0) * (x1 - x0)   # interp.edge_value
        # area2 > 0 is counter-clockwise in OpenGL's y-up window coordinates
        front = np.int64(area2 > 0) ^ flip
        culled = ((1 - front) & cull_back) | (front & cull_front)
        c0, c1 = pixel_span(x0, x1, x2, width)
        r0, r1 = pixel_span(y0, y1, y2, height)
        swap = area2 < 0
        xa = x2 if swap else x1
        x2 = x1 if swap else x2
        x1 = xa
        ya = y2 if swap else y1
        y2 = y1 if swap else y2
        y1 = ya
        za = z2 if swap else z1
        z2 = z1 if swap else z2
        z1 = za
        area2 = -area2 if swap else area2
        px = c0 * SUBPIXEL + HALF
        py = r0 * SUBPIXEL + HALF
        right_on = -np.int64(c1 > c0)
        down_on = -np.int64(r1 > r0)
        a00, a01, a10, a11 = corner_values(x0, y0, x1, y1, px, py, right_on, down_on)
        b00, b01, b10, b11 = corner_values(x1, y1, x2, y2, px, py, right_on, down_on)
        d00, d01, d10, d11 = corner_values(x2, y2, x0, y0, px, py, right_on, down_on)
        # a centre is covered when its three values are >= 0, i.e. when their or is
        mask = (np.int64((a00 | b00 | d00) >= 0)
                | ((np.int64((a01 | b01 | d01) >= 0) & -right_on) << 1)
                | ((np.int64((a10 | b10 | d10) >= 0) & -down_on) << 2)
                | ((np.int64((a11 | b11 | d11) >= 0) & (right_on & down_on) & 1) << 3))
        small = np.int64(c1 - c0 <= 1) & np.int64(r1 - r0 <= 1)
        lanes_i[KEEP + j] = (np.int64(area2 != 0) & (1 - culled) & np.int64(c0 <= c1)
                            & np.int64(r0 <= r1) & (np.int64(mask != 0) | (1 - small)))
        lanes_i[MASK + j] = mask
        lanes_i[X1 + j] = x1
        lanes_i[Y1 + j] = y1
        lanes_i[X2 + j] = x2
        lanes_i[Y2 + j] = y2
        lanes_i[C0 + j] = c0
        lanes_i[C1 + j] = c1
        lanes_i[R0 + j] = r0
        lanes_i[R1 + j] = r1
        # window depth as a plane over pixel positions through the snapped vertices:
        # z = za + zx·px + zy·py (screen-linear, as OpenGL requires of z_w); not finite
        # for a degenerate triangle, which is not kept
        fx0 = x0 / SUBPIXEL
        fy0 = y0 / SUBPIXEL
        fx1 = x1 / SUBPIXEL
        fy1 = y1 / SUBPIXEL
        fx2 = x2 / SUBPIXEL
        fy2 = y2 / SUBPIXEL
        area = area2 / (SUBPIXEL * SUBPIXEL)
        d1 = z1 - z0
        d2 = z2 - z0
        zx = ((fy0 - fy2) * d1 + (fy1 - fy0) * d2) / area
        zy = (-(fx0 - fx2) * d1 - (fx1 - fx0) * d2) / area
        lanes_f[ZA + j] = z0 - zx * fx0 - zy * fy0
        lanes_f[ZX + j] = zx
        lanes_f[ZY + j] = zy


@inline_kernel
def store_lane(j, lanes_i, lanes_f, face, k, rec_face, rec_fx, rec_fy, rec_z, rec_box,
               rec_mask, counts):
    """Write lane ``j`` (``setup_lanes``) as record ``k`` of face id ``face`` and add it to
    the band ``counts`` when kept. The record is written whatever the outcome; returns 1
    when kept, else 0 (the caller then reuses slot k)."""
    k = np.uint64(k)                            # unsigned: no negative-index checks
    rec_fx[k, 0] = lanes_i[X0 + j]
    rec_fx[k, 1] = lanes_i[X1 + j]
    rec_fx[k, 2] = lanes_i[X2 + j]
    rec_fy[k, 0] = lanes_i[Y0 + j]
    rec_fy[k, 1] = lanes_i[Y1 + j]
    rec_fy[k, 2] = lanes_i[Y2 + j]
    rec_z[k, 0] = lanes_f[ZA + j]
    rec_z[k, 1] = lanes_f[ZX + j]
    rec_z[k, 2] = lanes_f[ZY + j]
    r0 = lanes_i[R0 + j]
    r1 = lanes_i[R1 + j]
    rec_box[k, 0] = lanes_i[C0 + j]
    rec_box[k, 1] = lanes_i[C1 + j]
    rec_box[k, 2] = r0
    rec_box[k, 3] = r1
    rec_mask[k] = lanes_i[MASK + j]
    rec_face[k] = face
    keep = lanes_i[KEEP + j]
    for band in range(r0 >> BAND_SHIFT, (r1 >> BAND_SHIFT) + 1):    # none when r0 > r1
        counts[np.uint64(band)] += keep
    return keep


@inline_kernel
def cull_flags(cull, ccw_front):
    """``setup_lanes``'s (cull_back, cull_front, flip) for the cull mode and front face."""
    return np.int64(cull == CULL_BACK), np.int64(cull == CULL_FRONT), np.int64(not ccw_front)


@inline_kernel
def clipped_polygon(faces, f, clip, guard, needs, poly, scratch):
    """Clip face ``f`` against the planes in ``needs`` into ``poly``; returns its vertex
    count (0 when nothing remains)."""
    for v in range(3):
        i = faces[f, v]
        for k in range(4):
            poly[v, k] = clip[i, k]
    return clip_polygon(poly, 3, scratch, guard, needs)


@fragment_kernel
def setup_faces(faces, f0, f1, base, clip, screen, win_z, guard, width, height, cull,
                ccw_front, poly, scratch, lanes_i, lanes_f, rec_face, rec_fx, rec_fy, rec_z,
                rec_box, rec_mask, counts):
    """First pass over faces ``f0..f1-1`` (rows of ``faces``, which start at face id
    ``base`` of the mesh), records compacted from slot f0 on, ``SETUP_LANES`` faces at a
    time: trivial reject from the outcodes, then a face that needs no clipping is set up
    (``setup_lanes``) from the vertex stage's snapped window coordinates and outcodes
    (``screen``) and window depths (``win_z``), and a face that needs clipping (and keeps a
    polygon) takes a slot marked -2. ``counts`` (bands,) receives the band counts. Returns
    (slots taken, triangles kept, pieces the clipped faces yield: the records
    ``setup_clipped`` will write at most)."""
    cull_back, cull_front, flip = cull_flags(cull, ccw_front)
    n_lanes = SETUP_LANES
    pieces = 0
    kept = 0
    k = f0
    box_first = True
    for g in range(f0, f1, n_lanes):
        n = min(n_lanes, f1 - g)
        for j in range(n):
            i0 = np.uint64(faces[g + j, 0])     # unsigned: indexing without the check
            i1 = np.uint64(faces[g + j, 1])     # for negative indices (the faces are
            i2 = np.uint64(faces[g + j, 2])     # validated: 0 <= index < vertices)
            lanes_i[X0 + j] = screen[i0, 0]
            lanes_i[Y0 + j] = screen[i0, 1]
            lanes_i[X1 + j] = screen[i1, 0]
            lanes_i[Y1 + j] = screen[i1, 1]
            lanes_i[X2 + j] = screen[i2, 0]
            lanes_i[Y2 + j] = screen[i2, 1]
            c0 = screen[i0, 2]
            c1 = screen[i1, 2]
            c2 = screen[i2, 2]
            # bit 6 on: all three outside one plane; bits 0-5: the planes to clip against
            lanes_i[CODES + j] = (np.int64((c0 & c1 & c2) != 0) << 6) | ((c0 | c1 | c2) & 63)
        # first, when the last lanes kept at most half their faces, the pixel box alone
        # (vectorized): a face inside the clip volume whose box holds no pixel centre need
        # not be set up (most faces of a mesh of many triangles per pixel: 11.3M of the
        # 14M dragon's); faces to clip go on
        n_box = n
        if box_first:
            n_box = 0
            for j in range(min(n, SETUP_LANES)):
                c0, c1 = pixel_span(lanes_i[X0 + j], lanes_i[X1 + j], lanes_i[X2 + j], width)
                r0, r1 = pixel_span(lanes_i[Y0 + j], lanes_i[Y1 + j], lanes_i[Y2 + j],
                                    height)
                code = lanes_i[CODES + j]
                box = (((code == 0) & (c0 <= c1) & (r0 <= r1)) | ((code != 0) & (code < 64)))
                lanes_i[KEEP + j] = box
                n_box += box
        moved = 2 * n_box <= n
        if moved:                # few go on: those, in order, moved down to lanes 0, 1, ...
            n_box = 0
            for j in range(n):
                lanes_i[ORDER + n_box] = j
                n_box += lanes_i[KEEP + j]
            for e in range(n_box):
                j = lanes_i[ORDER + e]
                for row in range(X0, Y2 + 1, SETUP_LANES):
                    lanes_i[row + e] = lanes_i[row + j]
                lanes_i[CODES + e] = lanes_i[CODES + j]
        else:                    # most go on: all are set up where they are (the setup
            n_box = n            # rejects the others again)
        # their depths only now: most faces of a mesh of many triangles a pixel end at the
        # box, and need not read them
        for e in range(n_box):
            face = g + (lanes_i[ORDER + e] if moved else e)
            lanes_f[Z0 + e] = win_z[np.uint64(faces[face, 0])]
            lanes_f[Z1 + e] = win_z[np.uint64(faces[face, 1])]
            lanes_f[Z2 + e] = win_z[np.uint64(faces[face, 2])]
        setup_lanes(lanes_i, lanes_f, n_box, width, height, cull_back, cull_front, flip)
        # the lanes that take a slot, in order (branch-free): kept triangles and faces to
        # clip; the others cost nothing more
        n_taken = 0
        for e in range(n_box):
            code = lanes_i[CODES + e]
            lanes_i[TAKEN + n_taken] = e
            n_taken += ((code == 0) & (lanes_i[KEEP + e] != 0)) | ((code != 0) & (code < 64))
        box_first = 2 * n_taken <= n
        for q in range(n_taken):
            e = lanes_i[TAKEN + q]
            face = g + (lanes_i[ORDER + e] if moved else e)
            if lanes_i[CODES + e] == 0:
                kept += store_lane(e, lanes_i, lanes_f, base + face, k, rec_face, rec_fx,
                                   rec_fy, rec_z, rec_box, rec_mask, counts)
                k += 1
            else:
                code = lanes_i[CODES + e]
                n_poly = clipped_polygon(faces, face, clip, guard, code, poly, scratch)
                if n_poly >= 3:
                    rec_face[k] = CLIPPED
                    rec_box[k, 0] = 0
                    rec_box[k, 1] = 0
                    rec_box[k, 2] = face
                    k += 1
                    pieces += n_poly - 2
    return k - f0, kept, pieces


@fragment_kernel
def setup_clipped(faces, k0, k1, base, p0, clip, screen, guard, width, height, cull, ccw_front,
                  poly, scratch, lanes_i, lanes_f, rec_face, rec_fx, rec_fy, rec_z, rec_box,
                  rec_mask, counts):
    """Second pass over slots ``k0..k1-1`` (a chunk's slots from ``setup_faces``; face ids
    from ``base``): the fan of pieces of every slot marked -2, compacted, as records from
    ``p0`` on (``rec_box[k, :2]`` = where they start, how many were kept). Returns how many
    pieces were kept."""
    cull_back, cull_front, flip = cull_flags(cull, ccw_front)
    p = p0
    for k in range(k0, k1):
        if rec_face[k] != CLIPPED:
            continue
        f = rec_box[k, 2]
        needs = (screen[faces[f, 0], 2] | screen[faces[f, 1], 2] | screen[faces[f, 2], 2]) & 63
        n = clipped_polygon(faces, f, clip, guard, needs, poly, scratch)
        for t in range(n - 2):                   # the fan poly[0], poly[t + 1], poly[t + 2]
            for v in range(3):
                q = 0 if v == 0 else t + v
                x, y, z = window_point(poly[q, 0], poly[q, 1], poly[q, 2], poly[q, 3], width,
                                       height)
                lanes_i[X0 + 2 * v * SETUP_LANES + t] = snap(x)
                lanes_i[Y0 + 2 * v * SETUP_LANES + t] = snap(y)
                lanes_f[Z0 + v * SETUP_LANES + t] = z
        setup_lanes(lanes_i, lanes_f, n - 2, width, height, cull_back, cull_front, flip)
        rec_box[k, 0] = p
        for t in range(n - 2):
            p += store_lane(t, lanes_i, lanes_f, base + f, p, rec_face, rec_fx, rec_fy, rec_z,
                            rec_box, rec_mask, counts)
        rec_box[k, 1] = p - rec_box[k, 0]
    return p - p0


@kernel
def guard_band(width, height):
    """The guard-band factor g: clip at |x|, |y| <= g·w keeps screen coordinates within
    ±2**18 pixels, so snapped coordinates stay below 2**26 and edge functions below 2**54."""
    return math.ldexp(1.0, 18) / max(width, height)
