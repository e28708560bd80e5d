"""Forward rasterization: fragment by fragment, in submission order, for blended and
alpha-tested draws.

Owns the order of OpenGL's per-fragment operations for draws the visibility-first path
cannot do (a transparent fragment does not hide the ones behind it; a discarded one must
not write depth): for each record of a band, in submission order, each covered pixel
centre is depth tested against the depth buffer as it is at that moment; a fragment that
passes is coloured (``fragment.general_fragment``), discarded when its alpha is below the
alpha-test reference (OpenGL 2.1 §4.1.4, glAlphaFunc(GL_GEQUAL, ref): kept when
a >= ref), then its depth is written (when depth writes are on) and its colour blended
(``blend.py``). Coverage uses the same edge functions and exact row spans as ``raster.py``,
so a forward draw covers exactly the pixels a deferred one does.

``state`` (4,) int64: depth function code, depth write 0/1, blend mode, alpha test 0/1.
"""
import numpy as np

from .._jit import fragment_kernel
from .blend import blend_into
from .fragment import general_face_setup, general_fragment
from .texture import SPAN, sample_span
from .interp import HALF, SUBPIXEL
from .raster import TINY_COLUMNS, depth_passes, edge_coefficients, span_bound


@fragment_kernel
def forward_band(row_min, row_max, items, i0, i1, rec_face, rec_fx, rec_fy, rec_z, rec_box,
                 depth, color, width, height, state, alpha_ref, mode, faces, clip, eye,
                 normals, colors, has_colors, vertex_rgba, vertex_rest, uvs, material, lights,
                 ambient, texels, table, tex, e, adj, planes, lit, base, rgba, black, taps, tap_w,
                 trgba):
    """Draw records ``items[i0:i1]`` into rows ``row_min..row_max`` of the flat ``depth``
    (float32) and ``color`` (float32 RGBA) buffers. ``e`` (9,) int64 and the rest after
    ``tex`` are scratch (see ``fragment.shade_rows_general``). The texture is sampled a
    span of a row at a time (``texture.sample_span``), before the depth test of the span's
    fragments. Returns fragments written."""
    ndc_dx = 2.0 / width
    textured = tex[0] != 0
    depth_func = state[0]
    depth_write = state[1] != 0
    blend = state[2]
    alpha_test = state[3] != 0
    written = 0
    last = -1
    for i in range(i0, i1):
        rec = items[i]
        x0, x1, x2 = np.int64(rec_fx[rec, 0]), np.int64(rec_fx[rec, 1]), np.int64(rec_fx[rec, 2])
        y0, y1, y2 = np.int64(rec_fy[rec, 0]), np.int64(rec_fy[rec, 1]), np.int64(rec_fy[rec, 2])
        e[0], e[1], e[2] = edge_coefficients(x0, y0, x1, y1)
        e[3], e[4], e[5] = edge_coefficients(x1, y1, x2, y2)
        e[6], e[7], e[8] = edge_coefficients(x2, y2, x0, y0)
        face = rec_face[rec]
        if face != last:
            last = face
            general_face_setup(mode, face, faces, clip, eye, colors, has_colors, uvs, material,
                               lights, ambient, tex, adj, planes, lit, base, black)
        za, zx, zy = rec_z[rec, 0], rec_z[rec, 1], rec_z[rec, 2]
        tiny = rec_box[rec, 1] - rec_box[rec, 0] < TINY_COLUMNS
        for r in range(max(row_min, rec_box[rec, 2]), min(row_max, rec_box[rec, 3]) + 1):
            py = np.int64(r) * SUBPIXEL + HALF
            lo, hi = span_bound(e[0], e[1] * py + e[2], np.int64(rec_box[rec, 0]),
                                np.int64(rec_box[rec, 1]))
            lo, hi = span_bound(e[3], e[4] * py + e[5], lo, hi)
            lo, hi = span_bound(e[6], e[7] * py + e[8], lo, hi)
            start = rec_box[rec, 0] if tiny else lo   # depth stepped as raster.py steps it,
            zrow = za + zx * (start + 0.5) + zy * (r + 0.5)  # so both paths agree exactly
            row_yn = 1.0 - 2.0 * (r + 0.5) / height
            t = SPAN                                # this fragment's row in trgba
            for c in range(lo, hi + 1):
                if t == SPAN:
                    t = 0
                    if textured:
                        sample_span(texels, table, tex, planes, c, min(SPAN, hi + 1 - c), ndc_dx,
                                    row_yn, width, height, taps, tap_w, trgba)
                p = r * width + c
                z = zrow + zx * (c - start)
                z = z if z > 0.0 else 0.0
                zf = np.float32(z if z < 1.0 else 1.0)
                t += 1
                if not depth_passes(depth_func, zf, depth[p]):
                    continue
                general_fragment(mode, face, c, r, width, height, faces, eye, normals, colors,
                                 has_colors, vertex_rgba, vertex_rest, material, lights,
                                 ambient, tex, trgba[0, t - 1], trgba[1, t - 1],
                                 trgba[2, t - 1], trgba[3, t - 1], adj, planes, lit, base,
                                 rgba)
                if alpha_test and not rgba[3] >= alpha_ref:
                    continue
                if depth_write:
                    depth[p] = zf
                blend_into(blend, rgba[0], rgba[1], rgba[2], rgba[3], color, 4 * p)
                written += 1
    return written
