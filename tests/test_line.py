"""Integer midpoint lines: pixel sets, tie rule, clipping, batches, bad input."""
import numpy as np
import pytest
from PIL import Image, ImageDraw

import rasterjit as rj
from rasterjit.draw import line, lines

import reference as ref

OCTANTS = [(7, 3), (3, 7), (-3, 7), (-7, 3), (-7, -3), (-3, -7), (3, -7), (7, -3)]


def as_set(pixels):
    return {tuple(p) for p in np.asarray(pixels).tolist()}


@pytest.mark.parametrize("dx,dy", OCTANTS + [(5, 5), (-5, 5), (6, 0), (0, -6), (0, 0)])
def test_every_octant_matches_reference_and_counts(dx, dy):
    pts = line(2, 3, 2 + dx, 3 + dy)
    assert pts.dtype == np.int32 and pts.shape == (max(abs(dx), abs(dy)) + 1, 2)
    assert tuple(pts[0]) == (2, 3) and tuple(pts[-1]) == (2 + dx, 3 + dy)
    assert as_set(pts) == set(ref.line_pixels(2, 3, 2 + dx, 3 + dy))
    steps = np.abs(np.diff(pts, axis=0))
    assert steps.max(initial=0) <= 1  # 8-connected, one pixel per major step


def test_exact_small_grid_with_ties():
    # slope 1/2: the line passes exactly midway at odd x; ties go to the smaller y
    assert line(0, 0, 4, 2).tolist() == [[0, 0], [1, 0], [2, 1], [3, 1], [4, 2]]
    assert line(0, 0, 4, -2).tolist() == [[0, 0], [1, -1], [2, -1], [3, -2], [4, -2]]
    # y-major tie: smaller x
    assert line(0, 0, 2, 4).tolist() == [[0, 0], [0, 1], [1, 2], [1, 3], [2, 4]]


def test_random_segments_match_reference_both_directions():
    rng = np.random.default_rng(1)
    for _ in range(400):
        x0, y0, x1, y1 = (int(c) for c in rng.integers(-40, 40, 4))
        fwd = line(x0, y0, x1, y1)
        back = line(x1, y1, x0, y0)
        assert as_set(fwd) == set(ref.line_pixels(x0, y0, x1, y1))
        assert np.array_equal(fwd, back[::-1])


def test_large_coordinates_exact():
    # long, shallow, tie-prone segments near the coordinate limit: spot-check against the
    # closed form on the first and last pixels and on a clipped window
    big = 2 ** 30
    img = np.zeros((64, 64), np.uint8)
    seg = [(-big, -big + 7, big, big - 3)]
    written = lines(img, seg, 1)
    expect = np.zeros_like(img)
    from fractions import Fraction
    import math
    (x0, y0, x1, y1), = seg
    n = 0
    for x in range(64):
        y = math.ceil(y0 + Fraction(y1 - y0, x1 - x0) * (x - x0) - Fraction(1, 2))
        if 0 <= y < 64:
            expect[y, x] = 1
            n += 1
    assert written == n and np.array_equal(img, expect) and n > 0


@pytest.mark.parametrize("dtype,channels", [(np.uint8, 1), (np.uint8, 3), (np.float32, 4)])
def test_lines_batch_clipped_matches_reference(dtype, channels):
    rng = np.random.default_rng(2)
    h, w = 37, 53
    segs = rng.integers(-30, 90, size=(300, 4))
    colors = rng.integers(0, 256, size=(300, channels)).astype(np.float64)
    img = np.zeros((h, w, channels), dtype)
    got = lines(img, segs, colors)
    expect = np.zeros_like(img)
    want = ref.draw_lines(expect, segs, colors.astype(dtype))
    assert got == want and np.array_equal(img, expect)


def test_far_outside_segments_write_nothing():
    img = np.zeros((20, 30), np.float32)
    big = 2 ** 30
    segs = [(-big, -big, -big + 5, big), (big, big, big - 1, -big),
            (-big, 40, big, 45), (-big, -1, big, -1), (30, -big, 30, big)]
    assert lines(img, segs, 1.0) == 0
    assert not img.any()


def test_segment_crossing_image_counts_only_inside_pixels():
    img = np.zeros((10, 10), np.uint8)
    assert lines(img, [(-100, 5, 100, 5)], 7) == 10
    assert (img[5] == 7).all() and img.sum() == 70


def test_non_contiguous_and_2d_images_are_handled():
    base = np.zeros((10, 20, 3), np.uint8)
    view = base[:, ::2]              # non-contiguous (10, 10, 3)
    lines(view, [(0, 0, 9, 9)], (1, 2, 3))
    assert [tuple(view[i, i]) for i in range(10)] == [(1, 2, 3)] * 10
    assert base[:, 1::2].sum() == 0  # nothing written between the strided columns
    gray = np.zeros((5, 5), np.float32)
    assert lines(gray, (0, 4, 4, 0), 0.5) == 5 and gray[4, 0] == 0.5


def test_agrees_with_pillow_and_skimage_where_there_are_no_ties():
    # An odd major delta makes a midpoint tie impossible (2·i·dy is even, dx is odd), so
    # any correct midpoint/Bresenham line gives the same pixels; with ties the libraries
    # choose differently (Pillow and scikit-image do not promise a tie rule).
    from skimage.draw import line as sk_line
    rng = np.random.default_rng(3)
    checked = 0
    for _ in range(300):
        x0, y0, x1, y1 = (int(c) for c in rng.integers(0, 60, 4))
        if max(abs(x1 - x0), abs(y1 - y0)) % 2 == 0:
            continue
        ours = as_set(line(x0, y0, x1, y1))
        rr, cc = sk_line(y0, x0, y1, x1)
        assert ours == set(zip(cc.tolist(), rr.tolist()))
        canvas = Image.new("L", (60, 60))
        ImageDraw.Draw(canvas).line([(x0, y0), (x1, y1)], fill=255)
        ys, xs = np.nonzero(np.asarray(canvas))
        assert ours == set(zip(xs.tolist(), ys.tolist()))
        checked += 1
    assert checked > 100


@pytest.mark.parametrize("segments,exc,word", [
    ([(0, 0, 1)], ValueError, "segments"),
    ([(0, 0, 1.5, 2)], ValueError, "segments"),
    ([(0, 0, np.nan, 2)], ValueError, "segments"),
    ([(0, 0, 2 ** 31, 2)], ValueError, "segments"),
    ([("a", 0, 1, 2)], TypeError, "segments"),
])
def test_bad_segments(segments, exc, word):
    with pytest.raises(exc, match=word):
        lines(np.zeros((4, 4), np.uint8), segments, 1)


def test_bad_image_and_color():
    with pytest.raises(TypeError, match="image"):
        lines(np.zeros((4, 4), np.int16), [(0, 0, 1, 1)], 1)
    with pytest.raises(TypeError, match="image"):
        lines([[0, 0]], [(0, 0, 1, 1)], 1)
    ro = np.zeros((4, 4), np.uint8)
    ro.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        lines(ro, [(0, 0, 1, 1)], 1)
    with pytest.raises(ValueError, match="color"):
        lines(np.zeros((4, 4, 3), np.uint8), [(0, 0, 1, 1)], (1, 2))
    with pytest.raises(ValueError, match="color"):
        lines(np.zeros((4, 4), np.uint8), [(0, 0, 1, 1)], 300)
    with pytest.raises(ValueError, match="color"):
        lines(np.zeros((4, 4), np.float32), [(0, 0, 1, 1)], np.inf)
    # finite in float64 but inf once cast to the float32 image: refused, fast path or not
    for color in (1e300, -1e39, [1e300], np.array([1e300])):
        with pytest.raises(ValueError, match="color must fit float32"):
            lines(np.zeros((4, 4), np.float32), [(0, 0, 1, 1)], color)
    img = np.zeros((4, 4), np.float32)
    assert lines(img, [(0, 0, 3, 0)], 3e38) == 4 and np.isfinite(img).all()


def test_bad_line_arguments():
    with pytest.raises(TypeError, match="x0"):
        line(0.5, 0, 1, 1)
    with pytest.raises(ValueError, match="y1"):
        line(0, 0, 1, 2 ** 31)
    with pytest.raises(ValueError, match="pixels"):
        line(0, 0, 2 ** 30, 0)
