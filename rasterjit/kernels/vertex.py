"""Vertex stage: object-space vertices to clip space, outcodes, window coordinates, eye space.

Owns per-vertex transforms (OpenGL 2.1 spec §2.11: p_clip = P·V·M·p, p_eye = V·M·p, eye-space
normals by the inverse transpose of the upper 3x3 of V·M), and, for every vertex inside all
clip planes, the perspective divide, viewport transform and 1/256-pixel snap that triangle
setup would otherwise repeat for each of the ~6 faces sharing the vertex. The kernels work on
views of one chunk of vertices (indexed from 0, which keeps Numba's wraparound checks out
of the loops), so each worker (``parallel.vertex_stage``) takes chunks of its own.
"""
import math

import numpy as np

from .._jit import kernel
from .clip import outcode
from .interp import snap
from .setup import window_point


@kernel
def transform_positions(positions, mvp, guard, width, height, clip, screen, win_z):
    """For the vertices of ``positions`` (V, 3): clip coordinates into ``clip`` (V, 4)
    float64, and into ``screen`` (V, 3) int32 the snapped window position (x, y) and the
    clip outcode; window depth into ``win_z`` (V,). The window position is (0, 0) and the
    depth unspecified for a vertex outside a clip plane (setup clips its faces). Position
    and outcode share a row: setup reads them together, one cache line a vertex less (the
    14M dragon's vertices are far apart in memory).

    Flat 1-D indexing and the matrix held in scalars (not reloaded after every store) keep
    the loop tight, and the window point is computed for every vertex then selected, with
    no branch (500k vertices: 6.2 -> 2.5 ms on one thread)."""
    m00, m01, m02, m03 = mvp[0, 0], mvp[0, 1], mvp[0, 2], mvp[0, 3]
    m10, m11, m12, m13 = mvp[1, 0], mvp[1, 1], mvp[1, 2], mvp[1, 3]
    m20, m21, m22, m23 = mvp[2, 0], mvp[2, 1], mvp[2, 2], mvp[2, 3]
    m30, m31, m32, m33 = mvp[3, 0], mvp[3, 1], mvp[3, 2], mvp[3, 3]
    pos = positions.reshape(-1)
    out = clip.reshape(-1)
    xyc = screen.reshape(-1)
    for i in range(positions.shape[0]):
        x = float(pos[3 * i])
        y = float(pos[3 * i + 1])
        z = float(pos[3 * i + 2])
        cx = m00 * x + m01 * y + m02 * z + m03
        cy = m10 * x + m11 * y + m12 * z + m13
        cz = m20 * x + m21 * y + m22 * z + m23
        cw = m30 * x + m31 * y + m32 * z + m33
        out[4 * i] = cx
        out[4 * i + 1] = cy
        out[4 * i + 2] = cz
        out[4 * i + 3] = cw
        code = outcode(guard, cx, cy, cz, cw)
        inside = code & 63 == 0
        wx, wy, wz = window_point(cx, cy, cz, cw, width, height)
        xyc[3 * i] = np.int32(snap(wx if inside else 0.0))
        xyc[3 * i + 1] = np.int32(snap(wy if inside else 0.0))
        xyc[3 * i + 2] = code
        win_z[i] = wz


@kernel
def transform_eye(positions, mv, eye):
    """Eye coordinates of the vertices of ``positions`` (V, 3) into ``eye`` (V, 3) float64."""
    m00, m01, m02, m03 = mv[0, 0], mv[0, 1], mv[0, 2], mv[0, 3]
    m10, m11, m12, m13 = mv[1, 0], mv[1, 1], mv[1, 2], mv[1, 3]
    m20, m21, m22, m23 = mv[2, 0], mv[2, 1], mv[2, 2], mv[2, 3]
    pos = positions.reshape(-1)
    out = eye.reshape(-1)
    for i in range(positions.shape[0]):
        x = float(pos[3 * i])
        y = float(pos[3 * i + 1])
        z = float(pos[3 * i + 2])
        out[3 * i] = m00 * x + m01 * y + m02 * z + m03
        out[3 * i + 1] = m10 * x + m11 * y + m12 * z + m13
        out[3 * i + 2] = m20 * x + m21 * y + m22 * z + m23


@kernel
def transform_normals(normals, nmat, out):
    """Eye-space unit normals: ``out[i] = normalize(nmat · normals[i])``; a zero normal
    stays zero."""
    m00, m01, m02 = nmat[0, 0], nmat[0, 1], nmat[0, 2]
    m10, m11, m12 = nmat[1, 0], nmat[1, 1], nmat[1, 2]
    m20, m21, m22 = nmat[2, 0], nmat[2, 1], nmat[2, 2]
    nrm = normals.reshape(-1)
    res = out.reshape(-1)
    for i in range(normals.shape[0]):
        x = float(nrm[3 * i])
        y = float(nrm[3 * i + 1])
        z = float(nrm[3 * i + 2])
        ex = m00 * x + m01 * y + m02 * z
        ey = m10 * x + m11 * y + m12 * z
        ez = m20 * x + m21 * y + m22 * z
        length = math.sqrt(ex * ex + ey * ey + ez * ez)
        scale = 1.0 / length if length > 0.0 else 0.0
        res[3 * i] = ex * scale
        res[3 * i + 1] = ey * scale
        res[3 * i + 2] = ez * scale
