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
``z = za + zx·px + zy·py`` at pixel position (px, py), and ``rec_box[k]`` = (c0, c1, r0, r1),
the inclusive pixel columns and rows its centres can touch, clipped to the viewport.

A draw may set up its faces in batches (consecutive runs of faces, each set up, binned and
rasterized before the next, so the records only need room for one batch); ``rec_face`` holds
the mesh's face id.

Setup is one pass over the faces for the common case. The faces are split into chunks;
chunk ``[f0, f1)`` writes its records compacted from slot f0 on, in submission order: a
triangle that survives rejection, culling, the empty-box test and the small-primitive test
(``misses_centres``) takes the chunk's next free slot, so rejected triangles leave no holes
for binning and rasterization to skip. The band counts of
the binning stage are added on the way. A face that needs clipping takes a slot marked -2
(``rec_box[k, 2]`` = its face within the batch) and its pieces are counted; only when there
are any does a second pass (``setup_clipped``) clip those faces again and write their fans,
compacted too, into slots after the faces. Binning expands a -2 slot into its pieces where
it stands, so the records are visited in submission order whatever the chunking.
"""
import math

import numpy as np

from .._jit import inline_kernel, kernel
from .bin import BAND_SHIFT
from .clip import clip_polygon
from .interp import HALF, SUBPIXEL, snap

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


@inline_kernel
def setup_triangle(fx0, fy0, z0, fx1, fy1, z1, fx2, fy2, z2, width, height, cull, ccw_front,
                   face, k, rec_face, rec_fx, rec_fy, rec_z, rec_box, counts):
    """Set up the screen triangle of snapped window vertices (fx, fy) (int64, 1/256 pixel)
    with window depths z as record ``k`` and count it in the bands it touches
    (``counts``). Returns 1 when kept; 0, with nothing written, when it is culled,
    degenerate or covers no pixel centre."""
    area2 = (fx2 - fx0) * (fy1 - fy0) - (fy2 - fy0) * (fx1 - fx0)   # interp.edge_value
    if area2 == 0:
        return 0
    # area2 > 0 is counter-clockwise in OpenGL's y-up window coordinates
    front = (area2 > 0) == ccw_front
    if (cull == CULL_BACK and not front) or (cull == CULL_FRONT and front):
        return 0
    c0 = max(0, -((HALF - min(fx0, fx1, fx2)) // SUBPIXEL))    # ceil((min − 128)/256)
    c1 = min(width - 1, (max(fx0, fx1, fx2) - HALF) // SUBPIXEL)
    r0 = max(0, -((HALF - min(fy0, fy1, fy2)) // SUBPIXEL))
    r1 = min(height - 1, (max(fy0, fy1, fy2) - HALF) // SUBPIXEL)
    if c0 > c1 or r0 > r1:
        return 0
    if area2 < 0:
        fx1, fx2 = fx2, fx1
        fy1, fy2 = fy2, fy1
        z1, z2 = z2, z1
        area2 = -area2
    if c1 - c0 <= 1 and r1 - r0 <= 1 and misses_centres(fx0, fy0, fx1, fy1, fx2, fy2, c0, c1,
                                                          r0, r1):
        return 0
    rec_fx[k, 0] = fx0
    rec_fx[k, 1] = fx1
    rec_fx[k, 2] = fx2
    rec_fy[k, 0] = fy0
    rec_fy[k, 1] = fy1
    rec_fy[k, 2] = fy2
    rec_z[k, 0], rec_z[k, 1], rec_z[k, 2] = depth_plane(fx0, fy0, fx1, fy1, fx2, fy2, z0, z1, z2,
                                                       area2)
    rec_box[k, 0] = c0
    rec_box[k, 1] = c1
    rec_box[k, 2] = r0
    rec_box[k, 3] = r1
    rec_face[k] = face
    for band in range(r0 >> BAND_SHIFT, (r1 >> BAND_SHIFT) + 1):
        counts[band] += 1
    return 1


@kernel
def corner_values(xi, yi, xj, yj, px, py, step_x, step_y):
    """The biased edge value ``E − bias`` of the directed edge i → j (``raster.
    edge_coefficients``, evaluated relative to vertex i: the same integers) at the centre
    (px, py), one step right (``step_x``: 0 or 1 column), one step down (``step_y``) and
    both: returns the four values."""
    a = yj - yi
    b = xi - xj
    bias = 1 - ((a > 0) | ((a == 0) & (xj > xi)))
    e00 = a * (px - xi) + b * (py - yi) - bias
    right = (a << 8) if step_x else np.int64(0)     # a·SUBPIXEL: shifts, not products
    down = (b << 8) if step_y else np.int64(0)
    return e00, e00 + right, e00 + down, e00 + right + down


@kernel
def misses_centres(fx0, fy0, fx1, fy1, fx2, fy2, c0, c1, r0, r1):
    """True when the triangle of snapped vertices (positive doubled area) covers none of the
    centres of columns ``c0..c1`` and rows ``r0..r1``, a box of at most 2x2 (the
    rasterizer's coverage test: ``raster.edge_coefficients``). Small-primitive discard: in a
    mesh of many triangles per pixel most of them cover no centre at all (the 4M sphere:
    968k of 2.6M screen triangles, 935k of them in such boxes), and dropping them here saves
    their slot, their band entries and their raster work."""
    px = np.int64(c0) * SUBPIXEL + HALF
    py = np.int64(r0) * SUBPIXEL + HALF
    sx = c1 > c0
    sy = r1 > r0
    a00, a01, a10, a11 = corner_values(fx0, fy0, fx1, fy1, px, py, sx, sy)
    b00, b01, b10, b11 = corner_values(fx1, fy1, fx2, fy2, px, py, sx, sy)
    d00, d01, d10, d11 = corner_values(fx2, fy2, fx0, fy0, px, py, sx, sy)
    # a centre is covered when all three values are >= 0, i.e. their or is; none is when
    # every or has its sign bit set
    return ((a00 | b00 | d00) & (a01 | b01 | d01) & (a10 | b10 | d10)
            & (a11 | b11 | d11)) < 0


@kernel
def depth_plane(fx0, fy0, fx1, fy1, fx2, fy2, z0, z1, z2, area2):
    """Window depth as a plane over pixel positions through the snapped vertices:
    (za, zx, zy) with z = za + zx·px + zy·py (screen-linear, as OpenGL requires of z_w)."""
    x0 = fx0 / SUBPIXEL
    y0 = fy0 / SUBPIXEL
    x1 = fx1 / SUBPIXEL
    y1 = fy1 / SUBPIXEL
    x2 = fx2 / SUBPIXEL
    y2 = fy2 / SUBPIXEL
    area = area2 / (SUBPIXEL * SUBPIXEL)
    d1 = z1 - z0
    d2 = z2 - z0
    zx = ((y0 - y2) * d1 + (y1 - y0) * d2) / area
    zy = (-(x0 - x2) * d1 - (x1 - x0) * d2) / area
    return z0 - zx * x0 - zy * y0, zx, zy


@inline_kernel
def setup_piece(poly, t, width, height, cull, ccw_front, face, k, rec_face, rec_fx, rec_fy,
                rec_z, rec_box, counts):
    """``setup_triangle`` for the fan piece ``poly[0], poly[t], poly[t + 1]`` of a clipped
    polygon (clip space: divided, mapped and snapped here)."""
    x0, y0, z0 = window_point(poly[0, 0], poly[0, 1], poly[0, 2], poly[0, 3], width, height)
    x1, y1, z1 = window_point(poly[t, 0], poly[t, 1], poly[t, 2], poly[t, 3], width, height)
    x2, y2, z2 = window_point(poly[t + 1, 0], poly[t + 1, 1], poly[t + 1, 2], poly[t + 1, 3],
                              width, height)
    return setup_triangle(snap(x0), snap(y0), z0, snap(x1), snap(y1), z1, snap(x2), snap(y2),
                          z2, width, height, cull, ccw_front, face, k, rec_face, rec_fx, rec_fy,
                          rec_z, rec_box, counts)


@inline_kernel
def clipped_polygon(faces, f, clip, guard, needs, poly, scratch):
    """Clip face ``f`` against the planes in ``needs`` into ``poly``; returns its vertex
    count (0 when nothing remains)."""
    for v in range(3):
        i = faces[f, v]
        for k in range(4):
            poly[v, k] = clip[i, k]
    return clip_polygon(poly, 3, scratch, guard, needs)


@kernel
def setup_faces(faces, f0, f1, base, clip, codes, win_xy, win_z, guard, width, height, cull,
                ccw_front, poly, scratch, rec_face, rec_fx, rec_fy, rec_z, rec_box, counts):
    """First pass over faces ``f0..f1-1`` (rows of ``faces``, which start at face id
    ``base`` of the mesh), records compacted from slot f0 on: trivial reject from the
    outcodes, then a face that needs no clipping is set up from the vertex stage's snapped
    window coordinates ``win_xy``, ``win_z``, and a face that needs clipping (and keeps a
    polygon) takes a slot marked -2. ``counts`` (bands,) receives the band counts. Returns
    (slots taken, triangles kept, pieces the clipped faces yield: the records
    ``setup_clipped`` will write at most)."""
    pieces = 0
    kept = 0
    k = f0
    for f in range(f0, f1):
        c0 = codes[faces[f, 0]]
        c1 = codes[faces[f, 1]]
        c2 = codes[faces[f, 2]]
        needs = (c0 | c1 | c2) & 63
        if c0 & c1 & c2:                      # all three outside one plane
            continue
        if needs == 0:
            i0 = faces[f, 0]
            i1 = faces[f, 1]
            i2 = faces[f, 2]
            taken = setup_triangle(
                np.int64(win_xy[i0, 0]), np.int64(win_xy[i0, 1]), win_z[i0],
                np.int64(win_xy[i1, 0]), np.int64(win_xy[i1, 1]), win_z[i1],
                np.int64(win_xy[i2, 0]), np.int64(win_xy[i2, 1]), win_z[i2],
                width, height, cull, ccw_front, base + f, k, rec_face, rec_fx, rec_fy, rec_z,
                rec_box, counts)
            kept += taken
            k += taken
            continue
        n = clipped_polygon(faces, f, clip, guard, needs, poly, scratch)
        if n >= 3:
            rec_face[k] = CLIPPED
            rec_box[k, 0] = 0
            rec_box[k, 1] = 0
            rec_box[k, 2] = f
            k += 1
            pieces += n - 2
    return k - f0, kept, pieces


@kernel
def setup_clipped(faces, k0, k1, base, p0, clip, codes, guard, width, height, cull, ccw_front,
                  poly, scratch, rec_face, rec_fx, rec_fy, rec_z, rec_box, counts):
    """Second pass over slots ``k0..k1-1`` (a chunk's slots from ``setup_faces``; face ids
    from ``base``): the fan of pieces of every slot marked -2, compacted, as records from
    ``p0`` on (``rec_box[k, :2]`` = where they start, how many were kept). Returns how many
    pieces were kept."""
    p = p0
    for k in range(k0, k1):
        if rec_face[k] != CLIPPED:
            continue
        f = rec_box[k, 2]
        needs = (codes[faces[f, 0]] | codes[faces[f, 1]] | codes[faces[f, 2]]) & 63
        n = clipped_polygon(faces, f, clip, guard, needs, poly, scratch)
        rec_box[k, 0] = p
        for t in range(n - 2):
            p += setup_piece(poly, t + 1, width, height, cull, ccw_front, base + f, p,
                             rec_face, rec_fx, rec_fy, rec_z, rec_box, counts)
        rec_box[k, 1] = p - rec_box[k, 0]
    return p - p0


@kernel
def guard_band(width, height):
    """The guard-band factor g: clip at |x|, |y| <= g·w keeps screen coordinates within
    ±2**18 pixels, so snapped coordinates stay below 2**26 and edge functions below 2**54."""
    return math.ldexp(1.0, 18) / max(width, height)
