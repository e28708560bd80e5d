"""The general fragment colour: lighting with a texture, for every shading mode.

Owns how a texture combines with shading (DESIGN.md: the texture drives the diffuse
colour, or replaces the output) and the per-fragment colour of draws that need more than
the specialized variants in ``shade.py``: textured, blended or alpha-tested draws. The same
two helpers serve both ways a draw can run: deferred (``shade_rows_general``, colouring the
visible pixels of an id buffer, for opaque draws) and forward (``forward.py``, fragment by
fragment in submission order, for blending and alpha test).

"modulate": the texture multiplies the diffuse colour (material or vertex colour, rgba)
and the ambient colour when it follows the diffuse; specular and emission are not
textured. For Phong shading the product is lit per pixel. Flat and Gouraud light once per
face / vertex, and lighting is affine in the diffuse colour, so they light twice, with the
diffuse colour (L) and with black (R), and a pixel is R + t·(L − R) — the same as lighting
the textured diffuse colour. Unlit: the colour times the texture. When specular and
emission are black this is exactly OpenGL's GL_MODULATE. "replace": the texture's rgba is
the fragment colour (GL_REPLACE), no lighting.

``tex`` (5,) int64: [0] 1 when textured, [1] ``MODULATE`` / ``REPLACE``, [2] filter,
[3] wrap u, [4] wrap v (codes of ``texture.py``); ``texels`` and ``table`` as there.
Texture coordinates are interpolated and sampled a span of pixels at a time by
``texture.sample_span`` (into ``trgba`` scratch, (4, SPAN)); ``general_fragment`` takes the
texture's colour at its pixel.
"""

from .._jit import fragment_kernel, inline_kernel
from .shade import (FLAT, GOURAUD, PHONG, base_colors, face_attribute_planes, face_flat_color,
                    phong_point, prefetch_runs, row_runs)
from .texture import SPAN, sample_span

TEXTURE_MODES = ("modulate", "replace")
MODULATE, REPLACE = 0, 1


@inline_kernel
def general_face_setup(mode, f, faces, clip, eye, colors, has_colors, uvs, material, lights,
                       ambient, tex, adj, planes, lit, base, black):
    """Per face: the weight rows ``adj`` (3, 3), the planes (U, V, S) of the texture
    coordinates into ``planes`` (3, 3), and for flat shading the face's lit colour L into
    ``lit[0]`` and, when textured, its part R without the diffuse colour into ``lit[1]``
    (lit with ``black``, scratch the size of ``material``: the material without its
    diffuse colour)."""
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    face_attribute_planes(clip, i0, i1, i2, uvs, 2 if tex[0] != 0 else 0, adj, planes)
    if tex[0] == 0:
        planes[2, 0] = planes[0, 0]     # face_attribute_planes put S first: keep it last
        planes[2, 1] = planes[0, 1]
        planes[2, 2] = planes[0, 2]
    if mode == FLAT:
        face_flat_color(faces, f, eye, colors, has_colors, material, lights, ambient, base,
                        lit[0])
        if tex[0] != 0:
            for k in range(material.shape[0]):
                black[k] = material[k]
            for ch in range(3):
                black[3 + ch] = 0.0
            face_flat_color(faces, f, eye, colors, False, black, lights, ambient, base,
                            lit[1])


@inline_kernel
def general_fragment(mode, f, c, r, width, height, faces, eye, normals, colors, has_colors,
                     vertex_rgba, vertex_rest, material, lights, ambient, tex, tr, tg, tb, ta,
                     adj, planes, lit, base, out):
    """The rgba of face ``f`` at the centre of pixel (column ``c``, row ``r``) into ``out``
    (4,), after ``general_face_setup`` for ``f``; (``tr``, ``tg``, ``tb``, ``ta``) is the
    texture's colour there (read only when textured). ``vertex_rgba`` / ``vertex_rest``:
    Gouraud's per-vertex L and R (R read only when textured)."""
    xn = 2.0 * (c + 0.5) / width - 1.0
    yn = 1.0 - 2.0 * (r + 0.5) / height
    textured = tex[0] != 0
    if not textured:
        tr, tg, tb, ta = 1.0, 1.0, 1.0, 1.0
    elif tex[1] == REPLACE:
        out[0], out[1], out[2], out[3] = tr, tg, tb, ta
        return
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    w0 = adj[0, 0] * xn + adj[0, 1] * yn + adj[0, 2]
    w1 = adj[1, 0] * xn + adj[1, 1] * yn + adj[1, 2]
    w2 = adj[2, 0] * xn + adj[2, 1] * yn + adj[2, 2]
    total = w0 + w1 + w2
    if total != 0.0:
        w0, w1, w2 = w0 / total, w1 / total, w2 / total
    if mode == PHONG:
        base_colors(material, colors, has_colors, i0, i1, i2, w0, w1, w2, base)
        base[0] *= tr
        base[1] *= tg
        base[2] *= tb
        base[3] *= ta
        phong_point(i0, i1, i2, w0, w1, w2, eye, normals, material, lights, ambient, base, out)
        return
    # L into out, R into base
    if mode == GOURAUD:
        for ch in range(4):
            out[ch] = (w0 * vertex_rgba[i0, ch] + w1 * vertex_rgba[i1, ch]
                       + w2 * vertex_rgba[i2, ch])
        if textured:
            for ch in range(3):
                base[ch] = (w0 * vertex_rest[i0, ch] + w1 * vertex_rest[i1, ch]
                            + w2 * vertex_rest[i2, ch])
    elif mode == FLAT:
        for ch in range(4):
            out[ch] = lit[0, ch]
            base[ch] = lit[1, ch]
    else:
        base_colors(material, colors, has_colors, i0, i1, i2, w0, w1, w2, out)
        base[0], base[1], base[2] = 0.0, 0.0, 0.0
    if textured:
        out[0] = base[0] + tr * (out[0] - base[0])
        out[1] = base[1] + tg * (out[1] - base[1])
        out[2] = base[2] + tb * (out[2] - base[2])
        out[3] *= ta


@fragment_kernel
def shade_rows_general(row_min, row_max, col_min, col_max, ids, width, height, mode, faces,
                       clip, eye, normals, colors, has_colors, vertex_rgba, vertex_rest, uvs,
                       material, lights, ambient, texels, table, tex, color, adj, planes, lit,
                       base, rgba, black, taps, tap_w, trgba, starts):
    """Deferred general shading: colour every pixel of rows ``row_min..row_max``, columns
    ``col_min..col_max``, whose id is a face (>= 0) into the flat float32 ``color``, with
    per-face set-up once per run of pixels of one face and the texture sampled a span of the
    run at a time. ``adj``, ``planes`` (3, 3), ``lit`` (2, 4), ``base``, ``rgba`` (4,),
    ``black`` (like ``material``), ``taps``, ``tap_w``, ``trgba`` (4, SPAN) and ``starts``
    (width + 1,) int64 (``row_runs``) are scratch."""
    sx = 2.0 / width
    textured = tex[0] != 0
    for r in range(row_min, row_max + 1):
        yn = 1.0 - 2.0 * (r + 0.5) / height
        row_ids = ids[r * width:(r + 1) * width]
        n_row = row_runs(row_ids, col_min, col_max, starts)
        prefetch_runs(row_ids, starts, n_row, faces, clip, eye)
        for j in range(n_row):
            c, end = starts[j], starts[j + 1]
            f = row_ids[c]
            if f >= 0:
                general_face_setup(mode, f, faces, clip, eye, colors, has_colors, uvs,
                                   material, lights, ambient, tex, adj, planes, lit, base,
                                   black)
                for q0 in range(c, end, SPAN):
                    n = min(SPAN, end - q0)
                    if textured:
                        sample_span(texels, table, tex, planes, q0, n, sx, yn, width, height,
                                    taps, tap_w, trgba)
                    for k in range(n):
                        general_fragment(mode, f, q0 + k, r, width, height, faces, eye,
                                         normals, colors, has_colors, vertex_rgba,
                                         vertex_rest, material, lights, ambient, tex,
                                         trgba[0, k], trgba[1, k], trgba[2, k], trgba[3, k],
                                         adj, planes, lit, base, rgba)
                        p = 4 * (r * width + q0 + k)
                        for ch in range(4):
                            color[p + ch] = rgba[ch]
