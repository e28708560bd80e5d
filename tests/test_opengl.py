"""The pipeline against real OpenGL (Mesa's llvmpipe through moderngl, headless EGL).

An independent reference: coverage (pixel centres, the fill rule, 8 sub-pixel bits),
interpolated vertex colours, window depth, perspective and near-plane clipping, and per-pixel
lighting against OpenGL 2.1's fixed-function formula written in GLSL. Skipped, with the
reason, where moderngl or a headless EGL llvmpipe context is unavailable.

Where llvmpipe and rasterjit may legitimately differ (measured, then bounded below):
* llvmpipe computes the viewport transform in float32 and snaps (x − 0.5)·256 with
  round-to-even; rasterjit works in float64 and rounds ties up. A vertex within a float32
  rounding of a 1/512-pixel boundary snaps one step (1/256 px) apart, which moves a pixel
  centre closer than √2/256 px to an edge across it. Vertices on the 1/256 grid of a
  power-of-two frame are exact in both: there coverage must match exactly.
* llvmpipe clips triangles that leave the viewport to it (in float32) and re-snaps the
  new vertices, which moves the clipped edges by up to 1/512 px; rasterjit keeps the
  original edges (guard band). Only centres that close to an edge leaving the frame differ.
* A coordinate exactly halfway between two 1/256 steps (an odd multiple of 1/512 px)
  rounds half to even in llvmpipe (SSE cvtps on (x − 0.5)·256) and half up in rasterjit;
  neither OpenGL nor DESIGN.md fixes ties. Not tested here (arbitrary floats hit a tie with
  probability ~0); measured: 137 pixels differ on 91 of 200 triangles made only of ties.
"""
import numpy as np
import pytest

pytest.importorskip("moderngl", reason="moderngl is not installed (pip install moderngl): "
                                       "no OpenGL reference")

import rasterjit as rj                                   # noqa: E402
from rasterjit import glpeer                             # noqa: E402

_REASON = glpeer.available()
if _REASON:
    pytest.skip(f"no llvmpipe OpenGL context: {_REASON}", allow_module_level=True)

SNAP_STEP = np.sqrt(2.0) / 256     # farthest a one-step snap difference moves an edge (px)


def test_context_is_llvmpipe_with_8_subpixel_bits():
    info = glpeer.context().info
    assert "llvmpipe" in info["GL_RENDERER"]
    assert info["GL_SUBPIXEL_BITS"] == 8       # the same snapping as DESIGN.md's


# --- helpers ------------------------------------------------------------------------------
class Pair:
    """One frame size, rendered by both: rasterjit's Pipeline (identity view, the given
    projection) and an llvmpipe Target fed the same clip coordinates."""

    def __init__(self, width, height, projection=None):
        self.width, self.height = width, height
        self.pipe = rj.Pipeline(width, height, background=(0, 0, 0, 0))
        self.pipe.projection = np.eye(4) if projection is None else projection
        self.target = glpeer.Target(width, height, "f4")

    GL_FUNCS = {"less": "<", "lequal": "<=", "greater": ">", "gequal": ">="}

    def draw(self, vertices, faces, colors, depth_func="less", clear_depth=1.0):
        """Draw unlit with vertex colours on both; returns (ours, gl) colour, depth."""
        vertices = np.asarray(vertices, np.float32)
        colors = np.asarray(colors, np.float32)
        self.pipe.depth_func = depth_func
        self.pipe.clear_depth = clear_depth
        self.pipe.clear()
        self.pipe.draw(rj.Mesh(vertices, faces, colors=colors), shading="unlit")
        clip = np.c_[vertices.astype(np.float64), np.ones(len(vertices))] @ self.pipe.projection.T
        self.target.begin((0, 0, 0, 0), self.GL_FUNCS[depth_func], clear_depth)
        glpeer.Triangles(clip, faces, colors).draw()
        self.target.finish_and_read()
        return (self.pipe.color.copy(), self.pipe.depth.copy(), self.target.color_array(),
                self.target.depth_array())

    def coverage(self, ndc_xy):
        """Coverage masks (ours, gl) of one triangle given by NDC (x, y) float32 vertices."""
        v = np.c_[np.asarray(ndc_xy, np.float32), np.zeros(3, np.float32)]
        ours, _, gl, _ = self.draw(v, [[0, 1, 2]], np.ones((3, 4)))
        return ours[:, :, 3] > 0.5, gl[:, :, 3] > 0.5

    def to_ndc(self, px, py):
        """Pixel positions (y down) to NDC float32 (exact for 1/256 px on power-of-two frames)."""
        return np.c_[px / self.width * 2 - 1, 1 - py / self.height * 2].astype(np.float32)

    def window(self, ndc_xy):
        """NDC vertices (float32) to window pixels, y down, float64 (rasterjit's mapping)."""
        v = np.asarray(ndc_xy, np.float64)
        return (v[:, 0] + 1) / 2 * self.width, (1 - v[:, 1]) / 2 * self.height


def edge_distances(px, py, rows, cols):
    """Distance (px) of each pixel centre (rows, cols) to each of the triangle's three edge
    lines: (n, 3)."""
    cx, cy = cols + 0.5, rows + 0.5
    out = np.empty((len(rows), 3))
    for i in range(3):
        ax, ay, bx, by = px[i], py[i], px[(i + 1) % 3], py[(i + 1) % 3]
        cross = (cx - ax) * (by - ay) - (cy - ay) * (bx - ax)
        out[:, i] = np.abs(cross) / np.hypot(bx - ax, by - ay)
    return out


def centres_on_edges(tri, width, height):
    """How many pixel centres of the frame lie exactly on an edge of ``tri`` (pixel
    coordinates on the half-pixel lattice, so this is exact in floating point)."""
    cy, cx = np.mgrid[0:height, 0:width] + 0.5
    on = np.zeros((height, width), bool)
    for i in range(3):
        (ax, ay), (bx, by) = tri[i], tri[(i + 1) % 3]
        cross = (cx - ax) * (by - ay) - (cy - ay) * (bx - ax)
        within = ((cx - ax) * (bx - ax) + (cy - ay) * (by - ay) >= 0) & \
                 ((cx - bx) * (ax - bx) + (cy - by) * (ay - by) >= 0)
        on |= (cross == 0) & within
    return int(on.sum())


def compare_coverage(pair, triangles):
    """Draw each triangle (pixel coordinates, (3, 2)) alone on both; returns covered pixels,
    and for each differing pixel: (triangle index, distances to the three edges)."""
    covered, differing = 0, []
    for k, tri in enumerate(triangles):
        ndc = pair.to_ndc(tri[:, 0], tri[:, 1])
        ours, gl = pair.coverage(ndc)
        covered += int(gl.sum())
        rows, cols = np.nonzero(ours != gl)
        px, py = pair.window(ndc)
        differing += [(k, d) for d in edge_distances(px, py, rows, cols)]
    return covered, differing


def random_triangles(rng, n, lo, hi, size):
    """``n`` triangles with vertices in [lo, hi) (pixel units, per axis), on the 1/256 grid;
    a third of them small (about ``size`` px)."""
    tris = rng.uniform(lo, hi, (n, 3, 2))
    small = rng.uniform(lo, hi, (n // 3, 1, 2)) + rng.uniform(-size, size, (n // 3, 3, 2))
    tris[: n // 3] = np.clip(small, lo, np.asarray(hi) - 1e-3)
    return np.round(tris * 256) / 256


# --- coverage -----------------------------------------------------------------------------
def test_both_snap_vertices_to_1_256_pixel():
    """A left edge through the centres of column 10, its top vertex nudged right by 0.4/256
    px (snaps back: the centres lie on the edge, a left edge, so they are in) or by 0.6/256
    px (snaps to 1/256 px right: they are out). Finer snapping would keep the 0.4 nudge,
    coarser would drop the 0.6 one; OpenGL and rasterjit both show 8 bits."""
    pair = Pair(256, 128)
    for nudge, expected in ((0.4, 18), (0.6, 0)):
        tri = np.array([(10.5 + nudge / 256, 2.0), (10.5, 20.0), (30.0, 11.0)])
        ours, gl = pair.coverage(pair.to_ndc(tri[:, 0], tri[:, 1]))
        assert gl[:, 10].sum() == ours[:, 10].sum() == expected, nudge
        assert np.array_equal(ours, gl)


def test_coverage_matches_exactly_on_the_subpixel_grid():
    """Vertices on the 1/256 grid inside a 256x128 frame: both snap identically, so every
    pixel centre must agree, edges and ties included."""
    pair = Pair(256, 128)
    rng = np.random.default_rng(1)
    tris = random_triangles(rng, 240, (0, 0), (256, 128), 6)
    covered, differing = compare_coverage(pair, tris)
    assert covered > 300_000
    assert differing == [], f"{len(differing)} pixels differ: {differing[:5]}"


def test_fill_rule_matches_on_centres_exactly_on_edges():
    """Vertices on the half-pixel lattice: edges run through pixel centres (horizontal,
    vertical and diagonal), so the tie rule decides many pixels; OpenGL's (llvmpipe's
    top-left rule in its y-up FBO rows) and DESIGN.md's left/bottom rule must agree, for
    both windings, and two triangles sharing an edge must cover it once."""
    pair = Pair(64, 32)
    rng = np.random.default_rng(2)
    tris = np.round(rng.uniform((0, 0), (64, 32), (150, 3, 2)) * 2) / 2
    tris = np.concatenate([tris, tris[:, ::-1]])                # both windings
    quads = [((4.5, 4.5), (40.5, 4.5), (40.5, 28.5), (4.5, 28.5)),
             ((10, 3), (50.5, 8.5), (44, 30.5), (2.5, 20))]
    for q in quads:                                            # both diagonals of each quad
        q = np.array(q)
        tris = np.concatenate([tris, q[[[0, 1, 2], [0, 2, 3], [1, 2, 3], [1, 3, 0]]]])
    covered, differing = compare_coverage(pair, tris)
    assert covered > 40_000
    assert differing == [], f"{len(differing)} pixels differ: {differing[:5]}"
    assert sum(centres_on_edges(tri, 64, 32) for tri in tris) > 500      # ties decided
    # the first quad's two halves: disjoint, and together exactly its 36 x 24 pixels
    q = np.array(quads[0])
    ndc = pair.to_ndc(q[[0, 1, 2], 0], q[[0, 1, 2], 1])
    ndc2 = pair.to_ndc(q[[0, 2, 3], 0], q[[0, 2, 3], 1])
    a_ours, a_gl = pair.coverage(ndc)
    b_ours, b_gl = pair.coverage(ndc2)
    assert not (a_gl & b_gl).any() and not (a_ours & b_ours).any()
    assert ((a_gl | b_gl) == (a_ours | b_ours)).all() and (a_ours | b_ours).sum() == 36 * 24


def test_coverage_float_vertices_differ_only_next_to_edges():
    """Arbitrary float32 vertices in a 480x270 frame: the only differences are pixel
    centres within √2/256 px of an edge (a vertex snapped one step apart, see the module
    docstring); measured 1 such pixel in 1.9M covered here (7 in 10M over 1000 triangles),
    all closer than 0.0016 px to an edge."""
    pair = Pair(480, 270)
    rng = np.random.default_rng(3)
    tris = rng.uniform((0, 0), (480, 270), (200, 3, 2))
    covered, differing = compare_coverage(pair, tris)
    assert covered > 1_500_000
    for k, dist in differing:
        assert dist.min() < SNAP_STEP, (k, dist)
    assert len(differing) <= 1e-5 * covered


def test_coverage_off_screen_vertices_differ_only_next_to_clipped_edges():
    """Vertices up to 3/4 of a frame outside a 256x128 frame (1/256 grid): llvmpipe clips
    to the viewport and re-snaps; differences are confined to centres within 1/256 px of an
    edge with an end outside the frame (measured: 30 pixels in 805k covered here, 100 in
    4.4M over 1000 triangles, all within 0.0015 px of such an edge)."""
    pair = Pair(256, 128)
    rng = np.random.default_rng(4)
    tris = random_triangles(rng, 240, (-96, -48), (352, 176), 40)
    covered, differing = compare_coverage(pair, tris)
    assert covered > 500_000
    for k, dist in differing:
        tri = tris[k]
        outside = (tri[:, 0] < 0) | (tri[:, 0] > 256) | (tri[:, 1] < 0) | (tri[:, 1] > 128)
        leaves = outside | np.roll(outside, -1)        # edge i runs from vertex i to i + 1
        assert (dist[leaves] < 1 / 256).any(), (k, dist, leaves)
    assert len(differing) <= 1e-4 * covered


# --- attributes and depth ---------------------------------------------------------------
@pytest.mark.parametrize("func, clear_depth", [("less", 1.0), ("greater", 0.0),
                                               ("gequal", 0.0)])
def test_vertex_colours_and_depth_with_the_depth_test(func, clear_depth):
    """40 overlapping triangles with random vertex colours and depths, depth test "less"
    (and "greater", "gequal" on a depth buffer cleared to 0: a reversed depth range),
    ortho: the same winner everywhere, colours within 1e-4 (measured 8e-6) and window depth
    within 4e-6 (measured 1.8e-6 max, 6e-8 median: llvmpipe evaluates depth as a float32
    plane anchored at the framebuffer origin and stores 24 bits)."""
    pair = Pair(256, 128)
    rng = np.random.default_rng(5)
    tris = random_triangles(rng, 40, (0, 0), (256, 128), 30)
    ndc = pair.to_ndc(tris[:, :, 0].ravel(), tris[:, :, 1].ravel())
    z = rng.uniform(-0.95, 0.95, (len(ndc), 1)).astype(np.float32)
    colors = rng.uniform(0, 1, (len(ndc), 4))
    ours, our_depth, gl, gl_depth = pair.draw(np.c_[ndc, z], np.arange(len(ndc)).reshape(-1, 3),
                                              colors, func, clear_depth)
    drawn = gl_depth != clear_depth
    assert drawn.mean() > 0.5
    assert np.array_equal(drawn, our_depth != clear_depth)
    assert np.abs(our_depth - gl_depth).max() < 4e-6
    assert np.abs(ours - gl).max() < 1e-4


def test_perspective_interpolation_and_near_plane_clipping():
    """Triangles seen in perspective, many crossing the near plane or behind the camera:
    perspective-correct colours within 1e-4 (measured 1.3e-6) and depth within 1e-5
    (measured 5.9e-6) where both cover; coverage differs only along edges (both clip, in
    float32 there, float64 here; measured 2 pixels of 205k)."""
    w, h = 320, 240
    pair = Pair(w, h, rj.perspective(60, w / h, 0.5, 20))
    rng = np.random.default_rng(6)
    verts = rng.uniform((-3, -3, -9), (3, 3, 2), (60, 3))   # z > -0.5: in front of the near plane
    faces = np.arange(60).reshape(20, 3)
    clip = np.c_[verts, np.ones(60)] @ pair.pipe.projection.T
    behind = clip[:, 2] < -clip[:, 3]
    crossing = behind.reshape(20, 3).any(1) & ~behind.reshape(20, 3).all(1)
    assert crossing.sum() >= 6
    colors = rng.uniform(0, 1, (60, 4))
    total, differ = 0, 0
    for f in faces:                        # one triangle per frame: no depth-test winners
        ours, our_depth, gl, gl_depth = pair.draw(verts[f], [[0, 1, 2]], colors[f])
        ours_in, gl_in = our_depth < 1, gl_depth < 1
        both = ours_in & gl_in
        total += int(gl_in.sum())
        differ += int((ours_in != gl_in).sum())
        assert np.abs(ours[both] - gl[both]).max(initial=0) < 1e-4
        assert np.abs(our_depth[both] - gl_depth[both]).max(initial=0) < 1e-5
    assert total > 100_000
    assert differ <= 1e-4 * total


# --- lighting -----------------------------------------------------------------------------
def lit_sphere_pair(w, h, lights, material, n=20_000):
    """A Phong-shaded sphere drawn by rasterjit, and its llvmpipe twin (float colours)."""
    pipe = rj.Pipeline(w, h, background=(0, 0, 0, 0))
    pipe.view = rj.look_at((0.4, 0.3, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, w / h, 0.5, 10)
    pipe.lights = lights
    mesh = rj.shapes.sphere_with_triangles(n, radius=1.0).with_normals()
    pipe.draw(mesh, material, shading="phong")
    frame = glpeer.lit_frame(pipe, mesh, material, dtype="f4")
    frame.run()
    return pipe, frame


def check_lit(pipe, frame, shader):
    """Same silhouette (up to snapping: vertices transformed in float64 here, float32
    there), linear colours within 1e-4 (float32 shading on both sides) and 8-bit colours
    within 1 where both cover."""
    assert frame.mesh.shader == shader
    target = frame.target
    gl = target.color_array()
    ours_in, gl_in = pipe.depth < 1, target.depth_array() < 1
    both = ours_in & gl_in
    assert both.mean() > 0.3
    assert (ours_in != gl_in).sum() <= 1e-4 * gl_in.sum()
    err = np.abs(pipe.color[both] - gl[both])
    assert err.max() < 1e-4, np.unravel_index(err.argmax(), err.shape)
    gl8 = np.rint(np.clip(gl, 0, 1) * 255).astype(int)
    assert np.abs(pipe.to_array(alpha=True)[both].astype(int) - gl8[both]).max() <= 1


def test_unlit_frame_is_the_twin_of_an_unlit_draw():
    """``glpeer.unlit_frame`` (the triangle-size benchmark's peer) draws what
    ``pipe.draw(mesh, shading="unlit")`` draws: random overlapping triangles with RGB vertex
    colours, depth test less, 8-bit colour; pixels differ only next to edges (measured: 0
    of the 13k covered here)."""
    from rasterjit import bench
    pipe = bench.fill_pipe(192, 108)
    mesh = bench.sized_triangles(400, (1000, 50_000), 192, 108, seed=3)   # 10-500 px here
    frame = glpeer.unlit_frame(pipe, mesh)
    frame.run()
    pipe.draw(mesh, shading="unlit")
    gl = frame.target.color_array()
    covered = pipe.depth < 1
    assert covered.mean() > 0.5
    diff = np.abs(gl[:, :, :3].astype(int) - pipe.to_array()).max(2)
    assert (diff > 1).sum() <= 1e-3 * covered.sum()
    assert np.all(gl[:, :, 3][covered] == 255)
    with pytest.raises(rj.InputError, match="vertex colours"):
        glpeer.unlit_frame(pipe, rj.Mesh(mesh.vertices, mesh.faces))
    with pytest.raises(rj.InputError, match="blend"):
        glpeer.unlit_frame(pipe, mesh, blend="add")


def test_unlit_frame_blended_over_is_the_twin_of_a_blended_draw():
    """``glpeer.unlit_frame(..., blend="over")`` (the blending benchmark's peer) and
    ``pipe.draw(..., blend="over", depth_write=False)``: 60 triangles at alpha 0.2-0.8
    over an opaque background, many layers deep, blended in order by both. llvmpipe rounds
    to 8 bits after each blend, rasterjit at the end (measured: 21 of the 20,736 pixels
    differ by 2 of 255, and one, on an edge, by more)."""
    from rasterjit import bench
    pipe = bench.fill_pipe(192, 108)
    scene = bench.sized_triangles(60, (100_000, 400_000), 192, 108, seed=4)
    rng = np.random.default_rng(4)
    colors = np.c_[rng.uniform(0, 1, (scene.n_vertices, 3)),
                   np.repeat(rng.uniform(0.2, 0.8, 60), 3)]
    mesh = rj.Mesh(scene.vertices, scene.faces, colors=colors)
    frame = glpeer.unlit_frame(pipe, mesh, blend="over")
    frame.run()
    frame.run()                                    # the depth buffer is cleared again
    n = pipe.draw(mesh, shading="unlit", blend="over", depth_write=False)
    assert n > 3 * pipe.width * pipe.height        # layers: every fragment blended
    assert (pipe.depth == 1).all()
    gl = frame.target.color_array()
    diff = np.abs(gl[:, :, :3].astype(int) - pipe.to_array()).max(2)
    assert (diff > 1).sum() <= 3e-3 * diff.size
    assert (diff > 2).sum() <= 3e-4 * diff.size
    assert np.all(gl[:, :, 3] == 255)


def test_lit_sphere_lambert_matches_glsl():
    """The benchmark scene's lighting (per-pixel Lambert, one directional light, scene
    ambient): rasterjit's Lambert variant against the GLSL Lambert shader (measured: colours
    within 6.6e-6, identical 8-bit images)."""
    lights = [rj.AmbientLight((0.1, 0.1, 0.1)), rj.DirectionalLight((-1, -1, -1), (1, 1, 1))]
    check_lit(*lit_sphere_pair(320, 240, lights, rj.Material()), "lambert")


def test_lit_sphere_fixed_function_formula():
    """Directional, point (attenuated), spot and camera-attached lights, Blinn-Phong specular,
    emission and scene ambient, local viewer, per pixel, against OpenGL 2.1's formula in
    GLSL (measured: colours within 7.9e-6, 8-bit images differing by 1 on 0.004 % of the
    pixels)."""
    lights = [rj.AmbientLight((0.15, 0.1, 0.05)),
              rj.DirectionalLight((-1, -0.5, -1), (0.6, 0.6, 0.5)),
              rj.PointLight((2, 1.5, 2), (0.8, 0.5, 0.3), attenuation=(1, 0.1, 0.05)),
              rj.SpotLight((0, 2.5, 1.5), (0, -1, -0.6), (0.4, 0.7, 0.9), cutoff=35,
                           exponent=8, attenuation=(1, 0, 0.02)),
              rj.PointLight((0.5, 0.5, 0), (0.2, 0.2, 0.25), space="camera")]
    material = rj.Material(diffuse=(0.7, 0.6, 0.5), ambient=(0.3, 0.3, 0.4),
                           specular=(0.5, 0.5, 0.5), shininess=24, emission=(0.05, 0, 0.02))
    check_lit(*lit_sphere_pair(320, 240, lights, material), "fixed_function")
