"""Property-based tests (hypothesis) of the 2-D kernels, the mesh and transform helpers and
the 3-D pipeline: random and adversarial input checked against tests/reference.py or
against invariants.

* lines: pixel sets equal the exact reference, whichever endpoint comes first; clipped
  drawing equals the reference's in-image pixels, also for endpoints at ±2**30;
* polygon fill: masks equal the exact winding-number reference for both rules, on a
  quarter-pixel grid (many exact ties), with hundreds of vertices and thousands of
  self-intersections, degenerate and collinear contours and coordinates up to ±1e15;
  NaN/inf refused with the image untouched;
* flood fill: images and counts equal the breadth-first reference, 4/8 connectivity,
  tolerances, uint8/float32, 1-3 channels; large noise and serpentine mazes (the span
  stack must grow) for flood and boundary fill;
* triangulation: triangle areas sum to the polygon's area (and mapbox-earcut's), every
  triangle positive, indices valid; self-intersecting and collinear input terminates
  with valid triangles;
* barycentric: weights sum to 1, reproduce the point, agree with a linear solve;
* interpolated 2-D triangles: coverage equals the exact reference, both methods, also
  with vertices at the ±2**20 fixed-point limit; several triangles draw in order;
* NaN/inf in any float input of a 2-D function is refused with the image untouched;
* mesh and transforms: vertex normals equal the per-face reference, normalized / merge /
  flipped keep their promises, rotations are orthonormal, look_at / perspective map what
  they document, normal_matrix is the inverse transpose;
* the 3-D pipeline: depth and face ids equal the reference rasterizer for random
  triangles, triangles crossing the camera plane, vertices on a quarter-pixel grid (every
  tie decided by the top-left rule, exactly) and clip coordinates out to the guard band
  (screen coordinates of 2**17 pixels); far outside and past the guard band only
  invariants (ids valid, depth in [0, 1], untouched where nothing was drawn).

Every 2-D kernel writes into an image that is a window of a larger buffer whose margins
hold a sentinel: a write outside the image would change the margins.

Set RASTERJIT_HYPOTHESIS_SCALE=10 for a longer, random search; at the default of 1 (or
less) the file takes under half a minute and the examples are derandomized, so a run is
reproducible.
"""
import os

import mapbox_earcut
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import rasterjit as rj
import reference as ref
from rasterjit import draw
from test_pipeline import clip_coords, face_colored_mesh, face_ids

SCALE = float(os.environ.get("RASTERJIT_HYPOTHESIS_SCALE", "1"))


def examples(n):
    """Hypothesis settings for about ``n`` examples (times the scale), no deadline."""
    return settings(max_examples=max(1, int(n * SCALE)), deadline=None, derandomize=SCALE <= 1,
                    database=None)


# --- images inside a guarded buffer ------------------------------------------------------------
PAD = 64


def guarded(height, width, channels, dtype, fill=0):
    """(buffer, image): ``image`` is a C-contiguous (H, W, C) view into the middle of
    ``buffer``, whose PAD elements on either side hold a sentinel."""
    size = height * width * channels
    buffer = np.full(size + 2 * PAD, 173 if dtype == np.uint8 else -7.25, dtype)
    image = buffer[PAD:PAD + size].reshape(height, width, channels)
    image[...] = fill
    return buffer, image


def margins_intact(buffer):
    sentinel = buffer[0]
    return bool((buffer[:PAD] == sentinel).all() and (buffer[-PAD:] == sentinel).all())


# --- lines ------------------------------------------------------------------------------------
small = st.integers(-150, 150)


@examples(150)
@given(small, small, small, small)
def test_line_matches_reference_in_either_direction(x0, y0, x1, y1):
    got = draw.line(x0, y0, x1, y1)
    assert len(got) == max(abs(x1 - x0), abs(y1 - y0)) + 1
    assert set(map(tuple, got.tolist())) == set(ref.line_pixels(x0, y0, x1, y1))
    assert tuple(got[0]) == (x0, y0) and tuple(got[-1]) == (x1, y1)
    np.testing.assert_array_equal(draw.line(x1, y1, x0, y0)[::-1], got)


near = st.integers(-40, 70)
far = st.integers(-2 ** 30, 2 ** 30)
segment = st.one_of(st.tuples(near, near, near, near), st.tuples(far, far, far, far),
                    st.tuples(near, near, far, far))


@examples(80)
@given(st.lists(segment, min_size=1, max_size=40), st.integers(1, 33), st.integers(1, 70),
       st.sampled_from([np.uint8, np.float32]))
def test_lines_clip_exactly_and_stay_inside(segments, width, height, dtype):
    buffer, image = guarded(height, width, 1, dtype)
    colors = np.arange(1, len(segments) + 1, dtype=np.float64).reshape(-1, 1)
    count = draw.lines(image, segments, colors)
    want = np.zeros((height, width, 1), dtype)
    assert count == ref.draw_lines(want, segments, colors)
    np.testing.assert_array_equal(image, want)
    assert margins_intact(buffer)


# --- polygon fill -----------------------------------------------------------------------------
def grid_points(lo, hi, denominator, min_size=3, max_size=12):
    """Lists of (x, y) on a 1/denominator grid: many vertices exactly on pixel centres,
    edges through centres, horizontal edges and repeated points."""
    value = st.integers(lo * denominator, hi * denominator).map(lambda k: k / denominator)
    return st.lists(st.tuples(value, value), min_size=min_size, max_size=max_size)


H2, W2 = 14, 17
rules = st.sampled_from(["evenodd", "nonzero"])


@examples(120)
@given(st.lists(grid_points(-3, 20, 4), min_size=1, max_size=3), rules)
def test_polygon_mask_matches_reference(contours, rule):
    points = contours[0] if len(contours) == 1 else [np.array(c) for c in contours]
    got = draw.polygon_mask(points, H2, W2, rule)
    np.testing.assert_array_equal(got, ref.polygon_mask(contours, H2, W2, rule))


@examples(60)
@given(grid_points(-2, 18, 2), rules, st.sampled_from([np.uint8, np.float32]),
       st.integers(1, 4))
def test_fill_polygon_writes_the_mask_and_nothing_else(points, rule, dtype, channels):
    buffer, image = guarded(H2, W2, channels, dtype)
    count = draw.fill_polygon(image, points, 9, rule)
    mask = ref.polygon_mask([points], H2, W2, rule)
    assert count == mask.sum()
    np.testing.assert_array_equal(image, np.where(mask[:, :, None], dtype(9), dtype(0))
                                  .repeat(channels, axis=2))
    assert margins_intact(buffer)


def crossings(points):
    """Number of pairs of non-adjacent edges of the closed contour that properly cross."""
    p = np.asarray(points, np.float64)
    a, b = p, np.roll(p, -1, axis=0)

    def orient(o, q, r):
        return np.sign((q[..., 0] - o[..., 0]) * (r[..., 1] - o[..., 1])
                       - (q[..., 1] - o[..., 1]) * (r[..., 0] - o[..., 0]))

    i, j = np.triu_indices(len(p), 2)
    keep = (j - i) % len(p) != len(p) - 1
    i, j = i[keep], j[keep]
    return int(((orient(a[i], b[i], a[j]) * orient(a[i], b[i], b[j]) < 0)
                & (orient(a[j], b[j], a[i]) * orient(a[j], b[j], b[i]) < 0)).sum())


@examples(4)
@given(st.integers(0, 2 ** 32 - 1), rules)
def test_polygon_with_thousands_of_self_intersections(seed, rule):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-3, 20, (260, 2)).round(2)
    assert crossings(points) >= 2000
    np.testing.assert_array_equal(draw.polygon_mask(points, H2, W2, rule),
                                  ref.polygon_mask([points], H2, W2, rule))


@examples(60)
@given(st.integers(-6, 6), st.integers(-6, 6), st.integers(-20, 20), st.integers(-20, 20),
       st.lists(st.integers(-10, 10), min_size=3, max_size=10), rules)
def test_collinear_and_degenerate_polygons_cover_nothing(dx, dy, x0, y0, steps, rule):
    points = [(x0 + k * dx + 0.5, y0 + k * dy + 0.5) for k in steps]     # one exact line
    buffer, image = guarded(H2, W2, 1, np.uint8)
    assert draw.fill_polygon(image, points, 200, rule) == 0
    assert not image.any() and margins_intact(buffer)
    assert not ref.polygon_mask([points], H2, W2, rule).any()


huge_coord = st.one_of(st.floats(-1e15, 1e15), st.integers(-4, 20).map(float))


@examples(50)
@given(st.lists(st.tuples(huge_coord, huge_coord), min_size=3, max_size=7), rules)
def test_polygon_with_huge_coordinates_matches_reference(points, rule):
    np.testing.assert_array_equal(draw.polygon_mask(points, H2, W2, rule),
                                  ref.polygon_mask([points], H2, W2, rule))


@examples(40)
@given(grid_points(-2, 18, 2), st.sampled_from([np.nan, np.inf, -np.inf, 1e16]),
       st.data())
def test_polygon_refuses_non_finite_and_out_of_range_points(points, bad, data):
    k = data.draw(st.integers(0, len(points) - 1))
    axis = data.draw(st.integers(0, 1))
    pts = np.array(points)
    pts[k, axis] = bad
    buffer, image = guarded(H2, W2, 1, np.float32, fill=0.5)
    with pytest.raises(rj.InputError, match=rf"points\[{k}, {axis}\]"):
        draw.fill_polygon(image, pts, 1.0)
    assert (image == 0.5).all() and margins_intact(buffer)


def _nan_calls(image, pts):
    """Each 2-D entry point fed the same points with one bad value."""
    return {
        "lines": lambda: draw.lines(image, pts.reshape(2, 4), 1.0),
        "fill_polygon": lambda: draw.fill_polygon(image, pts, 1.0),
        "fill_triangles": lambda: draw.fill_triangles(image, pts[[0, 1, 2, 0, 2, 3]]
                                                      .reshape(2, 3, 2), 1.0),
        "triangulate": lambda: draw.triangulate(pts),
        "barycentric": lambda: draw.barycentric(pts[0], pts[1], pts[2], pts[3]),
    }


@examples(60)
@given(st.sampled_from(["lines", "fill_polygon", "fill_triangles", "triangulate",
                        "barycentric"]), st.sampled_from([np.nan, np.inf, -np.inf]),
       st.integers(0, 3), st.integers(0, 1))
def test_non_finite_input_is_refused_everywhere(name, bad, row, axis):
    pts = np.array([[1.0, 1.0], [9.0, 2.0], [4.0, 8.0], [2.0, 5.0]])
    pts[row, axis] = bad
    buffer, image = guarded(H2, W2, 1, np.float32, fill=0.5)
    with pytest.raises(rj.InputError, match="finite|NaN"):
        _nan_calls(image, pts)[name]()
    assert (image == 0.5).all() and margins_intact(buffer)


# --- flood fill -------------------------------------------------------------------------------
@st.composite
def flood_case(draw_):
    height, width = draw_(st.integers(1, 24)), draw_(st.integers(1, 24))
    channels = draw_(st.integers(1, 3))
    dtype = draw_(st.sampled_from([np.uint8, np.float32]))
    levels = draw_(st.integers(2, 4))
    seed = draw_(st.integers(0, 2 ** 32 - 1))
    rng = np.random.default_rng(seed)
    values = rng.integers(0, levels, (height, width, 1 if draw_(st.booleans()) else channels))
    scale = 60 if dtype == np.uint8 else 0.25
    image = np.broadcast_to(values * scale, (height, width, channels)).astype(dtype)
    x, y = draw_(st.integers(0, width - 1)), draw_(st.integers(0, height - 1))
    color = draw_(st.integers(0, levels)) * scale
    tolerance = draw_(st.sampled_from([0, 0, 1, 1.5])) * scale
    return image, (x, y), color, draw_(st.sampled_from([4, 8])), tolerance


@examples(150)
@given(flood_case())
def test_flood_fill_matches_reference(case):
    image, seed, color, connectivity, tolerance = case
    height, width, channels = image.shape
    buffer, work = guarded(height, width, channels, image.dtype)
    work[...] = image
    count = draw.flood_fill(work, seed, color, connectivity, tolerance)
    want, size = ref.flood_fill(image, seed, [color] * channels, connectivity, tolerance)
    assert count == size
    np.testing.assert_array_equal(work, want)
    assert margins_intact(buffer)


@examples(8)
@given(st.integers(0, 2 ** 32 - 1), st.sampled_from([4, 8]), st.integers(60, 160),
       st.sampled_from(["noise", "comb"]))
def test_flood_fill_of_large_mazes_matches_reference(seed, connectivity, size, kind):
    """Large images whose fills push thousands of spans: the stack must grow."""
    rng = np.random.default_rng(seed)
    if kind == "noise":
        image = (rng.random((size, size)) < 0.42).astype(np.uint8)
    else:                                       # one serpentine corridor: deep stacks
        image = np.zeros((size, size), np.uint8)
        image[1::2, :] = 1
        image[1::4, 0] = 0
        image[3::4, -1] = 0
        image[rng.integers(0, size, 20), rng.integers(0, size, 20)] ^= 1
    seeds = np.argwhere(image == 0)
    y, x = seeds[rng.integers(len(seeds))]
    work = image.copy()
    count = draw.flood_fill(work, (int(x), int(y)), 7, connectivity)
    want, size_ = ref.flood_fill(image, (x, y), 7, connectivity)
    assert count == size_
    np.testing.assert_array_equal(work, want)
    boundary = image.copy()
    filled = draw.boundary_fill(boundary, (int(x), int(y)), 7, 1, connectivity)
    want_b, n_b = ref.boundary_fill(image, (x, y), 7, 1, connectivity)
    assert filled == n_b
    np.testing.assert_array_equal(boundary, want_b)


# --- triangulation ----------------------------------------------------------------------------
@st.composite
def star_polygon(draw_, min_size=3, max_size=60):
    """A random star-shaped, hence simple, polygon around (cx, cy), at a random scale."""
    n = draw_(st.integers(min_size, max_size))
    rng = np.random.default_rng(draw_(st.integers(0, 2 ** 32 - 1)))
    jitter = min(0.45, (n / 2 - 1) / 2 - 0.01)       # every gap < pi: the centre sees all
    angles = (np.arange(n) + rng.uniform(-jitter, jitter, n)) * (2 * np.pi / n)
    radii = rng.uniform(0.2, 1.0, n)
    scale = 2.0 ** draw_(st.integers(-30, 30))
    center = rng.uniform(-5, 5, 2)
    points = (center + np.c_[radii * np.cos(angles), radii * np.sin(angles)]) * scale
    return points[::-1] if draw_(st.booleans()) else points


def earcut_area(points):
    tris = mapbox_earcut.triangulate_float64(points, np.array([len(points)], np.uint32))
    return np.abs(ref.triangle_areas(points, tris.reshape(-1, 3))).sum()


@examples(120)
@given(star_polygon())
def test_triangulation_of_simple_polygons_covers_their_area(points):
    tris = draw.triangulate(points)
    assert tris.dtype == np.int32 and tris.shape == (len(points) - 2, 3)
    areas = ref.triangle_areas(points, tris)
    assert (areas > 0).all()
    area = ref.polygon_area(points)
    assert np.isclose(areas.sum(), area, rtol=1e-9, atol=0)
    assert np.isclose(earcut_area(points), area, rtol=1e-9, atol=0)


@examples(40)
@given(star_polygon(max_size=16), st.lists(star_polygon(max_size=8), max_size=3))
def test_triangulation_with_holes_covers_outer_minus_holes(outer, holes):
    outer = outer / np.abs(outer).max() * 10 * len(holes + [0]) + 100
    placed = []
    for k, hole in enumerate(holes):      # shrink each hole into its own cell of the outer's disc
        hole = hole - hole.mean(axis=0)
        hole = hole / np.abs(hole).max() * 0.4
        placed.append(hole + outer.mean(axis=0) + (k - len(holes) / 2, 0))
    assume(all(ref.points_in_rings(h, [outer]).all() for h in placed))
    tris = draw.triangulate(outer, placed)
    verts = np.vstack([outer, *placed])
    areas = ref.triangle_areas(verts, tris)
    assert (areas > 0).all() and tris.max(initial=0) < len(verts)
    assert np.isclose(areas.sum(), ref.polygon_area(outer, placed), rtol=1e-9)


@examples(80)
@given(st.lists(st.tuples(st.integers(-8, 8), st.integers(-8, 8)), min_size=3, max_size=40))
def test_triangulation_of_any_point_list_terminates_with_valid_triangles(points):
    points = np.array(points, np.float64)        # self-intersecting, repeated, collinear
    tris = draw.triangulate(points)
    assert tris.ndim == 2 and tris.shape[1] == 3 and len(tris) <= len(points)
    assert tris.min(initial=0) >= 0 and tris.max(initial=0) < len(points)
    assert (ref.triangle_areas(points, tris) > 0).all()


@examples(30)
@given(st.integers(3, 30), st.integers(-5, 5), st.integers(-5, 5))
def test_triangulation_of_collinear_points_is_empty(n, dx, dy):
    assume(dx or dy)
    points = np.array([(k * dx, k * dy) for k in np.random.default_rng(n).permutation(n)],
                      np.float64)
    assert len(draw.triangulate(points)) == 0


# --- barycentric ------------------------------------------------------------------------------
finite = st.floats(-1e6, 1e6, allow_nan=False)
point = st.tuples(finite, finite)


@examples(150)
@given(st.lists(point, min_size=1, max_size=8), point, point, point)
def test_barycentric_reproduces_the_point(ps, a, b, c):
    a, b, c = (np.array(q) for q in (a, b, c))
    area = (b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0]
    scale = max(1.0, *np.abs([a, b, c]).ravel())
    assume(abs(area) > 1e-3 * scale * scale)
    lam = draw.barycentric(np.array(ps), a, b, c)
    m = np.array([[a[0], b[0], c[0]], [a[1], b[1], c[1]], [1, 1, 1]])
    want = np.linalg.solve(m, np.c_[np.array(ps), np.ones(len(ps))].T).T
    np.testing.assert_allclose(lam.sum(axis=1), 1.0, atol=1e-9)
    tol = 1e-7 * (1 + np.abs(want).max())
    np.testing.assert_allclose(lam, want, atol=tol)


@examples(40)
@given(point, point, st.floats(-3, 3, allow_nan=False))
def test_barycentric_refuses_degenerate_triangles(a, b, t):
    a, b = np.array(a), np.array(b)
    c = a + 2.0 * (b - a)                    # exactly collinear in floating point
    assume(((c - a) == 2.0 * (b - a)).all())
    with pytest.raises(rj.InputError, match="nonzero area"):
        draw.barycentric([t, t], a, b, c)


# --- interpolated 2-D triangles ---------------------------------------------------------------
H3, W3 = 13, 15
tri_coord = st.one_of(st.integers(-3 * 256, 18 * 256).map(lambda k: k / 256),
                      st.floats(-4, 19, allow_nan=False),
                      st.sampled_from([-2.0 ** 20, 2.0 ** 20, -2.0 ** 20 + 1.5, 2.0 ** 20 - 0.25]))


@examples(120)
@given(st.lists(st.tuples(tri_coord, tri_coord), min_size=3, max_size=3),
       st.sampled_from(["barycentric", "scanline"]), st.sampled_from([np.uint8, np.float32]))
def test_fill_triangle_coverage_matches_reference(tri, method, dtype):
    buffer, image = guarded(H3, W3, 1, dtype)
    count = draw.fill_triangle(image, np.array(tri), 7, method=method)
    mask = ref.triangle_coverage(tri, H3, W3)
    assert count == mask.sum()
    np.testing.assert_array_equal(image[:, :, 0] == 7, mask)
    assert margins_intact(buffer)


@examples(40)
@given(st.lists(st.tuples(st.floats(-2, 16), st.floats(-2, 16)), min_size=3, max_size=3))
def test_fill_triangle_colours_match_reference(tri):
    area = ref.triangle_areas(np.array([(float(ref.snap_256(x)), float(ref.snap_256(y)))
                                        for x, y in tri]), [[0, 1, 2]])[0]
    assume(abs(area) > 1.0)
    colors = np.eye(3)
    for method in ("barycentric", "scanline"):
        image = np.zeros((H3, W3, 3), np.float32)
        draw.fill_triangle(image, np.array(tri), colors, method=method)
        mask = ref.triangle_coverage(tri, H3, W3)
        want = ref.triangle_colors(tri, colors, H3, W3)
        np.testing.assert_allclose(image[mask], want[mask], atol=2e-5)


@examples(40)
@given(st.lists(st.lists(st.tuples(tri_coord, tri_coord), min_size=3, max_size=3),
                min_size=1, max_size=8), st.sampled_from(["barycentric", "scanline"]))
def test_fill_triangles_draw_in_order(tris, method):
    buffer, image = guarded(H3, W3, 1, np.float32)
    colors = np.repeat(np.arange(1, len(tris) + 1, dtype=np.float64)[:, None, None], 3, axis=1)
    count = draw.fill_triangles(image, np.array(tris), colors, method=method)
    want = np.zeros((H3, W3), np.float32)
    total = 0
    for k, tri in enumerate(tris):
        mask = ref.triangle_coverage(tri, H3, W3)
        want[mask] = k + 1
        total += int(mask.sum())
    assert count == total
    np.testing.assert_array_equal(image[:, :, 0], want)
    assert margins_intact(buffer)


# --- mesh and transforms ----------------------------------------------------------------------
@st.composite
def small_mesh(draw_):
    n = draw_(st.integers(3, 12))
    rng = np.random.default_rng(draw_(st.integers(0, 2 ** 32 - 1)))
    vertices = rng.uniform(-3, 3, (n, 3)).round(draw_(st.sampled_from([0, 1, 3])))
    faces = rng.integers(0, n, (draw_(st.integers(0, 20)), 3))
    return rj.Mesh(vertices, faces)


@examples(80)
@given(small_mesh(), st.sampled_from(["area", "angle"]))
def test_vertex_normals_match_reference(mesh, weighting):
    want, length, weight = ref.mesh_vertex_normals(mesh.vertices.astype(np.float64),
                                                   mesh.faces, weighting, return_weights=True)
    got = mesh.vertex_normals(weighting)
    np.testing.assert_array_equal(got[weight == 0], 0)      # in no face of nonzero area
    # elsewhere compare where the summed vectors do not nearly cancel (there the direction
    # is rounding noise: e.g. one triangle listed in both windings)
    conditioned = length > 1e-3 * weight
    np.testing.assert_allclose(got[conditioned], want[conditioned], atol=2e-5)


@examples(60)
@given(small_mesh(), small_mesh(), st.floats(0.01, 100))
def test_mesh_helpers_keep_their_promises(a, b, size):
    lengths = np.linalg.norm(a.face_normals(), axis=1)
    assert np.all((np.abs(lengths - 1) < 1e-5) | (lengths == 0))
    lo, hi = a.normalized(size).bounds()
    extent = hi - lo
    assert np.isclose(extent.max(), size, rtol=1e-5) or np.all(a.bounds()[0] == a.bounds()[1])
    np.testing.assert_allclose((lo + hi) / 2, 0, atol=1e-5 * max(size, extent.max()))
    both = rj.Mesh.merge([a, b])
    assert both.n_vertices == a.n_vertices + b.n_vertices
    np.testing.assert_array_equal(both.faces, np.vstack([a.faces, b.faces + a.n_vertices]))
    twice = a.flipped().flipped()
    np.testing.assert_array_equal(twice.faces, a.faces)
    np.testing.assert_array_equal(a.flipped().face_normals(), -a.face_normals())


angle = st.floats(-720, 720, allow_nan=False)
axis3 = st.tuples(finite, finite, finite).filter(lambda v: np.linalg.norm(v) > 1e-3)


@examples(100)
@given(angle, axis3, st.tuples(finite, finite, finite))
def test_rotation_is_orthonormal_and_keeps_its_axis(degrees, axis, p):
    r = rj.rotate(degrees, axis)
    np.testing.assert_allclose(r[:3, :3] @ r[:3, :3].T, np.eye(3), atol=1e-12)
    assert np.isclose(np.linalg.det(r[:3, :3]), 1.0)
    unit = np.array(axis) / np.linalg.norm(axis)
    np.testing.assert_allclose(r[:3, :3] @ unit, unit, atol=1e-12)
    np.testing.assert_allclose(rj.transform_points(r, [p])[0], r @ np.r_[p, 1.0],
                               rtol=1e-12, atol=1e-12 * (1 + np.abs(p).max()))


@examples(100)
@given(st.tuples(finite, finite, finite), st.tuples(finite, finite, finite), axis3)
def test_look_at_puts_the_eye_at_the_origin_looking_down_minus_z(eye, target, up):
    eye, target, up = (np.array(q) for q in (eye, target, up))
    forward = target - eye
    assume(np.linalg.norm(forward) > 1e-2)
    sine = np.linalg.norm(np.cross(forward / np.linalg.norm(forward), up / np.linalg.norm(up)))
    assume(sine > 1e-3)
    view = rj.look_at(eye, target, up)
    scale = 1 + np.abs(np.r_[eye, target]).max()
    np.testing.assert_allclose(view @ np.r_[eye, 1], [0, 0, 0, 1], atol=1e-9 * scale)
    t = view @ np.r_[target, 1]
    np.testing.assert_allclose(t[:2], 0, atol=1e-9 * scale)
    assert np.isclose(t[2], -np.linalg.norm(forward), rtol=1e-9)
    np.testing.assert_allclose(view[:3, :3] @ view[:3, :3].T, np.eye(3), atol=1e-12)


@examples(100)
@given(st.floats(1, 179), st.floats(0.1, 10), st.floats(1e-3, 10), st.floats(1.01, 1e4),
       st.floats(-1, 1), st.floats(-1, 1))
def test_perspective_maps_near_and_far_to_the_cube_faces(fov, aspect, near, ratio, sx, sy):
    far = near * ratio
    p = rj.perspective(fov, aspect, near, far)
    top = near * np.tan(np.radians(fov) / 2)
    for depth, z_ndc in ((near, -1.0), (far, 1.0)):
        x, y = sx * top * aspect * depth / near, sy * top * depth / near
        clip = p @ [x, y, -depth, 1.0]
        np.testing.assert_allclose(clip[:3] / clip[3], [sx, sy, z_ndc], atol=1e-7)


@examples(80)
@given(st.lists(finite, min_size=16, max_size=16))
def test_normal_matrix_is_the_inverse_transpose(entries):
    m = np.array(entries).reshape(4, 4)
    assume(np.linalg.cond(m[:3, :3]) < 1e8)
    n = rj.normal_matrix(m)
    np.testing.assert_allclose(n.T @ m[:3, :3], np.eye(3), atol=1e-6)


# --- the 3-D pipeline -------------------------------------------------------------------------
W4, H4 = 24, 18


def pipe_with_camera():
    pipe = rj.Pipeline(W4, H4, background=(0, 0, 0, 0))
    pipe.projection = rj.perspective(60, W4 / H4, 0.5, 20)
    return pipe


def render_and_reference(tris, **state):
    pipe = pipe_with_camera()
    for key, value in state.items():
        setattr(pipe, key, value)
    pipe.draw(face_colored_mesh(tris), shading="unlit")
    depth, ids = ref.render_depth_ids(clip_coords(pipe, tris), W4, H4, cull=pipe.cull,
                                      ccw_front=pipe.front_face == "ccw")
    return pipe, face_ids(pipe), depth, ids


def assert_matches(pipe, got, depth, ids):
    assert np.array_equal(got >= 0, ids >= 0), "coverage differs"
    np.testing.assert_allclose(pipe.depth, depth, atol=1e-6)
    assert (got != ids).sum() <= 2          # a different winner only where depths tie


vertex_in_view = st.tuples(st.floats(-6, 6), st.floats(-5, 5), st.floats(-15, -0.6))
vertex_anywhere = st.tuples(st.floats(-8, 8), st.floats(-8, 8), st.floats(-12, 6))


@examples(30)
@given(st.lists(st.lists(vertex_in_view, min_size=3, max_size=3), min_size=1, max_size=8),
       st.sampled_from(["none", "back", "front"]))
def test_pipeline_random_triangles_match_reference(tris, cull):
    assert_matches(*render_and_reference(np.array(tris), cull=cull))


@examples(30)
@given(st.lists(st.lists(vertex_anywhere, min_size=3, max_size=3), min_size=1, max_size=8))
def test_pipeline_triangles_crossing_the_camera_plane_match_reference(tris):
    tris = np.array(tris)
    assume((tris[:, :, 2] > -0.5).any())            # some vertex in front of the near plane
    assert_matches(*render_and_reference(tris))


far_coord = st.one_of(st.floats(-1e30, 1e30), st.floats(-1e6, 1e6), st.floats(-5, 5))


@examples(40)
@given(st.lists(st.lists(st.tuples(far_coord, far_coord, st.floats(-1e6, 1e3)),
                         min_size=3, max_size=3), min_size=1, max_size=6))
def test_pipeline_far_outside_and_past_the_guard_band_keeps_invariants(tris):
    tris = np.array(tris)
    pipe = pipe_with_camera()
    pipe.draw(face_colored_mesh(tris), shading="unlit")
    ids = face_ids(pipe)
    assert ids.min() >= -1 and ids.max() < len(tris)
    assert ((pipe.depth >= 0) & (pipe.depth <= 1)).all()
    assert (pipe.depth[ids < 0] == 1).all()         # nothing drawn there: depth untouched
    clip = clip_coords(pipe, tris)
    with np.errstate(all="ignore"):
        screen = np.abs(clip[:, :, :2] / clip[:, :, 3:4]).max(axis=2) * max(W4, H4)
    if ((clip[:, :, 3] > 0) & (screen < 2.0 ** 16)).all():   # no guard-band clipping:
        depth, want = ref.render_depth_ids(clip, W4, H4)      # the exact reference holds
        depth, want = ref.render_depth_ids(clip, W4, H4)
        assert_matches(pipe, ids, depth, want)


GUARD = 2.0 ** 18 / max(W4, H4)          # kernels/setup.py guard_band: |x|, |y| <= GUARD·w
band_coord = st.one_of(st.floats(-GUARD, GUARD), st.sampled_from([-GUARD, GUARD]),
                       st.floats(-1.5, 1.5))


@examples(25)
@given(st.lists(st.lists(st.tuples(band_coord, band_coord, st.floats(-0.99, 0.99)),
                         min_size=3, max_size=3), min_size=1, max_size=6))
def test_pipeline_at_the_fixed_point_limit_matches_reference(tris):
    """Clip coordinates with w = 1 reaching the guard band: screen coordinates up to
    2**17 pixels, snapped coordinates near 2**25 sub-pixel units, no clipping."""
    tris = np.array(tris)
    pipe = pipe_with_camera()
    pipe.projection = np.eye(4)
    pipe.draw(face_colored_mesh(tris), shading="unlit")
    depth, ids = ref.render_depth_ids(clip_coords(pipe, tris), W4, H4)
    assert_matches(pipe, face_ids(pipe), depth, ids)


quarter = st.integers(-2 * 4, (W4 + 2) * 4).map(lambda k: k / 4)
quarter_y = st.integers(-2 * 4, (H4 + 2) * 4).map(lambda k: k / 4)


@examples(40)
@given(st.lists(st.lists(st.tuples(quarter, quarter_y), min_size=3, max_size=3),
                min_size=1, max_size=10), st.sampled_from(["none", "back"]))
def test_pipeline_on_a_quarter_pixel_grid_matches_reference_exactly(tris, cull):
    """Vertices on pixel centres, edges through centres, shared edges, degenerate and
    repeated triangles, each triangle at its own depth: the top-left rule decides every
    tie, and the face ids must match the reference everywhere."""
    pixels = np.array(tris)                                  # (N, 3, 2) in pixels, y down
    depth = -0.9 + 1.7 * np.arange(len(tris)) / len(tris)
    ndc = np.empty(pixels.shape[:2] + (3,))
    ndc[..., 0] = pixels[..., 0] / W4 * 2 - 1
    ndc[..., 1] = 1 - pixels[..., 1] / H4 * 2
    ndc[..., 2] = depth[:, None]
    pipe = pipe_with_camera()
    pipe.projection = np.eye(4)
    pipe.cull = cull
    pipe.draw(face_colored_mesh(ndc), shading="unlit")
    want_depth, want = ref.render_depth_ids(clip_coords(pipe, ndc), W4, H4, cull=cull)
    np.testing.assert_array_equal(face_ids(pipe), want)
    np.testing.assert_allclose(pipe.depth, want_depth, atol=1e-6)
