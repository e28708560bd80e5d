"""Tests for rasterjit.transforms: hand-computed cases, the closed forms printed in the
OpenGL 2.1 / GLU 1.3 reference pages (written out again here, independently), properties
with a fixed RNG, scipy's Rotation, and bad input for every function."""
import math

import numpy as np
import pytest

import rasterjit as rj
from rasterjit import transforms as T

RNG_SEED = 20240611
ATOL = 1e-12


def apply(m, p):
    """m @ [p, 1] divided by w (a single point)."""
    q = m @ np.append(np.asarray(p, dtype=float), 1.0)
    return q[:3] / q[3]


# ------------------------------------------------------------------ reference closed forms
def gl_rotate_ref(angle, x, y, z):
    """glRotate's matrix as printed on the glRotate reference page."""
    n = math.sqrt(x * x + y * y + z * z)
    x, y, z = x / n, y / n, z / n
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    return np.array([
        [x * x * (1 - c) + c, x * y * (1 - c) - z * s, x * z * (1 - c) + y * s, 0],
        [y * x * (1 - c) + z * s, y * y * (1 - c) + c, y * z * (1 - c) - x * s, 0],
        [x * z * (1 - c) - y * s, y * z * (1 - c) + x * s, z * z * (1 - c) + c, 0],
        [0, 0, 0, 1]])


def rodrigues(angle, axis):
    """R = I + sin θ K + (1 - cos θ) K², K the cross-product matrix of the unit axis."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = math.radians(angle)
    return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K


def glu_perspective_ref(fovy, aspect, zn, zf):
    f = 1.0 / math.tan(math.radians(fovy) / 2)
    return np.array([[f / aspect, 0, 0, 0],
                     [0, f, 0, 0],
                     [0, 0, (zf + zn) / (zn - zf), 2 * zf * zn / (zn - zf)],
                     [0, 0, -1, 0]])


def gl_frustum_ref(l, r, b, t, n, f):
    return np.array([[2 * n / (r - l), 0, (r + l) / (r - l), 0],
                     [0, 2 * n / (t - b), (t + b) / (t - b), 0],
                     [0, 0, -(f + n) / (f - n), -2 * f * n / (f - n)],
                     [0, 0, -1, 0]])


def gl_ortho_ref(l, r, b, t, n, f):
    return np.array([[2 / (r - l), 0, 0, -(r + l) / (r - l)],
                     [0, 2 / (t - b), 0, -(t + b) / (t - b)],
                     [0, 0, -2 / (f - n), -(f + n) / (f - n)],
                     [0, 0, 0, 1]])


def mesa_look_at_ref(eye, center, up):
    """Mesa GLU's gluLookAt: z = eye - center, x = up × z, y = z × x, all normalized."""
    eye, center, up = (np.asarray(a, float) for a in (eye, center, up))
    z = eye - center
    z /= np.linalg.norm(z)
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = x, y, z
    tr = np.eye(4)
    tr[:3, 3] = -eye
    return m @ tr


# ------------------------------------------------------------------ translate / scale
def test_translate_forms_agree_and_move_points():
    m = T.translate(1, -2, 3.5)
    assert m.dtype == np.float64 and m.shape == (4, 4) and m.flags.c_contiguous
    np.testing.assert_array_equal(m, T.translate([1, -2, 3.5]))
    np.testing.assert_array_equal(m, T.translate(np.array([1, -2, 3.5])))
    np.testing.assert_array_equal(apply(m, [10, 20, 30]), [11, 18, 33.5])
    # a direction (w = 0) is not moved
    np.testing.assert_array_equal(m @ [1, 2, 3, 0], [1, 2, 3, 0])


def test_scale_uniform_three_and_vector():
    np.testing.assert_array_equal(T.scale(2), np.diag([2.0, 2, 2, 1]))
    np.testing.assert_array_equal(T.scale(2, 3, -4), np.diag([2.0, 3, -4, 1]))
    np.testing.assert_array_equal(T.scale([2, 3, -4]), np.diag([2.0, 3, -4, 1]))
    np.testing.assert_array_equal(T.scale(np.float32(0.5)), np.diag([0.5, 0.5, 0.5, 1]))
    np.testing.assert_array_equal(apply(T.scale(2, 3, 4), [1, 1, 1]), [2, 3, 4])


# ------------------------------------------------------------------ rotate
@pytest.mark.parametrize("func,axis,src,dst", [
    (T.rotate_z, (0, 0, 1), (1, 0, 0), (0, 1, 0)),
    (T.rotate_z, (0, 0, 1), (0, 1, 0), (-1, 0, 0)),
    (T.rotate_x, (1, 0, 0), (0, 1, 0), (0, 0, 1)),
    (T.rotate_x, (1, 0, 0), (0, 0, 1), (0, -1, 0)),
    (T.rotate_y, (0, 1, 0), (0, 0, 1), (1, 0, 0)),
    (T.rotate_y, (0, 1, 0), (1, 0, 0), (0, 0, -1)),
])
def test_quarter_turns_are_right_handed_and_exact(func, axis, src, dst):
    np.testing.assert_array_equal(apply(func(90), src), dst)
    np.testing.assert_array_equal(apply(T.rotate(90, axis), src), dst)
    # a longer axis is normalized
    np.testing.assert_array_equal(T.rotate(90, np.multiply(axis, 7.0)), func(90))


def test_rotate_hand_cases():
    # half turn about z negates x and y
    np.testing.assert_array_equal(T.rotate_z(180)[:3, :3], np.diag([-1.0, -1, 1]))
    np.testing.assert_array_equal(T.rotate_z(-90), T.rotate_z(270))
    np.testing.assert_array_equal(T.rotate_x(360), np.eye(4))
    # 120 degrees about (1, 1, 1) cycles the axes x -> y -> z -> x
    m = T.rotate(120, (1, 1, 1))
    np.testing.assert_allclose(apply(m, [1, 0, 0]), [0, 1, 0], atol=ATOL)
    np.testing.assert_allclose(apply(m, [0, 1, 0]), [0, 0, 1], atol=ATOL)
    # 30 degrees about z
    c, s = math.sqrt(3) / 2, 0.5
    np.testing.assert_allclose(apply(T.rotate_z(30), [1, 0, 0]), [c, s, 0], atol=ATOL)
    # the axis itself is fixed
    axis = np.array([0.3, -0.5, 0.8])
    np.testing.assert_allclose(apply(T.rotate(73.0, axis), axis), axis, atol=ATOL)


def test_rotate_matches_gl_reference_page_and_rodrigues():
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(50):
        axis = rng.normal(size=3) * rng.uniform(0.01, 100)
        angle = rng.uniform(-720, 720)
        m = T.rotate(angle, axis)
        np.testing.assert_allclose(m, gl_rotate_ref(angle, *axis), atol=ATOL)
        np.testing.assert_allclose(m[:3, :3], rodrigues(angle, axis), atol=ATOL)


def test_rotation_properties():
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(50):
        axis = rng.normal(size=3)
        angle = rng.uniform(-360, 360)
        m = T.rotate(angle, axis)
        r = m[:3, :3]
        np.testing.assert_allclose(r.T @ r, np.eye(3), atol=ATOL)
        assert abs(np.linalg.det(r) - 1.0) < ATOL
        np.testing.assert_allclose(m @ T.rotate(-angle, axis), np.eye(4), atol=ATOL)
        np.testing.assert_allclose(T.rotate(angle, -axis), T.rotate(-angle, axis), atol=ATOL)
        np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
        np.testing.assert_array_equal(m[:3, 3], [0, 0, 0])


def test_rotate_matches_scipy_rotation():
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    rng = np.random.default_rng(RNG_SEED + 2)
    for _ in range(30):
        axis = rng.normal(size=3)
        angle = rng.uniform(-360, 360)
        unit = axis / np.linalg.norm(axis)
        expected = Rotation.from_rotvec(unit * math.radians(angle)).as_matrix()
        np.testing.assert_allclose(T.rotate(angle, axis)[:3, :3], expected, atol=ATOL)
    # scipy's intrinsic/extrinsic conventions: extrinsic "xyz" = Rz @ Ry @ Rx
    a, b, c = 20.0, -35.0, 110.0
    expected = Rotation.from_euler("xyz", [a, b, c], degrees=True).as_matrix()
    ours = (T.rotate_z(c) @ T.rotate_y(b) @ T.rotate_x(a))[:3, :3]
    np.testing.assert_allclose(ours, expected, atol=ATOL)


# ------------------------------------------------------------------ look_at
def test_look_at_hand_case_default_camera():
    # eye on +z looking at the origin: just a translation by -5 in z
    np.testing.assert_array_equal(T.look_at([0, 0, 5], [0, 0, 0], [0, 1, 0]),
                                  T.translate(0, 0, -5))


def test_look_at_takes_eye_to_origin_and_target_onto_minus_z():
    rng = np.random.default_rng(RNG_SEED + 3)
    for _ in range(30):
        eye, target, up = rng.normal(size=(3, 3)) * 10
        m = T.look_at(eye, target, up)
        np.testing.assert_allclose(apply(m, eye), 0, atol=1e-10)
        t = apply(m, target)
        np.testing.assert_allclose(t[:2], 0, atol=1e-10)
        assert t[2] == pytest.approx(-np.linalg.norm(target - eye), rel=1e-12)
        # up projects onto +y (in the y-z plane of VCS, with y > 0)
        u = m[:3, :3] @ up
        assert abs(u[0]) < 1e-10 and u[1] > 0
        r = m[:3, :3]
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=ATOL)
        assert np.linalg.det(r) == pytest.approx(1.0, abs=ATOL)
        np.testing.assert_allclose(m, mesa_look_at_ref(eye, target, up), atol=1e-10)


def test_look_at_from_the_side():
    # eye on +x looking at the origin with y up: the view direction is world -x and
    # world +z is on the camera's left, so VCS x = -world z
    m = T.look_at([3, 0, 0], [0, 0, 0], [0, 1, 0])
    np.testing.assert_allclose(apply(m, [0, 0, 1]), [-1, 0, -3], atol=ATOL)
    np.testing.assert_allclose(apply(m, [0, 2, 0]), [0, 2, -3], atol=ATOL)


# ------------------------------------------------------------------ perspective / frustum
def test_perspective_maps_near_far_and_fov_edges():
    fov, aspect, n, f = 60.0, 1.5, 0.5, 20.0
    p = T.perspective(fov, aspect, n, f)
    half = math.tan(math.radians(fov / 2))
    for z, z_ndc in ((-n, -1.0), (-f, 1.0)):
        d = -z
        np.testing.assert_allclose(apply(p, [0, 0, z]), [0, 0, z_ndc], atol=ATOL)
        # fov edges: y = ±d·tan(fov/2) -> y_ndc = ±1; x = ±d·tan·aspect -> x_ndc = ±1
        np.testing.assert_allclose(apply(p, [0, d * half, z])[1], 1.0, atol=ATOL)
        np.testing.assert_allclose(apply(p, [0, -d * half, z])[1], -1.0, atol=ATOL)
        np.testing.assert_allclose(apply(p, [d * half * aspect, 0, z])[0], 1.0, atol=ATOL)
        np.testing.assert_allclose(apply(p, [-d * half * aspect, 0, z])[0], -1.0, atol=ATOL)
    # w_clip is the distance in front of the eye
    assert (p @ [0, 0, -7, 1])[3] == 7
    # depth is monotonic in distance
    zs = -np.linspace(n, f, 50)
    depth = [apply(p, [0, 0, z])[2] for z in zs]
    assert np.all(np.diff(depth) > 0)


def test_perspective_90_degrees_hand_matrix():
    expected = np.array([[1.0, 0, 0, 0], [0, 1, 0, 0], [0, 0, -11 / 9, -20 / 9], [0, 0, -1, 0]])
    np.testing.assert_allclose(T.perspective(90, 1, 1, 10), expected, atol=ATOL)


def test_perspective_and_frustum_match_reference_pages():
    rng = np.random.default_rng(RNG_SEED + 4)
    for _ in range(30):
        fov = rng.uniform(1, 179)
        aspect = rng.uniform(0.2, 5)
        n = rng.uniform(0.01, 10)
        f = n + rng.uniform(0.01, 1000)
        np.testing.assert_allclose(T.perspective(fov, aspect, n, f),
                                   glu_perspective_ref(fov, aspect, n, f), rtol=1e-12, atol=ATOL)
        l, b = rng.uniform(-5, 0, size=2)
        r, t = rng.uniform(0.1, 5, size=2)
        np.testing.assert_allclose(T.frustum(l, r, b, t, n, f),
                                   gl_frustum_ref(l, r, b, t, n, f), rtol=1e-12, atol=ATOL)
        # the symmetric frustum is the perspective with the matching fov and aspect
        top = n * math.tan(math.radians(fov) / 2)
        right = top * aspect
        np.testing.assert_allclose(T.frustum(-right, right, -top, top, n, f),
                                   T.perspective(fov, aspect, n, f), rtol=1e-12, atol=ATOL)


def test_frustum_maps_near_window_corners_to_cube_corners():
    l, r, b, t, n, f = -1.0, 3.0, -2.0, 0.5, 2.0, 9.0
    p = T.frustum(l, r, b, t, n, f)
    for x, sx in ((l, -1), (r, 1)):
        for y, sy in ((b, -1), (t, 1)):
            np.testing.assert_allclose(apply(p, [x, y, -n]), [sx, sy, -1], atol=ATOL)
            # the same ray at the far plane
            k = f / n
            np.testing.assert_allclose(apply(p, [x * k, y * k, -f]), [sx, sy, 1], atol=ATOL)


# ------------------------------------------------------------------ ortho
def test_ortho_maps_box_corners_to_cube_corners():
    l, r, b, t, n, f = -4.0, 2.0, 1.0, 3.0, -1.0, 5.0
    o = T.ortho(l, r, b, t, n, f)
    for x, sx in ((l, -1), (r, 1)):
        for y, sy in ((b, -1), (t, 1)):
            for z, sz in ((-n, -1), (-f, 1)):
                np.testing.assert_allclose(apply(o, [x, y, z]), [sx, sy, sz], atol=ATOL)
    np.testing.assert_array_equal(o[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(T.ortho(-1, 1, -1, 1, 1, -1), np.eye(4))


def test_ortho_matches_reference_page():
    rng = np.random.default_rng(RNG_SEED + 5)
    for _ in range(30):
        l, r, b, t, n, f = rng.uniform(-100, 100, size=6)
        np.testing.assert_allclose(T.ortho(l, r, b, t, n, f), gl_ortho_ref(l, r, b, t, n, f),
                                   rtol=1e-12, atol=ATOL)


# ------------------------------------------------------------------ viewport
def test_viewport_maps_ndc_corners_with_y_flipped():
    W, H = 640, 480
    vp = T.viewport(W, H)
    np.testing.assert_array_equal(apply(vp, [-1, 1, -1]), [0, 0, 0])      # top-left, near
    np.testing.assert_array_equal(apply(vp, [1, -1, 1]), [W, H, 1])       # bottom-right, far
    np.testing.assert_array_equal(apply(vp, [-1, -1, 0]), [0, H, 0.5])    # bottom-left
    np.testing.assert_array_equal(apply(vp, [0, 0, 0]), [W / 2, H / 2, 0.5])
    # the centre of pixel (c, r) comes from x_ndc = (2(c+0.5)/W - 1), y_ndc = 1 - 2(r+0.5)/H
    c, r = 3, 5
    ndc = [2 * (c + 0.5) / W - 1, 1 - 2 * (r + 0.5) / H, 0]
    np.testing.assert_allclose(apply(vp, ndc)[:2], [c + 0.5, r + 0.5], atol=1e-9)
    # affine: applying it to clip coordinates before the divide gives the same result
    clip = np.array([0.3, -0.2, 0.1, 2.0])
    after = vp @ clip
    np.testing.assert_allclose(after[:3] / after[3], apply(vp, clip[:3] / clip[3]), atol=ATOL)


def test_full_pipeline_lands_on_expected_pixel():
    W, H = 200, 100
    P = T.perspective(90, W / H, 1, 100)
    V = T.look_at([0, 0, 10], [0, 0, 0], [0, 1, 0])
    M = T.translate(0, 0, 5)                 # object origin at world z = 5, 5 units away
    clip = P @ V @ M @ [0, 5, 0, 1]          # 5 up at distance 5: on the top fov edge
    ndc = clip[:3] / clip[3]
    win = apply(T.viewport(W, H), ndc)
    np.testing.assert_allclose(win[:2], [W / 2, 0], atol=1e-9)   # top centre of the image
    assert 0 < win[2] < 1
    np.testing.assert_allclose(T.compose(P, V, M), P @ V @ M, atol=0)


# ------------------------------------------------------------------ normal_matrix
def test_normal_matrix_keeps_normals_perpendicular():
    rng = np.random.default_rng(RNG_SEED + 6)
    for _ in range(30):
        m = (T.translate(rng.normal(size=3)) @ T.rotate(rng.uniform(-180, 180), rng.normal(size=3))
             @ T.scale(rng.uniform(0.1, 10, size=3)) @ T.rotate(rng.uniform(0, 90), rng.normal(size=3)))
        nm = T.normal_matrix(m)
        assert nm.shape == (3, 3) and nm.flags.c_contiguous
        np.testing.assert_array_equal(nm, T.normal_matrix(m[:3, :3]))
        normal = rng.normal(size=3)
        tangent = np.cross(normal, rng.normal(size=3))       # perpendicular to the normal
        assert abs(normal @ tangent) < 1e-9
        n2, t2 = nm @ normal, m[:3, :3] @ tangent
        assert abs(n2 @ t2) < 1e-9 * np.linalg.norm(n2) * np.linalg.norm(t2)
    # while the plain matrix does not keep them perpendicular under non-uniform scale
    m = T.scale(1, 4, 1)
    normal, tangent = np.array([1.0, 1, 0]), np.array([1.0, -1, 0])
    assert (m[:3, :3] @ normal) @ (m[:3, :3] @ tangent) != 0
    assert (T.normal_matrix(m) @ normal) @ (m[:3, :3] @ tangent) == 0


def test_normal_matrix_hand_cases():
    np.testing.assert_allclose(T.normal_matrix(T.scale(2, 4, 0.5)), np.diag([0.5, 0.25, 2]))
    r = T.rotate(37, (1, 2, 3))
    np.testing.assert_allclose(T.normal_matrix(r), r[:3, :3], atol=ATOL)  # rotation: itself
    np.testing.assert_array_equal(T.normal_matrix(T.translate(1, 2, 3)), np.eye(3))
    # a tiny but well-conditioned uniform scale is not "singular"
    np.testing.assert_allclose(T.normal_matrix(T.scale(1e-200)), np.eye(3) * 1e200)


@pytest.mark.parametrize("m", [
    T.translate(5e7, 0, 0), T.translate(1e300, -1e300, 0), T.scale(1e200), T.scale(1e-300),
    T.scale(1, 1, 1e-20), T.look_at((0, 0, 1e8), (0, 0, 0), (0, 1, 0)),
    T.perspective(45, 1, 1e-6, 1e12), T.ortho(-1e9, 1e9, -1, 1, -1, 1),
    np.array([[1, 1e8, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),   # a large shear
    T.rotate(33, (1, 2, 3)) @ T.scale(1e150, 1e-150, 1)])
def test_well_conditioned_transforms_are_invertible(m):
    # a 4x4 condition number > 1e15 once refused these (the size of a translation or a
    # scale does not make a matrix singular)
    assert T.check_invertible(m, "view") is m
    assert np.isfinite(T.normal_matrix(m)).all()
    pipe = rj.Pipeline(4, 4)
    pipe.view = pipe.projection = m             # the pipeline's check is the same
    with pytest.raises(ValueError, match="model is singular"):
        pipe.draw(rj.shapes.cube(), model=m @ T.scale(1, 1, 0))


@pytest.mark.parametrize("m", [
    T.scale(0, 1, 1), T.scale(1e200, 1e200, 0), np.ones((4, 4)), np.zeros((4, 4)),
    np.diag([1, 1, 1, 0.0]), T.rotate(20, (0, 1, 0)) @ T.scale(1, 0, 1) @ T.translate(3, 4, 5),
    np.array([[1, 2, 3, 0], [2, 4, 6 + 1e-15, 0], [0, 0, 1, 0], [0, 0, 0, 1]])])
def test_singular_transforms_are_refused(m):
    with pytest.raises(ValueError, match="view is singular"):
        T.check_invertible(m, "view")


def test_invertibility_is_judged_on_the_matrix_as_it_is_now():
    # results are kept per matrix (by its values): a matrix changed in place after a check
    # is judged again, and matrices equal in value share a result
    m = T.rotate(30, (1, 0, 0)) @ T.translate(1, 2, 3)
    assert T.check_invertible(m, "model") is m
    m[2] = 0.0                                   # now flattens space
    with pytest.raises(ValueError, match="model is singular"):
        T.check_invertible(m, "model")
    with pytest.raises(ValueError, match="m is singular"):
        T.normal_matrix(m)
    m[2] = (0, 0, 1, 0)
    assert T.check_invertible(m, "model") is m
    assert np.allclose(T.normal_matrix(m) @ m[:3, :3].T, np.eye(3))
    pipe = rj.Pipeline(4, 4)
    for model in (m, np.diag([1.0, 1.0, 0.0, 1.0]), m):
        if model[2, 2] == 0:
            with pytest.raises(ValueError, match="model is singular"):
                pipe.draw(rj.shapes.cube(), model=model)
        else:
            pipe.draw(rj.shapes.cube(), model=model)


# ------------------------------------------------------------------ compose / as_matrix / points
def test_compose_left_to_right():
    a, b, c = T.rotate_x(30), T.translate(1, 2, 3), T.scale(2, 1, 3)
    np.testing.assert_array_equal(T.compose(a, b, c), a @ b @ c)
    np.testing.assert_array_equal(T.compose(a), a)
    np.testing.assert_array_equal(T.compose(), np.eye(4))
    # order matters: translate then rotate differs from rotate then translate
    assert not np.allclose(T.compose(a, b), T.compose(b, a))
    assert T.compose([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]).dtype == np.float64


def test_as_matrix_copies_and_converts():
    src = np.arange(16, dtype=np.int32).reshape(4, 4)
    out = T.as_matrix(src, "view")
    assert out.dtype == np.float64 and out.flags.c_contiguous and out.flags.writeable
    np.testing.assert_array_equal(out, src)
    out[0, 0] = 99
    assert src[0, 0] == 0
    f64 = np.asfortranarray(np.eye(4))
    res = T.as_matrix(f64, "view")
    assert res.flags.c_contiguous and not np.shares_memory(res, f64)
    np.testing.assert_array_equal(T.as_matrix(np.eye(4, dtype=np.float32).tolist(), "m"), np.eye(4))


def test_transform_points_is_m_times_homogeneous():
    rng = np.random.default_rng(RNG_SEED + 7)
    m = rng.normal(size=(4, 4))
    pts = rng.normal(size=(20, 3))
    out = T.transform_points(m, pts)
    assert out.shape == (20, 4) and out.dtype == np.float64 and out.flags.c_contiguous
    expected = np.array([m @ np.append(p, 1.0) for p in pts])
    np.testing.assert_allclose(out, expected, rtol=1e-13, atol=1e-13)
    assert T.transform_points(m, np.empty((0, 3))).shape == (0, 4)
    np.testing.assert_array_equal(T.transform_points(T.translate(1, 2, 3), [[0, 0, 0]]),
                                  [[1, 2, 3, 1]])


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("call,exc,words", [
    (lambda: T.translate("a"), TypeError, "x"),
    (lambda: T.translate(1.0), ValueError, "3-vector"),
    (lambda: T.translate(1, 2), TypeError, "z"),
    (lambda: T.translate(1, "b", 3), TypeError, "y"),
    (lambda: T.translate(1, 2, math.nan), ValueError, "z must be finite"),
    (lambda: T.translate([1, 2]), ValueError, "x must be 3"),
    (lambda: T.translate([1, 2, math.inf]), ValueError, "x[2]"),
    (lambda: T.translate(True, 1, 2), TypeError, "x must be a number"),
    (lambda: T.scale(None), TypeError, "x"),
    (lambda: T.scale(math.inf), ValueError, "x must be finite"),
    (lambda: T.scale(1, 2, None), TypeError, "z"),
    (lambda: T.scale([[1, 2, 3]]), ValueError, "x must be 3"),
    (lambda: T.scale(["a", "b", "c"]), TypeError, "x"),
    (lambda: T.rotate(30, (0, 0, 0)), ValueError, "axis must be non-zero"),
    (lambda: T.rotate(30, (0, 0)), ValueError, "axis"),
    (lambda: T.rotate(math.nan, (0, 0, 1)), ValueError, "angle_degrees"),
    (lambda: T.rotate("30", (0, 0, 1)), TypeError, "angle_degrees"),
    (lambda: T.rotate(30, "z"), TypeError, "axis"),
    (lambda: T.rotate_x(math.inf), ValueError, "angle_degrees"),
    (lambda: T.rotate_y(None), TypeError, "angle_degrees"),
    (lambda: T.rotate_z([90]), TypeError, "angle_degrees"),
    (lambda: T.look_at([1, 2, 3], [1, 2, 3], [0, 1, 0]), ValueError, "target"),
    (lambda: T.look_at([0, 0, 5], [0, 0, 0], [0, 0, 1]), ValueError, "up must not be parallel"),
    (lambda: T.look_at([0, 0, 5], [0, 0, 0], [0, 0, -3]), ValueError, "up must not be parallel"),
    (lambda: T.look_at([0, 0, 5], [0, 0, 0], [0, 0, 0]), ValueError, "up must be non-zero"),
    (lambda: T.look_at([0, 0, math.nan], [0, 0, 0], [0, 1, 0]), ValueError, "eye"),
    (lambda: T.look_at([0, 0, 5], [0, 0], [0, 1, 0]), ValueError, "target"),
    (lambda: T.look_at([0, 0, 5], [0, 0, 0], "up"), TypeError, "up"),
    (lambda: T.perspective(0, 1, 1, 10), ValueError, "fov_y_degrees"),
    (lambda: T.perspective(180, 1, 1, 10), ValueError, "fov_y_degrees"),
    (lambda: T.perspective(-10, 1, 1, 10), ValueError, "fov_y_degrees"),
    (lambda: T.perspective(math.nan, 1, 1, 10), ValueError, "fov_y_degrees"),
    (lambda: T.perspective(60, 0, 1, 10), ValueError, "aspect"),
    (lambda: T.perspective(60, -1, 1, 10), ValueError, "aspect"),
    (lambda: T.perspective(60, math.inf, 1, 10), ValueError, "aspect"),
    (lambda: T.perspective(60, 1, 0, 10), ValueError, "near"),
    (lambda: T.perspective(60, 1, -1, 10), ValueError, "near"),
    (lambda: T.perspective(60, 1, 2, 2), ValueError, "far"),
    (lambda: T.perspective(60, 1, 2, 1), ValueError, "far"),
    (lambda: T.perspective(60, 1, 1, math.inf), ValueError, "far"),
    (lambda: T.perspective("60", 1, 1, 10), TypeError, "fov_y_degrees"),
    (lambda: T.perspective(60, None, 1, 10), TypeError, "aspect"),
    (lambda: T.perspective(1e-320, 1, 1, 10), ValueError, "perspective"),
    (lambda: T.frustum(1, 1, -1, 1, 1, 10), ValueError, "left and right"),
    (lambda: T.frustum(-1, 1, 2, 2, 1, 10), ValueError, "bottom and top"),
    (lambda: T.frustum(-1, 1, -1, 1, 0, 10), ValueError, "near"),
    (lambda: T.frustum(-1, 1, -1, 1, 5, 1), ValueError, "far"),
    (lambda: T.frustum(-1, 1, -1, math.nan, 1, 10), ValueError, "top"),
    (lambda: T.frustum(-1, "1", -1, 1, 1, 10), TypeError, "right"),
    (lambda: T.frustum(0, 1e-320, -1, 1, 1, 10), ValueError, "frustum"),
    (lambda: T.look_at([1e308, 0, 0], [-1e308, 0, 0], [0, 1, 0]), ValueError, "target - eye"),
    (lambda: T.ortho(-1e308, 1e308, -1, 1, 1, 10), ValueError, "right - left overflows"),
    (lambda: T.ortho(-1, 1, -1, 1, -1e308, 1e308), ValueError, "far - near overflows"),
    (lambda: T.ortho(1, 1, -1, 1, 1, 10), ValueError, "left and right"),
    (lambda: T.ortho(-1, 1, 3, 3, 1, 10), ValueError, "bottom and top"),
    (lambda: T.ortho(-1, 1, -1, 1, 2, 2), ValueError, "near and far"),
    (lambda: T.ortho(-1, 1, -1, 1, math.inf, 2), ValueError, "near"),
    (lambda: T.ortho([0], 1, -1, 1, 1, 2), TypeError, "left"),
    (lambda: T.viewport(0, 10), ValueError, "width"),
    (lambda: T.viewport(10, -1), ValueError, "height"),
    (lambda: T.viewport(10.5, 10), TypeError, "width"),
    (lambda: T.viewport(10, True), TypeError, "height"),
    (lambda: T.normal_matrix(T.scale(1, 0, 1)), ValueError, "m is singular"),
    (lambda: T.normal_matrix(np.ones((4, 4))), ValueError, "m is singular"),
    (lambda: T.normal_matrix(np.eye(2)), ValueError, "m must be a 3x3 or 4x4"),
    (lambda: T.normal_matrix(np.full((3, 3), math.nan)), ValueError, "m must be finite"),
    (lambda: T.normal_matrix("m"), TypeError, "m"),
    (lambda: T.compose(np.eye(4), np.eye(3)), ValueError, "matrices[1]"),
    (lambda: T.compose(np.eye(4), "x"), TypeError, "matrices[1]"),
    (lambda: T.compose(np.full((4, 4), 1e200), np.full((4, 4), 1e200)), ValueError, "overflow"),
    (lambda: T.as_matrix(np.eye(3), "view"), ValueError, "view must be a 4x4"),
    (lambda: T.as_matrix([[1, 2], [3]], "view"), TypeError, "view"),
    (lambda: T.as_matrix(np.eye(4, dtype=bool), "projection"), TypeError, "projection"),
    (lambda: T.as_matrix(np.eye(4) * 1j, "model"), TypeError, "model"),
    (lambda: T.as_matrix(np.diag([1, 1, math.nan, 1]), "view"), ValueError, "view[2, 2]"),
    (lambda: T.as_matrix(None, "view"), TypeError, "view"),
    (lambda: T.transform_points(np.eye(3), [[0, 0, 0]]), ValueError, "m must be a 4x4"),
    (lambda: T.transform_points(np.eye(4), [[0, 0]]), ValueError, "points must have shape"),
    (lambda: T.transform_points(np.eye(4), [0, 0, 0]), ValueError, "points must have shape"),
    (lambda: T.transform_points(np.eye(4), [[0, math.nan, 0]]), ValueError, "points"),
    (lambda: T.transform_points(np.eye(4), [["a", "b", "c"]]), TypeError, "points"),
])
def test_bad_input(call, exc, words):
    with pytest.raises(exc) as info:
        call()
    assert words in str(info.value)
