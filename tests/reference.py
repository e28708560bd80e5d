"""Slow, obviously correct references for every kernel, written for clarity not speed.

Tests compare the fast kernels against these. Each reference follows the convention it
checks straight from its definition (pixel centres, tie rules), in plain Python/NumPy.
"""
import numpy as np


# --- lines -------------------------------------------------------------------------------
def line_pixels(x0, y0, x1, y1, window=None):
    """Pixels of the segment by definition: for each major coordinate the minor coordinate
    nearest the exact line, ties to the smaller one. Exact rational arithmetic.

    With ``window = (width, height)`` only the pixels inside the image are returned, and
    only major coordinates inside it are visited (so segments of 2**31 pixels stay cheap)."""
    from fractions import Fraction
    import math
    dx, dy = x1 - x0, y1 - y0
    if dx == 0 and dy == 0:
        return [(x0, y0)] if window is None or _inside((x0, y0), window) else []
    pixels = []
    if abs(dx) >= abs(dy):
        lo, hi = min(x0, x1), max(x0, x1)
        if window is not None:
            lo, hi = max(lo, 0), min(hi, window[0] - 1)
        for x in range(lo, hi + 1):
            y = y0 + Fraction(dy, dx) * (x - x0)
            pixels.append((x, math.ceil(y - Fraction(1, 2))))
    else:
        lo, hi = min(y0, y1), max(y0, y1)
        if window is not None:
            lo, hi = max(lo, 0), min(hi, window[1] - 1)
        for y in range(lo, hi + 1):
            x = x0 + Fraction(dx, dy) * (y - y0)
            pixels.append((math.ceil(x - Fraction(1, 2)), y))
    if window is not None:
        pixels = [p for p in pixels if _inside(p, window)]
    return pixels


def _inside(pixel, window):
    return 0 <= pixel[0] < window[0] and 0 <= pixel[1] < window[1]


def draw_lines(image, segments, colors):
    """Draw each segment's reference pixels that fall inside the image; returns writes."""
    h, w = image.shape[:2]
    count = 0
    for n, (x0, y0, x1, y1) in enumerate(segments):
        color = colors[n if len(colors) > 1 else 0]
        for x, y in line_pixels(int(x0), int(y0), int(x1), int(y1), window=(w, h)):
            image[y, x] = color
            count += 1
    return count


# --- scanline polygon fill -----------------------------------------------------------------
def polygon_winding(contours, height, width):
    """Winding number at every pixel centre, exactly, by brute force: (H, W) int array.

    For each centre (c + 0.5, r + 0.5) and each edge (a, b) of each closed contour: the
    edge counts when ``min(ya, yb) < yc <= max(ya, yb)`` (horizontal edges never) and the
    centre lies at or right of the edge's crossing, ``xc >= x_cross``; it adds +1 when the
    edge runs towards larger y, -1 otherwise. Every float64 is a dyadic rational, so all
    coordinates are scaled by one power of two to Python integers and compared exactly.
    """
    contours = [np.asarray(c, dtype=np.float64) for c in contours]
    values = [float(x) for c in contours for x in c.ravel()] + [0.5]
    scale = max(x.as_integer_ratio()[1] for x in values)
    def exact(x):
        num, den = float(x).as_integer_ratio()
        return num * (scale // den)
    xc = np.array([[exact(c + 0.5) for c in range(width)]] * height, dtype=object)
    yc = np.array([[exact(r + 0.5)] * width for r in range(height)], dtype=object)
    winding = np.zeros((height, width), dtype=np.int64)
    for contour in contours:
        n = len(contour)
        for i in range(n):
            xa, ya = (exact(t) for t in contour[i])
            xb, yb = (exact(t) for t in contour[(i + 1) % n])
            if ya == yb:
                continue
            sign = 1 if yb > ya else -1
            if ya > yb:
                xa, ya, xb, yb = xb, yb, xa, ya
            crosses = (ya < yc) & (yc <= yb)
            at_or_right = (xc - xa) * (yb - ya) - (xb - xa) * (yc - ya) >= 0
            winding += sign * (crosses & at_or_right).astype(np.int64)
    return winding


def polygon_mask(contours, height, width, rule="evenodd"):
    """Reference mask: odd winding count (evenodd) or nonzero winding (nonzero)."""
    winding = polygon_winding(contours, height, width)
    return (winding % 2 == 1) if rule == "evenodd" else (winding != 0)


# --- flood fill and boundary fill ----------------------------------------------------
def _flood_region(inside, seed, connectivity):
    """Breadth-first search over pixels: the set of (row, col) reachable from
    seed = (x, y) through pixels where ``inside[row, col]`` is true."""
    from collections import deque
    height, width = inside.shape
    x, y = seed
    steps = [(0, 1), (0, -1), (1, 0), (-1, 0)]
    if connectivity == 8:
        steps += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    region = set()
    if not inside[y, x]:
        return region
    region.add((y, x))
    queue = deque([(y, x)])
    while queue:
        r, c = queue.popleft()
        for dr, dc in steps:
            rr, cc = r + dr, c + dc
            if 0 <= rr < height and 0 <= cc < width and inside[rr, cc] \
                    and (rr, cc) not in region:
                region.add((rr, cc))
                queue.append((rr, cc))
    return region


def flood_fill(image, seed, color, connectivity=4, tolerance=0):
    """Filled copy of ``image`` and the region size. A pixel is in the region when it is
    connected to the seed through pixels that, on every channel, equal the seed pixel or
    lie within ``tolerance`` of it (|p - s| <= tol in float64)."""
    img = image.reshape(image.shape[0], image.shape[1], -1)
    x, y = seed
    s = img[y, x].astype(np.float64)
    tol = np.broadcast_to(np.asarray(tolerance, dtype=np.float64), s.shape)
    inside = np.zeros(img.shape[:2], bool)
    for r in range(img.shape[0]):
        for c in range(img.shape[1]):
            p = img[r, c].astype(np.float64)
            inside[r, c] = all(p[k] == s[k] or abs(p[k] - s[k]) <= tol[k]
                               for k in range(len(s)))
    region = _flood_region(inside, seed, connectivity)
    out = img.copy()
    for r, c in region:
        out[r, c] = np.asarray(color, dtype=img.dtype)
    return out.reshape(image.shape), len(region)


def boundary_fill(image, seed, color, boundary, connectivity=4):
    """Filled copy of ``image`` and the count: the pixels connected to the seed through
    pixels that are neither the boundary colour nor the fill colour become the fill."""
    img = image.reshape(image.shape[0], image.shape[1], -1)
    fill = np.broadcast_to(np.asarray(color, dtype=img.dtype), img.shape[2:])
    edge = np.broadcast_to(np.asarray(boundary, dtype=img.dtype), img.shape[2:])
    inside = np.zeros(img.shape[:2], bool)
    for r in range(img.shape[0]):
        for c in range(img.shape[1]):
            p = img[r, c]
            inside[r, c] = not np.array_equal(p, edge) and not np.array_equal(p, fill)
    region = _flood_region(inside, seed, connectivity)
    out = img.copy()
    for r, c in region:
        out[r, c] = fill
    return out.reshape(image.shape), len(region)


# --- interpolated triangles -----------------------------------------------------------------
def snap_256(value):
    """Snap a pixel coordinate to 1/256 pixel, nearest, ties up (as an exact Fraction)."""
    from fractions import Fraction
    import math
    return Fraction(math.floor(Fraction(value) * 256 + Fraction(1, 2)), 256)


def triangle_coverage(tri, height, width):
    """(H, W) bool: pixel centres inside the snapped triangle, by definition, with exact
    rationals. A centre on an edge counts when the edge is a left edge (interior to its +x
    side) or a bottom edge (horizontal, interior above it, smaller y) of the y-down image."""
    from fractions import Fraction
    p = [(snap_256(x), snap_256(y)) for x, y in tri]

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    mask = np.zeros((height, width), bool)
    if cross(p[0], p[1], p[2]) == 0:
        return mask
    edges = []
    for i in range(3):
        a, b, o = p[i], p[(i + 1) % 3], p[(i + 2) % 3]
        side = cross(a, b, o)          # the interior is where cross(a, b, q) has this sign
        if a[1] != b[1]:               # left edge: the opposite vertex lies to its +x side
            x_on_edge = a[0] + (b[0] - a[0]) * (o[1] - a[1]) / (b[1] - a[1])
            owns = o[0] > x_on_edge
        else:                          # bottom edge: the interior lies above it (smaller y)
            owns = o[1] < a[1]
        edges.append((a, b, side, owns))
    # only centres inside the bounding box can be covered
    import math
    rows = range(max(0, math.floor(min(q[1] for q in p)) - 1),
                 min(height, math.ceil(max(q[1] for q in p)) + 1))
    cols = range(max(0, math.floor(min(q[0] for q in p)) - 1),
                 min(width, math.ceil(max(q[0] for q in p)) + 1))
    for r in rows:
        for c in cols:
            q = (Fraction(2 * c + 1, 2), Fraction(2 * r + 1, 2))
            inside = True
            for a, b, side, owns in edges:
                e = cross(a, b, q)
                if e * side < 0 or (e == 0 and not owns):
                    inside = False
                    break
            mask[r, c] = inside
    return mask


def triangle_colors(tri, vertex_colors, height, width, snap=True):
    """(H, W, C) float64 colours from the linear system P = Σ λ_i v_i, Σ λ_i = 1 at every pixel
    centre (NumPy solve on the snapped vertices, or with ``snap=False`` on the vertices as
    given, as the 3-D pipeline interpolates; no edge functions)."""
    v = np.array([[float(snap_256(x)), float(snap_256(y))] if snap else [x, y] for x, y in tri],
                 np.float64)
    m = np.array([[v[0, 0], v[1, 0], v[2, 0]], [v[0, 1], v[1, 1], v[2, 1]], [1.0, 1.0, 1.0]])
    ys, xs = np.mgrid[0:height, 0:width]
    rhs = np.stack([xs.ravel() + 0.5, ys.ravel() + 0.5, np.ones(xs.size)])
    lam = np.linalg.solve(m, rhs)                     # (3, H*W)
    out = lam.T @ np.asarray(vertex_colors, np.float64)
    return out.reshape(height, width, -1)


# --- triangulation ---------------------------------------------------------------------

def ring_area(ring):
    """Signed shoelace area of a closed ring; > 0 when counter-clockwise with y up."""
    x, y = np.asarray(ring, dtype=np.float64).T
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def polygon_area(points, holes=()):
    """Area of the outer ring minus the areas of the holes."""
    return abs(ring_area(points)) - sum(abs(ring_area(h)) for h in holes)


def triangle_areas(verts, tris):
    """Signed areas of triangles (M, 3) of indices into verts, by the documented formula."""
    p = np.asarray(verts, dtype=np.float64)[np.asarray(tris)]
    return 0.5 * ((p[:, 1, 0] - p[:, 0, 0]) * (p[:, 2, 1] - p[:, 0, 1])
                  - (p[:, 2, 0] - p[:, 0, 0]) * (p[:, 1, 1] - p[:, 0, 1]))


def points_in_rings(q, rings, chunk=256):
    """Even-odd point-in-polygon of points q (K, 2) against all rings (outer and holes)."""
    q = np.asarray(q, dtype=np.float64)
    a = np.vstack([np.asarray(r, dtype=np.float64) for r in rings])
    b = np.vstack([np.roll(np.asarray(r, dtype=np.float64), -1, axis=0) for r in rings])
    inside = np.zeros(len(q), dtype=bool)
    for s in range(0, len(q), chunk):
        x = q[s:s + chunk, 0:1]
        y = q[s:s + chunk, 1:2]
        straddle = (a[:, 1] > y) != (b[:, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        inside[s:s + chunk] = (np.sum(straddle & (x < xc), axis=1) % 2) == 1
    return inside


def coverage_counts(verts, tris, q):
    """How many triangles contain each point of q (K, 2) strictly inside."""
    p = np.asarray(verts, dtype=np.float64)[np.asarray(tris)]
    x = np.asarray(q, dtype=np.float64)[:, 0:1]
    y = np.asarray(q, dtype=np.float64)[:, 1:2]
    inside = np.ones((len(q), len(p)), dtype=bool)
    for k in range(3):
        a = p[:, k]
        b = p[:, (k + 1) % 3]
        side = (b[:, 0] - a[:, 0]) * (y - a[:, 1]) - (b[:, 1] - a[:, 1]) * (x - a[:, 0])
        inside &= side > 0
    return inside.sum(axis=1)


def ear_clip(points):
    """O(n^3) ear clipping straight from the definition, for a simple polygon without
    holes whose vertices are in general position: orient counter-clockwise, then
    repeatedly clip the first convex vertex whose triangle contains no other remaining
    vertex (inside or on its boundary). Returns a list of index triples."""
    pts = np.asarray(points, dtype=np.float64)
    idx = list(range(len(pts)))
    if ring_area(pts) < 0:
        idx.reverse()

    def cross(a, b, c):
        return ((pts[b, 0] - pts[a, 0]) * (pts[c, 1] - pts[a, 1])
                - (pts[c, 0] - pts[a, 0]) * (pts[b, 1] - pts[a, 1]))

    tris = []
    while len(idx) > 3:
        for k in range(len(idx)):
            a, b, c = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            if cross(a, b, c) <= 0:
                continue
            others = [p for p in idx if p not in (a, b, c)]
            if not any(cross(a, b, p) >= 0 and cross(b, c, p) >= 0 and cross(c, a, p) >= 0
                       for p in others):
                tris.append((a, b, c))
                del idx[k]
                break
        else:
            raise ValueError("no ear found: the polygon is not simple")
    tris.append(tuple(idx))
    return tris


# --- mesh normals --------------------------------------------------------------------------
def mesh_vertex_normals(vertices, faces, weighting="area", return_weights=False):
    """Vertex normals by their definition, one face at a time in plain Python (float64).

    "area": the sum of each incident face's cross product (b - a) x (c - a), whose length is
    twice the face's area. "angle": the sum of each incident face's unit normal times the
    face's interior angle at the vertex, acos of the normalized dot product of the two edges
    leaving it (Thürmer & Wüthrich 1998). Then normalized; zero sums stay (0, 0, 0).
    With ``return_weights`` also returns, per vertex, the length of the sum and the sum of
    the lengths of the vectors summed (the first much smaller than the second means they
    nearly cancel: the direction is rounding noise)."""
    import math
    verts = [tuple(float(c) for c in row) for row in np.asarray(vertices)]
    sums = [[0.0, 0.0, 0.0] for _ in verts]
    weights = np.zeros(len(verts))

    def sub(p, q):
        return (p[0] - q[0], p[1] - q[1], p[2] - q[2])

    def cross(p, q):
        return (p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2], p[0] * q[1] - p[1] * q[0])

    def norm(p):
        return math.sqrt(p[0] ** 2 + p[1] ** 2 + p[2] ** 2)

    for face in np.asarray(faces).tolist():
        a, b, c = (verts[i] for i in face)
        n = cross(sub(b, a), sub(c, a))
        if norm(n) == 0.0:
            continue
        for k in range(3):
            if weighting == "area":
                weight = 1.0
            else:
                p, q, r = verts[face[k]], verts[face[(k + 1) % 3]], verts[face[(k + 2) % 3]]
                e1, e2 = sub(q, p), sub(r, p)
                cos = sum(x * y for x, y in zip(e1, e2)) / (norm(e1) * norm(e2))
                weight = math.acos(max(-1.0, min(1.0, cos))) / norm(n)
            for d in range(3):
                sums[face[k]][d] += weight * n[d]
            weights[face[k]] += weight * norm(n)
    out = np.zeros((len(verts), 3))
    lengths = np.zeros(len(verts))
    for i, s in enumerate(sums):
        lengths[i] = norm(s)
        if lengths[i] > 0.0:
            out[i] = [x / lengths[i] for x in s]
    return (out, lengths, weights) if return_weights else out


# --- the 3-D pipeline ---------------------------------------------------------------------
def clip_near_far(tri):
    """Sutherland–Hodgman of a clip-space triangle (3, 4) against z >= -w and z <= w."""
    poly = [np.asarray(p, np.float64) for p in tri]
    for dist in (lambda p: p[2] + p[3], lambda p: p[3] - p[2]):
        out = []
        for i in range(len(poly)):
            a, b = poly[i], poly[(i + 1) % len(poly)]
            da, db = dist(a), dist(b)
            if da >= 0:
                out.append(a)
            if (da >= 0) != (db >= 0):
                t = da / (da - db)
                out.append(a + t * (b - a))
        poly = out if len(out) >= 3 else []
    return poly


def render_depth_ids(clip_tris, width, height, cull="none", ccw_front=True,
                     depth_func="less", clear_depth=1.0):
    """Slow reference of the visibility pass: (depth (H, W) float32, ids (H, W) int), the
    depth buffer starting at ``clear_depth``.

    Each triangle (in clip space, drawn in order) is clipped at the near and far planes and
    fanned; each piece is divided, mapped to pixels (y down), snapped and covered by
    ``triangle_coverage``; window depth comes from the snapped screen triangle by solving
    for the barycentric weights, clamped to [0, 1], compared in float32.
    """
    import operator
    compare = {"less": operator.lt, "lequal": operator.le, "greater": operator.gt,
               "gequal": operator.ge, "equal": operator.eq, "notequal": operator.ne,
               "always": lambda a, b: True, "never": lambda a, b: False}[depth_func]
    depth = np.full((height, width), clear_depth, np.float32)
    ids = np.full((height, width), -1)
    for face, tri in enumerate(clip_tris):
        poly = clip_near_far(tri)
        for t in range(1, len(poly) - 1):
            corners = [poly[0], poly[t], poly[t + 1]]
            scr = [((p[0] / p[3] + 1) / 2 * width, (1 - p[1] / p[3]) / 2 * height,
                    (p[2] / p[3] + 1) / 2) for p in corners]
            snapped = [(float(snap_256(x)), float(snap_256(y))) for x, y, _ in scr]
            # orientation in OpenGL's y-up window coordinates
            (x0, y0), (x1, y1), (x2, y2) = [(x, height - y) for x, y in snapped]
            area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
            if area == 0:
                continue
            front = (area > 0) == ccw_front
            if (cull == "back" and not front) or (cull == "front" and front):
                continue
            mask = triangle_coverage([(x, y) for x, y, _ in scr], height, width)
            rows, cols = np.nonzero(mask)
            m = np.array([[snapped[0][0], snapped[1][0], snapped[2][0]],
                          [snapped[0][1], snapped[1][1], snapped[2][1]], [1.0, 1.0, 1.0]])
            for r, c in zip(rows, cols):
                lam = np.linalg.solve(m, [c + 0.5, r + 0.5, 1.0])
                z = np.float32(min(max(lam @ [s[2] for s in scr], 0.0), 1.0))
                if compare(z, depth[r, c]):
                    depth[r, c] = z
                    ids[r, c] = face
    return depth, ids


# --- texture sampling (OpenGL 2.1 §3.8.7-3.8.9) ---------------------------------------------
def texture_wrap(i, n, mode):
    """Texel index ``i`` (a Python int) wrapped into 0..n-1 by its definition."""
    if mode == "repeat":
        return i % n
    if mode == "clamp":
        return min(max(i, 0), n - 1)
    k = i % (2 * n)                     # mirrored repeat: 0 1 .. n-1 n-1 .. 1 0 0 1 ..
    return k if k < n else 2 * n - 1 - k


def texture_texel(level, i, j):
    """RGBA (float64) of texel column ``i``, row ``j`` counted from the BOTTOM (v = 0) of an
    (h, w, 4) level stored top row first."""
    return np.asarray(level[level.shape[0] - 1 - j, i], np.float64)


def texture_nearest(level, u, v, wrap_u, wrap_v):
    """GL_NEAREST: the texel (floor(u·w), floor(v·h)), wrapped; zeros for non-finite uv."""
    import math
    if not (math.isfinite(u) and math.isfinite(v)):
        return np.zeros(4)
    h, w = level.shape[:2]
    return texture_texel(level, texture_wrap(math.floor(u * w), w, wrap_u),
                         texture_wrap(math.floor(v * h), h, wrap_v))


def texture_bilinear(level, u, v, wrap_u, wrap_v):
    """GL_LINEAR: the 2x2 texels around (u·w − ½, v·h − ½), each index wrapped, weighted by
    the fractional parts; zeros for non-finite uv."""
    import math
    if not (math.isfinite(u) and math.isfinite(v)):
        return np.zeros(4)
    h, w = level.shape[:2]
    x, y = u * w - 0.5, v * h - 0.5
    i0, j0 = math.floor(x), math.floor(y)
    a, b = x - i0, y - j0
    total = np.zeros(4)
    for di, wi in ((0, 1 - a), (1, a)):
        for dj, wj in ((0, 1 - b), (1, b)):
            texel = texture_texel(level, texture_wrap(i0 + di, w, wrap_u),
                                  texture_wrap(j0 + dj, h, wrap_v))
            total += wi * wj * texel
    return total


def texture_trilinear(levels, u, v, lod, wrap_u, wrap_v):
    """GL_LINEAR_MIPMAP_LINEAR: λ <= 0 (or NaN) bilinear on level 0; else the blend of the
    bilinear samples of levels floor(λ) and floor(λ) + 1 by frac(λ), levels clamped to the
    last one."""
    import math
    last = len(levels) - 1
    if not lod > 0:
        return texture_bilinear(levels[0], u, v, wrap_u, wrap_v)
    if lod >= last:
        return texture_bilinear(levels[last], u, v, wrap_u, wrap_v)
    d = math.floor(lod)
    f = lod - d
    return ((1 - f) * texture_bilinear(levels[d], u, v, wrap_u, wrap_v)
            + f * texture_bilinear(levels[d + 1], u, v, wrap_u, wrap_v))


def texture_sample(levels, filter, wrap_u, wrap_v, uv, lod):
    """(N, 4) float64 samples of the level list ``levels`` at ``uv`` (N, 2) with ``lod`` (N,)."""
    out = np.zeros((len(uv), 4))
    for k, ((u, v), lam) in enumerate(zip(uv, lod)):
        u, v, lam = float(u), float(v), float(lam)
        if filter == "nearest":
            out[k] = texture_nearest(levels[0], u, v, wrap_u, wrap_v)
        elif filter == "bilinear":
            out[k] = texture_bilinear(levels[0], u, v, wrap_u, wrap_v)
        else:
            out[k] = texture_trilinear(levels, u, v, lam, wrap_u, wrap_v)
    return out


def texture_mipmaps(level0):
    """The mipmap chain by definition, texel by texel: level l+1 is max(1, w//2) x
    max(1, h//2) and its texel (s, t), t counted from the bottom, is the mean of level l's
    texels (min(2s + di, w − 1), min(2t + dj, h − 1)) for di, dj in {0, 1}."""
    levels = [np.asarray(level0, np.float64)]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        src = levels[-1]
        h, w = src.shape[:2]
        nh, nw = max(1, h // 2), max(1, w // 2)
        dst = np.zeros((nh, nw, src.shape[2]))
        for t in range(nh):
            for s in range(nw):
                acc = np.zeros(src.shape[2])
                for dj in (0, 1):
                    for di in (0, 1):
                        acc += texture_texel(src, min(2 * s + di, w - 1), min(2 * t + dj, h - 1))
                dst[nh - 1 - t, s] = acc / 4
        levels.append(dst)
    return levels
