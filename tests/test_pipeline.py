"""The 3-D pipeline against the slow reference: coverage, depth, clipping, culling, depth
functions, watertightness, perspective-correct interpolation, bad input."""
import numpy as np
import pytest

import rasterjit as rj
from rasterjit import pipeline

import reference as ref

W, H = 48, 36


def face_colored_mesh(vertices):
    """A mesh of separate triangles whose vertex colours encode the face index."""
    tris = np.asarray(vertices, np.float64).reshape(-1, 3, 3)
    m = tris.shape[0]
    code = (np.arange(m) + 1) / 4096.0
    colors = np.repeat(np.stack([code, code, code], axis=1), 3, axis=0)
    faces = np.arange(3 * m).reshape(m, 3)
    return rj.Mesh(tris.reshape(-1, 3), faces, colors=colors)


def face_ids(pipe):
    return np.rint(pipe.color[:, :, 0].astype(np.float64) * 4096).astype(int) - 1


def clip_coords(pipe, vertices, model=np.eye(4)):
    v = np.asarray(vertices, np.float64).reshape(-1, 3)
    clip = (pipe.projection @ pipe.view @ model @ np.c_[v, np.ones(len(v))].T).T
    return clip.reshape(-1, 3, 4)


def check_against_reference(pipe, vertices, clear_depth=1.0, **state):
    for key, value in state.items():
        setattr(pipe, key, value)
    mesh = face_colored_mesh(vertices)
    pipe.clear_depth = clear_depth
    pipe.clear()
    pipe.draw(mesh, shading="unlit")
    depth, ids = ref.render_depth_ids(clip_coords(pipe, vertices), pipe.width, pipe.height,
                                      cull=pipe.cull, ccw_front=pipe.front_face == "ccw",
                                      depth_func=pipe.depth_func, clear_depth=clear_depth)
    got = face_ids(pipe)
    assert np.array_equal(got >= 0, ids >= 0), "coverage differs"
    assert np.allclose(pipe.depth, depth, atol=1e-6)
    differ = got != ids
    # a different winner is only allowed where the two candidates tie in depth
    assert differ.sum() <= 2, np.argwhere(differ)
    return got


def perspective_pipe():
    pipe = rj.Pipeline(W, H, background=(0, 0, 0, 0))
    pipe.projection = rj.perspective(60, W / H, 0.5, 20)
    return pipe


def test_random_triangles_match_reference():
    rng = np.random.default_rng(20)
    pipe = perspective_pipe()
    for trial in range(4):
        tris = rng.uniform([-4, -3, -12], [4, 3, -1], size=(25, 3, 3))
        got = check_against_reference(pipe, tris)
        assert (got >= 0).mean() > 0.2


@pytest.mark.parametrize("func", ["less", "greater"])
def test_wide_overlapping_triangles_match_reference(monkeypatch, func):
    # boxes wider than raster.WIDE_COLUMNS: runs are skipped per 64-column segment where an
    # earlier triangle that wins the depth test already covers the segment; slanted both
    # ways in depth. With "greater" the farthest come first (and the buffer starts at 0).
    # The visibility words also equal the generic kernel's result bit for bit.
    rng = np.random.default_rng(22)
    pipe = rj.Pipeline(300, 50, background=(0, 0, 0, 0))
    pipe.projection = rj.perspective(40, 300 / 50, 0.5, 20)
    depth = rng.uniform(3, 8, 10)
    x = rng.uniform(-1.2, 1.2, (10, 3)) * depth[:, None] * 2
    x[:, 0], x[:, 1] = -2 * depth * rng.uniform(0.3, 1, 10), 2 * depth * rng.uniform(0.3, 1, 10)
    y = rng.uniform(-1.5, 1.5, (10, 3)) * depth[:, None] * 0.47
    z = -depth[:, None] + rng.uniform(-1.5, 1.5, (10, 3))
    order = np.argsort(depth if func == "less" else -depth)  # the winners first: the later
    tris = np.stack([x, y, z], axis=2)[order]               # ones are mostly hidden
    clip = clip_coords(pipe, tris)
    columns = (clip[:, :, 0] / clip[:, :, 3] + 1) / 2 * 300
    assert (columns.max(1) - columns.min(1) > 130).all()
    start = 1.0 if func == "less" else 0.0
    got = check_against_reference(pipe, tris, start, depth_func=func)
    assert (got >= 0).mean() > 0.5 and len(np.unique(got)) > 4
    words = pipe.depth.copy()
    monkeypatch.setattr(pipeline, "_WORD_FUNCS", {})
    assert np.array_equal(check_against_reference(pipe, tris, start, depth_func=func), got)
    assert np.array_equal(words.view(np.uint32), pipe.depth.view(np.uint32))


@pytest.mark.parametrize("size", [(1, 1), (2, 5), (3, 1), (7, 9), (65, 3)])
def test_narrow_and_tiny_framebuffers_match_reference(size):
    # rows narrower than the raster's 4-lane steps: lanes past a row's end must change nothing
    w, h = size
    rng = np.random.default_rng(w * 100 + h)
    pipe = rj.Pipeline(w, h, background=(0, 0, 0, 0))
    pipe.projection = rj.perspective(60, w / h, 0.5, 20)
    for trial in range(3):
        check_against_reference(pipe, rng.uniform([-4, -3, -12], [4, 3, -1], size=(15, 3, 3)))


def test_triangles_crossing_the_camera_plane_match_reference():
    rng = np.random.default_rng(21)
    pipe = perspective_pipe()
    tris = rng.uniform([-3, -3, -8], [3, 3, 3], size=(30, 3, 3))   # many with z > -near
    clip = clip_coords(pipe, tris)
    crossing = ((clip[:, :, 2] < -clip[:, :, 3]).any(1) & (clip[:, :, 2] >= -clip[:, :, 3]).any(1))
    assert crossing.sum() >= 5
    check_against_reference(pipe, tris)


def test_far_outside_and_huge_coordinates_write_nothing_outside():
    pipe = perspective_pipe()
    tris = np.array([[[-1e30, -1, -5], [1e30, -1, -5], [0, 1e30, -5]],        # huge, in front
                     [[50, 50, -5], [60, 50, -5], [55, 60, -5]],               # off to the side
                     [[-1, -1, 5], [1, -1, 5], [0, 1, 5]]])                     # behind the camera
    mesh = face_colored_mesh(tris)
    pipe.draw(mesh, shading="unlit")
    ids = face_ids(pipe)
    assert set(np.unique(ids)) <= {-1, 0}
    # the huge triangle covers the lower part of the frame up to its top edge y = 1e30·...:
    # in practice everything above y = -1 at depth 5 (the bottom edge), i.e. the upper rows
    rows = np.nonzero((ids == 0).all(axis=1))[0]
    assert rows.size > H // 2


@pytest.mark.parametrize("cull,front", [("back", "ccw"), ("front", "ccw"), ("back", "cw"),
                                        ("none", "ccw")])
def test_culling_matches_reference(cull, front):
    rng = np.random.default_rng(22)
    pipe = perspective_pipe()
    tris = rng.uniform([-3, -2, -9], [3, 2, -2], size=(20, 3, 3))
    check_against_reference(pipe, tris, cull=cull, front_face=front)


def test_ccw_in_object_space_is_front_in_opengl_terms():
    pipe = rj.Pipeline(8, 8)
    pipe.cull = "back"
    ccw = rj.Mesh([(-1, -1, 0), (1, -1, 0), (0, 1, 0)], [(0, 1, 2)])
    cw = rj.Mesh([(-1, -1, 0), (0, 1, 0), (1, -1, 0)], [(0, 1, 2)])
    assert pipe.draw(ccw, shading="unlit") > 0
    pipe.clear()
    assert pipe.draw(cw, shading="unlit") == 0


@pytest.mark.parametrize("func", ["never", "less", "equal", "lequal", "greater", "notequal",
                                  "gequal", "always"])
def test_depth_functions_match_reference(func):
    rng = np.random.default_rng(23)
    pipe = perspective_pipe()
    tris = rng.uniform([-3, -2, -9], [3, 2, -2], size=(12, 3, 3))
    tris[6:] = tris[:6]          # exact repeats: equal depths exercise the tie rules
    check_against_reference(pipe, tris, depth_func=func)


def test_clear_depth_is_what_clear_writes():
    # glClearDepth: a reversed depth range clears to 0 and draws with "greater"
    pipe = perspective_pipe()
    assert pipe.clear_depth == 1.0 and (pipe.depth == 1.0).all()
    pipe.clear_depth = 0
    assert pipe.clear_depth == 0.0 and (pipe.depth == 1.0).all()     # at the next clear
    pipe.clear()
    assert (pipe.depth == 0.0).all()
    pipe.clear_depth = 0.25
    pipe.clear(color=False)
    assert (pipe.depth == np.float32(0.25)).all()
    pipe.clear(depth=False)
    assert (pipe.depth == np.float32(0.25)).all()
    for bad in (-0.5, 1.5, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="clear_depth"):
            pipe.clear_depth = bad
    for bad in ("0", None, True, [0.0]):
        with pytest.raises(TypeError, match="clear_depth"):
            pipe.clear_depth = bad
    assert pipe.clear_depth == np.float32(0.25)
    fb = rj.Framebuffer(3, 2, clear_depth=0.0)
    assert (fb.depth == 0.0).all() and fb.clear_depth == 0.0


def test_depth_write_off_keeps_depth():
    pipe = perspective_pipe()
    quad = rj.shapes.grid(4, 4, 1, 1)
    pipe.draw(quad, model=rj.translate(0, 0, -5), shading="unlit", depth_write=False)
    assert (pipe.depth == 1.0).all() and (pipe.color[:, :, 3] > 0).any()


def test_exact_tiny_grids_every_edge_orientation():
    # ortho(0, W, H, 0) makes object (x, y) = pixel (x, y): compare with the 2-D rule
    size = 12
    pipe = rj.Pipeline(size, size)
    pipe.projection = rj.ortho(0, size, size, 0, -1, 1)
    rng = np.random.default_rng(24)
    shapes = [[(2, 2), (9, 2), (2, 9)], [(9, 2), (9, 9), (2, 9)], [(1.5, 1.5), (10.5, 1.5), (6, 10.5)],
              [(6, 1.5), (10.5, 10.5), (1.5, 10.5)], [(1.5, 6), (10.5, 1.5), (10.5, 10.5)],
              [(10.5, 6), (1.5, 10.5), (1.5, 1.5)]]
    shapes += [tuple(map(tuple, np.round(rng.uniform(0, size, (3, 2)) * 2) / 2)) for _ in range(30)]
    for tri in shapes:
        for order in (tri, tri[::-1]):
            pipe.clear()
            verts = [(x, y, 0.0) for x, y in order]
            pipe.draw(rj.Mesh(verts, [(0, 1, 2)]), material=rj.Material(diffuse=1), shading="unlit")
            want = ref.triangle_coverage(order, size, size)
            assert np.array_equal(pipe.color[:, :, 0] > 0, want), order


def test_small_triangles_match_the_2d_rule_exactly():
    # Triangles within a pixel or two: setup decides which centres a box of at most 2x2
    # covers, drops the triangle when none (small-primitive discard), and the "less"
    # rasterizer depth-tests just those centres. Vertices on an eighth-pixel grid put edges
    # through centres (the tie rule); each later triangle is nearer, so every covered
    # centre passes and the last triangle covering a pixel owns it.
    size = 16
    pipe = rj.Pipeline(size, size, background=(0, 0, 0, 0))
    pipe.projection = rj.ortho(0, size, size, 0, -1, 1)
    rng = np.random.default_rng(31)
    n = 3000
    tris = np.round((rng.uniform(0, size, (n, 1, 2)) + rng.uniform(-1.2, 1.2, (n, 3, 2))) * 8) / 8
    z = np.repeat(np.linspace(-0.9, 0.9, n)[:, None, None], 3, axis=1)   # larger z: nearer
    fragments = pipe.draw(face_colored_mesh(np.concatenate([tris, z], axis=2)), shading="unlit")
    cover = [ref.triangle_coverage(t, size, size) for t in tris]
    want = np.full((size, size), -1)
    for i, c in enumerate(cover):
        want[c] = i
    assert fragments == sum(int(c.sum()) for c in cover)
    np.testing.assert_array_equal(face_ids(pipe), want)
    covering = sum(bool(c.any()) for c in cover)
    assert covering <= pipe.stats["triangles"] < n      # some were dropped, none that covers


@pytest.mark.parametrize("cull,front", [("none", "ccw"), ("back", "ccw"), ("front", "cw")])
def test_groups_of_mostly_tiny_triangles_match_reference(cull, front):
    # Setup takes faces 64 at a time. After 64 that kept at most half their faces it first
    # tests the next 64's pixel boxes alone, and sets up only the faces whose box holds a
    # pixel centre (and those to clip), moved down to the first lanes. Here, in random
    # order: triangles within a pixel (most hold no centre), larger ones, and ones that
    # cross the far plane or the camera plane (clipped), so groups go both ways.
    rng = np.random.default_rng(41)
    pipe = perspective_pipe()
    n = 1500
    tiny = rng.random(n) < np.linspace(0.2, 1.0, n)  # from 1 in 5 to all: both ways
    centre = rng.uniform([-2.5, -1.8, -6], [2.5, 1.8, -5], (n, 1, 3))
    centre[tiny, :, 2] += 1.5                        # in front of the larger ones
    spread = np.where(tiny, 0.05, 0.4)               # a pixel is about 0.12 across at z = -4
    tris = centre + rng.uniform(-1, 1, (n, 3, 3)) * spread[:, None, None]
    crossing = ~tiny & (rng.random(n) < 0.3)         # clipped: most at the far plane,
    tris[crossing, 0, 2] = np.where(rng.random(n) < 0.1, 2.0, -30.0)[crossing]  # some near
    # and, among the last, mostly tiny, faces: stripes across the frame behind the rest,
    # each vertex far outside the guard band (no window position until clipped) but not
    # all beyond one plane; every other one wound the other way
    k = 8
    stripe = np.zeros(n, bool)
    stripe[rng.choice(np.arange(n // 2, n), k, replace=False)] = True
    y = np.linspace(-6, 6, k)
    ends = [np.c_[np.full(k, -1e6), y], np.c_[np.full(k, 1e6), y], np.c_[np.full(k, 1e6), y + 3]]
    ends[1][1::2], ends[2][1::2] = ends[2][1::2].copy(), ends[1][1::2].copy()
    tris[stripe] = np.stack([np.c_[e, np.full(k, -15.0)] for e in ends], axis=1)
    tiny &= ~stripe
    crossing &= ~stripe
    got = check_against_reference(pipe, tris, cull=cull, front_face=front)
    owners = np.unique(got[got >= 0])
    assert tiny[owners].sum() >= 10 and (~tiny[owners]).sum() >= 100
    assert crossing[owners].sum() >= 5 and stripe[owners].sum() >= 3


def test_watertight_grid_covers_every_pixel_once():
    # 200x200 quads (80k triangles) exactly covering the view: with depth "always" every
    # fragment passes, so W·H fragments and no empty pixel means exactly one hit per pixel
    w, h = 160, 120
    pipe = rj.Pipeline(w, h)
    pipe.projection = rj.ortho(-1, 1, -1, 1, -1, 1)
    pipe.depth_func = "always"
    mesh = rj.shapes.grid(2.0, 2.0, 200, 200)
    rng = np.random.default_rng(25)
    verts = mesh.vertices.copy()
    interior = (np.abs(verts[:, 0]) < 0.999) & (np.abs(verts[:, 1]) < 0.999)
    verts[interior, :2] += rng.uniform(-0.002, 0.002, (interior.sum(), 2))
    mesh = rj.Mesh(verts, mesh.faces)
    tri = mesh.vertices[mesh.faces].astype(np.float64)
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    areas = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    assert (areas > 0).all()        # the jitter folds no triangle over: a true tiling
    fragments = pipe.draw(mesh, material=rj.Material(diffuse=1), shading="unlit")
    assert fragments == w * h
    assert (pipe.color[:, :, 0] == 1).all()


def test_closed_sphere_front_and_back_cover_the_same_pixels():
    pipe = rj.Pipeline(120, 90)
    pipe.view = rj.look_at((0.3, 0.2, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(50, 120 / 90, 0.5, 10)
    pipe.depth_func = "always"
    sphere = rj.shapes.sphere(1.0, 48, 24)
    pipe.cull = "back"
    front = pipe.draw(sphere, material=rj.Material(diffuse=1), shading="unlit")
    covered_front = pipe.color[:, :, 0] == 1
    pipe.clear()
    pipe.cull = "front"
    back = pipe.draw(sphere, material=rj.Material(diffuse=1), shading="unlit")
    covered_back = pipe.color[:, :, 0] == 1
    # a convex closed surface: each covered pixel has exactly one front and one back fragment
    assert front == back == covered_front.sum() and np.array_equal(covered_front, covered_back)


def test_perspective_correct_uvs_on_a_grazing_plane():
    # a plane y = -1 seen at a grazing angle, vertex colours (u, v, 0) with u = x, v = -z
    # scaled to the plane's extent: the colour at each pixel must be the uv where the pixel's
    # ray meets the plane (affine screen-space interpolation is off by far more)
    w, h = 96, 64
    pipe = rj.Pipeline(w, h)
    pipe.view = rj.look_at((0, 0, 0), (0, -0.25, -1), (0, 1, 0))
    pipe.projection = rj.perspective(60, w / h, 0.1, 100)
    size = 40.0
    verts = np.array([(-size, -1, 0), (size, -1, 0), (size, -1, -size), (-size, -1, -size)])
    uvs = np.c_[(verts[:, 0] + size) / (2 * size), -verts[:, 2] / size, np.zeros(4)]
    mesh = rj.Mesh(verts, [(0, 1, 2), (0, 2, 3)], colors=uvs)
    pipe.draw(mesh, shading="unlit")
    inv = np.linalg.inv(pipe.projection @ pipe.view)
    rows, cols = np.nonzero(pipe.depth < 1)
    assert rows.size > w * h / 4
    xn = 2 * (cols + 0.5) / w - 1
    yn = 1 - 2 * (rows + 0.5) / h
    near = inv @ np.stack([xn, yn, -np.ones_like(xn), np.ones_like(xn)])
    far = inv @ np.stack([xn, yn, np.ones_like(xn), np.ones_like(xn)])
    near, far = near[:3] / near[3], far[:3] / far[3]
    t = (-1 - near[1]) / (far[1] - near[1])
    hit = near + t * (far - near)
    u = (hit[0] + size) / (2 * size)
    v = -hit[2] / size
    got = pipe.color[rows, cols]
    assert np.abs(got[:, 0] - u).max() < 2e-3 and np.abs(got[:, 1] - v).max() < 2e-3
    # and a checkerboard of 16 x 16 cells agrees away from cell borders
    cu, cv = np.floor(u * 16), np.floor(v * 16)
    gu, gv = np.floor(got[:, 0] * 16), np.floor(got[:, 1] * 16)
    border = (np.abs(u * 16 - np.rint(u * 16)) < 0.02) | (np.abs(v * 16 - np.rint(v * 16)) < 0.02)
    assert np.array_equal(((cu + cv) % 2)[~border], ((gu + gv) % 2)[~border])


def test_empty_mesh_draws_nothing():
    pipe = rj.Pipeline(8, 8)
    assert pipe.draw(rj.Mesh(np.zeros((0, 3)), np.zeros((0, 3), int))) == 0
    assert (pipe.depth == 1).all()


def test_to_array_and_save(tmp_path):
    pipe = rj.Pipeline(10, 6, background=(1.0, 0.5, 0.0))
    arr = pipe.to_array()
    assert arr.shape == (6, 10, 3) and arr.dtype == np.uint8 and tuple(arr[0, 0]) == (255, 128, 0)
    assert pipe.to_array(alpha=True).shape == (6, 10, 4)
    path = pipe.save(str(tmp_path / "out.png"))
    from PIL import Image
    assert np.array_equal(np.asarray(Image.open(path)), arr)
    assert pipe._repr_png_().startswith(b"\x89PNG")
    for bad in ("out.xyz", "out"):
        with pytest.raises(ValueError, match=r"cannot save .*out.*\.png"):
            pipe.save(str(tmp_path / bad))
        assert not (tmp_path / bad).exists()
    with pytest.raises(TypeError, match="path"):
        pipe.save(3)
    assert pipe.save(str(tmp_path / "OUT.JPG")).endswith("OUT.JPG")


@pytest.mark.parametrize("attr,value,exc,word", [
    ("view", np.full((4, 4), np.nan), ValueError, "view"),
    ("view", np.eye(3), ValueError, "view"),
    ("projection", "x", TypeError, "projection"),
    ("cull", "sideways", ValueError, "cull"),
    ("front_face", "left", ValueError, "front_face"),
    ("depth_func", "lessish", ValueError, "depth_func"),
    ("lights", [object()], TypeError, "lights"),
    ("lights", None, TypeError, "lights must be a sequence of lights"),
    ("lights", rj.AmbientLight(), TypeError, r"wrap a single light in a list"),
    ("lights", 3, TypeError, "lights must be a sequence of lights"),
    ("lights", "sun", TypeError, "lights must be a sequence of lights"),
])
def test_bad_state(attr, value, exc, word):
    pipe = rj.Pipeline(4, 4)
    with pytest.raises(exc, match=word):
        setattr(pipe, attr, value)


def test_framebuffer_arrays_and_size_cannot_be_replaced():
    # a swapped-in (1, 1, 4) colour array was written as 64x64 pixels: heap corruption
    pipe = rj.Pipeline(16, 16)
    fb = pipe.framebuffer
    for attr, value in (("color", np.zeros((1, 1, 4), np.float32)), ("depth", np.zeros((1, 1))),
                        ("width", 10 ** 6), ("height", 10 ** 6)):
        with pytest.raises(AttributeError):
            setattr(fb, attr, value)
    with pytest.raises(AttributeError):
        pipe.framebuffer = rj.Framebuffer(1, 1)
    with pytest.raises(ValueError, match="background"):
        fb.background = (1, 2)
    fb.background = (0, 0, 1)
    pipe.clear()
    assert tuple(pipe.to_array()[0, 0]) == (0, 0, 255)
    assert pipe.draw(rj.shapes.sphere(), shading="unlit") > 0
    assert pipe.color is fb.color and pipe.color.shape == (16, 16, 4)


def test_bad_draw_arguments():
    pipe = rj.Pipeline(4, 4)
    mesh = rj.shapes.cube()
    with pytest.raises(TypeError, match="mesh"):
        pipe.draw("cube")
    with pytest.raises(TypeError, match="material"):
        pipe.draw(mesh, material=(1, 0, 0))
    with pytest.raises(ValueError, match="shading"):
        pipe.draw(mesh, shading="toon")
    with pytest.raises(ValueError, match="model"):
        pipe.draw(mesh, model=np.full((4, 4), np.inf))
    with pytest.raises(ValueError, match="model"):
        pipe.draw(mesh, model=np.zeros((4, 4)))
    with pytest.raises(ValueError, match="width"):
        rj.Pipeline(0, 4)
    with pytest.raises(TypeError, match="height"):
        rj.Pipeline(4, 2.5)
    seg = np.zeros((1, 6))
    for bias in ("a", None, True, [1e-4]):
        with pytest.raises(TypeError, match="depth_bias must be a number"):
            pipe.draw_lines(seg, depth_bias=bias)
    for write in ("no", 1, None):
        with pytest.raises(TypeError, match="depth_write must be True or False"):
            pipe.draw_lines(seg, depth_write=write)
    assert pipe.draw_lines(seg, depth_bias=np.float32(0), depth_write=np.bool_(True)) >= 0


MESHES = __import__("os").path.join(__import__("os").path.dirname(__file__), "..", "..", "shared",
                                    "meshes")


def test_real_mesh_silhouette_and_depth_match_reference():
    import os
    path = os.path.join(MESHES, "stanford_bunny_npm.ply")
    if not os.path.exists(path):
        pytest.skip("../shared/meshes is not present")
    mesh = rj.load_mesh(path)
    lo, hi = mesh.bounds()
    center, radius = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    pipe = rj.Pipeline(64, 56)
    pipe.view = rj.look_at(center + (0.3 * radius, 0.4 * radius, 2.2 * radius), center, (0, 1, 0))
    pipe.projection = rj.perspective(45, 64 / 56, 0.5 * radius, 6 * radius)
    pipe.cull = "back"
    colored = face_colored_mesh(mesh.vertices[mesh.faces])
    pipe.draw(colored, shading="unlit")
    depth, ids = ref.render_depth_ids(clip_coords(pipe, mesh.vertices[mesh.faces]), 64, 56,
                                      cull="back")
    got = face_ids(pipe)
    assert (ids >= 0).mean() > 0.2
    assert np.array_equal(got >= 0, ids >= 0)
    assert np.allclose(pipe.depth, depth, atol=1e-6)
    assert (got != ids).sum() <= 3


def test_3d_lines_depth_tested_and_clipped():
    pipe = perspective_pipe()
    wall = rj.shapes.grid(4, 4, 1, 1)
    pipe.draw(wall, rj.Material(diffuse=(0, 0, 1)), model=rj.translate(0, 0, -6), shading="unlit")
    # in front of the wall: drawn, with exactly the 2-D line's pixels between its end pixels
    seg = np.array([[(-1.0, -0.5, -4.0), (1.0, 0.7, -4.0)]])
    n = pipe.draw_lines(seg, (1, 1, 0))
    v = seg.reshape(-1, 3)
    clip = (pipe.projection @ pipe.view @ np.c_[v, np.ones(2)].T).T
    ends = [(int(np.floor((c[0] / c[3] + 1) / 2 * W)), int(np.floor((1 - c[1] / c[3]) / 2 * H)))
            for c in clip]
    want = {tuple(p) for p in rj.draw.line(*ends[0], *ends[1])}
    drawn = {(c, r) for r, c in zip(*np.nonzero(pipe.color[:, :, 0] == 1))}
    assert drawn == want and n == len(want)
    # behind the wall: hidden
    pipe.clear(color=False)
    pipe.color[...] = 0
    pipe.draw(wall, rj.Material(diffuse=(0, 0, 1)), model=rj.translate(0, 0, -6), shading="unlit")
    assert pipe.draw_lines([[(-0.5, 0, -8.0), (0.5, 0, -8.0)]], (1, 1, 0)) == 0
    # crossing the camera plane: only the part in front is drawn, nothing out of bounds
    assert pipe.draw_lines([[(0, -0.5, 3.0), (0.2, -0.4, -3.0)]], (1, 0, 0)) > 0
    assert pipe.draw_lines([[(-1e30, 0, -2), (1e30, 0, -2)]], (0, 1, 0)) == W


def test_3d_lines_follow_a_reversed_depth_function():
    # with "greater" on a buffer cleared to 0 the larger depth wins, for lines too: a line
    # on the far side of a wall shows, one on the near side is hidden, and a wireframe on
    # the wall itself shows (its bias now adds)
    pipe = perspective_pipe()
    pipe.depth_func, pipe.clear_depth = "greater", 0.0
    pipe.clear()
    wall = rj.shapes.grid(4, 4, 1, 1)
    pipe.draw(wall, rj.Material(diffuse=(0, 0, 1)), model=rj.translate(0, 0, -6), shading="unlit")
    assert (pipe.color[:, :, 2] == 1).mean() > 0.2
    assert pipe.draw_lines([[(-0.5, 0, -8.0), (0.5, 0, -8.0)]], (1, 1, 0)) > 0
    assert pipe.draw_lines([[(-0.5, 0.2, -4.0), (0.5, 0.2, -4.0)]], (1, 0, 0)) == 0
    covered = pipe.depth > 0
    for bias, shown in ((1e-4, True), (-1e-3, False)):    # on the wall only as it should
        pipe.color[...] = 0
        assert pipe.draw_wireframe(wall, (0, 1, 0), model=rj.translate(0, 0, -6),
                                   depth_bias=bias) > 0
        on_wall = ((pipe.color[:, :, 1] == 1) & covered).sum()
        assert on_wall > 10 if shown else on_wall == 0    # the diagonal: about 20
    pipe.depth_func = "less"                          # the same wall, the usual way round
    pipe.clear_depth = 1.0
    pipe.clear()
    pipe.draw(wall, rj.Material(diffuse=(0, 0, 1)), model=rj.translate(0, 0, -6), shading="unlit")
    assert pipe.draw_lines([[(-0.5, 0, -8.0), (0.5, 0, -8.0)]], (1, 1, 0)) == 0
    assert pipe.draw_lines([[(-0.5, 0.2, -4.0), (0.5, 0.2, -4.0)]], (1, 0, 0)) > 0


@pytest.mark.parametrize("func", ["greater", "gequal"])
def test_reversed_z_with_greater_draws_the_usual_image(func):
    # a reversed-Z projection (window depth 1 - z_w: the near plane at 1) with "greater"
    # (or "gequal") on a buffer cleared to 0 keeps the same surfaces as the usual one with
    # "less": Phong-lit intersecting meshes and a depth-tested wireframe, pixel for pixel
    images = []
    for reverse in (False, True):
        pipe = rj.Pipeline(160, 90, background=(0.1, 0.1, 0.15))
        pipe.view = rj.look_at((0, 0.5, 3.5), (0, 0, 0), (0, 1, 0))
        pipe.projection = rj.perspective(40, 160 / 90, 0.5, 10)
        if reverse:
            pipe.projection = np.diag([1.0, 1.0, -1.0, 1.0]) @ pipe.projection
            pipe.depth_func, pipe.clear_depth = func, 0.0
            pipe.clear()
        pipe.lights = [rj.AmbientLight(0.1), rj.DirectionalLight((-1, -1, -1))]
        pipe.draw(rj.shapes.torus(), rj.Material(diffuse=(0.8, 0.3, 0.2), specular=0.5),
                  shading="phong")
        pipe.draw(rj.shapes.sphere(0.6), rj.Material(diffuse=(0.2, 0.5, 0.9)),
                  model=rj.translate(0.3, 0, 0.2), shading="phong")
        pipe.draw_wireframe(rj.shapes.cube(), (1, 1, 1),
                            model=rj.translate(-0.2, 0.1, 0) @ rj.scale(1.4))
        images.append(pipe.to_array())
    usual, reversed_z = images
    assert len(np.unique(usual.reshape(-1, 3), axis=0)) > 100          # a lit picture
    assert (usual == 255).all(axis=2).sum() > 50                        # wireframe pixels
    assert np.array_equal(usual, reversed_z)


def test_wireframe_draws_every_edge_of_a_quad():
    pipe = rj.Pipeline(32, 32)
    pipe.projection = rj.ortho(0, 32, 32, 0, -1, 1)
    quad = rj.Mesh([(4, 4, 0), (28, 4, 0), (28, 28, 0), (4, 28, 0)], [(0, 1, 2), (0, 2, 3)])
    n = pipe.draw_wireframe(quad, (1, 1, 1))
    lines = np.zeros((32, 32), np.uint8)
    rj.draw.lines(lines, [(4, 4, 28, 4), (28, 4, 28, 28), (28, 28, 4, 28), (4, 28, 4, 4),
                          (4, 4, 28, 28)], 1)
    assert np.array_equal(pipe.color[:, :, 0] == 1, lines[:, :, ] == 1) and n >= lines.sum()


THREAD_SCENE = r"""
import hashlib, sys
import numpy as np
import rasterjit as rj
rng = np.random.default_rng(30)
pipe = rj.Pipeline(160, 120)
pipe.view = rj.look_at((0, 0, 3), (0, 0, 0), (0, 1, 0))
pipe.projection = rj.perspective(40, 160 / 120, 0.5, 10)
pipe.lights = [rj.AmbientLight(0.1), rj.DirectionalLight((-1, -1, -1), (1, 1, 1))]
digest = hashlib.sha256()
sphere = rj.shapes.sphere_with_triangles(20000, radius=1.2)
tris = rng.uniform([-3, -3, -4], [3, 3, 4], size=(300, 3, 3))     # many cross the near plane
tris[150:] = tris[:150]                                             # exact depth ties
soup = rj.Mesh(tris.reshape(-1, 3), np.arange(900).reshape(300, 3),
               colors=rng.uniform(0, 1, (900, 3)))
for mesh, shading in ((sphere, "unlit"), (sphere, "phong"), (soup, "unlit"), (soup, "gouraud")):
    for func in ("less", "lequal", "greater", "gequal"):
        pipe.depth_func = func
        pipe.clear_depth = 0.0 if func in ("greater", "gequal") else 1.0
        pipe.clear()
        fragments = pipe.draw(mesh, shading=shading)
        digest.update(np.int64(fragments).tobytes())
        digest.update(pipe.color.tobytes())
        digest.update(pipe.depth.tobytes())
print(digest.hexdigest())
"""


def test_output_is_bit_identical_for_one_and_two_threads():
    import os
    import subprocess
    import sys
    digests = []
    for threads in ("1", "2"):
        env = dict(os.environ, NUMBA_NUM_THREADS=threads)
        run = subprocess.run([sys.executable, "-c", THREAD_SCENE], env=env, capture_output=True,
                             text=True, timeout=300)
        assert run.returncode == 0, run.stderr
        digests.append(run.stdout.strip())
    assert len(digests[0]) == 64 and digests[0] == digests[1]


def test_threads_setting_gives_the_same_image():
    import numba
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs NUMBA_NUM_THREADS >= 2")
    images = []
    for threads in (1, 2, None):
        pipe = rj.Pipeline(160, 120, threads=threads)
        pipe.view = rj.look_at((0.3, 0.2, 2.6), (0, 0, 0), (0, 1, 0))
        pipe.projection = rj.perspective(45, 160 / 120, 0.5, 10)
        pipe.lights = [rj.DirectionalLight((-1, -1, -1))]
        pipe.draw(rj.shapes.sphere_with_triangles(20_000, radius=1.2), shading="phong")
        images.append((pipe.color.copy(), pipe.depth.copy()))
    for color, depth in images[1:]:
        assert np.array_equal(color, images[0][0]) and np.array_equal(depth, images[0][1])
    pipe = rj.Pipeline(8, 8)
    with pytest.raises(ValueError, match="threads"):
        pipe.threads = 0
    with pytest.raises(ValueError, match="threads"):
        rj.Pipeline(8, 8, threads=numba.config.NUMBA_NUM_THREADS + 1)
    with pytest.raises(TypeError, match="threads"):
        pipe.threads = 1.5


def spy_on_worker(monkeypatch, module, name, record):
    """Replace the worker kernel ``module.name`` by one that passes worker 0's arguments
    after (t, n_workers) to ``record`` (once per stage run) and then runs the kernel."""
    worker = getattr(module, name)

    def spy(t, n_workers, *args):
        if t == 0:
            record(args)
        return worker(t, n_workers, *args)
    monkeypatch.setattr(module, name, spy)


@pytest.mark.parametrize("model", ["blinn-phong", "phong", "oren-nayar", "cook-torrance"])
@pytest.mark.parametrize("two_sided", [False, True])
def test_phong_runs_variant_matches_the_general_phong_kernel(model, two_sided, monkeypatch):
    # without vertex colours Phong runs by runs of one face (attribute planes per run); with
    # vertex colours equal to the material's diffuse it takes the general per-pixel kernel
    pipe = rj.Pipeline(96, 72)
    pipe.view = rj.look_at((0.4, 0.3, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, 96 / 72, 0.5, 10)
    pipe.lights = [rj.AmbientLight((0.1, 0.2, 0.1)), rj.DirectionalLight((-1, -1, -1), (1, 0.9, 0.8)),
                   rj.PointLight((2, 1, 3), (0.9, 0.8, 0.7), attenuation=(1, 0.1, 0.02)),
                   rj.SpotLight((0, 3, 2), (0, -1, -0.6), (0.5, 0.5, 0.6), cutoff=35, exponent=4),
                   rj.DirectionalLight((1, 0, -1), (0.2, 0.3, 0.4), space="camera")]
    # an open hemisphere cup seen from inside and out, so two-sided lighting flips normals
    sphere = rj.shapes.sphere_with_triangles(3000, radius=1.2)
    cup = sphere.submesh(sphere.vertices[sphere.faces].mean(axis=1)[:, 2] < 0.3)
    diffuse = (0.8, 0.5, 0.3, 0.9)
    material = rj.Material(ambient=(0.3, 0.2, 0.1), diffuse=diffuse, specular=(0.6, 0.5, 0.4),
                           shininess=24, emission=(0.05, 0, 0), model=model, roughness=0.4)
    colored = rj.Mesh(cup.vertices, cup.faces, normals=cup.normals,
                      colors=np.tile(diffuse, (cup.n_vertices, 1)))
    from rasterjit.kernels import parallel
    calls = []
    spy_on_worker(monkeypatch, parallel, "shade_stage_phong_runs", lambda args: calls.append(1))
    images = []
    for mesh in (cup, colored):
        pipe.clear()
        pipe.draw(mesh, material=material, shading="phong", two_sided=two_sided)
        images.append(pipe.color.copy())
    assert calls == [1]                        # the first draw ran by runs, the second not
    assert (pipe.depth < 1).mean() > 0.5 and images[0][:, :, :3].std() > 0.05
    assert np.abs(images[0] - images[1]).max() < 1e-5


@pytest.mark.parametrize("shininess", [24.0, 13.7, 0.0, 300.0])
def test_blinn_variant_matches_the_general_phong_kernel(shininess, monkeypatch):
    # one-sided Blinn-Phong with only directional lights runs by runs with a vectorized
    # specular (the power by squaring for a whole shininess below 256, else pow); with
    # vertex colours equal to the material's diffuse it takes the general per-pixel kernel
    pipe = rj.Pipeline(96, 72)
    pipe.view = rj.look_at((0.4, 0.3, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, 96 / 72, 0.5, 10)
    pipe.lights = [rj.AmbientLight((0.1, 0.2, 0.1)), rj.DirectionalLight((-1, -1, -1), (1, 0.9, 0.8)),
                   rj.DirectionalLight((1, 0.2, -1), (0.2, 0.3, 0.4), space="camera"),
                   rj.DirectionalLight((0, 0, -1), (0.3, 0.3, 0.3))]
    sphere = rj.shapes.sphere_with_triangles(3000, radius=1.2)
    diffuse = (0.8, 0.5, 0.3, 0.9)
    material = rj.Material(ambient=(0.3, 0.2, 0.1), diffuse=diffuse, specular=(0.6, 0.5, 0.4),
                           shininess=shininess, emission=(0.05, 0, 0))
    colored = rj.Mesh(sphere.vertices, sphere.faces, normals=sphere.normals,
                      colors=np.tile(diffuse, (sphere.n_vertices, 1)))
    from rasterjit.kernels import parallel
    calls = []
    spy_on_worker(monkeypatch, parallel, "shade_stage_directional",
                  lambda args: calls.append(args[7] is not None))
    images = []
    for mesh in (sphere, colored):
        pipe.clear()
        pipe.draw(mesh, material=material, shading="phong")
        images.append(pipe.color.copy())
    assert calls == [True]                     # the directional kernel, with specular
    lit = pipe.depth < 1
    assert lit.mean() > 0.4
    if 0 < shininess < 100:                     # a highlight brighter than the diffuse part
        assert images[0][..., 0].max() > 0.95 and images[0][lit][:, 0].min() < 0.5
    assert np.abs(images[0] - images[1]).max() < 1e-5


@pytest.mark.parametrize("specular, shininess", [(False, 0.0), (True, 13.7), (True, 24.0)])
def test_directional_kernel_matches_a_per_pixel_numpy_evaluation(specular, shininess,
                                                                  monkeypatch):
    # the directional kernel sets up a run of one face's pixels once (planes copied from
    # the previous row's runs when the face was there), lights long runs on their own and
    # gathers the pixels of short ones: every pixel against the lighting formula evaluated
    # directly, with perspective-correct weights solved from the clip-space vertices
    from rasterjit.kernels import parallel
    from rasterjit.kernels.shade import LONG_RUN
    width, height = 160, 120
    pipe = rj.Pipeline(width, height)
    pipe.view = rj.look_at((0.4, 0.3, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, width / height, 0.5, 10)
    pipe.lights = [rj.AmbientLight(0.1), rj.DirectionalLight((-1, -1, -1), (1, 0.9, 0.8)),
                   rj.DirectionalLight((1, 0.2, -1), (0.2, 0.3, 0.4), space="camera")]
    big = rj.shapes.sphere_with_triangles(200, radius=0.8)        # runs of many pixels
    small = rj.shapes.sphere_with_triangles(20000, radius=0.6)    # runs of a pixel or two
    shift = np.array([0.75, 0.0, 0.0])
    mesh = rj.Mesh(np.r_[big.vertices - shift, small.vertices + shift],
                   np.r_[big.faces, small.faces + big.n_vertices],
                   normals=np.r_[big.normals, small.normals])
    material = rj.Material(diffuse=(0.8, 0.5, 0.3, 0.9), ambient=0.4, emission=(0.05, 0, 0),
                           specular=0.6 if specular else 0.0, shininess=shininess)
    calls = []
    spy_on_worker(monkeypatch, parallel, "shade_stage_directional", calls.append)
    pipe.draw(mesh, material=material, shading="phong")
    assert len(calls) == 1 and (calls[0][7] is not None) == specular
    ids, spans, _, _, faces, clip, normals, ray, eye, dir_lights, rgba, _, whole, _ = calls[0]
    assert eye is None                           # a perspective: the view vector from rays
    assert whole == (24 if shininess == 24.0 else -1)        # the power by squaring, or pow
    # the draw's ids are those in the columns spans[band] of each band of rows (the shading
    # looks at no others, and they are not written)
    from rasterjit.kernels.bin import BAND_ROWS
    ids = ids.reshape(height, width)
    in_span = np.zeros_like(ids, bool)
    for band, (c0, c1) in enumerate(spans):
        in_span[band * BAND_ROWS:(band + 1) * BAND_ROWS, c0:c1 + 1] = True
    assert in_span.any() and not in_span.all()
    ids = np.where(in_span, ids, -1)
    # both kinds of run, and faces that carry over from one row to the next
    starts = np.diff(ids, axis=1, prepend=-2) != 0
    lengths = np.diff(np.r_[np.flatnonzero(starts.ravel()), ids.size])
    covered = ids.ravel()[starts.ravel()] >= 0
    assert (lengths[covered] >= LONG_RUN).sum() > 20 and (lengths[covered] < 3).sum() > 500
    assert ((ids[1:] == ids[:-1]) & (ids[1:] >= 0)).sum() > 1000
    rows, cols = np.nonzero(ids >= 0)
    f = ids[rows, cols]
    xn = (cols + 0.5) * 2.0 / width - 1.0
    yn = 1.0 - 2.0 * (rows + 0.5) / height
    corners = faces[f]                                           # (P, 3)
    m = clip[corners][:, :, [0, 1, 3]].transpose(0, 2, 1)        # columns (x, y, w)
    b = np.linalg.solve(m, np.stack([xn, yn, np.ones_like(xn)], axis=1)[:, :, None])[:, :, 0]
    b /= b.sum(axis=1, keepdims=True)
    n = np.einsum("pv,pvc->pc", b, normals[corners])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    expected = np.tile(rgba[:3], (len(f), 1))
    for light in dir_lights:
        ndotl = n @ light[0:3]
        expected += np.maximum(ndotl, 0.0)[:, None] * light[3:6]
    if specular:
        eye = mesh.vertices @ pipe.view[:3, :3].T + pipe.view[:3, 3]   # model: identity
        p = np.einsum("pv,pvc->pc", b, eye[corners])
        for light in dir_lights:
            h = light[0:3] - p / np.linalg.norm(p, axis=1, keepdims=True)
            h /= np.linalg.norm(h, axis=1, keepdims=True)
            power = np.maximum(np.einsum("pc,pc->p", n, h), 0.0) ** shininess
            expected += np.where(n @ light[0:3] > 0, power, 0.0)[:, None] * light[6:9]
    got = pipe.color[rows, cols]
    assert np.abs(got[:, :3] - expected).max() < 1e-5
    assert np.all(got[:, 3] == np.float32(0.9))                  # the background's is 1
    assert expected.std(axis=0).min() > 0.05                     # not a flat image


def test_blinn_variant_view_vector_from_rays_or_positions_matches_the_general_kernel(
        monkeypatch):
    # the Blinn-Phong directional kernel takes its view vector from the pixel's ray under a
    # perspective projection, from interpolated eye-space positions under any other: an
    # off-centre frustum and an orthographic projection must both give what the general
    # Phong kernel gives (vertex colours select it)
    from rasterjit.kernels import parallel
    calls = []
    spy_on_worker(monkeypatch, parallel, "shade_stage_directional", calls.append)
    pipe = rj.Pipeline(120, 90)
    pipe.view = rj.look_at((0.6, 0.4, 3), (0, 0, 0), (0, 1, 0))
    pipe.lights = [rj.AmbientLight(0.1), rj.DirectionalLight((-1, -1, -1), (1, 0.9, 0.8)),
                   rj.DirectionalLight((1, 0.2, -1), (0.3, 0.3, 0.4), space="camera")]
    sphere = rj.shapes.sphere_with_triangles(3000, radius=1.0)
    colored = rj.Mesh(sphere.vertices, sphere.faces, normals=sphere.normals,
                      colors=np.tile((0.8, 0.5, 0.3, 1.0), (sphere.n_vertices, 1)))
    material = rj.Material(diffuse=(0.8, 0.5, 0.3), specular=0.7, shininess=20)
    for projection, rays in ((rj.frustum(-0.3, 0.15, -0.1, 0.25, 0.5, 10), True),
                             (rj.ortho(-1.5, 1.5, -1.2, 1.2, 0.1, 10), False)):
        pipe.projection = projection
        images = []
        for mesh in (sphere, colored):
            calls.clear()
            pipe.clear()
            pipe.draw(mesh, material=material, shading="phong")
            assert len(calls) == (1 if mesh is sphere else 0)
            if calls:
                ray, eye = calls[0][7], calls[0][8]
                assert (ray is not None) == rays and (eye is not None) == (not rays)
            images.append(pipe.color.copy())
        lit = images[1][..., 0] > 0.05
        assert lit.mean() > 0.3 and images[1][..., 0].max() > 0.9     # a highlight
        assert np.abs(images[0] - images[1]).max() < 1e-5


def test_lambert_and_constant_variants_match_the_general_shading_kernels():
    # a black specular selects the Lambert kernel; vertex colours the general Phong kernel
    pipe = rj.Pipeline(96, 72)
    pipe.view = rj.look_at((0.4, 0.3, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, 96 / 72, 0.5, 10)
    pipe.lights = [rj.AmbientLight((0.1, 0.2, 0.1)), rj.DirectionalLight((-1, -1, -1), (1, 0.9, 0.8)),
                   rj.DirectionalLight((1, 0, -1), (0.2, 0.3, 0.4), space="camera")]
    sphere = rj.shapes.sphere_with_triangles(3000, radius=1.2)
    images = []
    colored = rj.Mesh(sphere.vertices, sphere.faces, normals=sphere.normals,
                      colors=np.tile((0.8, 0.5, 0.3, 0.9), (sphere.n_vertices, 1)))
    for mesh in (sphere, colored):     # vertex colours take the general Phong kernel
        pipe.clear()
        material = rj.Material(diffuse=(0.8, 0.5, 0.3, 0.9), emission=(0.05, 0, 0))
        pipe.draw(mesh, material=material, shading="phong")
        images.append(pipe.color.copy())
    assert (images[0][:, :, 0] > 0.3).mean() > 0.3
    assert np.abs(images[0] - images[1]).max() < 1e-5
    # unlit with one vertex colour everywhere equals unlit with that material colour
    pipe.clear()
    pipe.draw(sphere, material=rj.Material(diffuse=(0.25, 0.5, 0.75)), shading="unlit")
    constant = pipe.color.copy()
    pipe.clear()
    colored = rj.Mesh(sphere.vertices, sphere.faces,
                      colors=np.tile([0.25, 0.5, 0.75], (sphere.n_vertices, 1)))
    pipe.draw(colored, shading="unlit")
    assert np.abs(constant - pipe.color).max() < 1e-6


def _two_spheres():
    """A large sphere over most of a 64x160 frame (five bands of rows) and, in front of it,
    a small one inside the top band; both with uvs and vertex colours."""
    big = rj.shapes.sphere(radius=2.2, segments=40, rings=24)
    small = rj.shapes.sphere(radius=0.15, segments=10, rings=5, center=(0.1, 2.0, 2.0))
    rng = np.random.default_rng(3)
    return [rj.Mesh(m.vertices, m.faces, normals=m.normals, uvs=m.uvs,
                    colors=rng.uniform(0.2, 1.0, (m.n_vertices, 4)).astype(np.float32))
            for m in (big, small)]


def _concatenated(a, b):
    colors = None if a.colors is None else np.r_[a.colors, b.colors]
    return rj.Mesh(np.r_[a.vertices, b.vertices], np.r_[a.faces, b.faces + a.n_vertices],
                   normals=np.r_[a.normals, b.normals], uvs=np.r_[a.uvs, b.uvs], colors=colors)


@pytest.mark.parametrize("case", [
    "unlit", "unlit colors", "flat", "gouraud", "phong", "phong point light", "phong specular",
    "phong textured", "gouraud textured", "lequal", "batches"])
def test_a_draw_into_some_bands_equals_one_draw_of_both_meshes(case, monkeypatch):
    # The second draw has records in the top band only: the raster and shading stages skip
    # the other bands, whose ids still hold the first draw's (larger) face ids. Drawing both
    # meshes one after the other must give what one draw of both does, bit for bit.
    big, small = _two_spheres()
    if case != "unlit colors":
        big, small = (rj.Mesh(m.vertices, m.faces, normals=m.normals, uvs=m.uvs)
                      for m in (big, small))
    shading = case.split()[0] if case not in ("lequal", "batches") else "phong"
    material = rj.Material(diffuse=(0.8, 0.6, 0.4, 1.0), specular=0.5 if "specular" in case
                           else 0.0, shininess=16)
    if "textured" in case:
        texels = np.random.default_rng(4).uniform(0, 1, (16, 16, 3)).astype(np.float32)
        material = rj.Material(diffuse=(0.9, 0.9, 0.9, 1.0),
                               texture=rj.Texture(texels, filter="bilinear"))
    if case == "batches":
        monkeypatch.setattr(pipeline, "_ONE_BATCH_MAX", 0)
        monkeypatch.setattr(pipeline, "_BATCH_FACES", 500)
    images = []
    for draws in ([big, small], [_concatenated(big, small)]):
        pipe = rj.Pipeline(64, 160)
        pipe.projection = rj.ortho(-1, 1, -2.5, 2.5, -5, 5)
        pipe.lights = [rj.AmbientLight((0.2, 0.2, 0.2)), rj.DirectionalLight((-1, -0.5, -1))]
        if case == "phong point light":
            pipe.lights = pipe.lights + [rj.PointLight((0.5, 2.5, 3.0), (0.6, 0.6, 0.6))]
        if case == "lequal":
            pipe.depth_func = "lequal"
        passed = sum(pipe.draw(mesh, material=material, shading=shading) for mesh in draws)
        images.append((pipe.color.copy(), pipe.depth.copy(), passed))
    (color, depth, passed), (color1, depth1, passed1) = images
    top = depth[:32] < 1
    assert top.mean() > 0.3 and (depth[32:] < 1).mean() > 0.5       # both meshes drawn
    assert not np.array_equal(color[:32], color[32:64])               # and not one colour
    assert np.array_equal(depth, depth1) and np.array_equal(color, color1)
    assert passed == passed1


@pytest.mark.parametrize("case", [
    "unlit", "unlit colors", "flat", "gouraud", "phong", "phong specular", "phong point light",
    "phong textured", "gouraud textured", "two-sided", "over", "lequal", "batches",
    "two threads"])
def test_copies_in_one_draw_equal_one_draw_each(case, monkeypatch):
    # draw(mesh, model=stack) is N draws in one: the same colour, depth and fragment count
    # as drawing the mesh once per matrix, in that order, bit for bit
    mesh = rj.shapes.sphere(radius=0.5, segments=12, rings=6)
    rng = np.random.default_rng(7)
    colors = rng.uniform(0.2, 1.0, (mesh.n_vertices, 4)).astype(np.float32)
    mesh = rj.Mesh(mesh.vertices, mesh.faces, normals=mesh.normals, uvs=mesh.uvs,
                   colors=colors if case == "unlit colors" else None)
    stack = np.array([rj.compose(rj.translate(*rng.uniform(-1.2, 1.2, 2), rng.uniform(-1, 1)),
                                 rj.rotate(rng.uniform(0, 360), (1, 1, 0)),
                                 rj.scale(rng.uniform(0.5, 1.5), 1.0, rng.uniform(0.5, 1.5)))
                      for _ in range(9)])
    shading = {"two-sided": "gouraud", "over": "phong", "lequal": "phong", "batches": "phong",
               "two threads": "phong"}.get(case, case.split()[0])
    material = rj.Material(diffuse=(0.8, 0.6, 0.4, 0.6 if case == "over" else 1.0),
                           specular=0.5 if "specular" in case else 0.0, shininess=16)
    if "textured" in case:
        texels = rng.uniform(0, 1, (16, 16, 3)).astype(np.float32)
        material = rj.Material(texture=rj.Texture(texels, filter="bilinear"))
    if case == "batches":
        monkeypatch.setattr(pipeline, "_ONE_BATCH_MAX", 0)
        monkeypatch.setattr(pipeline, "_BATCH_FACES", 100)
    args = dict(material=material, shading=shading, two_sided=case == "two-sided",
                blend="over" if case == "over" else None)
    images = []
    for models in (list(stack), [stack]):
        pipe = rj.Pipeline(96, 64, threads=2 if case == "two threads" else 1)
        pipe.view = rj.look_at((0.3, 0.4, 4), (0, 0, 0), (0, 1, 0))
        pipe.projection = rj.perspective(50, 1.5, 0.5, 10)
        pipe.lights = [rj.AmbientLight(0.2), rj.DirectionalLight((-1, -0.5, -1))]
        if case == "phong point light":
            pipe.lights = pipe.lights + [rj.PointLight((0.5, 1.5, 2.0), (0.6, 0.6, 0.6))]
        if case == "lequal":
            pipe.depth_func = "lequal"
        passed = sum(pipe.draw(mesh, model=m, **args) for m in models)
        images.append((pipe.color.copy(), pipe.depth.copy(), passed))
    (color, depth, passed), (color1, depth1, passed1) = images
    assert (depth < 1).mean() > 0.2 and color[..., :3].max() > 0.1     # something drawn
    assert np.array_equal(depth, depth1) and np.array_equal(color, color1)
    assert passed == passed1


def test_copies_are_checked_each():
    pipe = rj.Pipeline(16, 12)
    cube = rj.shapes.cube()
    good = np.array([np.eye(4), rj.translate(0.5, 0, 0)])
    assert pipe.draw(cube, model=np.zeros((0, 4, 4))) == 0
    assert (pipe.depth == 1).all()                               # no copies: nothing drawn
    singular = good.copy()
    singular[1] = rj.scale(1, 0, 1)
    with pytest.raises(ValueError, match=r"model\[1\] is singular"):
        pipe.draw(cube, model=singular)
    not_finite = good.copy()
    not_finite[1, 0, 3] = np.inf
    with pytest.raises(ValueError, match=r"model\[1\] must be finite"):
        pipe.draw(cube, model=not_finite)
    with pytest.raises(ValueError, match=r"model must be a 4x4 matrix or an \(N, 4, 4\)"):
        pipe.draw(cube, model=np.zeros((2, 3, 3)))
    with pytest.raises(ValueError, match="model must be a 4x4 matrix"):
        pipe.draw(cube, model=np.eye(3))
    with pytest.raises(ValueError, match=r"an \(N, 4, 4\) stack of them, got shape \(1, 2"):
        pipe.draw(cube, model=np.zeros((1, 2, 4, 4)))
    many = rj.Mesh(np.eye(3), np.zeros((1 << 20, 3), np.int64))   # 2**31 triangles in all
    with pytest.raises(ValueError, match=r"more than 2\*\*31 - 1"):
        pipe.draw(many, model=np.broadcast_to(np.eye(4), (1 << 11, 4, 4)))
    assert (pipe.depth == 1).all()                               # refused before drawing
    assert pipe.draw(cube, model=good, shading="unlit") > 0


@pytest.mark.parametrize("shading", ["unlit", "gouraud", "phong"])
def test_a_stack_of_one_is_one_draw(shading):
    mesh = rj.shapes.sphere(0.6, 12, 6)
    m = rj.compose(rj.translate(0.2, -0.1, 0), rj.rotate(30, (0, 1, 1)), rj.scale(1, 0.5, 1))
    images = []
    for model in (m, m[None]):
        pipe = rj.Pipeline(48, 36)
        pipe.lights = [rj.DirectionalLight((0, -1, -1))]
        passed = pipe.draw(mesh, model=model, shading=shading)
        images.append((pipe.color.copy(), pipe.depth.copy(), passed))
    assert images[0][2] > 0 and images[0][2] == images[1][2]
    assert np.array_equal(images[0][0], images[1][0])
    assert np.array_equal(images[0][1], images[1][1])
