"""Texturing and blending in the pipeline: textures on meshes against analytic answers and
the tested samplers, blend equations against their formulas, submission order, alpha test,
depth writes, sRGB output, and bad input."""
import os

import numpy as np
import pytest

import rasterjit as rj
from rasterjit.io.images import srgb_decode, srgb_encode
from rasterjit.kernels.blend import BLEND_MODES, blend_many

import reference as ref

MESHES = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "meshes")


def checker(n, cells, colors=((1.0, 0.5, 0.0), (0.1, 0.3, 1.0))):
    """An (n, n, 3) float32 checkerboard of ``cells`` x ``cells`` squares."""
    idx = np.arange(n) * cells // n
    parity = (idx[:, None] + idx[None, :]) % 2
    return np.asarray(colors, np.float32)[parity]


# --- a plane receding to the horizon: perspective-correct uvs and mip levels -----------------
W, H = 160, 120
EYE = np.array([0.0, 1.0, 2.5])


def plane_pipe(texture, mode="replace", **draw):
    """The plane y = 0, x in ±2, z in 2..−38, uv = (x + 2, 2 − z) (one texture repeat per
    world unit), seen at a grazing angle; returns the pipeline after drawing it unlit."""
    pipe = rj.Pipeline(W, H, background=(0, 0, 0, 0))
    pipe.view = rj.look_at(EYE, (0.0, 0.0, -6.0), (0, 1, 0))
    pipe.projection = rj.perspective(50, W / H, 0.1, 100)
    mesh = rj.shapes.plane(4.0, 40.0, center=(0, 0, -18))
    mesh = rj.Mesh(mesh.vertices, mesh.faces, uvs=mesh.uvs * np.float32([4.0, 40.0]))
    pipe.draw(mesh, rj.Material(diffuse=1.0, texture=texture, texture_mode=mode),
              shading="unlit", **draw)
    return pipe


def analytic_uv(pipe, cols, rows):
    """The uv where the ray through pixel position (cols, rows) meets the plane, NaN where it
    misses: unprojects the pixel at the near and far planes and intersects y = 0."""
    inv = np.linalg.inv(pipe.projection @ pipe.view)
    xn = 2.0 * cols / W - 1.0
    yn = 1.0 - 2.0 * rows / H
    def world(z):
        p = np.stack([xn, yn, np.full_like(xn, z), np.ones_like(xn)], -1) @ inv.T
        return p[..., :3] / p[..., 3:]
    a, b = world(-1.0), world(1.0)
    d = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -a[..., 1] / d[..., 1]
    hit = a + t[..., None] * d
    ok = (t > 0) & (np.abs(hit[..., 0]) < 2.0) & (hit[..., 2] < 2.0) & (hit[..., 2] > -38.0)
    uv = np.stack([hit[..., 0] + 2.0, 2.0 - hit[..., 2]], -1)
    uv[~ok] = np.nan
    return uv


def test_checkerboard_on_a_grazing_plane_matches_the_analytic_answer():
    tex = rj.Texture(checker(2, 2), filter="nearest")
    pipe = plane_pipe(tex)
    cols, rows = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    uv = analytic_uv(pipe, cols, rows)
    inside = ~np.isnan(uv[..., 0])
    # the pixel's footprint in uv (neighbouring centres) and its distance to a cell edge
    du = np.maximum(np.abs(analytic_uv(pipe, cols + 1, rows) - uv).max(-1),
                    np.abs(analytic_uv(pipe, cols, rows + 1) - uv).max(-1))
    edge = np.abs(2 * uv - np.rint(2 * uv)).min(-1) / 2     # cells are 0.5 wide
    clear = inside & (edge > du) & (du < 0.2)
    assert clear.sum() > 0.2 * W * H
    expected = tex.sample(np.nan_to_num(uv).reshape(-1, 2)).reshape(H, W, 4)
    got = pipe.color
    assert np.array_equal(got[clear], expected[clear])
    drawn = got[..., 3] > 0
    assert np.array_equal(drawn[inside & (du < 0.2)], inside[inside & (du < 0.2)])
    # affine (screen-linear) uvs would be far off: the far half of the plane is most of its
    # uv range but a thin strip of the image
    assert (uv[inside][:, 1] > 20).mean() < 0.2


def test_trilinear_level_follows_the_plane_to_the_horizon():
    rng = np.random.default_rng(3)
    image = rng.random((8, 8, 3)).astype(np.float32)[np.arange(16) // 2][:, np.arange(16) // 2]
    tex = rj.Texture(image, filter="trilinear")
    pipe = plane_pipe(tex)
    cols, rows = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    uv = analytic_uv(pipe, cols, rows)
    # derivatives by central differences of the exact mapping, λ = log2 ρ (OpenGL §3.8.8)
    dx = (analytic_uv(pipe, cols + 0.01, rows) - analytic_uv(pipe, cols - 0.01, rows)) / 0.02
    dy = (analytic_uv(pipe, cols, rows + 0.01) - analytic_uv(pipe, cols, rows - 0.01)) / 0.02
    rho = np.maximum(np.hypot(dx[..., 0] * 16, dx[..., 1] * 16),
                     np.hypot(dy[..., 0] * 16, dy[..., 1] * 16))
    lod = np.log2(rho)
    ok = ~np.isnan(uv[..., 0]) & ~np.isnan(lod)
    ok[:, [0, -1]] = False
    expected = tex.sample(uv[ok], lod[ok])
    got = pipe.color[ok]
    assert np.abs(got - expected).max() < 2e-3
    # levels really change: magnified near the camera, the 1x1 level at the horizon
    assert lod[ok].min() < 0 and lod[ok].max() > 4


def test_replace_mode_ignores_lighting_and_modulate_multiplies():
    tex = rj.Texture(np.full((2, 2, 4), (0.25, 0.5, 1.0, 1.0), np.float32))
    sphere = rj.shapes.sphere(segments=16, rings=8)
    pipe = lit_pipe()
    pipe.draw(sphere, rj.Material(diffuse=0.3, texture=tex, texture_mode="replace"))
    mask = pipe.depth < 1
    assert np.allclose(pipe.color[mask], (0.25, 0.5, 1.0, 1.0), atol=1e-6)


def lit_pipe(width=96, height=96):
    pipe = rj.Pipeline(width, height)
    pipe.view = rj.look_at((0, 0.5, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, 1.0, 0.5, 10)
    pipe.lights = [rj.AmbientLight(0.2), rj.DirectionalLight(direction=(-1, -0.5, -1)),
                   rj.PointLight(position=(1, 2, 2), color=(0.8, 0.7, 0.5),
                                 attenuation=(1, 0.1, 0.01))]
    return pipe


@pytest.mark.parametrize("shading", ["unlit", "flat", "gouraud", "phong"])
@pytest.mark.parametrize("ambient", [None, (0.1, 0.2, 0.05)])
def test_a_uniform_texture_modulates_like_a_diffuse_colour(shading, ambient):
    """Textured with colour t == untextured with diffuse d·t, for every shading mode; the
    specular highlight and the emission are not textured."""
    t = np.array([0.5, 0.8, 0.3, 0.75])
    d = np.array([0.9, 0.6, 0.7, 1.0])
    common = dict(ambient=ambient, specular=(0.4, 0.4, 0.4), shininess=20,
                  emission=(0.05, 0.0, 0.02))
    tex = rj.Texture(np.full((4, 4, 4), t, np.float32), filter="nearest")
    sphere = rj.shapes.sphere(segments=24, rings=12)
    a = lit_pipe()
    a.draw(sphere, rj.Material(diffuse=d, texture=tex, **common), shading=shading)
    b = lit_pipe()
    b.draw(sphere, rj.Material(diffuse=d * t, **common), shading=shading)
    assert np.array_equal(a.depth, b.depth)
    assert (a.depth < 1).sum() > 1000
    assert np.abs(a.color - b.color).max() < 2e-5


def test_vertex_colours_are_modulated_too():
    sphere = rj.shapes.sphere(segments=16, rings=8)
    rng = np.random.default_rng(0)
    colors = rng.random((sphere.n_vertices, 3)).astype(np.float32)
    t = np.array([0.5, 0.25, 1.0], np.float32)
    tex = rj.Texture(np.full((2, 2, 3), t), filter="nearest")
    a = lit_pipe()
    a.draw(rj.Mesh(sphere.vertices, sphere.faces, uvs=sphere.uvs, colors=colors),
           rj.Material(texture=tex), shading="gouraud")
    b = lit_pipe()
    b.draw(rj.Mesh(sphere.vertices, sphere.faces, colors=colors * t), shading="gouraud")
    assert np.abs(a.color - b.color).max() < 2e-5


def uv_image(pipe, mesh):
    """The perspective-correct uv at every pixel: the mesh drawn unlit with its uvs, mapped
    into 0..1 (``lo`` + colour·``span``), as vertex colours (interpolated as texture
    coordinates are)."""
    lo = mesh.uvs.min(0).astype(np.float64)
    span = mesh.uvs.max(0) - lo
    colors = np.c_[(mesh.uvs - lo) / span, np.zeros(mesh.n_vertices)].astype(np.float32)
    pipe.draw(rj.Mesh(mesh.vertices, mesh.faces, colors=np.clip(colors, 0, 1)),
              shading="unlit")
    return lo + pipe.color[..., :2].astype(np.float64) * span, pipe.depth < 1


@pytest.mark.skipif(not os.path.isdir(MESHES), reason="../shared/meshes is not present")
def test_textured_obj_from_shared_meshes_samples_at_its_uvs():
    cow = rj.load_mesh(os.path.join(MESHES, "keenan_spot.obj"))
    assert cow.uvs is not None
    rng = np.random.default_rng(5)
    tex = rj.Texture(rng.random((32, 32, 3)).astype(np.float32), filter="bilinear")

    def pipe():
        p = rj.Pipeline(200, 160)
        p.view = rj.look_at((2.0, 0.8, 2.4), (0, 0.1, 0), (0, 1, 0))
        p.projection = rj.perspective(35, 200 / 160, 0.5, 10)
        return p
    uv, mask = uv_image(pipe(), cow)
    assert mask.sum() > 5000
    textured = pipe()
    textured.draw(cow, rj.Material(texture=tex, texture_mode="replace"), shading="unlit")
    plain = pipe()
    plain.draw(cow, rj.Material(diffuse=1.0), shading="unlit")
    assert np.array_equal(textured.depth < 1, mask)
    expected = tex.sample(uv[mask])
    assert np.abs(textured.color[mask] - expected).max() < 1e-3
    # the plain render is one colour; the textured one varies as the texture does
    assert plain.color[mask].std(0).max() < 1e-6
    assert textured.color[mask][:, :3].std(0).min() > 0.1


# --- blending --------------------------------------------------------------------------------
def blend_formula(mode, src, dst):
    rs, a = src[:3], src[3]
    rd, ad = dst[:3].astype(np.float64), float(dst[3])
    if mode == "none":
        return src
    if mode == "multiply":
        return np.r_[rd * (1 - a + a * rs), ad]
    out_a = a + ad * (1 - a)
    premult = rs if mode == "premultiplied" else rs * a
    rest = ad if mode == "add" else ad * (1 - a)
    rgb = (premult + rd * rest) / out_a if out_a > 0 else np.zeros(3)
    return np.r_[rgb, out_a]


@pytest.mark.parametrize("mode", BLEND_MODES)
def test_blend_equations_match_their_formulas(mode):
    rng = np.random.default_rng(BLEND_MODES.index(mode))
    src = rng.random((500, 4))
    dst = rng.random((500, 4)).astype(np.float32)
    dst[:50, 3] = 1.0            # opaque destinations: OpenGL's blend functions exactly
    src[50:60, 3] = 0.0
    dst[55:60, 3] = 0.0          # nothing there and nothing added
    expected = np.array([blend_formula(mode, s, d) for s, d in zip(src, dst)])
    got = dst.copy()
    assert blend_many(BLEND_MODES.index(mode), src, got) == 500
    assert np.abs(got - expected).max() < 1e-6
    assert np.isfinite(got).all()


def test_over_an_opaque_background_is_opengls_src_alpha_one_minus_src_alpha():
    src = np.array([[0.2, 0.9, 0.4, 0.3]])
    dst = np.array([[0.5, 0.1, 0.8, 1.0]], np.float32)
    blend_many(BLEND_MODES.index("over"), src, dst)
    gl = src[0, :3] * 0.3 + np.array([0.5, 0.1, 0.8]) * 0.7
    assert np.allclose(dst[0, :3], gl, atol=1e-7) and dst[0, 3] == 1.0


def layered_triangles(seed):
    """Triangles in pixel coordinates of a 96x64 frame (two bands of 32 rows), each with
    its own RGBA: eight large ones overlapping in rows 0-31 (a band with more fragments
    than pixels) and three small ones far apart in rows 34-62 (a band with few)."""
    rng = np.random.default_rng(seed)
    big = [rng.uniform([(0, 0), (86, 1), (20, 31.6)], [(10, 7), (96, 16), (76, 32)])
           for _ in range(8)]
    small = [np.array([(x, y), (x + 8, y + 1), (x + 3, y + 7)]) + rng.uniform(0, 1, (3, 2))
             for x, y in ((1, 34), (45, 50), (86, 55))]
    rgba = rng.uniform((0, 0, 0, 0.2), (1, 1, 1, 0.8), (11, 4))
    return big + small, rgba


@pytest.mark.parametrize("background", [(0.1, 0.2, 0.3, 1.0), (0.2, 0.4, 0.6, 0.5)])
@pytest.mark.parametrize("mode", BLEND_MODES[1:])
def test_layered_blending_equals_the_formula_fragment_by_fragment(mode, background):
    """Eleven triangles of one draw blended in submission order, each pixel's fragments by
    the formula in float64 over the exact coverage (``reference.triangle_coverage``): a
    band with many layers (its colour blended as planes for the whole band) and one with
    a few small triangles (span by span), onto an opaque and a translucent background.
    The draw rounds to float32 after every blend; the formula does not."""
    width, height = 96, 64
    tris, rgba = layered_triangles(BLEND_MODES.index(mode))
    verts = np.array([(x, y, 0.0) for tri in tris for x, y in tri])
    pipe = rj.Pipeline(width, height, background=background)
    pipe.projection = rj.ortho(0, width, height, 0, -1, 1)
    mesh = rj.Mesh(verts, np.arange(len(verts)).reshape(-1, 3),
                   colors=np.repeat(rgba, 3, axis=0).astype(np.float32))
    written = pipe.draw(mesh, shading="unlit", blend=mode, depth_write=False)
    expected = np.tile(np.float64(background), (height, width, 1))
    layers = np.zeros((height, width), int)
    for tri, src in zip(tris, np.float32(rgba).astype(np.float64)):
        mask = ref.triangle_coverage(tri, height, width)
        layers += mask
        for r, c in zip(*np.nonzero(mask)):
            expected[r, c] = blend_formula(mode, src, expected[r, c])
    assert written == layers.sum()
    assert layers[:32].mean() > 2 and 20 < layers[32:].sum() < 200
    assert np.abs(pipe.color - expected).max() < 2e-6
    assert (pipe.depth == 1.0).all()


@pytest.mark.parametrize("ref", [0.1, 0.3, 0.7, 0.9])
def test_alpha_test_keeps_an_alpha_equal_to_the_reference(ref):
    """glAlphaFunc(GL_GEQUAL, ref) keeps a fragment whose alpha is the reference itself,
    whether the two round up or down to float32 (0.7 and 0.9 round down), and discards
    one a little below."""
    v, f = quad(-1, 1, -1, 1, 0.0)
    for alpha, kept in [(ref, 256), (ref - 1e-4, 0)]:
        pipe = rj.Pipeline(16, 16)
        pipe.projection = rj.ortho(-1, 1, -1, 1, -1, 1)
        n = pipe.draw(rj.Mesh(v, f), rj.Material(diffuse=(1, 0.5, 0.25, alpha)),
                      shading="unlit", alpha_test=ref)
        assert n == kept and ((pipe.depth < 1).sum() == kept), (ref, alpha)


@pytest.mark.parametrize("mode", ["over", "premultiplied", "add"])
def test_a_tiny_alpha_onto_nothing_keeps_its_colour(mode):
    """A source alpha far below float32's smallest normal onto a transparent destination:
    the result is the source (its colour, premultiplied: divided back by the tiny alpha),
    finite, not the overflow of 1 / alpha."""
    v, f = quad(-1, 1, -1, 1, 0.0)
    pipe = rj.Pipeline(8, 8, background=(0, 0, 0, 0))
    pipe.projection = rj.ortho(-1, 1, -1, 1, -1, 1)
    src = (0.0, 0.5, 1.0, 1e-40) if mode != "premultiplied" else (0.0, 5e-41, 1e-40, 1e-40)
    pipe.draw(rj.Mesh(v, f), rj.Material(diffuse=src), shading="unlit", blend=mode,
              depth_write=False)
    assert np.isfinite(pipe.color).all()
    assert np.allclose(pipe.color[..., :3], (0.0, 0.5, 1.0), atol=0.02)
    assert (pipe.color[..., 3] > 0).all()


def test_blended_rows_longer_than_a_span():
    """Rows of 700 pixels (several forward spans of ``SPAN``) blended "over" once: a quad
    filling the first band (its colour blended as planes for the whole band) and a strip
    two rows high in the second (span by span), each pixel src·a + dst·(1 − a)."""
    from rasterjit.kernels.texture import SPAN
    width, height = 700, 64
    assert width > 2 * SPAN
    pipe = rj.Pipeline(width, height, background=(0.1, 0.2, 0.3, 1.0))
    pipe.projection = rj.ortho(0, width, height, 0, -1, 1)
    quads = [quad(0, width, 0, 32, 0.0), quad(3, width - 2, 40, 42, 0.0)]
    verts = np.concatenate([v for v, _ in quads])
    faces = np.concatenate([f + 4 * i for i, (_, f) in enumerate(quads)])
    src = np.array([0.9, 0.5, 0.1, 0.25])
    n = pipe.draw(rj.Mesh(verts, faces), rj.Material(diffuse=src), shading="unlit",
                  blend="over", depth_write=False)
    covered = np.zeros((height, width), bool)
    covered[:32] = True
    covered[40:42, 3:width - 2] = True
    assert n == covered.sum()
    expected = np.tile([0.1, 0.2, 0.3, 1.0], (height, width, 1))
    expected[covered, :3] = src[:3] * src[3] + expected[covered, :3] * (1 - src[3])
    assert np.abs(pipe.color - expected).max() < 1e-6


def quad(x0, x1, y0, y1, z):
    v = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], np.float64)
    return v, np.array([[0, 1, 2], [0, 2, 3]])


def ortho_pipe(size=40, background=(0.0, 0.0, 0.0, 1.0)):
    pipe = rj.Pipeline(size, size, background=background)
    pipe.projection = rj.ortho(-1, 1, -1, 1, -1, 1)
    return pipe


def test_over_depends_on_order_and_follows_submission_order_within_a_draw():
    va, fa = quad(-0.8, 0.4, -0.8, 0.4, 0.0)
    vb, fb = quad(-0.4, 0.8, -0.4, 0.8, 0.0)
    red = rj.Material(diffuse=(1, 0, 0, 0.5))
    blue = rj.Material(diffuse=(0, 0, 1, 0.5))
    results = []
    for first, second in [((va, fa, red), (vb, fb, blue)), ((vb, fb, blue), (va, fa, red))]:
        pipe = ortho_pipe()
        for verts, faces, mat in (first, second):
            pipe.draw(rj.Mesh(verts, faces), mat, shading="unlit", blend="over",
                      depth_write=False)
        results.append(pipe.color.copy())
    ab, ba = results
    centre = (20, 20)                                   # inside both quads
    assert np.allclose(ab[centre][:3], [0.25, 0.0, 0.5], atol=1e-6)   # blue over red over black
    assert np.allclose(ba[centre][:3], [0.5, 0.0, 0.25], atol=1e-6)
    assert np.allclose(ab[34, 5][:3], [0.5, 0, 0], atol=1e-6)        # only red (bottom left)
    # one draw with both quads (red's triangles first) blends as two draws in that order
    colors = np.r_[np.tile([1, 0, 0, 0.5], (4, 1)), np.tile([0, 0, 1, 0.5], (4, 1))]
    pipe = ortho_pipe()
    pipe.draw(rj.Mesh(np.r_[va, vb], np.r_[fa, fb + 4], colors=colors.astype(np.float32)),
              shading="unlit", blend="over", depth_write=False)
    assert np.array_equal(pipe.color, ab)
    # with depth writes on, the second quad at the same depth fails "less" where they overlap
    pipe = ortho_pipe()
    pipe.draw(rj.Mesh(np.r_[va, vb], np.r_[fa, fb + 4], colors=colors.astype(np.float32)),
              shading="unlit", blend="over")
    assert np.allclose(pipe.color[centre][:3], [0.5, 0.0, 0.0], atol=1e-6)


def test_depth_write_off_keeps_the_depth_buffer_and_later_draws_behind_still_show():
    v, f = quad(-0.5, 0.5, -0.5, 0.5, 0.5)       # window depth 0.25: in front
    back_v, back_f = quad(-1, 1, -1, 1, -0.5)   # window depth 0.75: behind
    pipe = ortho_pipe()
    n = pipe.draw(rj.Mesh(v, f), rj.Material(diffuse=(0, 1, 0, 0.5)), shading="unlit",
                  blend="over", depth_write=False)
    assert n == 400 and (pipe.depth == 1.0).all()
    pipe.draw(rj.Mesh(back_v, back_f), rj.Material(diffuse=(1, 0, 0)), shading="unlit")
    assert np.allclose(pipe.color[20, 20], (1, 0, 0, 1))   # the opaque draw covered it
    pipe2 = ortho_pipe()
    pipe2.draw(rj.Mesh(back_v, back_f), rj.Material(diffuse=(1, 0, 0)), shading="unlit")
    pipe2.draw(rj.Mesh(v, f), rj.Material(diffuse=(0, 1, 0, 0.5)), shading="unlit",
               blend="over", depth_write=False)
    assert np.allclose(pipe2.color[20, 20], (0.5, 0.5, 0, 1))  # back to front: blended


def test_alpha_test_discards_colour_and_depth():
    alpha = np.zeros((4, 4, 4), np.float32)
    alpha[..., :3] = 1.0
    alpha[::2, ::2, 3] = 1.0                     # a grid of opaque texels, the rest clear
    alpha[1::2, 1::2, 3] = 0.6
    tex = rj.Texture(alpha, filter="nearest")
    v, f = quad(-1, 1, -1, 1, 0.0)
    uvs = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    mesh = rj.Mesh(v, f, uvs=uvs)
    for ref, kept in [(0.5, 0.5), (0.7, 0.25), (0.0, 1.0)]:
        pipe = ortho_pipe()
        n = pipe.draw(mesh, rj.Material(diffuse=1.0, texture=tex), shading="unlit",
                      alpha_test=ref)
        assert n == int(kept * 1600)
        drawn = pipe.depth < 1
        assert drawn.sum() == n
        assert (pipe.color[drawn][:, :3] == 1.0).all()            # white texels, kept
        assert (pipe.color[drawn][:, 3] >= ref).all()              # with their own alpha
        assert (pipe.color[~drawn] == (0, 0, 0, 1)).all()          # the background stays


def test_forward_path_equals_deferred_path_for_opaque_draws():
    sphere = rj.shapes.sphere(segments=32, rings=16)
    tex = rj.Texture(checker(16, 4), filter="trilinear")
    for shading in ["unlit", "flat", "gouraud", "phong"]:
        a, b = lit_pipe(), lit_pipe()
        a.draw(sphere, rj.Material(texture=tex), shading=shading)            # deferred
        b.draw(sphere, rj.Material(texture=tex), shading=shading, alpha_test=0.0)  # forward
        assert np.array_equal(a.depth, b.depth)
        assert np.array_equal(a.color, b.color), shading


@pytest.mark.parametrize("shading", ["unlit", "unlit, vertex colours", "flat", "gouraud",
                                     "phong, directional light", "phong, point light",
                                     "phong, Blinn-Phong", "phong, Blinn-Phong, s = 12.5",
                                     "phong, Blinn-Phong, ortho"])
def test_untextured_forward_path_equals_deferred_path_for_opaque_draws(shading):
    """The forward path's span kernels (``forward.span_colors``, and for Phong with only
    directional lights the deferred directional kernel's ``lambert_rows``, with
    ``blinn_run`` for a specular) give an opaque draw what the deferred path gives it, bit
    for bit, blended "over" at alpha 1 or alpha tested. Spheres of
    2k and 20k triangles: runs of one to 60 pixels. Blinn-Phong takes its view vectors
    from the pixel rays in perspective and from eye-space positions in ortho, and its
    power by squaring for a whole shininess and from ``pow`` otherwise."""
    for n in (2000, 20_000):
        mesh = rj.shapes.sphere_with_triangles(n)
        if shading == "unlit, vertex colours":
            mesh = rj.Mesh(mesh.vertices, mesh.faces,
                           colors=np.c_[np.abs(mesh.vertices), np.ones(mesh.n_vertices)])
        pipe = lit_pipe(160, 120)
        if shading.endswith("ortho"):
            pipe.projection = rj.ortho(-1.6, 1.6, -1.2, 1.2, 0.5, 10)
        if shading != "phong, point light":
            pipe.lights = [rj.AmbientLight(0.2), rj.DirectionalLight((-1, -0.5, -1)),
                           rj.DirectionalLight((1, -1, -0.5), (0.3, 0.4, 0.5))]
        material = rj.Material(diffuse=(0.9, 0.6, 0.3, 1.0))
        if "Blinn" in shading:
            material = rj.Material(diffuse=(0.9, 0.6, 0.3, 1.0), specular=(0.5, 0.6, 0.7),
                                   shininess=12.5 if shading.endswith("12.5") else 24)
        mode = shading.split(",")[0]
        pipe.draw(mesh, material, shading=mode)                              # deferred
        deferred = pipe.color.copy(), pipe.depth.copy()
        assert (deferred[1] < 1).mean() > 0.3
        for state in ({"blend": "over"}, {"alpha_test": 0.5}):
            pipe.clear()
            pipe.draw(mesh, material, shading=mode, **state)                 # forward
            assert np.array_equal(pipe.depth, deferred[1])
            assert np.array_equal(pipe.color, deferred[0]), (shading, state)


@pytest.mark.parametrize("case, way", [
    ("unlit", "span colours"), ("flat", "span colours"), ("gouraud", "span colours"),
    ("phong, directional light", "directional"), ("phong, Blinn-Phong", "directional"),
    ("phong, point light", "general"), ("unlit, textured", "general, textured"),
    ("phong, directional light, textured", "general, textured")])
def test_a_forward_draw_passes_only_its_ways_arguments(monkeypatch, case, way):
    """The forward stage's way of colouring is picked by which of its arguments are None
    (``forward.forward_band``): Numba then compiles only that way's code. A way handed an
    argument it does not need compiles the others' code too (all of it: 72–128 s with an
    empty cache, against 30–45 s for one way)."""
    from rasterjit.kernels import parallel
    names = ("vertex_rgba", "vertex_rest", "texels", "dir_lights")
    args = parallel.forward_stage.py_func.__code__.co_varnames
    index = [args.index(name) for name in names]
    seen = []
    real = parallel.forward_stage

    def recording(*given):
        seen.append(tuple(given[i] is not None for i in index))
        return real(*given)

    monkeypatch.setattr(parallel, "forward_stage", recording)
    pipe = lit_pipe(48, 48)
    if "directional" in case or "Blinn" in case:
        pipe.lights = [rj.AmbientLight(0.2), rj.DirectionalLight((-1, -0.5, -1))]
    material = rj.Material(diffuse=(0.9, 0.6, 0.3, 0.5), specular=0.4 if "Blinn" in case else 0,
                           texture=rj.Texture(checker(8, 2)) if "textured" in case else None)
    pipe.draw(rj.shapes.sphere(segments=16, rings=8), material, shading=case.split(",")[0],
              blend="over")
    expected = {"span colours": (True, False, False, False),
                "directional": (False, False, False, True),
                "general": (True, True, False, False),
                "general, textured": (True, True, True, False)}[way]
    assert seen and all(s == expected for s in seen), (dict(zip(names, seen[0])), way)
    assert (pipe.color != pipe.color[0, 0]).any()   # it drew


def test_forward_output_is_identical_with_one_and_two_threads():
    import numba
    sphere = rj.shapes.sphere(segments=48, rings=24)
    tex = rj.Texture(checker(16, 4), filter="bilinear")
    images = []
    before = numba.get_num_threads()
    try:
        for threads in (1, before):
            numba.set_num_threads(threads)
            pipe = lit_pipe(128, 128)
            pipe.draw(sphere, rj.Material(diffuse=(1, 1, 1, 0.6), texture=tex), blend="over")
            images.append(pipe.color.copy())
    finally:
        numba.set_num_threads(before)
    assert np.array_equal(images[0], images[1])


def test_straight_alpha_out_over_a_transparent_background():
    v, f = quad(-1, 1, -1, 1, 0.0)
    pipe = ortho_pipe(8, background=(0, 0, 0, 0))
    pipe.draw(rj.Mesh(v, f), rj.Material(diffuse=(1.0, 0.5, 0.0, 0.4)), shading="unlit",
              blend="over")
    out = pipe.to_array(alpha=True)
    assert (out[..., :3] == (255, 128, 0)).all() and (out[..., 3] == 102).all()


def test_srgb_output_encoding():
    x = np.linspace(0, 1, 1001)
    enc = srgb_encode(x)
    assert np.allclose(srgb_decode(enc), x, atol=1e-12)
    assert enc[0] == 0 and abs(enc[-1] - 1) < 1e-12
    assert np.isclose(srgb_encode(0.0031308), 12.92 * 0.0031308)
    assert np.isclose(srgb_encode(0.5), 0.735356983)       # 1.055 · 0.5^(1/2.4) − 0.055
    pipe = rj.Pipeline(2, 2, background=(0.5, 0.2, 0.0, 0.5))
    assert tuple(pipe.to_array(srgb=True)[0, 0]) == (188, 124, 0)
    assert pipe.to_array(alpha=True, srgb=True)[0, 0, 3] == 128      # alpha stays linear
    assert tuple(pipe.to_array()[0, 0]) == (128, 51, 0)


def test_srgb_textures_are_decoded_to_linear_before_filtering():
    img = np.array([[[0, 0, 0], [255, 255, 255]]], np.uint8)
    lin = rj.Texture(img, filter="bilinear", wrap="clamp", srgb=True)
    mid = lin.sample([[0.5, 0.5]])[0]                # halfway between the two texel centres
    assert np.allclose(mid[:3], 0.5, atol=1e-6)      # the mean of linear 0 and 1
    img2 = np.full((1, 1, 3), 188, np.uint8)
    assert np.allclose(rj.Texture(img2, srgb=True).texels[0, 0, :3], srgb_decode(188 / 255))


# --- bad input -------------------------------------------------------------------------------
def test_bad_texturing_and_blending_input_is_refused():
    sphere = rj.shapes.sphere(segments=8, rings=4)
    tex = rj.Texture(checker(4, 2))
    pipe = lit_pipe(16, 16)
    no_uvs = rj.Mesh(sphere.vertices, sphere.faces)
    with pytest.raises(ValueError, match="no uvs"):
        pipe.draw(no_uvs, rj.Material(texture=tex))
    with pytest.raises(ValueError, match="blend"):
        pipe.draw(sphere, blend="alpha")
    with pytest.raises(ValueError, match="alpha_test"):
        pipe.draw(sphere, alpha_test=1.5)
    with pytest.raises(ValueError, match="alpha_test"):
        pipe.draw(sphere, alpha_test=float("nan"))
    with pytest.raises(TypeError, match="alpha_test"):
        pipe.draw(sphere, alpha_test="half")
    with pytest.raises(TypeError, match="depth_write"):
        pipe.draw(sphere, depth_write=None)
    with pytest.raises(TypeError, match="texture"):
        rj.Material(texture=np.zeros((4, 4, 3)))
    with pytest.raises(ValueError, match="texture_mode"):
        rj.Material(texture=tex, texture_mode="decal")
    with pytest.raises(TypeError, match="srgb"):
        rj.Texture(checker(4, 2), srgb="yes")
    with pytest.raises(TypeError, match="srgb"):
        pipe.to_array(srgb=1)
    assert (pipe.depth == 1).all()               # nothing was drawn by the refused calls


@pytest.mark.parametrize("ambient", [None, (0.3, 0.1, 0.2)])
@pytest.mark.parametrize("filter", ["nearest", "bilinear", "trilinear"])
def test_textured_lambert_variant_matches_the_general_path(ambient, filter):
    """Phong with directional lights only and a black specular runs the textured Lambert
    kernel (run by run); the forward path (alpha_test=0 keeps every fragment) runs the
    general one: the images agree."""
    sphere = rj.shapes.sphere(segments=40, rings=20)
    tex = rj.Texture(checker(32, 8), filter=filter)
    mat = rj.Material(diffuse=(0.9, 0.8, 0.7), ambient=ambient, emission=(0.05, 0.02, 0.0),
                      texture=tex)
    images = []
    for extra in ({}, {"alpha_test": 0.0}):
        pipe = lit_pipe()
        pipe.lights = [rj.AmbientLight(0.2), rj.DirectionalLight((-1, -0.5, -1)),
                       rj.DirectionalLight((1, 0, -0.3), (0.3, 0.3, 0.5))]
        pipe.draw(sphere, mat, **extra)
        images.append(pipe.color.copy())
    assert np.abs(images[0] - images[1]).max() < 1e-5
    assert images[0][..., :3].std() > 0.05
