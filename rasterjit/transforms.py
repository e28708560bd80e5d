"""The coordinate-system matrices of the projective pipeline (pure NumPy, no kernels).

Owns the 4x4 matrices that take a point from object coordinates (OCS) through world (WCS),
viewing (VCS), clipping (CCS) and normalized device (NDCS) to device coordinates (DCS):
modelling (``translate``, ``scale``, ``rotate``), viewing (``look_at``), projection
(``perspective``, ``frustum``, ``ortho``) and the viewport map, plus the normal matrix,
composition, validation of user-supplied matrices and a vectorized point transform.

Conventions (DESIGN.md): numpy (4, 4) float64, column vectors,
``p_clip = P @ V @ M @ [x, y, z, 1]``; right-handed world; the camera looks down -z in VCS;
NDC cube [-1, 1]^3; DCS x right, y down, window depth ``z_w = (z_ndc + 1)/2`` in [0, 1].
Each constructor returns the same matrix as its OpenGL 2.1 / GLU 1.3 namesake.

Does not own: the perspective divide, clipping or any per-vertex loop over a mesh (the
vertex stage kernels do that; ``transform_points`` is a convenience for tests and tools).
"""
import functools
import math
import numbers

import numpy as np

from . import _validate as v
from .errors import InputError, InputTypeError

# look_at refuses an up vector within this angle (radians, as sin) of the view direction:
# nearer than that the side vector s = f x up loses most of its significant digits.
_PARALLEL_TOLERANCE = 1e-9
# A square matrix is called singular when, equilibrated (see _relative_determinant), the
# absolute determinant of its unit-length rows is below this: about 4 decimal digits above
# the rounding noise (n·eps ~ 1e-15) of an exactly singular one.
_SINGULAR_TOLERANCE = 1e-12


# ---------------------------------------------------------------- argument helpers
def _number(value, name):
    """A finite Python float (numpy scalars and 0-d arrays accepted, bools refused)."""
    if isinstance(value, (bool, np.bool_)):
        raise InputTypeError(f"{name} must be a number, got {v._describe(value)}")
    if isinstance(value, numbers.Real):
        result = float(value)
    elif isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        result = float(value)
    else:
        raise InputTypeError(f"{name} must be a number, got {v._describe(value)}")
    if not math.isfinite(result):
        raise InputError(f"{name} must be finite, got {result}")
    return result


def _vec3(value, name):
    """A finite (3,) float64 array."""
    arr = v.numeric_array(value, name)
    if arr.shape != (3,):
        raise InputError(f"{name} must be 3 numbers, got shape {arr.shape}")
    arr = arr.astype(np.float64)
    if not np.all(np.isfinite(arr)):
        i = int(np.argmax(~np.isfinite(arr)))
        raise InputError(f"{name} must be finite; {name}[{i}] is {arr[i]}")
    return arr


def _three(x, y, z, names, func):
    """(x, y, z) as a (3,) array from three numbers or from one 3-vector ``x``."""
    if y is None and z is None:
        if np.ndim(x) == 0:
            _number(x, names[0])  # TypeError for a non-number, ValueError for inf/NaN
            raise InputError(f"{func}(x) with one argument needs a 3-vector x, "
                             f"got {v._describe(x)}; pass x, y, z")
        return _vec3(x, names[0])
    if y is None or z is None:
        raise InputTypeError(f"{func} takes x, y and z together or one 3-vector, "
                             f"got y={y!r}, z={z!r}")
    return np.array([_number(x, names[0]), _number(y, names[1]), _number(z, names[2])])


def _unit(vec, name, what="non-zero"):
    """``vec / |vec|``, computed without underflow; ValueError for the zero vector."""
    big = np.max(np.abs(vec))
    if big == 0.0:
        raise InputError(f"{name} must be {what}, got {vec.tolist()}")
    scaled = vec / big
    return scaled / math.sqrt(float(scaled @ scaled))


def _finite_result(m, func):
    if not np.all(np.isfinite(m)):
        raise InputError(f"{func}: these arguments give a matrix with inf/NaN entries "
                         f"(overflow); choose less extreme values")
    return m


def _cos_sin(degrees):
    """cos and sin of an angle in degrees; exact 0/±1 at multiples of 90 degrees."""
    reduced = math.fmod(degrees, 360.0)
    if reduced == math.floor(reduced) and int(reduced) % 90 == 0:
        return {0: (1.0, 0.0), 90: (0.0, 1.0), 180: (-1.0, 0.0),
                270: (0.0, -1.0)}[int(reduced) % 360]
    rad = math.radians(reduced)
    return math.cos(rad), math.sin(rad)


# ---------------------------------------------------------------- validation and products
def as_matrix(m, name):
    """Check a user-supplied 4x4 matrix; return a float64 C-contiguous copy.

    TypeError when ``m`` is not numeric, ValueError when its shape is not (4, 4) or an
    entry is NaN/inf; both messages name ``name``. The pipeline uses this for
    ``pipe.view = <any 4x4>`` and the like.
    """
    arr = v.numeric_array(m, name)
    if arr.shape != (4, 4):
        raise InputError(f"{name} must be a 4x4 matrix, got shape {arr.shape}")
    arr = np.array(arr, dtype=np.float64, order="C", copy=True)
    if not np.isfinite(arr).all():
        r, c = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"{name} must be finite; {name}[{r}, {c}] is {arr[r, c]}")
    return arr


def compose(*matrices):
    """The product of 4x4 matrices from left to right: ``compose(P, V, M) == P @ V @ M``.

    Each argument is checked with :func:`as_matrix` (named ``matrices[i]``); no argument
    gives the identity. ValueError when the product overflows to inf/NaN.
    """
    result = np.eye(4)
    for i, m in enumerate(matrices):
        with np.errstate(over="ignore", invalid="ignore"):
            result = result @ as_matrix(m, f"matrices[{i}]")
    return _finite_result(np.ascontiguousarray(result), "compose")


def _relative_determinant(a):
    """|det| of ``a`` (square, finite) made scale-free: each column divided by its largest
    magnitude, then each row by its largest magnitude and by its length. A diagonal scaling
    never changes whether a matrix is invertible, so the result depends neither on uniform
    or per-axis scale (``scale(1e200)``, ``scale(1, 1, 1e-20)``) nor on the size of a
    translation (``translate(5e7, 0, 0)``, whose last column the column scaling shrinks);
    it is in 0..1 (Hadamard's inequality), 1 for orthogonal rows, 0 with a zero row or
    column or a rank-deficient matrix.

    Every draw checks its model and model-view matrices, and a scene draws the same ones
    frame after frame, so results are kept for the last matrices seen (about 40 us of
    numpy calls each, against 2 us for the look-up)."""
    a = np.asarray(a, dtype=np.float64)
    return _equilibrated_determinant(a.shape, a.tobytes())


@functools.lru_cache(maxsize=1024)
def _equilibrated_determinant(shape, data):
    """``_relative_determinant`` of the float64 matrix of ``shape`` whose bytes are
    ``data``."""
    a = np.frombuffer(data, np.float64).reshape((1,) + shape)
    return float(_relative_determinants(a)[0])


def _relative_determinants(a):
    """``_relative_determinant`` of each matrix of a finite (N, n, n) stack, at once."""
    a = np.array(a, dtype=np.float64)
    cols = np.max(np.abs(a), axis=1, keepdims=True)         # (N, 1, n)
    usable = np.all(cols > 0, axis=(1, 2))                  # else 0: a zero column or row
    a /= np.where(cols > 0, cols, 1.0)
    rows = np.max(np.abs(a), axis=2, keepdims=True)         # (N, n, 1)
    usable &= np.all(rows > 0, axis=(1, 2))
    a /= np.where(rows > 0, rows, 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):   # the zero rows of unusable ones
        a /= np.sqrt(np.einsum("kij,kij->ki", a, a))[:, :, None]   # entries <= 1: no overflow
        det = np.abs(np.linalg.det(a))
    return np.where(usable, det, 0.0)


def _singular(name, rel, m):
    return InputError(f"{name} is singular (not invertible: its scale-free determinant is "
                      f"{rel:.3g}): {np.asarray(m).tolist()}"[:400])


def check_invertible(m, name):
    """Raise InputError "``name`` is singular" when the square finite matrix ``m`` has no
    numerically usable inverse (see :func:`_relative_determinant`: the test is scale- and
    translation-invariant); return ``m``."""
    rel = _relative_determinant(m)
    if not rel >= _SINGULAR_TOLERANCE:
        raise _singular(name, rel, m)
    return m


def check_invertible_stack(stack, name):
    """:func:`check_invertible` for each matrix of a finite (N, n, n) stack at once (the
    first singular one, ``stack[i]``, is named "``name``[i]"); returns ``stack``."""
    rel = _relative_determinants(stack)
    bad = np.flatnonzero(~(rel >= _SINGULAR_TOLERANCE))
    if bad.size:
        raise _singular(f"{name}[{bad[0]}]", rel[bad[0]], stack[bad[0]])
    return stack


def transform_points(m, points):
    """Homogeneous images of 3-D points: (N, 3) -> (N, 4), row i = ``m @ [p_i, 1]``.

    ``m`` is any finite 4x4; ``points`` a finite (N, 3) array (N may be 0). No divide by w.
    """
    m = as_matrix(m, "m")
    pts = v.float_points(points, "points", min_points=0, dims=3)
    return np.ascontiguousarray(pts @ m[:, :3].T + m[:, 3])


def normal_matrix(m):
    """The 3x3 inverse transpose of the upper-left 3x3 of ``m`` (a 3x3 or 4x4 matrix).

    Takes object-space normals to the space ``m`` maps points into, keeping them
    perpendicular to transformed surfaces under non-uniform scale (OpenGL 2.1 spec §2.11.3:
    normals are transformed by the inverse transpose of the model-view matrix's upper-left
    3x3). The result is not normalized; renormalize transformed normals.
    ValueError "m is singular" when that 3x3 has no (numerically usable) inverse.
    """
    arr = v.numeric_array(m, "m")
    if arr.shape not in ((3, 3), (4, 4)):
        raise InputError(f"m must be a 3x3 or 4x4 matrix, got shape {arr.shape}")
    a = np.array(arr[:3, :3], dtype=np.float64)
    if not np.isfinite(a).all():
        raise InputError("m must be finite; its upper-left 3x3 holds NaN or inf")
    return _inverse_transpose(a.tobytes()).copy()


@functools.lru_cache(maxsize=1024)
def _inverse_transpose(data):
    """``normal_matrix`` of the finite 3x3 float64 matrix whose bytes are ``data``, kept
    for the last matrices seen (each draw lit per vertex or pixel asks for its model-view
    matrix's; a scene asks for the same ones frame after frame). Never handed out: the
    caller copies it."""
    return inverse_transposes(np.frombuffer(data, np.float64).reshape(1, 3, 3), "m")[0]


def inverse_transposes(a, name):
    """``normal_matrix`` of each matrix of a finite (N, 3, 3) float64 stack, at once; the
    first that has none is named "``name``" (N = 1) or "``name``[i]"."""
    rel = _relative_determinants(a)
    bad = np.flatnonzero(~(rel >= _SINGULAR_TOLERANCE))
    which = (lambda i: name) if a.shape[0] == 1 else (lambda i: f"{name}[{i}]")
    if bad.size:
        raise InputError(f"{which(bad[0])} is singular (its upper-left 3x3 has scale-free "
                         f"determinant {rel[bad[0]]:.3g}); a normal matrix needs an "
                         f"invertible transform")
    with np.errstate(over="ignore"):
        inverse = np.linalg.inv(a).transpose(0, 2, 1)
    bad = np.flatnonzero(~np.isfinite(inverse).all(axis=(1, 2)))
    if bad.size:
        raise InputError(f"{which(bad[0])}'s upper-left 3x3 is invertible but its inverse "
                         f"overflows float64 (a scale below about 1e-308)")
    return np.ascontiguousarray(inverse)


# ---------------------------------------------------------------- modelling (OCS -> WCS)
def translate(x, y=None, z=None):
    """Translation by (x, y, z): three numbers or one 3-vector ``x``.

    glTranslate (OpenGL 2.1 spec §2.11.2): ``[[1,0,0,x],[0,1,0,y],[0,0,1,z],[0,0,0,1]]``.
    """
    t = _three(x, y, z, ("x", "y", "z"), "translate")
    m = np.eye(4)
    m[:3, 3] = t
    return m


def scale(x, y=None, z=None):
    """Scaling by (x, y, z): one number (uniform), three numbers, or one 3-vector ``x``.

    glScale (OpenGL 2.1 spec §2.11.2): ``diag(x, y, z, 1)``. Zero factors are allowed
    (a flattening projection); :func:`normal_matrix` refuses such matrices.
    """
    if y is None and z is None and np.ndim(x) == 0:
        s = _number(x, "x")
        factors = np.array([s, s, s])
    else:
        factors = _three(x, y, z, ("x", "y", "z"), "scale")
    return np.diag(np.append(factors, 1.0))


def rotate(angle_degrees, axis):
    """Rotation by ``angle_degrees`` about ``axis`` (3 numbers, normalized here).

    Right-handed: counter-clockwise when looking down the axis towards the origin.
    The glRotate matrix (OpenGL 2.1 spec §2.11.2), with (x, y, z) = axis/|axis|,
    c = cos(angle), s = sin(angle)::

        [[x²(1-c)+c,  xy(1-c)-zs, xz(1-c)+ys, 0],
         [yx(1-c)+zs, y²(1-c)+c,  yz(1-c)-xs, 0],
         [zx(1-c)-ys, zy(1-c)+xs, z²(1-c)+c,  0],
         [0,          0,          0,          1]]

    Multiples of 90 degrees use exact cos/sin, so ``rotate(90, (0, 0, 1))`` takes x
    exactly to y. ValueError for a zero axis.
    """
    angle = _number(angle_degrees, "angle_degrees")
    x, y, z = _unit(_vec3(axis, "axis"), "axis")
    c, s = _cos_sin(angle)
    t = 1.0 - c
    m = np.eye(4)
    m[:3, :3] = [[x * x * t + c, x * y * t - z * s, x * z * t + y * s],
                 [y * x * t + z * s, y * y * t + c, y * z * t - x * s],
                 [z * x * t - y * s, z * y * t + x * s, z * z * t + c]]
    return m


def rotate_x(deg):
    """``rotate(deg, (1, 0, 0))``: takes y towards z."""
    return rotate(deg, (1.0, 0.0, 0.0))


def rotate_y(deg):
    """``rotate(deg, (0, 1, 0))``: takes z towards x."""
    return rotate(deg, (0.0, 1.0, 0.0))


def rotate_z(deg):
    """``rotate(deg, (0, 0, 1))``: takes x towards y."""
    return rotate(deg, (0.0, 0.0, 1.0))


# ---------------------------------------------------------------- viewing (WCS -> VCS)
def look_at(eye, target, up):
    """The viewing matrix of a camera at ``eye`` looking at ``target``, ``up`` roughly up.

    gluLookAt (GLU 1.3 spec §4.1 and its reference page):
    f = (target - eye)/|target - eye|, up' = up/|up|, s = f × up', s' = s/|s|, u = s' × f
    (the reference page's matrix uses s unnormalized, which is orthonormal only when up is
    perpendicular to f; the SGI/Mesa GLU implementation normalizes s, as here), then::

        [[ s'0,  s'1,  s'2, 0],
         [ u0,   u1,   u2,  0],      @ translate(-eye)
         [-f0,  -f1,  -f2,  0],
         [ 0,    0,    0,   1]]

    In VCS the eye is the origin, ``target`` lies on -z and ``up`` projects onto +y.
    ValueError naming ``target`` when it equals ``eye``, naming ``up`` when it is zero
    or (within about 1e-9 rad) parallel to the view direction.
    """
    eye = _vec3(eye, "eye")
    target = _vec3(target, "target")
    up = _vec3(up, "up")
    with np.errstate(over="ignore"):
        direction = target - eye
    if not np.all(np.isfinite(direction)):
        raise InputError(f"target - eye overflows (eye={eye.tolist()}, target={target.tolist()})")
    f = _unit(direction, "target", what="different from eye")
    up_n = _unit(up, "up")
    s = np.cross(f, up_n)
    if math.sqrt(float(s @ s)) < _PARALLEL_TOLERANCE:
        raise InputError(f"up must not be parallel to the view direction target - eye "
                         f"(up={up.tolist()}, direction={f.tolist()})")
    s = _unit(s, "up")
    u = np.cross(s, f)
    rot = np.eye(4)
    rot[0, :3], rot[1, :3], rot[2, :3] = s, u, -f
    return _finite_result(rot @ translate(-eye), "look_at")


# ---------------------------------------------------------------- projection (VCS -> CCS)
def _near_far(near, far, positive):
    near = _number(near, "near")
    far = _number(far, "far")
    if positive:
        if near <= 0.0:
            raise InputError(f"near must be > 0, got {near}")
        if far <= near:
            raise InputError(f"far must be greater than near, got near={near}, far={far}")
    elif near == far:
        raise InputError(f"near and far must differ, both are {near}")
    if not math.isfinite(far - near):
        raise InputError(f"far - near overflows (near={near}, far={far})")
    return near, far


def _extent(low, high, low_name, high_name):
    low = _number(low, low_name)
    high = _number(high, high_name)
    if low == high:
        raise InputError(f"{low_name} and {high_name} must differ, both are {low}")
    if not math.isfinite(high - low):
        raise InputError(f"{high_name} - {low_name} overflows "
                         f"({low_name}={low}, {high_name}={high})")
    return low, high


def perspective(fov_y_degrees, aspect, near, far):
    """A perspective projection with vertical field of view ``fov_y_degrees``.

    gluPerspective (GLU 1.3 spec §4.1 and its reference page), with f = cot(fov_y/2)::

        [[f/aspect, 0, 0,                       0                      ],
         [0,        f, 0,                       0                      ],
         [0,        0, (far+near)/(near-far),   2·far·near/(near-far)  ],
         [0,        0, -1,                      0                      ]]

    A view-space point at z = -near maps to z_ndc = -1, at z = -far to +1; a point on the
    top/bottom edge of the field of view to y_ndc = ±1. ``aspect`` is width/height.
    Requires 0 < fov_y_degrees < 180, aspect > 0, 0 < near < far, all finite.
    """
    fov = _number(fov_y_degrees, "fov_y_degrees")
    if not 0.0 < fov < 180.0:
        raise InputError(f"fov_y_degrees must lie strictly between 0 and 180, got {fov}")
    aspect = _number(aspect, "aspect")
    if aspect <= 0.0:
        raise InputError(f"aspect must be > 0, got {aspect}")
    near, far = _near_far(near, far, positive=True)
    c, s = _cos_sin(fov / 2.0)
    f = c / s
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return _finite_result(m, "perspective")


def frustum(left, right, bottom, top, near, far):
    """A perspective projection of the frustum with near-plane window [left, right] x
    [bottom, top] at distance ``near``.

    glFrustum (OpenGL 2.1 spec §2.11.2)::

        [[2n/(r-l), 0,        (r+l)/(r-l),  0           ],
         [0,        2n/(t-b), (t+b)/(t-b),  0           ],
         [0,        0,        -(f+n)/(f-n), -2fn/(f-n)  ],
         [0,        0,        -1,           0           ]]

    Requires left != right, bottom != top, 0 < near < far, all finite.
    """
    left, right = _extent(left, right, "left", "right")
    bottom, top = _extent(bottom, top, "bottom", "top")
    near, far = _near_far(near, far, positive=True)
    m = np.zeros((4, 4))
    m[0, 0] = 2.0 * near / (right - left)
    m[0, 2] = (right + left) / (right - left)
    m[1, 1] = 2.0 * near / (top - bottom)
    m[1, 2] = (top + bottom) / (top - bottom)
    m[2, 2] = -(far + near) / (far - near)
    m[2, 3] = -2.0 * far * near / (far - near)
    m[3, 2] = -1.0
    return _finite_result(m, "frustum")


def ortho(left, right, bottom, top, near, far):
    """A parallel projection of the box [left, right] x [bottom, top] x [-near, -far].

    glOrtho (OpenGL 2.1 spec §2.11.2)::

        [[2/(r-l), 0,       0,        -(r+l)/(r-l)],
         [0,       2/(t-b), 0,        -(t+b)/(t-b)],
         [0,       0,       -2/(f-n), -(f+n)/(f-n)],
         [0,       0,       0,        1           ]]

    ``near`` and ``far`` are distances along -z and may be negative (behind the eye);
    requires left != right, bottom != top, near != far, all finite.
    """
    left, right = _extent(left, right, "left", "right")
    bottom, top = _extent(bottom, top, "bottom", "top")
    near, far = _near_far(near, far, positive=False)
    m = np.eye(4)
    m[0, 0] = 2.0 / (right - left)
    m[0, 3] = -(right + left) / (right - left)
    m[1, 1] = 2.0 / (top - bottom)
    m[1, 3] = -(top + bottom) / (top - bottom)
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return _finite_result(m, "ortho")


# ---------------------------------------------------------------- viewport (NDCS -> DCS)
def viewport(width, height):
    """The map from NDC to device coordinates of a ``width`` x ``height`` image.

    x = (x_ndc + 1)/2·W, y = (1 - y_ndc)/2·H (y down, row 0 at the top), z_w = (z_ndc + 1)/2,
    w unchanged::

        [[W/2, 0,    0,   W/2],
         [0,   -H/2, 0,   H/2],
         [0,   0,    1/2, 1/2],
         [0,   0,    0,   1  ]]

    This is glViewport(0, 0, W, H) with glDepthRange(0, 1) (OpenGL 2.1 spec §2.11.1)
    followed by the flip to a top-row-first image. Because its last row is [0, 0, 0, 1]
    it may also be applied to clip coordinates before the divide.
    ``width`` and ``height`` are positive integers.
    """
    w = v.integer(width, "width", minimum=1)
    h = v.integer(height, "height", minimum=1)
    m = np.eye(4)
    m[0, 0], m[0, 3] = w / 2.0, w / 2.0
    m[1, 1], m[1, 3] = -h / 2.0, h / 2.0
    m[2, 2], m[2, 3] = 0.5, 0.5
    return m
