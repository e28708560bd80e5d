"""Lighting against closed forms and a direct NumPy evaluation of OpenGL's formula."""
import numpy as np
import pytest

import rasterjit as rj

N = 96


def ortho_sphere_pipe(lights, **material):
    pipe = rj.Pipeline(N, N)
    pipe.view = rj.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.ortho(-1.1, 1.1, -1.1, 1.1, 1, 10)
    pipe.lights = lights
    return pipe


def sphere_normals():
    """Unit normals of the unit sphere seen along -z, at every pixel centre, and a mask
    of pixels well inside the silhouette."""
    c = (np.arange(N) + 0.5) / N * 2.2 - 1.1
    x, y = np.meshgrid(c, -c)
    r2 = x * x + y * y
    inside = r2 < 0.9 ** 2
    z = np.sqrt(np.clip(1 - r2, 0, None))
    return np.stack([x, y, z], axis=-1), inside


@pytest.mark.parametrize("shading", ["phong", "gouraud"])
@pytest.mark.parametrize("direction", [(0, 0, -1), (-1, -1, -1), (1, 0, 0), (0.3, -0.2, 0.9)])
def test_lambert_sphere_matches_closed_form(shading, direction):
    ka, kd, light = 0.2, np.array([0.8, 0.6, 0.4]), np.array([1.0, 0.9, 0.8])
    pipe = ortho_sphere_pipe([rj.AmbientLight(ka), rj.DirectionalLight(direction, light)])
    segments = 256 if shading == "gouraud" else 96
    pipe.draw(rj.shapes.sphere(1.0, segments, segments // 2), rj.Material(diffuse=kd),
              shading=shading)
    n, inside = sphere_normals()
    to_light = -np.asarray(direction, float) / np.linalg.norm(direction)
    want = ka * kd + kd * light * np.clip(n @ to_light, 0, None)[..., None]
    got = pipe.color[:, :, :3]
    tol = 1 / 255 if shading == "phong" else 3 / 255
    assert np.abs(got[inside] - want[inside]).max() <= tol


def test_lighting_formula_with_specular_point_and_spot_lights():
    # per-pixel Phong on the sphere vs OpenGL's formula evaluated directly with NumPy
    eye = np.array([0.0, 0.0, 5.0])
    point = rj.PointLight((2, 1, 3), (0.9, 0.8, 0.7), attenuation=(1, 0.1, 0.02))
    spot = rj.SpotLight((0, 3, 2), (0, -1, -0.6), (0.5, 0.5, 0.6), cutoff=35, exponent=4)
    mat = rj.Material(diffuse=(0.7, 0.5, 0.3), specular=(0.5, 0.5, 0.5), shininess=20,
                      emission=(0.05, 0, 0))
    pipe = ortho_sphere_pipe([rj.AmbientLight(0.1), point, spot])
    pipe.draw(rj.shapes.sphere(1.0, 128, 64), mat, shading="phong")
    n, inside = sphere_normals()
    p = n.copy()                                     # on the unit sphere, position = normal
    v = eye - p
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    c = np.full(p.shape, 0.1) * mat.diffuse[:3] + mat.emission[:3]
    for light in (point, spot):
        d = light.position - p
        dist = np.linalg.norm(d, axis=-1, keepdims=True)
        l = d / dist
        att = 1 / (light.attenuation[0] + light.attenuation[1] * dist + light.attenuation[2] * dist ** 2)
        if isinstance(light, rj.SpotLight):
            axis = light.direction / np.linalg.norm(light.direction)
            cos_a = -(l @ axis)[..., None]
            att = att * np.where(cos_a >= np.cos(np.radians(light.cutoff)),
                                 np.clip(cos_a, 0, None) ** light.exponent, 0.0)
        ndotl = np.sum(n * l, axis=-1, keepdims=True)
        h = l + v
        h /= np.linalg.norm(h, axis=-1, keepdims=True)
        ndoth = np.clip(np.sum(n * h, axis=-1, keepdims=True), 0, None)
        c += att * (np.clip(ndotl, 0, None) * mat.diffuse[:3] * light.color
                    + (ndotl > 0) * ndoth ** mat.shininess * mat.specular[:3] * light.color)
    assert np.abs(pipe.color[:, :, :3][inside] - c[inside]).max() < 1.5 / 255


def test_point_light_attenuation_law_on_a_plane():
    # a plane z = 0 facing +z, point light at height h above the centre: intensity at
    # distance d along the plane is kd·(h/r)/(kc + kl·r + kq·r²), r = sqrt(d² + h²)
    h, kd = 1.0, 0.9
    pipe = rj.Pipeline(N, N)
    pipe.view = rj.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.ortho(-4, 4, -4, 4, 1, 10)
    pipe.lights = [rj.PointLight((0, 0, h), 1.0, attenuation=(0.5, 0.3, 0.2))]
    pipe.draw(rj.shapes.grid(8, 8, 4, 4), rj.Material(diffuse=kd), shading="phong")
    c = (np.arange(N) + 0.5) / N * 8 - 4
    x, y = np.meshgrid(c, -c)
    r = np.sqrt(x * x + y * y + h * h)
    want = kd * (h / r) / (0.5 + 0.3 * r + 0.2 * r * r)
    assert np.abs(pipe.color[:, :, 0] - want).max() < 1 / 255
    assert pipe.color[N // 2, N // 2, 0] > 3 * pipe.color[N // 2, 2, 0]


def test_spot_light_is_zero_outside_its_cone():
    pipe = rj.Pipeline(N, N)
    pipe.view = rj.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.ortho(-4, 4, -4, 4, 1, 10)
    pipe.lights = [rj.SpotLight((0, 0, 2), (0, 0, -1), 1.0, cutoff=30, exponent=0)]
    pipe.draw(rj.shapes.grid(8, 8, 4, 4), rj.Material(diffuse=1.0), shading="phong")
    c = (np.arange(N) + 0.5) / N * 8 - 4
    x, y = np.meshgrid(c, -c)
    angle = np.degrees(np.arctan2(np.hypot(x, y), 2.0))
    lit = pipe.color[:, :, 0] > 0
    assert not lit[angle > 30.5].any() and lit[angle < 29.5].all()


def test_headlight_moves_with_the_camera_world_light_does_not():
    sphere = rj.shapes.sphere(1.0, 64, 32)
    images = {}
    for space in ("world", "camera"):
        for eye in ((0, 0, 5), (5, 0, 0)):
            pipe = rj.Pipeline(48, 48)
            pipe.view = rj.look_at(eye, (0, 0, 0), (0, 1, 0))
            pipe.projection = rj.ortho(-1.2, 1.2, -1.2, 1.2, 1, 10)
            pipe.lights = [rj.DirectionalLight((0, 0, -1), 1.0, space=space)]
            pipe.draw(sphere, rj.Material(diffuse=1.0), shading="phong")
            images[space, eye] = pipe.color[:, :, 0].copy()
    # a headlight lights whatever the camera sees head-on: the same image from both eyes
    assert np.abs(images["camera", (0, 0, 5)] - images["camera", (5, 0, 0)]).max() < 0.02
    # the world light shines along -z: seen from +x the sphere is half lit (its left half)
    side = images["world", (5, 0, 0)]
    assert side[24, 8] > 0.5 and side[24, 40] == 0


def test_no_lights_gives_emission_only_and_unlit_ignores_lights():
    pipe = ortho_sphere_pipe([])
    pipe.draw(rj.shapes.sphere(), rj.Material(diffuse=0.8, emission=(0.1, 0.2, 0.3)))
    n, inside = sphere_normals()
    assert np.allclose(pipe.color[:, :, :3][inside], (0.1, 0.2, 0.3), atol=1e-6)
    pipe = ortho_sphere_pipe([rj.DirectionalLight((0, 0, -1))])
    pipe.draw(rj.shapes.sphere(), rj.Material(diffuse=(0.8, 0.1, 0.1)), shading="unlit")
    assert np.allclose(pipe.color[:, :, :3][inside], (0.8, 0.1, 0.1), atol=1e-6)


def test_flat_shading_is_constant_per_face_and_lit():
    pipe = ortho_sphere_pipe([rj.DirectionalLight((0, 0, -1))])
    pipe.draw(rj.shapes.sphere(1.0, 12, 6), rj.Material(diffuse=1.0), shading="flat")
    values = np.unique(np.round(pipe.color[:, :, 0][pipe.depth < 1], 6))
    assert 5 < values.size <= 12 * 5 * 2


def test_no_negative_or_nan_output_for_random_lights():
    rng = np.random.default_rng(30)
    pipe = ortho_sphere_pipe([])
    for _ in range(5):
        lights = [rj.AmbientLight(rng.uniform(0, 0.3)),
                  rj.DirectionalLight(rng.normal(size=3), rng.uniform(0, 2, 3)),
                  rj.PointLight(rng.normal(size=3) * 3, rng.uniform(0, 2, 3),
                                attenuation=rng.uniform(0, 1, 3) + (0.1, 0, 0)),
                  rj.SpotLight(rng.normal(size=3) * 3, rng.normal(size=3), rng.uniform(0, 2, 3),
                               cutoff=rng.uniform(5, 90), exponent=rng.uniform(0, 50))]
        pipe.lights = lights
        pipe.clear()
        pipe.draw(rj.shapes.sphere(1.0, 32, 16),
                  rj.Material(diffuse=rng.uniform(0, 1, 3), specular=rng.uniform(0, 1, 3),
                              shininess=rng.uniform(0, 128)))
        assert np.isfinite(pipe.color).all() and pipe.color.min() >= 0


# --- reflectance models and two-sided lighting ------------------------------------------
from rasterjit.kernels.shade import light_points      # noqa: E402
from rasterjit.lights import pack_lights               # noqa: E402

MODELS = ("blinn-phong", "phong", "oren-nayar", "cook-torrance")


def unit(a):
    return a / np.linalg.norm(a, axis=-1, keepdims=True)


def dot(a, b):
    return np.sum(a * b, axis=-1, keepdims=True)


def kernel_light(normals, points, mat, lights, two_sided=False):
    """``light_points`` with lights given in eye space (view = identity)."""
    packed, ambient = pack_lights(lights, np.eye(4))
    out = np.zeros((len(points), 4))
    model = np.append(ambient, 1.0 if two_sided else 0.0)
    assert light_points(np.ascontiguousarray(normals), np.ascontiguousarray(points),
                        mat.packed(), packed, model, out) == len(points)
    return out


def reference_light(n, p, mat, lights):
    """Each model's formula from its paper, evaluated directly with NumPy (one-sided)."""
    v = unit(-p)
    kd, ks = mat.diffuse[:3], mat.specular[:3]
    ambient = sum((light.color for light in lights if isinstance(light, rj.AmbientLight)),
                  np.zeros(3))
    c = mat.emission[:3] + ambient * kd + np.zeros_like(p)
    sigma = mat.roughness
    for light in lights:
        if isinstance(light, rj.AmbientLight):
            continue
        if isinstance(light, rj.DirectionalLight):
            l, att = unit(-light.direction) + np.zeros_like(p), 1.0
        else:
            d = light.position - p
            dist = np.linalg.norm(d, axis=-1, keepdims=True)
            l = d / dist
            kc, kl, kq = light.attenuation
            att = 1 / (kc + kl * dist + kq * dist ** 2)
        nl = dot(n, l)
        lit = nl > 0
        nl_c = np.clip(nl, 1e-12, 1)
        diffuse = np.clip(nl, 0, None)
        if mat.model == "oren-nayar":
            s2 = sigma ** 2
            a = 1 - 0.5 * s2 / (s2 + 0.33)
            b = 0.45 * s2 / (s2 + 0.09)
            theta_i = np.arccos(np.clip(nl, -1, 1))
            theta_r = np.arccos(np.clip(dot(n, v), 0, 1))
            alpha, beta = np.maximum(theta_i, theta_r), np.minimum(theta_i, theta_r)
            lt, vt = unit(l - nl * n), unit(v - dot(n, v) * n)
            cos_phi = np.clip(dot(lt, vt), 0, None)
            diffuse = diffuse * (a + b * cos_phi * np.sin(alpha) * np.tan(beta))
        h = unit(l + v)
        if mat.model == "blinn-phong":
            spec = np.clip(dot(n, h), 0, None) ** mat.shininess * ks
        elif mat.model == "phong":
            r = 2 * nl * n - l
            spec = np.clip(dot(r, v), 0, None) ** mat.shininess * ks
        elif mat.model == "oren-nayar":
            spec = np.clip(dot(n, h), 0, None) ** mat.shininess * ks
        else:
            alpha = max(sigma ** 2, 1e-3)
            nv = dot(n, v)
            nh = dot(n, h)
            d_ggx = alpha ** 2 / (np.pi * (nh ** 2 * (alpha ** 2 - 1) + 1) ** 2)

            def smith_lambda(cos):
                tan2 = (1 - cos ** 2) / cos ** 2
                return (-1 + np.sqrt(1 + alpha ** 2 * tan2)) / 2

            nv_c = np.clip(nv, 1e-12, 1)
            g = 1 / (1 + smith_lambda(nl_c) + smith_lambda(nv_c))
            f = ks + (1 - ks) * (1 - np.clip(dot(v, h), 0, 1)) ** 5
            spec = np.where(nv > 0, d_ggx * g * f / (4 * nl_c * nv_c) * nl_c, 0.0)
        c = c + np.where(lit, att * (diffuse * kd + spec) * light.color, 0.0)
    return c


def random_surface_points(rng, n):
    normals = unit(rng.normal(size=(n, 3)))
    points = rng.uniform((-2, -2, -8), (2, 2, -2), (n, 3))
    return normals, points


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("roughness", [0.0, 0.3, 0.8, 1.0])
def test_models_match_their_formulas(model, roughness):
    rng = np.random.default_rng(31)
    normals, points = random_surface_points(rng, 400)
    lights = [rj.AmbientLight(0.05), rj.DirectionalLight(rng.normal(size=3), (1, 0.8, 0.6)),
              rj.DirectionalLight(rng.normal(size=3), 0.5),
              rj.PointLight((1, 2, 0), (0.7, 0.9, 1.0), attenuation=(1, 0.05, 0.01))]
    mat = rj.Material(diffuse=(0.7, 0.5, 0.3), specular=(0.6, 0.5, 0.4), shininess=15,
                      emission=(0.02, 0, 0), model=model, roughness=roughness)
    got = kernel_light(normals, points, mat, lights)
    want = reference_light(normals, points, mat, lights)
    # cook-torrance at roughness 0 is a near-delta lobe (D up to 1/(π·1e-6)): relative error
    assert np.allclose(got[:, :3], want, rtol=1e-9, atol=1e-9)
    assert np.allclose(got[:, 3], mat.diffuse[3])


def test_blinn_phong_model_is_unchanged_opengl_lighting():
    rng = np.random.default_rng(32)
    normals, points = random_surface_points(rng, 200)
    lights = [rj.DirectionalLight((-1, -2, -1), 1.0), rj.PointLight((0, 1, 1), 0.8)]
    kw = dict(diffuse=0.6, specular=0.4, shininess=10)
    got = kernel_light(normals, points, rj.Material(**kw), lights)
    # a hand-written Blinn-Phong (OpenGL 2.1 §2.14.1) independent of reference_light
    v = unit(-points)
    want = np.zeros_like(points)
    for light in lights:
        l = (unit(-light.direction) + 0 * points if isinstance(light, rj.DirectionalLight)
             else unit(light.position - points))
        nl = dot(normals, l)
        nh = np.clip(dot(normals, unit(l + v)), 0, None)
        want += np.where(nl > 0, nl * 0.6 + nh ** 10 * 0.4, 0) * light.color
    assert np.allclose(got[:, :3], want, atol=1e-12)


@pytest.mark.parametrize("model", MODELS)
def test_models_give_no_negative_or_nan_output(model):
    rng = np.random.default_rng(33)
    normals, points = random_surface_points(rng, 300)
    # grazing light and view: light directions in the tangent plane of the normal (up to
    # rounding), normals perpendicular to the view direction, normals straight at the light
    tangent = unit(np.cross(normals[:100], rng.normal(size=(100, 3))))
    view_perp = unit(np.cross(unit(-points[100:200]), rng.normal(size=(100, 3))))
    normals = np.concatenate([normals[:100], view_perp, normals[200:]])
    for roughness in (0.0, 1e-6, 0.5, 1.0):
        for shininess in (0.0, 1.0, 128.0):
            mat = rj.Material(diffuse=(1, 1, 1), specular=(1, 0.5, 0), shininess=shininess,
                              model=model, roughness=roughness)
            for k in range(0, 100, 25):
                lights = [rj.DirectionalLight(-tangent[k], 1.0),
                          rj.DirectionalLight(-normals[k], 1.0),
                          rj.PointLight(points[150] + 1e-9, 1.0),      # nearly at a point
                          rj.DirectionalLight(points[150], 1.0)]        # from the eye
                for two_sided in (False, True):
                    out = kernel_light(normals, points, mat, lights, two_sided)
                    assert np.isfinite(out).all() and out.min() >= 0, (roughness, shininess)


def test_oren_nayar_with_zero_roughness_is_lambert():
    rng = np.random.default_rng(34)
    normals, points = random_surface_points(rng, 300)
    lights = [rj.AmbientLight(0.1), rj.DirectionalLight(rng.normal(size=3), 1.0),
              rj.PointLight((0, 2, 0), 0.6)]
    lambert = kernel_light(normals, points, rj.Material(diffuse=(0.9, 0.6, 0.3)), lights)
    oren = kernel_light(normals, points,
                        rj.Material(diffuse=(0.9, 0.6, 0.3), model="oren-nayar", roughness=0),
                        lights)
    assert np.array_equal(lambert, oren)
    # rough: darker than Lambert facing the light, brighter at grazing back-scatter
    rough = kernel_light(normals, points,
                         rj.Material(diffuse=(0.9, 0.6, 0.3), model="oren-nayar", roughness=1),
                         lights)
    assert not np.allclose(rough, lambert)
    # and a rendered sphere: the Lambert fast path and the general path agree
    images = []
    for model in ("blinn-phong", "oren-nayar"):
        pipe = ortho_sphere_pipe([rj.AmbientLight(0.1), rj.DirectionalLight((-1, -1, -1))])
        pipe.draw(rj.shapes.sphere(1.0, 64, 32), rj.Material(model=model, roughness=0.0))
        images.append(pipe.color.copy())
    assert np.abs(images[0] - images[1]).max() < 1e-5


def test_cook_torrance_roughness_broadens_the_highlight():
    peaks, areas = [], []
    for roughness in (0.2, 0.35, 0.5, 0.7, 1.0):
        pipe = ortho_sphere_pipe([rj.DirectionalLight((-0.3, -0.3, -1), 1.0)])
        pipe.draw(rj.shapes.sphere(1.0, 128, 64),
                  rj.Material(diffuse=0, specular=0.9, model="cook-torrance",
                              roughness=roughness))
        spec = pipe.color[:, :, 0][pipe.depth < 1]
        peaks.append(spec.max())
        areas.append(int((spec > 0.5 * spec.max()).sum()))
    assert all(a > b for a, b in zip(peaks, peaks[1:])), peaks
    assert all(a < b for a, b in zip(areas, areas[1:])), areas
    assert peaks[0] > 10 * peaks[-1]


def open_hemisphere():
    """The far half (z < 0) of the unit sphere: seen from +z, a cup showing its inside."""
    sphere = rj.shapes.sphere(1.0, 96, 48)
    centroid_z = sphere.vertices[sphere.faces].mean(axis=1)[:, 2]
    return rj.Mesh(sphere.vertices, sphere.faces[centroid_z < 0], normals=sphere.normals)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_two_sided_lights_the_inside_of_an_open_hemisphere(shading):
    cup = open_hemisphere()
    lit = {}
    for two_sided in (False, True):
        pipe = ortho_sphere_pipe([rj.DirectionalLight((0, 0, -1), 1.0)])   # a headlight
        pipe.draw(cup, rj.Material(diffuse=1.0), shading=shading, two_sided=two_sided)
        lit[two_sided] = pipe.color[:, :, 0][pipe.depth < 1]
    n, inside = sphere_normals()
    assert lit[False].size == lit[True].size == (pipe.depth < 1).sum() > 0.5 * N * N
    assert lit[False].max() < 1e-6                  # one-sided: the outward normals face away
    assert lit[True].mean() > 0.5
    if shading == "phong":
        # the flipped normal of the inside at pixel (x, y) is (x, y, sqrt(1 - r²)): Lambert
        pipe = ortho_sphere_pipe([rj.DirectionalLight((0, 0, -1), 1.0)])
        pipe.draw(cup, rj.Material(diffuse=1.0), two_sided=True)
        assert np.abs(pipe.color[:, :, 0][inside] - n[..., 2][inside]).max() < 1 / 255


def test_two_sided_leaves_front_faces_alone():
    pipe = ortho_sphere_pipe([rj.AmbientLight(0.1), rj.DirectionalLight((-1, -1, -1)),
                              rj.PointLight((1, 1, 3), 0.5)])
    images = []
    for two_sided in (False, True):
        pipe.clear()
        pipe.draw(rj.shapes.sphere(1.0, 48, 24), rj.Material(specular=0.5, model="phong"),
                  two_sided=two_sided)
        images.append(pipe.color[:, :, :3].copy())
    # facing is judged with the local viewer at the eye (0, 0, 5): on the unit sphere
    # n·v > 0 where z > 0.2; nearer the rim two-sided lighting flips the normal
    n, inside = sphere_normals()
    front = inside & (n[..., 2] > 0.3)
    assert np.abs(images[0][front] - images[1][front]).max() < 1e-6
    with pytest.raises(TypeError, match="two_sided"):
        pipe.draw(rj.shapes.sphere(), two_sided="yes")


def test_material_model_and_roughness_are_validated_and_packed():
    mat = rj.Material(model="cook-torrance", roughness=0.25)
    packed = mat.packed()
    assert packed.shape == (17,) and packed[15] == MODELS.index("cook-torrance")
    assert packed[16] == 0.25
    assert rj.Material().model == "blinn-phong" and rj.Material().packed()[15] == 0
    assert rj.Material().roughness == 0.5
    with pytest.raises(ValueError, match="model"):
        rj.Material(model="lambert")
    for bad in (-0.1, 1.5, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="roughness"):
            rj.Material(roughness=bad)
    for bad in (True, "0.5", None, [0.5]):
        with pytest.raises(TypeError, match="roughness"):
            rj.Material(roughness=bad)


def test_scene_keys_for_models_and_two_sided(tmp_path):
    from rasterjit.io import SceneError, render_scene
    base = ('[canvas]\nwidth = 48\nheight = 48\n[camera]\neye = [0, 0, 4]\n'
            '[[light]]\ntype = "directional"\ndirection = [0, 0, -1]\n')
    images = {}
    for name, mesh in {
            "plain": 'shape = "sphere"\n',
            "ct": 'shape = "sphere"\nmaterial = { specular = [0.9, 0.9, 0.9], '
                  'model = "cook-torrance", roughness = 0.3 }\n',
            "one": 'shape = "plane"\nrotate = [[-90, 1, 0, 0]]\n',       # facing away
            "two": 'shape = "plane"\nrotate = [[-90, 1, 0, 0]]\ntwo_sided = true\n'}.items():
        path = tmp_path / f"{name}.toml"
        path.write_text(base + '[[mesh]]\n' + mesh)
        images[name] = render_scene(str(path))
    assert np.abs(images["ct"] - images["plain"]).max() > 0.1       # a highlight
    assert images["one"].max() == 0 and images["two"].max() > 0.5      # lit from behind
    for bad, word in (('model = "wood"', "model"), ("roughness = 2.0", "roughness")):
        path = tmp_path / "bad.toml"
        path.write_text(base + '[[mesh]]\nshape = "sphere"\nmaterial = { ' + bad + ' }\n')
        with pytest.raises(SceneError, match=word):
            render_scene(str(path))


def test_gouraud_and_phong_agree_on_a_fine_sphere_and_differ_on_a_coarse_one():
    lights = [rj.AmbientLight(0.1), rj.DirectionalLight((-1, -1, -1))]
    mat = rj.Material(diffuse=0.7, specular=0.8, shininess=60)
    images = {}
    for segments in (16, 384):
        for shading in ("gouraud", "phong"):
            pipe = ortho_sphere_pipe(lights)
            pipe.draw(rj.shapes.sphere(1.0, segments, segments // 2), mat, shading=shading)
            images[segments, shading] = pipe.color[:, :, 0].copy()
    n, inside = sphere_normals()
    fine = np.abs(images[384, "gouraud"] - images[384, "phong"])[inside].max()
    coarse = np.abs(images[16, "gouraud"] - images[16, "phong"])[inside].max()
    assert fine < 0.03 and coarse > 0.15


@pytest.mark.parametrize("make,word", [
    (lambda: rj.AmbientLight(-0.1), "color"),
    (lambda: rj.DirectionalLight((0, 0, -1), (1, np.nan, 1)), "color"),
    (lambda: rj.DirectionalLight((0, 0, 0)), "direction"),
    (lambda: rj.PointLight((0, 0, np.inf)), "position"),
    (lambda: rj.PointLight((0, 0, 1), attenuation=(0, 0, 0)), "attenuation"),
    (lambda: rj.PointLight((0, 0, 1), attenuation=(1, -1, 0)), "attenuation"),
    (lambda: rj.SpotLight((0, 0, 1), cutoff=95), "cutoff"),
    (lambda: rj.SpotLight((0, 0, 1), cutoff=-1), "cutoff"),
    (lambda: rj.SpotLight((0, 0, 1), exponent=129), "exponent"),
    (lambda: rj.SpotLight((0, 0, 1), direction=(0, 0, 0)), "direction"),
    (lambda: rj.SpotLight(cutoff="30"), "cutoff must be a number"),
    (lambda: rj.SpotLight(cutoff=np.array([30.0])), "cutoff must be a number"),
    (lambda: rj.SpotLight(exponent=None), "exponent must be a number"),
    (lambda: rj.SpotLight(cutoff=True), "cutoff must be a number"),
    (lambda: rj.DirectionalLight(space="screen"), "space"),
    (lambda: rj.Material(model="lambertian"), "model"),
    (lambda: rj.Material(shininess=-1), "shininess"),
])
def test_bad_light_and_material_input_names_the_field(make, word):
    with pytest.raises((ValueError, TypeError), match=word):
        make()


@pytest.mark.parametrize("scale", [1e-200, 1.0, 1e200, 1e-320])
def test_light_directions_of_any_finite_size_light_alike(scale):
    # normalizing (1e-200, 0, -1e-200) underflowed, (1e200, 0, -1e200) overflowed: black
    want = rj.lights.pack_lights([rj.DirectionalLight((1, 0, -1)),
                                  rj.SpotLight(direction=(1, 0, -1))], np.eye(4))[0]
    got = rj.lights.pack_lights([rj.DirectionalLight((scale, 0, -scale)),
                                 rj.SpotLight(direction=(scale, 0, -scale))], np.eye(4))[0]
    np.testing.assert_allclose(got, want, atol=1e-15)
    for view in (rj.scale(1e-300), rj.scale(1e300), rj.rotate(30, (1, 2, 3))):
        packed = rj.lights.pack_lights([rj.DirectionalLight((scale, 0, -scale))], view)[0]
        np.testing.assert_allclose(np.linalg.norm(packed[0, 1:4]), 1.0)
    pipe = ortho_sphere_pipe([rj.DirectionalLight((scale, 0, -scale))])
    pipe.draw(rj.shapes.sphere(), shading="phong")
    assert pipe.to_array()[pipe.height // 2, pipe.width // 2].max() > 100


def test_light_position_beyond_float64_in_eye_space_is_refused():
    pipe = rj.Pipeline(4, 4)
    pipe.view = rj.scale(1e200)
    pipe.lights = [rj.PointLight((1e200, 0, 0))]
    with pytest.raises(ValueError, match=r"lights\[0\] \(PointLight\) is not finite"):
        pipe.draw(rj.shapes.cube())


@pytest.mark.parametrize("make, field, value, word", [
    (rj.Material, "diffuse", (1, 2), "diffuse"),
    (rj.Material, "diffuse", (1, 1, 1, 2), "diffuse alpha"),
    (rj.Material, "shininess", "8", "shininess must be a number"),
    (rj.Material, "roughness", 1.5, "roughness"),
    (rj.Material, "model", "lambertian", "model"),
    (rj.Material, "texture", 3, "texture"),
    (rj.Material, "emission", np.nan, "emission"),
    (rj.DirectionalLight, "direction", (0, 0, 0), "direction"),
    (rj.DirectionalLight, "color", (1, 2), "color"),
    (rj.PointLight, "attenuation", (0, 0, 0), "attenuation"),
    (rj.PointLight, "position", (0, 0), "position"),
    (rj.SpotLight, "cutoff", 120, "cutoff"),
    (rj.SpotLight, "exponent", "a", "exponent must be a number"),
    (rj.AmbientLight, "color", -1, "color"),
])
def test_fields_changed_after_construction_are_checked(make, field, value, word):
    # the packed arrays the kernels read are built from these fields without further checks
    obj = make()
    before = getattr(obj, field)
    with pytest.raises((ValueError, TypeError), match=word):
        setattr(obj, field, value)
    after = getattr(obj, field)
    assert after is before or np.array_equal(after, before)        # left as it was
    with pytest.raises(AttributeError, match="no attribute"):
        obj.colour = (1, 0, 0)                                      # a misspelt field


def test_fields_changed_after_construction_take_effect():
    pipe = rj.Pipeline(48, 36)
    pipe.view = rj.look_at((0, 0, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, 48 / 36, 0.5, 10)
    light = rj.DirectionalLight((0, 0, -1), (1, 1, 1))
    pipe.lights = [light]
    material = rj.Material(diffuse=(0.8, 0.8, 0.8))
    sphere = rj.shapes.sphere(1.0, 32, 16)
    images = []
    for change in (None, ("diffuse", (1.0, 0.0, 0.0)), ("color", (0.0, 1.0, 0.0))):
        if change is not None:
            target = material if change[0] == "diffuse" else light
            setattr(target, *change)
        pipe.clear()
        pipe.draw(sphere, material=material, shading="phong")
        images.append(pipe.color[18, 24, :3].copy())         # the sphere's centre
    assert np.allclose(images[0], images[0][0]) and images[0][0] > 0.5       # grey
    assert images[1][0] > 0.5 and images[1][1] == 0 and images[1][2] == 0    # red diffuse
    assert np.all(images[2] == 0)        # red diffuse under a green light: black


def test_checked_arrays_are_read_only_copies():
    # a field cannot change behind its check: not through the array it was given, nor in place
    given = np.array([0.0, 0.0, -1.0])
    light = rj.DirectionalLight(given)
    given[:] = 0.0                                   # would be the zero vector
    assert light.direction.tolist() == [0.0, 0.0, -1.0]
    with pytest.raises(ValueError, match="read-only"):
        light.direction[2] = np.nan
    material = rj.Material(diffuse=(0.5, 0.5, 0.5))
    with pytest.raises(ValueError, match="read-only"):
        material.diffuse[3] = 7.0                    # alpha outside 0..1
    material.diffuse = (0.25, 0.5, 0.75)             # assigning anew is how to change it
    assert material.diffuse.tolist() == [0.25, 0.5, 0.75, 1.0]


def test_copies_of_lights_and_materials_are_checked_too():
    # copy, deepcopy and pickle restore the fields through the checks: read-only copies
    import copy
    import pickle
    light = rj.SpotLight((0, 0, 3), (0, 0, -1), cutoff=25.0)
    material = rj.Material(diffuse=(0.5, 0.25, 0.75), texture=rj.Texture.checker(4, 16))
    for original in (light, material):
        for clone in (copy.copy(original), copy.deepcopy(original),
                      pickle.loads(pickle.dumps(original))):
            field = "direction" if original is light else "diffuse"
            assert np.array_equal(getattr(clone, field), getattr(original, field))
            with pytest.raises(ValueError, match="read-only"):
                getattr(clone, field)[0] = np.nan


def _state_image(state, mesh):
    """One draw of ``mesh`` in ``state``'s lights, view, projection and draw arguments."""
    pipe = rj.Pipeline(40, 30)
    pipe.view, pipe.projection, pipe.lights = state["view"], state["projection"], state["lights"]
    pipe.draw(mesh, **state["draw"])
    return pipe.color.copy()


def test_kept_shading_state_follows_every_change():
    # A pipeline keeps the packed lights, material and shading variant from draw to draw
    # (Pipeline.eye_lights, _DrawState.shading_state). After each change below, a draw in
    # that pipeline must equal, bit for bit, the same draw in a fresh pipeline.
    sphere = rj.shapes.sphere(1.0, 24, 12)
    light = rj.DirectionalLight((0, 0, -1), (1, 1, 1))
    ambient = rj.AmbientLight((0.1, 0.1, 0.1))
    material = rj.Material(diffuse=(0.8, 0.8, 0.8))
    pipe = rj.Pipeline(40, 30)
    pipe.view = rj.look_at((0, 0, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, 40 / 30, 0.5, 10)
    pipe.lights = [light]
    args = {"material": material, "shading": "phong"}

    def same_list():                       # the pipeline's own list, changed in place
        pipe.lights.append(ambient)

    def spot():
        pipe.lights = [rj.SpotLight((0, 0, 3), (0, 0, -1), cutoff=10.0)]   # the sphere: 19.5°

    def bigger_spot():
        pipe.lights[0].cutoff = 40.0

    def move_view_in_place():
        pipe.view[0, 3] = 0.25

    def specular():
        material.specular = (0.5, 0.5, 0.5)

    def another_material():                # equal values, another object
        args["material"] = rj.Material(diffuse=(0.8, 0.8, 0.8), specular=(0.5, 0.5, 0.5))

    def orthographic():
        pipe.projection = rj.ortho(-2, 2, -1.5, 1.5, 0.5, 10)

    def see_through():
        args.update(shading="phong", blend="over")
        args["material"].diffuse = (0.8, 0.8, 0.8, 0.5)

    changes = [                            # each changes the image, but for two_sided
        lambda: setattr(light, "color", (1.0, 0.2, 0.2)),
        lambda: setattr(light, "direction", (1.0, 0.0, -1.0)),
        same_list,
        lambda: setattr(ambient, "color", (0.0, 0.3, 0.0)),
        lambda: setattr(material, "diffuse", (0.2, 0.4, 0.9)),
        specular,
        lambda: setattr(material, "shininess", 7.5),
        lambda: setattr(material, "model", "phong"),
        another_material,
        orthographic,
        lambda: args.update(shading="gouraud"),
        lambda: args.update(two_sided=True),     # a closed sphere's outside: no change
        lambda: args.update(shading="flat"),
        lambda: args.update(shading="unlit"),
        see_through,
        move_view_in_place,
        spot,
        bigger_spot,
        lambda: setattr(pipe.lights[0], "position", (1.0, 0.0, 2.0)),
    ]
    before = None
    for i, change in enumerate([None] + changes):
        if change is not None:
            change()
        pipe.clear()
        pipe.draw(sphere, **args)
        state = {"view": pipe.view.copy(), "projection": pipe.projection,
                 "lights": list(pipe.lights), "draw": dict(args)}
        want = _state_image(state, sphere)
        assert np.array_equal(pipe.color, want), f"change {i}"
        assert want[..., :3].max() > 0.05, f"change {i}: a black image"
        if change is not None and i != 12:                      # 12: two_sided
            assert not np.array_equal(want, before), f"change {i} changed nothing"
        before = want


def test_kept_shading_state_does_not_keep_a_material_alive():
    # a scene that makes a material (with a texture, perhaps large) per draw must not have
    # the pipeline hold on to every one of them
    import gc
    import weakref
    pipe = rj.Pipeline(32, 24)
    pipe.lights = [rj.DirectionalLight((0, 0, -1))]
    sphere = rj.shapes.sphere(0.8, 16, 8)
    refs, reds = [], []
    for red in (1.0, 0.5, 0.25):
        material = rj.Material(diffuse=(red, 0.0, 0.0))
        pipe.clear()
        pipe.draw(sphere, material=material, shading="phong")
        reds.append(float(pipe.color[12, 16, 0]))
        refs.append(weakref.ref(material))
        del material
    gc.collect()
    assert all(ref() is None for ref in refs)
    assert reds[0] > reds[1] > reds[2] > 0


def test_showcase_microfacet_row_goes_from_glossy_to_rough():
    import os
    from rasterjit.io import render_scene
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    img = render_scene(os.path.join(root, "scenes", "showcase.toml"), width=500, height=260)
    peaks = [img[150:230, x0:x0 + 90].max() for x0 in (8, 106, 205, 303, 400)]
    assert all(a > b for a, b in zip(peaks, peaks[1:])), peaks


@pytest.mark.parametrize("colors", [None, 3, 4])
@pytest.mark.parametrize("two_sided", [False, True])
@pytest.mark.parametrize("follow", [False, True])
def test_gouraud_lambert_vertex_kernel_equals_the_general_one(colors, two_sided, follow):
    """Gouraud's vertex lighting for only directional lights and a black specular
    (``vertex_lighting_lambert``, branch-free, lights outside the vertex loop) gives the
    general kernel's rgba bit for bit: vertex colours or not, the ambient colour following
    the diffuse one or not, two-sided flips, normals facing away from every light."""
    from rasterjit.kernels.shade import vertex_lighting, vertex_lighting_lambert
    rng = np.random.default_rng(17)
    n = 4000
    normals = unit(rng.normal(size=(n, 3))).astype(np.float32)
    eye = rng.uniform([-2, -2, -6], [2, 2, -1], (n, 3))
    vertex_colors = rng.uniform(0, 1, (n, colors or 4)).astype(np.float32)
    mat = rj.Material(diffuse=(0.8, 0.6, 0.4, 0.7), emission=(0.05, 0.0, 0.02),
                      ambient=None if follow else (0.3, 0.2, 0.1))
    lights = [rj.AmbientLight((0.2, 0.25, 0.3)), rj.DirectionalLight((-1, -0.5, -1)),
              rj.DirectionalLight((1, -1, -0.5), (0.3, 0.4, 0.5)),
              rj.DirectionalLight((0, 1, 0.2), (0.9, 0.1, 0.2))]
    packed, ambient = pack_lights(lights, np.eye(4))
    model = np.append(ambient, 1.0 if two_sided else 0.0)
    has = colors is not None
    general, lean = np.zeros((n, 4)), np.zeros((n, 4))
    vertex_lighting(0, n, eye, normals, vertex_colors, has, mat.packed(), packed, model,
                    np.empty(4), general)
    vertex_lighting_lambert(0, n, eye, normals, vertex_colors, has, mat.packed(), packed,
                            model, lean)
    assert np.array_equal(general, lean)
    ndotl = normals @ packed[:, 1:4].T              # each light lights some and not others,
    assert (ndotl > 0).any(axis=0).all() and (ndotl < 0).any(axis=0).all()
    assert 0.2 < (np.sum(normals * eye, axis=1) > 0).mean() < 0.8   # and some face away
