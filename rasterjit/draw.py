"""The 2-D scan-conversion API: lines, polygons, flood fill, triangulation, interpolation.

Each function validates its arguments (``rasterjit._validate``), converts them once to
the plain arrays a kernel takes, and calls one kernel from ``rasterjit.kernels``; there
are no pixel loops here. Images are numpy arrays of shape (H, W) or (H, W, C), dtype
uint8 or float32, changed in place; colours are in the image's units (0..255 for uint8).
Coordinates are (x, y) with x to the right and y down; pixel (column c, row r) has its
centre at (c + 0.5, r + 0.5) for the functions that take float coordinates, while the
integer line functions address pixels (x, y) = (column, row) directly.
"""
import numpy as np

from . import _validate as v
from ._jit import default_threads, run_workers
from .errors import InputError, InputTypeError
from .kernels import flood as _flood
from .kernels import interp as _interp
from .kernels import line as _line
from .kernels import parallel as _parallel
from .kernels import scanline as _scanline
from .kernels import triangulate as _triangulate

# Longest segment ``line`` will materialize as a pixel list (64M pixels, 512 MiB of int32).
MAX_LINE_PIXELS = 1 << 26


def line(x0, y0, x1, y1):
    """The pixels of the integer midpoint line from (x0, y0) to (x1, y1), both included.

    Returns an (N, 2) int32 array of (x, y) in order from the first endpoint, with
    ``N = max(|x1 - x0|, |y1 - y0|) + 1``. Ties (the line passing exactly midway between two
    pixels) go to the pixel with the smaller minor coordinate, so swapping the endpoints
    gives the same pixel set, reversed. Coordinates are integers with ``|v| <= 2**30``.
    """
    coords = [v.integer(value, name, -v.COORD_LIMIT, v.COORD_LIMIT)
              for value, name in ((x0, "x0"), (y0, "y0"), (x1, "x1"), (y1, "y1"))]
    n = max(abs(coords[2] - coords[0]), abs(coords[3] - coords[1])) + 1
    if n > MAX_LINE_PIXELS:
        raise InputError(f"line from ({x0}, {y0}) to ({x1}, {y1}) has {n} pixels, more than "
                         f"{MAX_LINE_PIXELS}; draw it clipped with draw.lines instead")
    out = np.empty((n, 2), dtype=np.int32)
    _line.line_pixels(*coords, out)
    return out


def lines(image, segments, color):
    """Draw integer midpoint lines into ``image``, clipped to it; returns pixels written.

    ``segments`` is (N, 4) integers ``(x0, y0, x1, y1)`` (|v| <= 2**30) or a single
    4-sequence; each segment covers exactly the pixels of :func:`line` that fall inside the
    image, so clipping never moves a pixel and a segment far outside writes nothing.
    ``color`` is a scalar, C values, or an (N, C) array of one colour per segment; segments are
    drawn in order. The count includes pixels written more than once.
    """
    work, original = v.image_target(image)
    segs = v.int_array(segments, "segments", "(x0, y0, x1, y1)")
    if segs.ndim == 1 and segs.shape[0] == 4:
        segs = segs.reshape(1, 4)
    if segs.ndim != 2 or segs.shape[1] != 4:
        raise InputError(f"segments must have shape (N, 4), got {segs.shape}")
    colors = v.color_values(color, work.shape[2], work.dtype, rows=segs.shape[0])
    threads = default_threads()
    count = sum(run_workers(_parallel.draw_segments_worker, threads, work, segs, colors,
                            2 * threads))
    v.image_commit(work, original)
    return int(count)


# --- scanline polygon fill (kernels/scanline.py) -------------------------------------------

_POLYGON_RULES = {"evenodd": _scanline.fill_evenodd, "nonzero": _scanline.fill_nonzero}


def _polygon_contours(points):
    """``points`` as ``(vertices (N, 2) float64, starts (K + 1,) int64)`` for the kernel.

    Finiteness and the ±1e15 range are checked by the kernel (it returns -1 and writes
    nothing); :func:`_bad_points` then words the error. A single C-contiguous float64
    array is passed through without any numpy pass over it.
    """
    if (type(points) is np.ndarray and points.dtype == np.float64 and points.ndim == 2
            and points.shape[1] == 2 and points.shape[0] >= 3 and points.flags.c_contiguous):
        return points, np.array([0, points.shape[0]], np.int64)
    if isinstance(points, (list, tuple)) and points and np.ndim(points[0]) == 2:
        rings = [v.float_points(ring, f"points[{k}]", min_points=3)
                 for k, ring in enumerate(points)]
        starts = np.zeros(len(rings) + 1, np.int64)
        np.cumsum([len(ring) for ring in rings], out=starts[1:])
        return np.ascontiguousarray(np.concatenate(rings)), starts
    vertices = v.float_points(points, "points", min_points=3)
    return vertices, np.array([0, vertices.shape[0]], np.int64)


def _bad_points(vertices, starts):
    """The ValueError for vertices the kernel refused (NaN, inf or beyond the limit)."""
    limit = _scanline.COORD_LIMIT
    bad = np.argwhere(~(np.abs(vertices) <= limit))[0]
    ring = np.searchsorted(starts, bad[0], side="right") - 1
    where = (f"points[{bad[0]}, {bad[1]}]" if len(starts) == 2 else
             f"points[{ring}][{bad[0] - starts[ring]}, {bad[1]}]")
    value = vertices[tuple(bad)]
    problem = "must be finite" if not np.isfinite(value) else f"must lie within ±{limit:g}"
    return InputError(f"points {problem}; {where} is {value}")


def fill_polygon(image, points, color, rule="evenodd"):
    """Fill a polygon (one or several contours) into ``image``; returns pixels written.

    ``points`` is an (N, 2) float array of (x, y) vertices of one closed contour (N >= 3),
    or a list/tuple of such arrays: several contours filled together as one shape, e.g.
    outer rings and holes. ``rule`` is ``"evenodd"`` (parity: a pixel is inside when a ray
    from its centre crosses the contours an odd number of times, so holes need no
    particular orientation) or ``"nonzero"`` (inside when the winding number is nonzero,
    so a hole must wind opposite to the ring around it, and overlapping same-direction
    rings are unioned).

    A pixel (column c, row r) is covered when its centre (c + 0.5, r + 0.5) is inside. A
    centre exactly on an edge is inside when that edge is a left or a bottom edge (bottom =
    larger y), decided exactly, so polygons sharing an edge cover each pixel along it
    exactly once. Horizontal edges add no crossings. Only the bounding box clipped to the
    image is scanned: vertices may lie far outside (|coordinate| <= 1e15) at no extra cost,
    and nothing outside the image is written. Each pixel is written at most once, so the
    count is the number of pixels covered.
    """
    work, original = v.image_target(image)
    vertices, starts = _polygon_contours(points)
    fill = _POLYGON_RULES[v.choice(rule, "rule", tuple(_POLYGON_RULES))]
    colors = v.color_values(color, work.shape[2], work.dtype)
    count = fill(work, colors, vertices, starts)
    if count < 0:
        raise _bad_points(vertices, starts)
    v.image_commit(work, original)
    return count


def polygon_mask(points, height, width, rule="evenodd"):
    """The (height, width) bool mask of the pixels :func:`fill_polygon` would cover.

    ``points`` and ``rule`` as in :func:`fill_polygon`; ``height`` and ``width`` are
    integers >= 1 (one byte per pixel must fit the memory budget).
    """
    height = v.integer(height, "height", minimum=1)
    width = v.integer(width, "width", minimum=1)
    v.check_memory(height * width, f"a {height}x{width} polygon mask")
    vertices, starts = _polygon_contours(points)
    fill = _POLYGON_RULES[v.choice(rule, "rule", tuple(_POLYGON_RULES))]
    scratch = np.zeros((height, width, 1), np.uint8)
    if fill(scratch, np.ones((1, 1), np.uint8), vertices, starts) < 0:
        raise _bad_points(vertices, starts)
    return scratch.reshape(height, width).view(bool)


# --- flood fill and boundary fill (kernels/flood.py) ---------------------------------


def _flood_seed(seed, width, height):
    """The seed pixel (x, y) = (column, row) as ints inside a width x height image."""
    try:
        sx, sy = seed
    except (TypeError, ValueError):
        raise InputTypeError(f"seed must be a pair (x, y) of integers, got "
                             f"{v._describe(seed)}") from None
    x = v.integer(sx, "seed x")
    y = v.integer(sy, "seed y")
    if not (0 <= x < width and 0 <= y < height):
        raise InputError(f"seed (x, y) = ({x}, {y}) lies outside the image: x must be in "
                         f"0..{width - 1} and y in 0..{height - 1}")
    return x, y


def _flood_widen(connectivity):
    """0 for 4-connectivity, 1 for 8 (how far a scan range reaches past a run)."""
    value = v.integer(connectivity, "connectivity")
    if value not in (4, 8):
        raise InputError(f"connectivity must be 4 or 8, got {value}")
    return 1 if value == 8 else 0


def _flood_tolerance(tolerance, channels):
    """Per-channel tolerance as a (channels,) float64 array, finite and >= 0."""
    try:
        arr = np.asarray(tolerance, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputTypeError(f"tolerance must be a number or {channels} numbers, got "
                             f"{v._describe(tolerance)}") from None
    if arr.ndim == 0:
        arr = np.full(channels, float(arr))
    elif arr.shape != (channels,):
        raise InputError(f"tolerance must be a scalar or {channels} value(s) to match the "
                         f"image's channels, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise InputError(f"tolerance must be finite and >= 0, got {tolerance!r}"[:200])
    return np.ascontiguousarray(arr)


def flood_fill(image, seed, color, connectivity=4, tolerance=0):
    """Fill the region connected to ``seed`` whose pixels match the seed's colour.

    A pixel matches when on every channel it equals the seed pixel's colour or
    |pixel - seed| <= ``tolerance`` (in the image's units, compared in float64; a scalar
    or one value per channel). The region is the set of matching pixels reached from
    ``seed`` = (x, y) = (column, row) through 4- or 8-connected neighbours
    (``connectivity``); it is judged on the image as it was before the call. Every
    pixel of it is set to ``color``. NaN never matches.

    Returns the region's size, the number of pixels now holding ``color`` because of
    this call — also when some or all of them held it already: with ``color`` equal to
    the seed colour and tolerance 0 the image is unchanged and the region's size is
    returned. Span-based seed fill (Heckbert 1990), see ``rasterjit.kernels.flood``.
    """
    work, orig = v.image_target(image)
    height, width, channels = work.shape
    x, y = _flood_seed(seed, width, height)
    widen = _flood_widen(connectivity)
    fill = v.color_values(color, channels, work.dtype)[0]
    tol = _flood_tolerance(tolerance, channels)
    seed_colour = work[y, x].copy()
    flat = work.reshape(-1)
    stack = np.empty(_flood.SEGMENT * _flood.INITIAL_SEGMENTS, np.int64)
    if _flood.matches(fill, 0, channels, seed_colour, tol):
        mask = np.empty(height * width, np.uint8)
        count = _flood.flood_fill_masked(flat, height, width, channels, x, y, fill,
                                         seed_colour, tol, widen, mask, stack)
    elif channels == 1 and tol[0] == 0:   # plain equality: the specialised fill
        count = _flood.flood_fill_equal(flat, height, width, x, y, seed_colour[0],
                                        fill[0], widen, stack)
    else:
        count = _flood.flood_fill_span(flat, height, width, channels, x, y, fill,
                                       seed_colour, tol, widen, stack)
    v.image_commit(work, orig)
    return int(count)


def boundary_fill(image, seed, color, boundary, connectivity=4):
    """Fill outward from ``seed`` up to pixels of the ``boundary`` colour.

    The classic "draw the edges, then fill the interior" method (Foley-van Dam's
    boundary fill): every pixel reached from ``seed`` = (x, y) through 4- or 8-connected
    neighbours (``connectivity``) that is neither the ``boundary`` colour nor already
    ``color`` is set to ``color``. Pixels already holding ``color`` stop the fill like
    the boundary does; with ``color`` equal to ``boundary`` the fill still stops at the
    boundary. A seed on a boundary or fill-coloured pixel fills nothing. Colours must
    match on every channel exactly. Returns the number of pixels filled (all of them
    changed). Span-based seed fill (Heckbert 1990), see ``rasterjit.kernels.flood``.
    """
    work, orig = v.image_target(image)
    height, width, channels = work.shape
    x, y = _flood_seed(seed, width, height)
    widen = _flood_widen(connectivity)
    fill = v.color_values(color, channels, work.dtype)[0]
    edge = v.color_values(boundary, channels, work.dtype, name="boundary")[0]
    stack = np.empty(_flood.SEGMENT * _flood.INITIAL_SEGMENTS, np.int64)
    count = _flood.boundary_fill_span(work.reshape(-1), height, width, channels, x, y,
                                      fill, edge, widen, stack)
    v.image_commit(work, orig)
    return int(count)


# --- interpolation ---------------------------------------------------------------------

# 2-D triangle vertices must lie within this many pixels of the origin (fixed-point range).
TRIANGLE_LIMIT = 2.0 ** 20


def barycentric(p, a, b, c):
    """Barycentric coordinates of point(s) ``p`` in triangle ``a, b, c`` from signed areas.

    ``p`` is (2,) or (N, 2); ``a``, ``b``, ``c`` are (2,). Returns (N, 3) float64
    ``(alpha, beta, gamma)`` with ``p = alpha·a + beta·b + gamma·c`` and ``alpha + beta +
    gamma = 1``: ``alpha = area(p, b, c) / area(a, b, c)`` and so on, signed, so points outside
    have a negative coordinate. A degenerate (zero-area) triangle is a ValueError.
    The coordinates do not depend on scale: everything is first scaled by a power of two
    (exact) that brings the triangle's corners into [-1, 1], so corners near ±1e300 or
    1e-300 give the same result as near 1; a point so far outside that a coordinate
    exceeds float64 is a ValueError.
    """
    pts = v.float_points(np.atleast_2d(v.numeric_array(p, "p")), "p")
    a, b, c = (v.float_point(q, name) for q, name in ((a, "a"), (b, "b"), (c, "c")))
    peak = max(float(np.max(np.abs(q))) for q in (a, b, c))
    if peak > 0.0:
        shift = -int(np.frexp(peak)[1])
        with np.errstate(over="ignore"):
            a, b, c, pts = (np.ldexp(q, shift) for q in (a, b, c, pts))
    area = _cross(b - a, c - a)
    if area == 0.0:
        raise InputError(f"a, b, c must span a triangle of nonzero area, got {a}, {b}, {c}")
    with np.errstate(over="ignore", invalid="ignore"):
        alpha = _cross(b - pts, c - pts) / area
        beta = _cross(c - pts, a - pts) / area
        gamma = 1.0 - alpha - beta
    out = np.stack([alpha, beta, gamma], axis=1)
    if not np.all(np.isfinite(out)):
        row = int(np.argwhere(~np.isfinite(out))[0, 0])
        raise InputError(f"p[{row}] is so far from the triangle that its barycentric "
                         f"coordinates overflow float64")
    return out


def _cross(u, w):
    return u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]


def fill_triangles(image, triangles, colors, method="barycentric"):
    """Fill triangles with colours interpolated from their vertices; returns pixels written.

    ``triangles`` is (N, 3, 2) float (x, y) pixel coordinates (or (3, 2) for one); vertices are
    snapped to 1/256 pixel and a pixel is covered when its centre is inside, centres on an
    edge going to the triangle whose left or bottom edge it is (so a shared edge is drawn
    once). ``colors`` is one colour (scalar or C values), (3, C) vertex colours used for every
    triangle, or (N, 3, C). ``method`` is "barycentric" (weights from edge functions) or
    "scanline" (bilinear: along the left and right edges, then across each span); both cover
    the same pixels and agree to rounding. Either winding is accepted; degenerate triangles
    draw nothing, and so does N = 0 (returns 0). Vertices must lie within ±2**20 pixels.
    Colours are in the image's units and refused (not clamped) outside them: finite, 0..255
    for uint8, within float32's range for float32, as for every colour of this module.
    """
    work, original = v.image_target(image)
    scanline = v.choice(method, "method", ("barycentric", "scanline")) == "scanline"
    tris = v.numeric_array(triangles, "triangles")
    if tris.shape == (3, 2):
        tris = tris.reshape(1, 3, 2)
    if tris.ndim != 3 or tris.shape[1:] != (3, 2):
        raise InputError(f"triangles must have shape (N, 3, 2) or (3, 2), got {tris.shape}")
    tris = v.float_points(tris.reshape(-1, 2), "triangles", min_points=0).reshape(-1, 3, 2)
    if tris.size and np.abs(tris).max() > TRIANGLE_LIMIT:
        raise InputError("triangles vertices must lie within ±2**20 pixels")
    cols = _vertex_colors(colors, tris.shape[0], work.shape[2], work.dtype)
    if tris.shape[0] == 0:
        return 0
    quantize = work.dtype == np.uint8
    count = _interp.fill_triangles(work, tris, cols, scanline, quantize)
    v.image_commit(work, original)
    return int(count)


def fill_triangle(image, vertices, colors, method="barycentric"):
    """Fill one triangle (``vertices`` (3, 2)); see :func:`fill_triangles`."""
    return fill_triangles(image, vertices, colors, method)


def _vertex_colors(colors, n, channels, dtype):
    """Colours as (n, 3, C) float64: one colour, (3, C) vertex colours, or (n, 3, C), in
    the image's units (finite; 0..255 for uint8; within float32's range for float32)."""
    arr = v.numeric_array(colors, "colors").astype(np.float64)
    if arr.ndim <= 1:
        if arr.ndim == 1 and arr.shape[0] != channels:
            raise InputError(f"colors must have {channels} value(s) to match the image's "
                             f"channels, got {arr.shape[0]}")
        arr = np.broadcast_to(arr, (channels,))
    v.check_color_range(arr, dtype, "colors")        # before broadcasting (to N = 0, too)
    if arr.shape in ((channels,), (3, channels)):
        arr = np.broadcast_to(arr, (n, 3, channels))
    if arr.shape != (n, 3, channels):
        raise InputError(f"colors must be one colour, (3, {channels}) vertex colours or "
                         f"({n}, 3, {channels}), got shape {arr.shape}")
    return np.ascontiguousarray(arr)


# --- triangulation -------------------------------------------------------------------


def _triangulate_rings(points, holes):
    """Validated rings: [outer, *holes] as finite (Ni, 2) float64 arrays, Ni >= 3."""
    rings = [v.float_points(points, "points", min_points=3)]
    if holes is None:
        return rings
    if isinstance(holes, np.ndarray) and holes.ndim != 3:
        raise InputError("holes must be a sequence of (N, 2) arrays (wrap a single hole in "
                         f"a list: holes=[hole]), got an array of shape {holes.shape}")
    try:
        hole_list = list(holes)
    except TypeError:
        raise InputTypeError("holes must be a sequence of (N, 2) arrays, got "
                             f"{type(holes).__name__}") from None
    for i, hole in enumerate(hole_list):
        rings.append(v.float_points(hole, f"holes[{i}]", min_points=3))
    return rings


def triangulate(points, holes=()):
    """Triangulate a polygon, optionally with holes.

    points: (N, 2) float outer ring, N >= 3, finite; holes: a sequence of (Ni, 2) rings,
    Ni >= 3 (None or () for none). Rings are closed implicitly (do not repeat the first
    point) and may run either way round. Returns (M, 3) int32 indices into
    ``np.vstack([points, *holes])``.

    Every triangle (i0, i1, i2) has positive signed area
    ``(x1 - x0)(y2 - y0) - (x2 - x0)(y1 - y0) > 0``: counter-clockwise with y up, which is
    clockwise as drawn in the y-down image. Zero-area triangles are never returned.
    A strictly convex polygon without holes is fanned from vertex 0 (N - 2 triangles);
    anything else goes through ear clipping with hole bridges (Eberly 2002, in the manner
    of mapbox/earcut), giving N - 2 + 2·(number of holes) triangles for a simple polygon
    with no repeated or collinear vertices (fewer when such vertices are dropped).
    Self-intersecting input terminates with a best-effort set of triangles.
    """
    rings = _triangulate_rings(points, holes)
    verts = np.vstack(rings) if len(rings) > 1 else rings[0]
    peak = float(np.max(np.abs(verts)))
    if peak > 0.0:   # scale by a power of two into [-1, 1]: exact, and no overflow later
        verts = np.ascontiguousarray(np.ldexp(verts, -int(np.frexp(peak)[1])))
    if len(rings) == 1:
        winding = _triangulate.convex_winding(verts)
        if winding != 0:
            out = np.empty((len(verts) - 2, 3), np.int32)
            return out[:_triangulate.fan(verts, winding, out)].copy()
    ring_start = np.cumsum([0] + [len(r) for r in rings]).astype(np.int64)
    out = np.empty((len(verts) + 2 * len(rings), 3), np.int32)
    return out[:_triangulate.ear_clip(verts, ring_start, out)].copy()
