"""Texture sampling (kernels/texture.py) and the Texture container (rasterjit/texture.py).

The kernels are checked against tests/reference.py (texel-by-texel definitions with Python
integers) for every filter and wrap pair, against scipy.ndimage.map_coordinates for bilinear
(through the coordinate change: array column = u·W − ½, array row = H − ½ − v·H, since the
image's row 0 is its top while v = 0 is its bottom; scipy's "grid-wrap", "nearest" and
"reflect" modes are GL's repeat, clamp-to-edge and mirrored repeat), and on exact tiny cases.
"""
import numba
import numpy as np
import pytest
from PIL import Image
from scipy import ndimage

import reference as ref
from rasterjit.kernels import texture as K
from rasterjit.texture import Texture, mipmap_chain

FILTERS = ("nearest", "bilinear", "trilinear")
WRAPS = ("repeat", "clamp", "mirror")
WRAP_PAIRS = [(a, b) for a in WRAPS for b in WRAPS]


def random_image(h, w, seed=0):
    return np.random.default_rng(seed).random((h, w, 4)).astype(np.float32)


def sample(tex, uv, lod=None):
    """sample_many on ``tex``'s packed arrays: (N, 4) float32."""
    uv = np.ascontiguousarray(uv, np.float64)
    lod = np.zeros(len(uv)) if lod is None else np.ascontiguousarray(lod, np.float64)
    out = np.full((len(uv), 4), -1.0, np.float32)
    assert K.sample_many(*tex.packed(), uv, lod, out) == len(uv)
    return out


def make_uvs(w, h, seed=1):
    """Random uvs far outside [0, 1], big ones, and uvs exactly on texel edges and centres."""
    rng = np.random.default_rng(seed)
    uv = [rng.uniform(-3, 4, (120, 2)),
          rng.choice([-1, 1], (20, 2)) * 10.0 ** rng.integers(3, 16, (20, 2)),
          rng.uniform(-2, 2, (20, 2)) + rng.integers(-10 ** 6, 10 ** 6, (20, 2))]
    ku = np.arange(-w, 2 * w + 1)
    kv = np.arange(-h, 2 * h + 1)
    for off in (0.0, 0.5):                              # texel edges, texel centres
        gu, gv = np.meshgrid((ku + off) / w, (kv + off) / h)
        uv.append(np.column_stack([gu.ravel(), gv.ravel()]))
    return np.vstack(uv)


def make_lods(levels, n, seed=2):
    rng = np.random.default_rng(seed)
    lod = rng.uniform(-1.0, levels + 1.0, n)
    lod[::5] = rng.integers(-1, levels + 1, lod[::5].shape)     # integer λ too
    return lod


# --- against the reference ----------------------------------------------------------------
@pytest.mark.parametrize("shape", [(4, 8), (3, 5)])
@pytest.mark.parametrize("filter", FILTERS)
def test_every_filter_and_wrap_pair_matches_reference(filter, shape):
    img = random_image(*shape)
    uv = make_uvs(shape[1], shape[0])
    levels = ref.texture_mipmaps(img)
    for wrap in WRAP_PAIRS:
        tex = Texture(img, filter=filter, wrap=wrap)
        lod = make_lods(tex.levels, len(uv))
        got = sample(tex, uv, lod)
        want = ref.texture_sample(levels, filter, *wrap, uv, lod)
        np.testing.assert_allclose(got, want, rtol=0, atol=2e-6, err_msg=f"{filter} {wrap}")


@pytest.mark.parametrize("wrap, mode", [("repeat", "grid-wrap"), ("clamp", "nearest"),
                                        ("mirror", "reflect")])
def test_bilinear_matches_scipy_map_coordinates(wrap, mode):
    h, w = 6, 9
    img = random_image(h, w, seed=3)
    uv = np.random.default_rng(4).uniform(-2.5, 3.5, (500, 2))
    got = sample(Texture(img, "bilinear", wrap), uv)
    rows, cols = h - 0.5 - uv[:, 1] * h, uv[:, 0] * w - 0.5
    for c in range(4):
        want = ndimage.map_coordinates(img[:, :, c].astype(np.float64), [rows, cols],
                                       order=1, mode=mode)
        np.testing.assert_allclose(got[:, c], want, atol=1e-5)


# --- exact tiny cases ----------------------------------------------------------------------
TL, TR, BL, BR = (1.0, 0, 0, 1), (0, 1.0, 0, 1), (0, 0, 1.0, 1), (1.0, 1.0, 1.0, 0.5)
SQUARE = np.array([[TL, TR], [BL, BR]], np.float32)      # image row 0 is the top


def test_nearest_2x2_texel_centres_and_v_up():
    tex = Texture(SQUARE, "nearest")
    got = sample(tex, [(0.25, 0.75), (0.75, 0.75), (0.25, 0.25), (0.75, 0.25),
                       (0.1, 0.0), (0.9, 0.49)])
    np.testing.assert_array_equal(got, [TL, TR, BL, BR, BL, BR])


def test_bilinear_2x2_centres_mean_and_edges_per_wrap():
    mean = SQUARE.reshape(4, 4).mean(axis=0)
    for wrap in WRAPS:
        tex = Texture(SQUARE, "bilinear", wrap)
        got = sample(tex, [(0.25, 0.75), (0.75, 0.25), (0.5, 0.5)])
        np.testing.assert_array_equal(got[:2], [TL, BR])
        np.testing.assert_allclose(got[2], mean, atol=1e-7)
    # the bottom-left corner (0, 0): taps at texel indices -1 and 0 in both directions
    corner = {w: sample(Texture(SQUARE, "bilinear", w), [(0.0, 0.0)])[0] for w in WRAPS}
    np.testing.assert_array_equal(corner["clamp"], BL)        # -1 -> 0
    np.testing.assert_array_equal(corner["mirror"], BL)       # -1 -> 0 (edge repeats)
    np.testing.assert_allclose(corner["repeat"], mean, atol=1e-7)   # -1 -> 1: all four


def test_bilinear_1d_ramp_weights():
    ramp = np.array([[0.0, 1.0, 2.0, 3.0]], np.float32)          # 1 x 4 grey
    tex = Texture(ramp, "bilinear", "clamp")
    u = np.array([0.125, 0.25, 0.375 + 0.0625, 0.875, 1.0, -5.0])
    got = sample(tex, np.column_stack([u, np.full(len(u), 0.3)]))[:, 0]
    np.testing.assert_allclose(got, [0.0, 0.5, 1.25, 3.0, 3.0, 0.0], atol=1e-7)


def test_nearest_texel_edges_and_wrap_sequences():
    row = np.arange(4, dtype=np.float32)[None, :]                    # texel i has value i
    centres = (np.arange(-8, 12) + 0.5) / 4
    edges = np.arange(-8, 12) / 4                                    # exact: u·W is k
    want = {"repeat": [0, 1, 2, 3] * 5,
            "clamp": [0] * 8 + [0, 1, 2, 3] + [3] * 8,
            "mirror": [0, 1, 2, 3, 3, 2, 1, 0] * 2 + [0, 1, 2, 3]}
    for wrap in WRAPS:
        tex = Texture(row, "nearest", wrap)
        for u in (centres, edges):
            got = sample(tex, np.column_stack([u, np.full(len(u), 0.5)]))[:, 0]
            np.testing.assert_array_equal(got, want[wrap], err_msg=wrap)


def test_wrap_u_and_v_are_independent():
    img = random_image(4, 4, seed=5)
    tex = Texture(img, "nearest", ("clamp", "repeat"))
    got = sample(tex, [(1.3, 1.1), (-0.2, -0.9)])
    # u clamps to the last / first column; v = 1.1 repeats to 0.1 (bottom row), -0.9 to 0.1
    np.testing.assert_array_equal(got, [img[3, 3], img[3, 0]])


# --- hostile values --------------------------------------------------------------------------
def test_nonfinite_uv_gives_zeros_and_huge_uv_stays_in_range():
    img = random_image(3, 5, seed=6)
    texels = set(map(tuple, img.reshape(-1, 4)))
    uv = np.array([(np.nan, 0.5), (0.5, np.nan), (np.inf, 0.2), (0.2, -np.inf)])
    huge = np.array([(1e308, -1e308), (-1.7e308, 3e300), (1e30, 5e-324), (2.0 ** 62, -2.0 ** 70)])
    for filter in FILTERS:
        for wrap in WRAPS:
            tex = Texture(img, filter, wrap)
            np.testing.assert_array_equal(sample(tex, uv, np.full(4, 1.5)), 0.0)
            got = sample(tex, huge, np.array([0.5, 9.0, -3.0, np.nan]))
            assert np.all(np.isfinite(got)) and np.all(got >= 0) and np.all(got <= 1)
            if filter == "nearest":
                assert all(tuple(t) in texels for t in got)


def test_sample_many_refuses_mismatched_arrays():
    flat, table, f, wu, wv = Texture(random_image(2, 2), "bilinear").packed()
    uv, lod = np.full((3, 2), 0.5), np.zeros(3)
    out = np.zeros((3, 3), np.float32)
    assert K.sample_many(flat, table, f, wu, wv, uv, lod, out) == 0       # 3 channels
    out = np.zeros((2, 4), np.float32)
    assert K.sample_many(flat, table, f, wu, wv, uv, lod, out) == 2       # shortest wins
    bad = table.copy()
    bad[0, 2] = 3                                                         # level too tall
    bad.setflags(write=False)
    assert K.sample_many(flat, bad, f, wu, wv, uv, lod, out) == 0


# --- mipmaps ------------------------------------------------------------------------------------
def test_mipmap_sizes_table_and_layout():
    tex = Texture(random_image(8, 16), "trilinear")
    sizes = [(16, 8), (8, 4), (4, 2), (2, 1), (1, 1)]
    flat, table, *_ = tex.packed()
    assert tex.levels == 5 and table.dtype == np.int64 and table.shape == (5, 4)
    assert [tuple(r) for r in table[:, 1:3]] == sizes
    np.testing.assert_array_equal(table[:, 3], 4 * table[:, 1])
    np.testing.assert_array_equal(table[1:, 0], np.cumsum(4 * table[:-1, 1] * table[:-1, 2]))
    assert table[0, 0] == 0 and flat.size == table[-1, 0] + 4
    assert flat.dtype == np.float32 and flat.flags.c_contiguous and not flat.flags.writeable
    for i, (w, h) in enumerate(sizes):
        lev = tex.level(i)
        assert lev.shape == (h, w, 4)
        np.testing.assert_array_equal(flat[table[i, 0]:table[i, 0] + lev.size], lev.ravel())
    assert np.shares_memory(tex.texels, flat) and tex.texels.shape == (8, 16, 4)
    assert Texture(random_image(8, 16), "bilinear").levels == 1


def test_mipmap_box_filter_counts_blocks_from_the_bottom_left():
    img = random_image(4, 4, seed=7).astype(np.float64)
    level1 = mipmap_chain(img.astype(np.float32))[1]
    np.testing.assert_allclose(level1[1, 0], img[2:4, 0:2].mean(axis=(0, 1)), atol=1e-7)
    np.testing.assert_allclose(level1[0, 1], img[0:2, 2:4].mean(axis=(0, 1)), atol=1e-7)
    odd = random_image(3, 5, seed=8).astype(np.float64)             # 5 wide, 3 tall
    chain = mipmap_chain(odd.astype(np.float32))
    assert [lv.shape[:2] for lv in chain] == [(3, 5), (1, 2), (1, 1)]
    # the bottom two rows (image rows 1, 2) make level 1; the last column is left out
    np.testing.assert_allclose(chain[1][0, 0], odd[1:3, 0:2].mean(axis=(0, 1)), atol=1e-7)
    np.testing.assert_allclose(chain[1][0, 1], odd[1:3, 2:4].mean(axis=(0, 1)), atol=1e-7)
    np.testing.assert_allclose(chain[2][0, 0], chain[1][0].mean(axis=0), atol=1e-7)


@pytest.mark.parametrize("shape", [(7, 5), (1, 9), (6, 1), (16, 16)])
def test_mipmaps_match_reference_and_keep_constants(shape):
    img = random_image(*shape, seed=9)
    chain = Texture(img, "trilinear")
    want = ref.texture_mipmaps(img)
    assert chain.levels == len(want) == int(np.log2(max(shape))) + 1
    for i, lv in enumerate(want):
        np.testing.assert_allclose(chain.level(i), lv, atol=1e-6)
    const = Texture(np.full(shape + (3,), 0.3, np.float32), "trilinear")
    for i in range(const.levels):
        lv = const.level(i)
        np.testing.assert_array_equal(lv, np.broadcast_to(np.float32([.3, .3, .3, 1]), lv.shape))


# --- trilinear ---------------------------------------------------------------------------------
def test_trilinear_integer_lod_is_bilinear_on_that_level_and_blends_between():
    img = random_image(16, 32, seed=10)
    tri = Texture(img, "trilinear", "mirror")
    uv = np.random.default_rng(11).uniform(-1.5, 2.5, (300, 2))
    per_level = [sample(Texture(np.array(tri.level(i)), "bilinear", "mirror"), uv)
                 for i in range(tri.levels)]
    for d in range(tri.levels):
        np.testing.assert_array_equal(sample(tri, uv, np.full(len(uv), float(d))), per_level[d])
    for lam in (0.25, 1.5, 3.75):
        d, f = int(lam), lam - int(lam)
        want = (1 - f) * per_level[d].astype(np.float64) + f * per_level[d + 1]
        np.testing.assert_allclose(sample(tri, uv, np.full(len(uv), lam)), want, atol=1e-6)
    for lam, level in ((-2.0, 0), (0.0, 0), (np.nan, 0), (tri.levels - 1.0, -1),
                       (40.0, -1), (np.inf, -1), (-np.inf, 0)):
        np.testing.assert_array_equal(sample(tri, uv, np.full(len(uv), lam)), per_level[level])


def test_lod_from_derivatives_closed_forms():
    lod = K.lod_from_derivatives
    assert lod(1 / 64, 0.0, 0.0, 1 / 32, 64.0, 32.0) == 0.0         # one texel per pixel
    assert lod(4 / 64, 0.0, 0.0, 4 / 32, 64.0, 32.0) == 2.0
    assert lod(3 / 64, 4 / 32, 0.0, 0.0, 64.0, 32.0) == pytest.approx(np.log2(5.0))
    assert lod(0.0, 0.0, -8 / 64, 0.0, 64.0, 32.0) == 3.0           # the larger axis wins
    assert lod(1 / 128, 1 / 64, 0.0, 0.0, 64.0, 32.0) == pytest.approx(np.log2(np.hypot(.5, .5)))
    assert lod(0.0, 0.0, 0.0, 0.0, 64.0, 32.0) == -np.inf


# --- Texture from arrays and files ------------------------------------------------------------
@pytest.mark.parametrize("dtype, scale", [(np.uint8, 255), (np.uint16, 65535),
                                          (np.float32, 1), (np.float64, 1)])
@pytest.mark.parametrize("channels", [0, 1, 2, 3, 4])                  # 0: (H, W)
def test_texture_from_array_dtypes_and_channels(dtype, scale, channels):
    rng = np.random.default_rng(12)
    shape = (3, 5) if channels == 0 else (3, 5, channels)
    raw = rng.integers(0, scale + 1, shape) if scale > 1 else rng.uniform(-0.5, 2.0, shape)
    arr = raw.astype(dtype)
    tex = Texture(arr)
    values = arr.astype(np.float64).reshape(3, 5, -1) / scale
    c = max(channels, 1)
    want = np.ones((3, 5, 4))
    want[:, :, :3] = values[:, :, :3] if c >= 3 else values[:, :, :1]
    if c in (2, 4):
        want[:, :, 3] = values[:, :, c - 1]
    assert tex.channels == c and tex.texels.dtype == np.float32
    assert tex.texels.shape == (3, 5, 4) and tex.texels.flags.c_contiguous
    np.testing.assert_allclose(tex.texels, want, rtol=1e-6)
    assert (tex.width, tex.height) == (5, 3)


def test_texture_accepts_non_contiguous_arrays_and_does_not_keep_them():
    arr = random_image(6, 8)[::2, ::-1, :3]
    tex = Texture(arr)
    np.testing.assert_array_equal(tex.texels[:, :, :3], arr)
    arr[...] = 0
    assert tex.texels[:, :, :3].max() > 0
    assert not tex.texels.flags.writeable


def write_png(path, arr):
    Image.fromarray(arr).save(path)
    return path


def test_texture_from_png_files(tmp_path):
    rng = np.random.default_rng(13)
    rgba = rng.integers(0, 256, (4, 6, 4)).astype(np.uint8)
    cases = {"L": rgba[:, :, 0], "LA": rgba[:, :, :2], "RGB": rgba[:, :, :3], "RGBA": rgba}
    for mode, arr in cases.items():
        path = write_png(tmp_path / f"{mode}.png", arr)
        tex = Texture(path)
        assert Image.open(path).mode == mode
        np.testing.assert_array_equal(tex.texels, Texture(arr).texels)
        assert tex.channels == (arr.shape[2] if arr.ndim == 3 else 1)
    grey16 = (rng.integers(0, 65536, (4, 6))).astype(np.uint16)
    tex = Texture(str(write_png(tmp_path / "g16.png", grey16)))
    assert tex.channels == 1
    np.testing.assert_allclose(tex.texels[:, :, 0], grey16 / 65535.0, rtol=1e-6)
    pal = Image.new("P", (6, 4))
    pal.putdata((rgba[:, :, 0] % 4).ravel().tolist())
    pal.putpalette([255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255])
    pal.save(tmp_path / "p.png", transparency=3)
    assert Image.open(tmp_path / "p.png").mode == "P"
    tex = Texture(tmp_path / "p.png")
    colors = np.array([(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1), (1, 1, 1, 0)], np.float32)
    assert tex.channels == 4
    np.testing.assert_array_equal(tex.texels, colors[rgba[:, :, 0] % 4])
    # v = 0 is the bottom row of the file as it is seen
    tex = Texture(tmp_path / "RGB.png", "nearest")
    np.testing.assert_array_equal(sample(tex, [(0.01, 0.01)])[0, :3], tex.texels[3, 0, :3])
    np.testing.assert_allclose(tex.texels[3, 0, :3], rgba[3, 0, :3] / 255.0, rtol=1e-7)


BAD_ARRAYS = [
    (np.zeros((0, 4), np.float32), ValueError, "empty"),
    (np.zeros((4, 0, 3), np.uint8), ValueError, "empty"),
    (np.array([[0.0, np.nan]]), ValueError, "finite"),
    (np.array([[0.0, np.inf]], np.float32), ValueError, "finite"),
    (np.array([[1e39]]), ValueError, "finite"),                     # beyond float32
    (np.zeros((2, 2), np.int32), TypeError, "dtype"),
    (np.zeros((2, 2), bool), TypeError, "dtype"),
    (np.zeros((2, 2), np.float16), TypeError, "dtype"),
    (np.zeros((2, 2), np.complex64), TypeError, "dtype"),
    (np.zeros((2, 2, 5), np.uint8), ValueError, "channels"),
    (np.zeros((2, 2, 0), np.uint8), ValueError, "channels"),
    (np.zeros(4, np.uint8), ValueError, "shape"),
    (np.zeros((2, 2, 2, 2), np.uint8), ValueError, "shape"),
    ([[0.0, 1.0]], TypeError, "numpy array"),
    (None, TypeError, "numpy array"),
]


@pytest.mark.parametrize("image, error, words", BAD_ARRAYS)
def test_bad_images_are_refused(image, error, words):
    with pytest.raises(error, match=f"image.*{words}|{words}.*image"):
        Texture(image)


def test_bad_files_filters_and_wraps_are_refused(tmp_path):
    with pytest.raises(FileNotFoundError, match="image: no such file"):
        Texture(tmp_path / "missing.png")
    (tmp_path / "notes.png").write_text("not an image")
    with pytest.raises(ValueError, match="could not be read as an image"):
        Texture(str(tmp_path / "notes.png"))
    img = random_image(2, 2)
    for bad in ("linear", "Nearest", None, 1):
        with pytest.raises(ValueError, match="filter must be one of 'nearest'"):
            Texture(img, filter=bad)
    for bad in ("clamp_to_edge", None, ("repeat",), ("repeat", "clamp", "mirror")):
        with pytest.raises(ValueError, match="wrap must be one of"):
            Texture(img, wrap=bad)
    with pytest.raises(ValueError, match=r"wrap_v \(wrap\[1\]\) must be one of"):
        Texture(img, wrap=("repeat", "wrap"))


def test_texture_sample_method():
    img = random_image(4, 8, seed=14)
    tex = Texture(img, "trilinear", ("mirror", "clamp"))
    uv = np.random.default_rng(15).uniform(-1, 2, (50, 2))
    np.testing.assert_array_equal(tex.sample(uv, lod=1.25), sample(tex, uv, np.full(50, 1.25)))
    lods = np.linspace(-1, 4, 50)
    np.testing.assert_array_equal(tex.sample(uv, lods), sample(tex, uv, lods))
    assert tex.sample(np.zeros((0, 2))).shape == (0, 4)
    with pytest.raises(ValueError, match="uv must be finite"):
        tex.sample([(0.5, np.nan)])
    with pytest.raises(ValueError, match="lod must be a number or 2 values"):
        tex.sample([(0.5, 0.5), (0.1, 0.1)], lod=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="lod must not be NaN"):
        tex.sample([(0.5, 0.5)], lod=np.nan)
    assert "levels=4" in repr(tex)


# --- sample_span, the shading loops' sampler ----------------------------------------------
@numba.njit(cache=False)
def _sample_span(texels, table, tex, planes, c0, n, sx, yn, width, height, out):
    taps = np.zeros((4, K.SPAN), np.int64)
    tap_w = np.zeros((4, K.SPAN))
    K.sample_span(texels, table, tex, planes, c0, n, sx, yn, width, height, taps, tap_w, out)


@pytest.mark.parametrize("filter", FILTERS)
@pytest.mark.parametrize("wrap", ["repeat", "clamp", "mirror"])
def test_sample_span_is_sample_at_pixel_by_pixel(filter, wrap):
    """sample_span's fast path (in-range spans; texels kept when neighbouring samples share
    their 2x2 block or slide one column) and its general path give exactly sample_at's value
    at every pixel (sample_each: one sample_at a pixel): magnified (0.1 to 1 texel a pixel:
    repeats and slides), minified (jumps of several texels), perspective (S varies along
    the span) and spans crossing the edges."""
    tex = Texture(random_image(48, 64, seed=21), filter, wrap)
    texels, table, *codes = tex.packed()
    codes = np.array([1, 0, *codes], np.int64)
    width, height = 640, 480
    sx = 2.0 / width
    rng = np.random.default_rng(22)
    fast = 0
    for case in range(300):
        texels_per_px = 10.0 ** rng.uniform(-1, 0.7)           # 0.1 .. 5 texels a pixel
        s = np.array([rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 1.0])
        if case % 3 == 0:
            s[:2] = 0.0                                          # affine: S constant
        du = texels_per_px / (64 * sx) * rng.choice([-1, 1]) * (case % 5 != 0)  # or constant
        dv = rng.uniform(-0.2, 0.2) * du
        planes = np.array([[du, rng.uniform(-0.3, 0.3), rng.uniform(0.1, 0.9)],
                           [dv, rng.uniform(-0.3, 0.3), rng.uniform(0.1, 0.9)], s])
        n = int(rng.integers(1, K.SPAN + 1))
        c0 = int(rng.integers(0, width - n + 1))
        yn = rng.uniform(-1, 1)
        span, each = np.full((4, K.SPAN), -1.0), np.full((4, K.SPAN), -2.0)
        _sample_span(texels, table, codes, planes, c0, n, sx, yn, width, height, span)
        K.sample_each(texels, table, codes, planes, c0, n, sx, yn, width, height, each)
        np.testing.assert_array_equal(span[:, :n], each[:, :n])
        fast += filter != "trilinear" and K.span_inside(table, planes, (c0 + 0.5) * sx - 1.0,
                                                        (c0 + n - 0.5) * sx - 1.0, yn,
                                                        filter == "nearest")
    assert filter == "trilinear" or fast > 60, fast            # both paths were taken


def test_texture_attributes_are_read_only():
    # the texels, mipmaps and kernel codes are built for them once: changing one afterwards
    # (a bilinear texture told it is trilinear has no mipmaps) must not reach the kernels
    tex = Texture(np.zeros((4, 8, 3), np.uint8), filter="bilinear")
    for name, value in (("filter", "trilinear"), ("wrap", ("clamp", "clamp")), ("srgb", True),
                        ("width", 16), ("height", 2), ("channels", 4),
                        ("texels", np.zeros((4, 8, 4), np.float32))):
        with pytest.raises(AttributeError):
            setattr(tex, name, value)
    assert (tex.filter, tex.wrap, tex.width, tex.height, tex.levels) == (
        "bilinear", ("repeat", "repeat"), 8, 4, 1)
    assert not tex.texels.flags.writeable
