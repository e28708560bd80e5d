"""Primitive clipping in homogeneous clip coordinates (before the perspective divide).

Owns the clip planes and the polygon clipper. Planes are written as ``d(p) = plane · p >= 0``
for p = (x, y, z, w):

* near ``z + w >= 0`` and far ``w − z >= 0`` (so every kept point has w > 0 under a
  perspective projection and window depth in [0, 1]);
* a guard band ``|x|, |y| <= g·w``, far outside the viewport, which bounds screen
  coordinates so that fixed-point edge functions cannot overflow (the viewport's own
  edges are never clipped: the rasterizer's bounding box does that exactly);
* the viewport planes ``|x|, |y| <= w`` serve only for trivial rejection.

Clipping is Sutherland–Hodgman (Sutherland & Hodgman 1974; Blinn & Newell 1978 for the
homogeneous form), one plane at a time, into small caller-provided scratch polygons.
"""
from .._jit import kernel

N_CLIP_PLANES = 6          # near, far, guard band left/right/bottom/top
MAX_POLY = 3 + N_CLIP_PLANES


@kernel
def plane_distance(plane, guard, x, y, z, w):
    """Signed distance of (x, y, z, w) to clip plane ``plane`` (0..5); inside when >= 0."""
    if plane == 0:
        return z + w
    if plane == 1:
        return w - z
    if plane == 2:
        return x + guard * w
    if plane == 3:
        return guard * w - x
    if plane == 4:
        return y + guard * w
    return guard * w - y


@kernel
def outcode(guard, x, y, z, w):
    """Bits 0..5: outside clip plane i. Bits 6..9: outside the viewport left/right/bottom/top
    (for rejection only). A non-finite coordinate is outside everything."""
    code = 0
    for plane in range(N_CLIP_PLANES):
        d = plane_distance(plane, guard, x, y, z, w)
        if not d >= 0.0:                    # also true for NaN
            code |= 1 << plane
    if not x >= -w:
        code |= 1 << 6
    if not x <= w:
        code |= 1 << 7
    if not y >= -w:
        code |= 1 << 8
    if not y <= w:
        code |= 1 << 9
    return code


@kernel
def put_on_plane(poly, i, plane, guard):
    """Set the clipped coordinate of the new vertex ``poly[i]`` exactly onto ``plane``.

    Interpolating between far-apart vertices (1e30) loses every digit of the small crossing
    coordinate to cancellation; the plane equation gives it back exactly.
    """
    w = poly[i, 3]
    if plane == 0:
        poly[i, 2] = -w
    elif plane == 1:
        poly[i, 2] = w
    elif plane == 2:
        poly[i, 0] = -guard * w
    elif plane == 3:
        poly[i, 0] = guard * w
    elif plane == 4:
        poly[i, 1] = -guard * w
    else:
        poly[i, 1] = guard * w


@kernel
def clip_polygon(poly, count, scratch, guard, planes_mask):
    """Clip the polygon ``poly[:count]`` ((MAX_POLY, 4) float64) against every plane whose bit
    is set in ``planes_mask``; the result is left in ``poly``. Returns the new vertex count
    (0 when nothing remains). ``scratch`` is a second (MAX_POLY, 4) buffer."""
    for plane in range(N_CLIP_PLANES):
        if not (planes_mask >> plane) & 1 or count == 0:
            continue
        n_out = 0
        for i in range(count):
            j = (i + 1) % count
            di = plane_distance(plane, guard, poly[i, 0], poly[i, 1], poly[i, 2], poly[i, 3])
            dj = plane_distance(plane, guard, poly[j, 0], poly[j, 1], poly[j, 2], poly[j, 3])
            if di >= 0.0:
                for k in range(4):
                    scratch[n_out, k] = poly[i, k]
                n_out += 1
            if (di >= 0.0) != (dj >= 0.0):
                t = di / (di - dj)
                for k in range(4):
                    scratch[n_out, k] = poly[i, k] + t * (poly[j, k] - poly[i, k])
                put_on_plane(scratch, n_out, plane, guard)
                n_out += 1
        for i in range(n_out):
            for k in range(4):
                poly[i, k] = scratch[i, k]
        count = n_out if n_out >= 3 else 0
    return count
