"""Barycentric coordinates and interpolated (Gouraud) triangles, barycentric and scanline."""
import numpy as np
import pytest

from rasterjit.draw import barycentric, fill_triangle, fill_triangles

import reference as ref

METHODS = ["barycentric", "scanline"]


def random_triangles(rng, n, lo=-8.0, hi=40.0, grid=False):
    tris = rng.uniform(lo, hi, size=(n, 3, 2))
    if grid:  # vertices on the half-pixel grid: many centres exactly on edges
        tris = np.round(tris * 2) / 2
    return tris


def covered(img):
    return img.reshape(img.shape[0], img.shape[1], -1).any(axis=2)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("grid", [False, True])
def test_coverage_matches_reference_exactly(method, grid):
    rng = np.random.default_rng(10 + grid)
    for tri in random_triangles(rng, 40, grid=grid):
        img = np.zeros((32, 32), np.float32)
        n = fill_triangle(img, tri, 1.0, method=method)
        want = ref.triangle_coverage(tri, 32, 32)
        assert np.array_equal(img > 0, want), tri
        assert n == want.sum()


def test_tiny_grid_tie_rule():
    # right triangle (1,1) (7,1) (1,7): centres on the hypotenuse x + y = 8 (a right edge) are
    # out; a left/bottom edge through centres is in
    img = np.zeros((8, 8), np.uint8)
    fill_triangle(img, [(1, 1), (7, 1), (1, 7)], 1)
    want = np.array([[int(1 <= c and 1 <= r and c + r < 7) for c in range(8)] for r in range(8)])
    assert np.array_equal(img, want)
    # edges through centres: vertical left edge x = 1.5 and bottom edge y = 5.5 are in,
    # right edge x = 4.5 and top edge y = 2.5 are out
    img = np.zeros((8, 8), np.uint8)
    fill_triangles(img, [[(1.5, 2.5), (4.5, 2.5), (4.5, 5.5)], [(1.5, 2.5), (4.5, 5.5), (1.5, 5.5)]], 1)
    want = np.zeros((8, 8), np.uint8)
    want[3:6, 1:4] = 1
    assert np.array_equal(img, want)


@pytest.mark.parametrize("method", METHODS)
def test_shared_edges_cover_each_pixel_once(method):
    # a 10x10 grid of quads with jittered interior vertices, two triangles each, covers the
    # frame's interior: every pixel hit exactly once, no cracks, no double hits
    rng = np.random.default_rng(4)
    n, size = 10, 64
    xs = np.linspace(0, size, n + 1)
    gx, gy = np.meshgrid(xs, xs)
    jitter = rng.uniform(-2.5, 2.5, size=gx.shape + (2,))
    jitter[[0, -1], :, :] = 0
    jitter[:, [0, -1], :] = 0
    pts = np.stack([gx, gy], axis=-1) + jitter
    hits = np.zeros((size, size), np.int32)
    for i in range(n):
        for j in range(n):
            a, b, c, d = pts[i, j], pts[i, j + 1], pts[i + 1, j + 1], pts[i + 1, j]
            for tri in ([a, b, c], [a, c, d]):
                img = np.zeros((size, size), np.uint8)
                fill_triangle(img, tri, 1, method=method)
                hits += img
    assert hits.min() == 1 and hits.max() == 1


@pytest.mark.parametrize("method", METHODS)
def test_colors_match_linear_solve(method):
    rng = np.random.default_rng(5)
    for tri in random_triangles(rng, 25):
        cols = rng.uniform(0, 1, size=(3, 3))
        img = np.zeros((32, 32, 3), np.float32)
        fill_triangle(img, tri, cols, method=method)
        mask = ref.triangle_coverage(tri, 32, 32)
        want = ref.triangle_colors(tri, cols, 32, 32)
        assert np.allclose(img[mask], want[mask], atol=2e-6)
        assert not img[~mask].any()


def test_scanline_and_barycentric_agree_on_uint8_and_rgba():
    rng = np.random.default_rng(6)
    tris = random_triangles(rng, 60, -20, 100)
    cols = rng.uniform(0, 255, size=(60, 3, 4))
    a = np.zeros((80, 90, 4), np.uint8)
    b = np.zeros((80, 90, 4), np.uint8)
    na = fill_triangles(a, tris, cols, method="barycentric")
    nb = fill_triangles(b, tris, cols, method="scanline")
    assert na == nb > 0
    # same coverage; colours differ at most by one step where rounding falls differently
    assert np.abs(a.astype(int) - b.astype(int)).max() <= 1


def test_matches_matplotlib_linear_interpolator():
    tri_mod = pytest.importorskip("matplotlib.tri")
    tri = np.array([(3.25, 2.5), (45.75, 12.0), (14.0, 38.5)])
    vals = np.array([[0.0], [1.0], [0.25]])
    img = np.zeros((48, 48), np.float32)
    fill_triangle(img, tri, vals, method="scanline")
    t = tri_mod.Triangulation(tri[:, 0], tri[:, 1], [[0, 1, 2]])
    interp = tri_mod.LinearTriInterpolator(t, vals[:, 0])
    mask = ref.triangle_coverage(tri, 48, 48)
    rows, cols = np.nonzero(mask)
    want = interp(cols + 0.5, rows + 0.5)
    assert np.allclose(img[rows, cols], want, atol=1e-6)


def test_degenerate_and_offscreen_draw_nothing():
    img = np.zeros((16, 16), np.uint8)
    assert fill_triangle(img, [(1, 1), (5, 5), (9, 9)], 1) == 0
    assert fill_triangle(img, [(1, 1), (1, 1), (1, 1)], 1) == 0
    assert fill_triangle(img, [(-1e6, -1e6), (-1e6 + 5, -1e6), (-1e6, -1e6 + 5)], 1) == 0
    assert not img.any()
    # huge triangle covering the image: cost bounded by the image, fills it all
    assert fill_triangle(img, [(-1e6, -1e6), (1e6, -1e6), (0, 1e6)], 1) == 256


def test_winding_does_not_matter():
    img1 = np.zeros((20, 20), np.uint8)
    img2 = np.zeros((20, 20), np.uint8)
    fill_triangle(img1, [(2, 3), (17, 6), (8, 18)], 5)
    fill_triangle(img2, [(2, 3), (8, 18), (17, 6)], 5)
    assert np.array_equal(img1, img2) and img1.any()


def test_barycentric_closed_forms():
    a, b, c = (0.0, 0.0), (4.0, 0.0), (0.0, 4.0)
    got = barycentric([(0, 0), (4, 0), (0, 4), (1, 1), (4, 4)], a, b, c)
    want = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.5, 0.25, 0.25], [-1, 1, 1]]
    assert np.allclose(got, want)
    assert barycentric(np.array([1.0, 2.0]), a, b, c).shape == (1, 3)


def test_barycentric_against_linear_solve():
    rng = np.random.default_rng(7)
    for _ in range(50):
        a, b, c = rng.uniform(-10, 10, (3, 2))
        p = rng.uniform(-20, 20, (30, 2))
        got = barycentric(p, a, b, c)
        m = np.array([[a[0], b[0], c[0]], [a[1], b[1], c[1]], [1, 1, 1]])
        want = np.linalg.solve(m, np.vstack([p.T, np.ones(30)])).T
        assert np.allclose(got, want, atol=1e-9)
        assert np.allclose(got @ np.array([a, b, c]), p)


def test_barycentric_is_scale_free():
    # corners at 1e200 overflowed the area to inf and returned NaN
    for k in (1e200, 1e-200, 2.0 ** 1000, 1.0):
        got = barycentric([(k, k), (0.5 * k, 0.5 * k)], (0, 0), (2 * k, 0), (0, 2 * k))
        np.testing.assert_allclose(got, [(0, 0.5, 0.5), (0.5, 0.25, 0.25)], atol=1e-15)
    with pytest.raises(ValueError, match=r"p\[1\] .*overflow"):
        barycentric([(0, 0), (1e308, 1e308)], (0, 0), (1, 0), (0, 1))


def test_zero_triangles_draw_nothing():
    img = np.zeros((4, 4), np.uint8)
    assert fill_triangles(img, np.zeros((0, 3, 2)), 1) == 0
    assert fill_triangles(img, np.zeros((0, 3, 2)), [(1,), (2,), (3,)]) == 0
    assert not img.any()
    with pytest.raises(ValueError, match="colors"):
        fill_triangles(img, np.zeros((0, 3, 2)), 300)


@pytest.mark.parametrize("method", ["barycentric", "scanline"])
def test_out_of_range_vertex_colours_are_refused(method):
    # 1e19 and above came out black on uint8 (the kernel's float-to-int conversion);
    # 1e300 became inf in a float32 image
    tri = [(0, 0), (5, 0), (0, 5)]
    for value in (255.5, 300.0, -1.0, 1e19, 1e300):
        with pytest.raises(ValueError, match="colors must lie in 0..255"):
            fill_triangle(np.zeros((5, 5, 3), np.uint8), tri, np.full((3, 3), value), method)
        with pytest.raises(ValueError, match="colors must lie in 0..255"):
            fill_triangle(np.zeros((5, 5, 3), np.uint8), tri, value, method)
    for value in (1e39, -1e300, np.inf, np.nan):
        with pytest.raises(ValueError, match="colors must (fit float32|be finite)"):
            fill_triangle(np.zeros((5, 5), np.float32), tri, [(value,), (0,), (0,)], method)
    img = np.zeros((5, 5, 3), np.uint8)
    assert fill_triangle(img, tri, np.full((3, 3), 255.0), method) > 0 and img.max() == 255
    img = np.zeros((5, 5), np.float32)
    assert fill_triangle(img, tri, 3e38, method) > 0 and np.isfinite(img).all()


def test_bad_input():
    img = np.zeros((8, 8, 3), np.uint8)
    with pytest.raises(ValueError, match="triangles"):
        fill_triangle(img, [(0, 0), (1, 1)], 1)
    with pytest.raises(ValueError, match="triangles"):
        fill_triangle(img, [(0, 0), (1, np.nan), (3, 3)], 1)
    with pytest.raises(ValueError, match="2\\*\\*20"):
        fill_triangle(img, [(0, 0), (1, 1e9), (3, 3)], 1)
    with pytest.raises(ValueError, match="colors"):
        fill_triangle(img, [(0, 0), (5, 1), (3, 3)], [(1, 2), (3, 4), (5, 6)])
    with pytest.raises(ValueError, match="method"):
        fill_triangle(img, [(0, 0), (5, 1), (3, 3)], 1, method="gouraud")
    with pytest.raises(TypeError, match="triangles"):
        fill_triangle(img, "abc", 1)
    with pytest.raises(ValueError, match="nonzero area"):
        barycentric((0, 0), (0, 0), (1, 1), (2, 2))
    with pytest.raises(ValueError, match="p"):
        barycentric([(0, np.inf)], (0, 0), (1, 0), (0, 1))
    with pytest.raises(ValueError, match="a"):
        barycentric((0, 0), (0, 0, 0), (1, 0), (0, 1))
