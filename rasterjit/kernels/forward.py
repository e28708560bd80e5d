"""Forward rasterization: fragment by fragment, in submission order, for blended and
alpha-tested draws.

Owns the order of OpenGL's per-fragment operations for draws the visibility-first path
cannot do (a transparent fragment does not hide the ones behind it; a discarded one must
not write depth): for each record of a band, in submission order, each covered pixel
centre is depth tested against the depth buffer as it is at that moment; a fragment that
passes is coloured (``fragment.general_fragment``; a span at a time by ``span_colors`` for
the untextured unlit, flat and Gouraud modes, and by ``shade.lambert_rows`` for Phong with
only directional lights, with ``shade.blinn_lights`` for a Blinn-Phong specular: the
deferred directional kernels' values), discarded when its alpha is below the
alpha-test reference (OpenGL 2.1 §4.1.4, glAlphaFunc(GL_GEQUAL, ref): kept when
a >= ref), then its depth is written (when depth writes are on) and its colour blended
(``blend.py``, in float32 into the colour held as planes, a channel a row: the band's
columns when its records have about as many fragments as it has pixels there, else each
span's). Coverage uses the same edge functions and exact row spans as ``raster.py``, so a
forward draw covers exactly the pixels a deferred one does.

``state`` (4,) int64: depth function code, depth write 0/1, blend mode, alpha test 0/1.
"""
import numpy as np

from .._jit import fragment_kernel, inline_kernel
from .blend import BLEND_NONE, BLEND_OVER, blend_values
from .fragment import general_face_setup, general_fragment
from .shade import (FLAT, GOURAUD, UNLIT, blinn_lights, color_planes_row,
                    lambert_rows, plane_rgba, run_planes, weighted_planes)

SPEC_NONE, SPEC_RAYS, SPEC_EYE = 0, 1, 2    # a directional draw's specular: none, or its
                                            # view vectors from the pixel rays / positions
from .texture import SPAN, sample_span
from .interp import HALF, SUBPIXEL
from .raster import TINY_COLUMNS, band_columns, depth_passes, edge_coefficients, span_bound


@inline_kernel
def span_depths(depth, p0, n, zrow, zx, k0, depth_func, zs, ok):
    """Depth test the ``n`` fragments of a span at pixels ``p0..``, fragment k at window
    depth ``zrow + zx·(k0 + k)`` clamped to [0, 1] in float32 (as ``raster.py`` steps it),
    into ``zs`` and ``ok``. Returns how many passed."""
    passed = 0
    row = depth[p0:p0 + n]                  # indexed from 0: no wraparound checks
    for k in range(n):
        z = zrow + zx * (k0 + k)
        z = z if z > 0.0 else 0.0
        zf = np.float32(z if z < 1.0 else 1.0)
        zs[k] = zf
        good = depth_passes(depth_func, zf, row[k])
        ok[k] = good
        passed += good
    return passed


@inline_kernel
def interpolate_span(vals, i0, i1, i2, adj, c0, n, width, yn, out):
    """Rows ``i0``, ``i1``, ``i2`` of ``vals`` (RGBA) interpolated with
    ``general_fragment``'s weights at the ``n`` pixels from column ``c0`` into ``out``
    (4, SPAN)."""
    a0, a1, a2 = adj[0, 0], adj[0, 1] * yn, adj[0, 2]
    b0, b1, b2 = adj[1, 0], adj[1, 1] * yn, adj[1, 2]
    d0, d1, d2 = adj[2, 0], adj[2, 1] * yn, adj[2, 2]
    r0, r1, r2 = vals[i0, 0], vals[i1, 0], vals[i2, 0]
    g0, g1, g2 = vals[i0, 1], vals[i1, 1], vals[i2, 1]
    u0, u1, u2 = vals[i0, 2], vals[i1, 2], vals[i2, 2]
    v0, v1, v2 = vals[i0, 3], vals[i1, 3], vals[i2, 3]
    for k in range(n):
        xn = 2.0 * (c0 + k + 0.5) / width - 1.0
        w0 = a0 * xn + a1 + a2
        w1 = b0 * xn + b1 + b2
        w2 = d0 * xn + d1 + d2
        total = w0 + w1 + w2
        nonzero = total != 0.0
        w0 = w0 / total if nonzero else w0
        w1 = w1 / total if nonzero else w1
        w2 = w2 / total if nonzero else w2
        out[0, k] = w0 * r0 + w1 * r1 + w2 * r2
        out[1, k] = w0 * g0 + w1 * g1 + w2 * g2
        out[2, k] = w0 * u0 + w1 * u1 + w2 * u2
        out[3, k] = w0 * v0 + w1 * v1 + w2 * v2


@inline_kernel
def span_colors(mode, f, c0, n, width, yn, faces, colors, has_colors, vertex_rgba, material,
                adj, lit, coef, out):
    """The rgba of the untextured unlit, flat and Gouraud modes for the ``n`` pixels from
    column ``c0`` of a row (``yn`` its NDC y) of face ``f`` into ``out`` (4, SPAN), as
    straight loops over the span that LLVM vectorizes: ``general_fragment``'s operations
    in its order (bit-identical), except for unlit vertex colours, which are the deferred
    kernel's (``shade.shade_rows_unlit_colors``: the face's colour planes ``coef``, from
    ``face_attribute_planes``; bit-identical to an opaque draw)."""
    if mode == FLAT:
        for k in range(n):
            for ch in range(4):
                out[ch, k] = lit[0, ch]
    elif mode == GOURAUD:
        interpolate_span(vertex_rgba, faces[f, 0], faces[f, 1], faces[f, 2], adj, c0, n,
                         width, yn, out)
    elif has_colors:                        # shade_rows_unlit_colors' planes (``coef``)
        four = colors.shape[1] > 3
        p = color_planes_row(coef, 4 if four else 3, yn)
        sx = 2.0 / width
        for k in range(n):
            cr, cg, cb, ca = plane_rgba(p, (c0 + k + 0.5) * sx - 1.0, four)
            out[0, k] = cr
            out[1, k] = cg
            out[2, k] = cb
            out[3, k] = ca
    else:
        for k in range(n):
            for ch in range(4):
                out[ch, k] = material[3 + ch]


@inline_kernel
def alpha_tested(n, ok, srgba, alpha_ref):
    """The alpha test of a span's ``n`` fragments: those that passed the depth test
    (``ok``) stay in ``ok`` where their alpha (``srgba`` row 3, float32) is at least
    ``alpha_ref`` rounded to float32, so an alpha that equals the reference passes
    whichever way both rounded. Returns how many are left."""
    ref = np.float32(alpha_ref)
    kept = 0
    for k in range(n):
        keep = ok[k] & (srgba[3, k] >= ref)
        ok[k] = keep
        kept += keep
    return kept


@inline_kernel
def to_planes(color, p, planes, q, n):
    """Pixels ``p..p + n − 1`` of the flat interleaved RGBA ``color`` into columns
    ``q..q + n − 1`` of the (4, L) float32 ``planes``, a channel a row."""
    src = color[4 * p:4 * (p + n)]          # views indexed from 0: no wraparound checks
    r, g, b, a = planes[0, q:q + n], planes[1, q:q + n], planes[2, q:q + n], planes[3, q:q + n]
    for k in range(n):
        r[k] = src[4 * k]
        g[k] = src[4 * k + 1]
        b[k] = src[4 * k + 2]
        a[k] = src[4 * k + 3]


@inline_kernel
def from_planes(planes, q, color, p, n):
    """``to_planes`` back: columns ``q..`` of ``planes`` into pixels ``p..`` of ``color``."""
    dst = color[4 * p:4 * (p + n)]
    r, g, b, a = planes[0, q:q + n], planes[1, q:q + n], planes[2, q:q + n], planes[3, q:q + n]
    for k in range(n):
        dst[4 * k] = r[k]
        dst[4 * k + 1] = g[k]
        dst[4 * k + 2] = b[k]
        dst[4 * k + 3] = a[k]


@inline_kernel
def band_planes(items, i0, i1, rec_box, row_min, row_max):
    """Whether a band's colour is worth turning into planes for its records ``items[i0:i1]``:
    (dense, c0, c1) with c0..c1 the columns they reach and dense when their boxes' area in
    rows ``row_min..row_max`` is at least twice the band's over those columns. A triangle
    covers about half its box, so then there are at least as many fragments to blend as
    pixels to move, and moving a pixel costs about what blending one in place did."""
    lo, hi = band_columns(items, i0, i1, rec_box)
    area = np.int64(0)
    for i in range(i0, i1):
        k = items[i]
        rows = min(row_max, np.int64(rec_box[k, 3])) - max(row_min, np.int64(rec_box[k, 2])) + 1
        area += (np.int64(rec_box[k, 1]) - rec_box[k, 0] + 1) * max(rows, np.int64(0))
    return hi >= lo and area >= 2 * (hi - lo + 1) * (row_max - row_min + 1), lo, hi


@inline_kernel
def finish_span(blend, n, ok, zs, srgba, depth_write, depth, p0, planes, q):
    """The last per-fragment operations of a span's ``n`` fragments at pixels ``p0..``:
    those still in ``ok`` (depth and alpha tests passed) write their depth ``zs`` (when
    ``depth_write``) and blend their colour ``srgba`` (4, SPAN) float32 into the colour,
    held as planes: columns ``q..q + n − 1`` of ``planes`` (4, L) float32 are the span's
    pixels. The others store what is there, so the loop has no branch, and every lane is
    straight float32 code (the interleaved RGBA itself costs shuffles a fragment: 2.7
    against 0.7 ns blended "over")."""
    r, g, b, a = planes[0, q:q + n], planes[1, q:q + n], planes[2, q:q + n], planes[3, q:q + n]
    for k in range(n):
        keep = ok[k]
        dr, dg, db, da = r[k], g[k], b[k], a[k]
        nr, ng, nb, na = blend_values(blend, srgba[0, k], srgba[1, k], srgba[2, k],
                                      srgba[3, k], dr, dg, db, da)
        r[k] = nr if keep else dr
        g[k] = ng if keep else dg
        b[k] = nb if keep else db
        a[k] = na if keep else da
    if depth_write:                         # a loop of its own: no branch in the one above
        row_depth = depth[p0:p0 + n]        # indexed from 0: no wraparound checks
        for k in range(n):
            row_depth[k] = zs[k] if ok[k] else row_depth[k]


@fragment_kernel
def forward_band(row_min, row_max, items, i0, i1, rec_face, rec_fx, rec_fy, rec_z, rec_box,
                 depth, color, width, height, state, alpha_ref, mode, faces, clip, eye,
                 normals, colors, has_colors, vertex_rgba, vertex_rest, uvs, material, lights,
                 ambient, texels, table, tex, e, adj, planes, lit, base, rgba, black, taps, tap_w,
                 trgba, srgba, zs, ok, dir_lights, directional_rgba, specular,
                 ray, shininess, whole, face_planes, lit32, spec, coef, band_rgba, span_rgba):
    """Draw records ``items[i0:i1]`` into rows ``row_min..row_max`` of the flat ``depth``
    (float32) and ``color`` (float32 RGBA) buffers. ``e`` (9,) int64 and the rest after
    ``tex`` are scratch (see ``fragment.shade_rows_general``; ``srgba`` (4, SPAN) float32,
    ``zs`` (SPAN,) float32, ``ok`` (SPAN,) bool, ``face_planes`` (N_PLANES,), ``lit32``
    (3, SPAN + LANES) of the colour's dtype, ``spec`` (SPAN + LANES,), ``coef`` (5, 3) for
    unlit vertex colours, ``band_rgba`` (4, BAND_ROWS·width) and ``span_rgba`` (4, SPAN)
    float32 for the colour as planes).

    The way fragments are coloured is chosen by which arguments are None, so that Numba
    prunes the other ways' code before typing it and a draw compiles little more than its
    way needs (all of it took 72–128 s with an empty cache; one way takes a third to a half;
    the general way also compiles ``span_colors``, which no None argument of it excludes):
    - ``texels`` None: untextured, nothing sampled; else ``texture.sample_span`` over each
      span first.
    - ``vertex_rest`` not None (Gouraud's per-vertex R; the general way):
      ``general_fragment`` for each fragment that passed.
    - else ``dir_lights`` not None (the directional way, Phong with only directional lights
      untextured; ``vertex_rgba`` is None there): the deferred directional variants' values
      (``dir_lights``, ``directional_rgba``: ``shade.lambert_rows``; then, unless
      ``specular`` is SPEC_NONE, each light's Blinn-Phong term, ``shade.blinn_lights`` with
      ``shininess`` and ``whole`` and the view vectors from the pixel rays ``ray`` (4,) or
      the eye-space positions ``eye``: the same values as an opaque draw). Both specular
      versions are in this one compiled way (the None arguments at the two calls are
      pruned there).
    - else (untextured unlit, flat and Gouraud; ``vertex_rgba``, Gouraud's per-vertex L,
      not None) ``span_colors``.

    A row's covered run goes in spans of ``SPAN`` pixels: the span's fragments are depth
    tested first (``span_depths``: a triangle's own fragments never overlap, so testing them
    before writing any is the same as one by one); a span none passed is done. Then its
    fragments are coloured and alpha tested, and their depth written and colour blended in
    order. Blending works on the colour as planes (``finish_span``): a band with many
    fragments for its pixels (``band_planes``) has its columns turned into planes in
    ``band_rgba`` first and back at the end; in another, each span is, in ``span_rgba``.
    Returns fragments written."""
    ndc_dx = 2.0 / width
    depth_func = state[0]
    depth_write = state[1] != 0
    blend = state[2]
    alpha_test = state[3] != 0
    unlit_colors = mode == UNLIT and has_colors     # read on span_colors' way only
    written = 0
    last = -1
    dense, b0, b1 = band_planes(items, i0, i1, rec_box, row_min, row_max)
    if dense:
        for r in range(row_min, row_max + 1):
            to_planes(color, r * width + b0, band_rgba, (r - row_min) * width + b0, b1 - b0 + 1)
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
            if dir_lights is not None:
                if specular == SPEC_EYE:        # with the positions' planes
                    run_planes(faces, clip, normals, eye, face, face_planes)
                else:
                    run_planes(faces, clip, normals, None, face, face_planes)
            elif vertex_rest is None and unlit_colors:  # the weights are general_face_setup's
                weighted_planes(adj, colors, colors.shape[1], faces[face, 0], faces[face, 1],
                                faces[face, 2], coef)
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
            for c0 in range(lo, hi + 1, SPAN):
                n = min(SPAN, hi + 1 - c0)
                p0 = r * width + c0
                passed = span_depths(depth, p0, n, zrow, zx, c0 - start, depth_func, zs, ok)
                if passed == 0:
                    continue
                if texels is not None:
                    sample_span(texels, table, tex, planes, c0, n, ndc_dx, row_yn, width,
                                height, taps, tap_w, trgba)
                if vertex_rest is not None:
                    for k in range(n):
                        if ok[k]:
                            general_fragment(mode, face, c0 + k, r, width, height, faces, eye,
                                             normals, colors, has_colors, vertex_rgba,
                                             vertex_rest, material, lights, ambient, tex,
                                             trgba[0, k], trgba[1, k], trgba[2, k],
                                             trgba[3, k], adj, planes, lit, base, rgba)
                            for ch in range(4):
                                srgba[ch, k] = rgba[ch]
                elif dir_lights is not None:
                    lambert_rows(lit32, c0, c0 + n, ndc_dx, row_yn, face_planes, dir_lights,
                                 directional_rgba)
                    if specular == SPEC_RAYS:
                        blinn_lights(lit32, c0, c0 + n, ndc_dx, row_yn, face_planes, ray, None,
                                     dir_lights, shininess, whole, spec)
                    elif specular == SPEC_EYE:
                        blinn_lights(lit32, c0, c0 + n, ndc_dx, row_yn, face_planes, None,
                                     eye, dir_lights, shininess, whole, spec)
                    for k in range(n):
                        srgba[0, k] = lit32[0, k]
                        srgba[1, k] = lit32[1, k]
                        srgba[2, k] = lit32[2, k]
                        srgba[3, k] = directional_rgba[3]
                elif vertex_rgba is not None:
                    span_colors(mode, face, c0, n, width, row_yn, faces, colors, has_colors,
                                vertex_rgba, material, adj, lit, coef, srgba)
                if alpha_test:
                    passed = alpha_tested(n, ok, srgba, alpha_ref)
                written += passed
                if dense:
                    target, q = band_rgba, (r - row_min) * width + c0
                else:
                    target, q = span_rgba, 0
                    to_planes(color, p0, span_rgba, 0, n)
                if blend == BLEND_OVER:         # a constant mode: the loop vectorizes
                    finish_span(BLEND_OVER, n, ok, zs, srgba, depth_write, depth, p0, target, q)
                elif blend == BLEND_NONE:
                    finish_span(BLEND_NONE, n, ok, zs, srgba, depth_write, depth, p0, target, q)
                else:
                    finish_span(blend, n, ok, zs, srgba, depth_write, depth, p0, target, q)
                if not dense:
                    from_planes(span_rgba, 0, color, p0, n)
    if dense:
        for r in range(row_min, row_max + 1):
            from_planes(band_rgba, (r - row_min) * width + b0, color, r * width + b0,
                        b1 - b0 + 1)
    return written
