"""Draws set up, binned and rasterized in batches of faces (``pipeline._BATCH_FACES``) give
the images, depth, fragment counts and screen-triangle counts of one batch, bit for bit."""
import numpy as np
import pytest

import rasterjit as rj
from rasterjit import pipeline
from rasterjit.kernels.raster import WORD_MODES

DEPTH_FUNCS = ("never", "less", "equal", "lequal", "greater", "notequal", "gequal", "always")


def scene_pipe(w=160, h=120):
    pipe = rj.Pipeline(w, h, background=(0.1, 0.2, 0.3, 1.0))
    pipe.view = rj.look_at((0, 0.3, 2.2), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(50, w / h, 0.5, 10)
    pipe.lights = [rj.AmbientLight((0.1, 0.1, 0.1)),
                   rj.DirectionalLight((-1, -1, -1), (1, 1, 1))]
    return pipe


def shuffled_sphere(n=3000, seed=1):
    """A sphere with its faces in random order (batches then cover the whole image, and
    faces of one batch overlap those of others)."""
    mesh = rj.shapes.sphere_with_triangles(n)
    order = np.random.default_rng(seed).permutation(mesh.n_faces)
    return rj.Mesh(mesh.vertices, mesh.faces[order], mesh.normals, mesh.uvs)


def random_triangles(seed, n=400):
    """Random triangles in front of and crossing the near plane (many are clipped), with
    repeated depths so ties happen."""
    rng = np.random.default_rng(seed)
    tris = rng.uniform([-2, -2, -4], [2, 2, 2.2], size=(n, 3, 3))
    tris[::3, :, 2] = np.round(tris[::3, :, 2])                 # coplanar in z: depth ties
    tris[1::7] = tris[::7][:len(tris[1::7])]                   # exact duplicates later on
    colors = rng.uniform(0, 1, (3 * n, 4))
    return rj.Mesh(tris.reshape(-1, 3), np.arange(3 * n).reshape(n, 3), colors=colors)


def draw_both(monkeypatch, meshes, batch, setup=None, **draw):
    """Draw ``meshes`` (one after the other, into one pipeline) unbatched and in batches of
    ``batch`` faces; returns both (colour, depth, stats list)."""
    out = []
    for size in (1 << 40, batch):
        monkeypatch.setattr(pipeline, "_BATCH_FACES", size)
        monkeypatch.setattr(pipeline, "_ONE_BATCH_MAX", 0)
        pipe = scene_pipe()
        if setup:
            setup(pipe)
        stats = []
        for mesh, kw in meshes:
            pipe.draw(mesh, **{**draw, **kw})
            stats.append({k: pipe.stats[k] for k in ("triangles", "fragments")})
        out.append((pipe.color.copy(), pipe.depth.copy(), stats))
    return out


def assert_same(a, b):
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert a[2] == b[2]


@pytest.mark.parametrize("batch", [1, 7, 250])
def test_phong_sphere_batches_identical(monkeypatch, batch):
    a, b = draw_both(monkeypatch, [(shuffled_sphere(), {})], batch, shading="phong")
    assert (a[1] < 1).mean() > 0.2          # the sphere covers a good part of the frame
    assert_same(a, b)


@pytest.mark.parametrize("func", DEPTH_FUNCS)
def test_depth_functions_batches_identical(monkeypatch, func):
    """Two draws: the second with ``func`` over the first's depth (ties, clipped faces)."""
    first = random_triangles(3)
    meshes = (first, rj.Mesh.merge([random_triangles(4, 300), first.submesh(np.arange(100))]))
    a_b = []
    for size in (1 << 40, 13):
        monkeypatch.setattr(pipeline, "_BATCH_FACES", size)
        monkeypatch.setattr(pipeline, "_ONE_BATCH_MAX", 0)
        pipe = scene_pipe()
        stats = []
        pipe.draw(meshes[0], shading="unlit")
        stats.append(pipe.stats["fragments"])
        pipe.depth_func = func
        pipe.draw(meshes[1], shading="gouraud")
        stats.append(pipe.stats["fragments"])
        stats.append(pipe.stats["triangles"])
        a_b.append((pipe.color.copy(), pipe.depth.copy(), stats))
    assert a_b[0][2][1] > 0 or func == "never"
    assert_same(*a_b)


@pytest.mark.parametrize("batch", [9, 250])
@pytest.mark.parametrize("depth_write", [True, False])
@pytest.mark.parametrize("cull", ["none", "back"])
def test_clipped_triangles_and_depth_write_batches_identical(monkeypatch, depth_write, cull,
                                                             batch):
    """Batches of 250 faces clip into more pieces than their records have room for (the
    records grow within a batch); batches of 9 do not."""
    def setup(pipe):
        pipe.cull = cull
    a, b = draw_both(monkeypatch, [(random_triangles(5), {}), (random_triangles(6), {})],
                     batch, setup=setup, shading="unlit", depth_write=depth_write)
    assert a[2][0]["triangles"] > 400 if cull == "none" else True   # clipping made pieces
    assert_same(a, b)


@pytest.mark.parametrize("blend, alpha_test", [("over", None), ("add", None), (None, 0.5)])
def test_forward_path_batches_identical(monkeypatch, blend, alpha_test):
    mat = rj.Material(diffuse=(0.8, 0.5, 0.2, 0.6))
    meshes = [(shuffled_sphere(2000, 2), {}), (random_triangles(7), {"shading": "unlit"})]
    a, b = draw_both(monkeypatch, meshes, 11, material=mat, blend=blend,
                     alpha_test=alpha_test)
    assert_same(a, b)


def test_textured_and_flat_batches_identical(monkeypatch):
    tex = rj.Texture(np.random.default_rng(0).uniform(0, 1, (16, 16, 4)).astype(np.float32))
    meshes = [(shuffled_sphere(2500, 3), {"material": rj.Material(texture=tex)}),
              (shuffled_sphere(1500, 4), {"shading": "flat",
                                          "model": rj.translate(0.3, 0.2, 0.5)})]
    a, b = draw_both(monkeypatch, meshes, 100)
    assert_same(a, b)


STORED_DEPTHS = np.array([-1.0, -0.0, 0.0, 1e-30, 0.25, 0.5, 0.75, 1.0, 2.0, np.inf, np.nan,
                          -np.inf, 0.0], np.float32)
STORED_DEPTHS.view(np.uint32)[-1] = 0xFFC00000                       # a negative NaN


def on_the_depth_planes():
    """Triangles of an ortho frame at window depth exactly 0 (the near plane) and 1 (the
    far one), between them, and crossing both, each drawn twice (ties) and a third time
    later in the list."""
    rng = np.random.default_rng(41)
    tris = rng.uniform([-1.2, -1.2, -1.3], [1.2, 1.2, 1.3], (90, 3, 3))
    tris[:20, :, 2] = 1.0                  # eye z = 1: the near plane of ortho(.., -1, 1)
    tris[20:40, :, 2] = -1.0               # the far plane
    tris = np.concatenate([tris, tris[::-1], tris[:30]])
    return rj.Mesh(tris.reshape(-1, 3), np.arange(3 * len(tris)).reshape(-1, 3),
                   colors=rng.uniform(0, 1, (3 * len(tris), 4)))


def words_equal_generic(monkeypatch, mesh, func, size, stored, background=(0, 0, 0)):
    """Draw ``mesh`` unlit in an ortho frame of ``size`` (W, H) with ``depth_func`` over
    the depth buffer set to ``stored``, on the visibility words and on the generic kernel
    (``_WORD_FUNCS`` emptied); asserts the same colours, depth bits and fragment counts and
    returns (colour, depth) of the words. (The words' table is ``raster.WORD_MODES``, not
    ``pipeline._WORD_FUNCS``, which an earlier call has left emptied.)"""
    results = []
    for word_funcs in (WORD_MODES, {}):
        monkeypatch.setattr(pipeline, "_WORD_FUNCS", word_funcs)
        pipe = rj.Pipeline(*size, background=background)
        pipe.projection = rj.ortho(-1, 1, -1, 1, -1, 1)
        pipe.depth_func = func
        pipe.depth[:] = stored
        fragments = pipe.draw(mesh, shading="unlit")
        results.append((pipe.color.copy(), pipe.depth.view(np.uint32).copy(), fragments))
    (color, depth, n), (color_ref, depth_ref, n_ref) = results
    assert n == n_ref > 0
    assert np.array_equal(depth, depth_ref)
    assert np.array_equal(color, color_ref)
    return color, depth


@pytest.mark.parametrize("func", ["less", "lequal", "greater", "gequal"])
@pytest.mark.parametrize("batch", [1 << 40, 17])
def test_visibility_words_equal_the_generic_depth_kernel(monkeypatch, func, batch):
    """"less", "lequal", "greater" and "gequal" with depth writes run on visibility words;
    every other state on the generic kernel, which compares floats as OpenGL does. Both
    give the same colours, depths (to the bit: −0.0 and NaN stay as they were where nothing
    passes) and fragment counts, over stored depths no fragment passes (NaN; negative with
    "less", above 1 with "greater"), that every fragment passes (negative with "greater"),
    that only a fragment at depth 0 or 1 passes with "lequal" and "gequal", ordinary ones,
    and ones above 1 and infinite, for ties between faces of the draw and with the stored
    values, in one batch and in batches of 17 faces."""
    monkeypatch.setattr(pipeline, "_BATCH_FACES", batch)
    monkeypatch.setattr(pipeline, "_ONE_BATCH_MAX", 0 if batch < 100 else 1 << 22)
    assert pipeline.DEPTH_FUNCS.index(func) in pipeline._WORD_FUNCS
    background = (0.1, 0.2, 0.3, 1.0)
    stored = np.resize(STORED_DEPTHS, (61, 97))
    color, _ = words_equal_generic(monkeypatch, on_the_depth_planes(), func, (97, 61), stored,
                                   background)
    drawn = (color != np.float32(background)).any(axis=2)
    assert not (drawn & np.isnan(stored)).any()
    if func in ("less", "lequal"):
        assert not (drawn & (stored < 0)).any()
        assert (drawn & (stored == 0)).any() == (func == "lequal")     # ±0: only "lequal"
        assert (drawn & (stored == 1)).sum() > 20 and (drawn & (stored > 1)).sum() > 20
    else:
        assert not (drawn & (stored > 1)).any()
        assert (drawn & (stored == 1)).any() == (func == "gequal")     # 1: only "gequal"
        assert (drawn & (stored == 0)).sum() > 20 and (drawn & (stored < 0)).sum() > 20


def crossing_planes():
    """Two planes across a whole ortho frame, slanted in depth opposite ways along x, so
    they cross mid-frame, each drawn again later (ties), and a level plane through both."""
    corners = np.array([[-1.2, -1.2], [1.2, -1.2], [1.2, 1.2], [-1.2, 1.2]])
    quads = []
    for slope, offset in ((0.8, 0.0), (-0.7, 0.25), (0.8, 0.0), (0.0, 0.05), (-0.7, 0.25)):
        quads.append(np.column_stack([corners, slope * corners[:, 0] + offset]))
    verts = np.concatenate(quads)
    faces = np.array([[0, 1, 2], [0, 2, 3]]) + 4 * np.arange(len(quads))[:, None, None]
    colors = np.repeat(np.random.default_rng(5).uniform(0, 1, (len(quads), 4)), 4, axis=0)
    return rj.Mesh(verts, faces.reshape(-1, 3), colors=colors)


@pytest.mark.parametrize("func", ["less", "lequal", "greater", "gequal"])
def test_wide_runs_on_words_equal_the_generic_depth_kernel(monkeypatch, func):
    """Triangles wider than ``raster.WIDE_COLUMNS`` skip a run's part in a 64-column
    segment that cannot pass there (the nearest end of it, for "greater" the end of
    largest depth, against the segment's bound): with planes crossing inside segments whose
    bounds are known, the words give the generic kernel's colours and depths bit for bit,
    after a clear to 1 (or 0 for "greater", "gequal") and over the stored depths."""
    mesh = crossing_planes()
    for start in (1.0 if func in ("less", "lequal") else 0.0, None):
        stored = start if start is not None else np.resize(STORED_DEPTHS, (40, 301))
        color, _ = words_equal_generic(monkeypatch, mesh, func, (301, 40), stored)
        if start is not None:        # both slanted planes win on a side of the crossing
            colors = {tuple(c) for c in color[20].round(6)}
            assert len(colors) >= 2
