"""The parallel drivers: every ``prange`` loop in rasterjit lives in this module.

Each driver splits its work into disjoint output regions (row bands of the image, chunks
of a vertex or triangle array), one ``prange`` iteration per region. An iteration writes
only its own region and visits items in submission order, so results are bit-identical
to a serial run whatever the thread count; there are no shared writes and no allocation
inside the parallel loops. The per-region work is a serial kernel from a sibling module.
"""
import numpy as np
from numba import prange

from .._jit import parallel_kernel
from .line import draw_segments_in_rows


@parallel_kernel
def draw_segments_banded(image, segments, colors, n_bands):
    """Draw ``segments`` (N, 4) int64 into ``image`` (H, W, C) over ``n_bands`` row bands."""
    height = image.shape[0]
    n_bands = max(1, min(n_bands, height))
    counts = np.zeros(n_bands, dtype=np.int64)
    for band in prange(n_bands):
        row_min = band * height // n_bands
        row_max = (band + 1) * height // n_bands - 1
        counts[band] = draw_segments_in_rows(image, segments, colors, row_min, row_max)
    return counts.sum()


# --- the 3-D frame ---------------------------------------------------------------------
from .bin import BAND_ROWS, bin_offsets, fill_bins
from .clip import MAX_POLY
from .raster import pack_words, raster_band_generic, raster_band_less, unpack_words
from .setup import setup_clipped, setup_faces
from .shade import (ATTR_ROWS, N_PLANES, shade_rows_constant, shade_rows_directional,
                    shade_rows_flat, shade_rows_gouraud, shade_rows_phong, shade_rows_phong_runs,
                    shade_rows_unlit_colors, vertex_lighting)
from .vertex import transform_eye, transform_normals, transform_positions


@parallel_kernel
def clear_stage(color, rgba, depth, value, n_chunks):
    """Clear the flat (N·4) float32 ``color`` to ``rgba`` (4,) and the flat (N,) float32
    ``depth`` to ``value``, by chunks of pixels; an empty array is left alone (clearing
    colour or depth only)."""
    n = max(color.shape[0] // 4, depth.shape[0])
    for chunk in prange(n_chunks):
        p0 = chunk * n // n_chunks
        p1 = (chunk + 1) * n // n_chunks
        if color.shape[0] >= 4 * p1:
            for p in range(p0, p1):
                color[4 * p] = rgba[0]
                color[4 * p + 1] = rgba[1]
                color[4 * p + 2] = rgba[2]
                color[4 * p + 3] = rgba[3]
        if depth.shape[0] >= p1:
            for p in range(p0, p1):
                depth[p] = value


@parallel_kernel
def vertex_stage(positions, mvp, mv, guard, width, height, normals, nmat, clip, codes, win_xy,
                 win_z, eye, eye_normals, n_chunks):
    """Clip positions, outcodes, snapped window positions and, when ``eye`` / ``normals``
    have rows, eye positions and eye normals, by chunks."""
    n = positions.shape[0]
    for chunk in prange(n_chunks):
        v0 = chunk * n // n_chunks
        v1 = (chunk + 1) * n // n_chunks
        transform_positions(positions[v0:v1], mvp, guard, width, height, clip[v0:v1],
                            codes[v0:v1], win_xy[v0:v1], win_z[v0:v1])
        if eye.shape[0] == n:
            transform_eye(positions[v0:v1], mv, eye[v0:v1])
        if normals.shape[0] == n:
            transform_normals(normals[v0:v1], nmat, eye_normals[v0:v1])


@parallel_kernel
def lighting_stage(eye, normals, colors, has_colors, material, lights, ambient, out, n_chunks):
    """Gouraud: lit rgba per vertex, by chunks."""
    n = eye.shape[0]
    base = np.empty((n_chunks, 4))
    for chunk in prange(n_chunks):
        v0 = chunk * n // n_chunks
        v1 = (chunk + 1) * n // n_chunks
        vertex_lighting(v0, v1, eye, normals, colors, has_colors, material, lights, ambient,
                        base[chunk], out)


@parallel_kernel
def setup_stage(faces, base, clip, codes, win_xy, win_z, guard, width, height, cull, ccw_front,
                rec_face, rec_fx, rec_fy, rec_z, rec_box, counts):
    """First setup pass over ``faces`` (a batch: the mesh's faces from id ``base`` on):
    chunk ``i`` of the faces writes their slots and its row of the band ``counts``
    (chunks, bands). Returns (chunks, 2) int64: triangles kept, and pieces of its clipped
    faces."""
    m = faces.shape[0]
    n_chunks = counts.shape[0]
    result = np.zeros((n_chunks, 2), np.int64)
    poly = np.empty((n_chunks, MAX_POLY, 4))
    scratch = np.empty((n_chunks, MAX_POLY, 4))
    for chunk in prange(n_chunks):
        counts[chunk, :] = 0
        kept, pieces = setup_faces(faces, chunk * m // n_chunks, (chunk + 1) * m // n_chunks,
                                   base, clip, codes, win_xy, win_z, guard, width, height, cull,
                                   ccw_front, poly[chunk], scratch[chunk], rec_face, rec_fx,
                                   rec_fy, rec_z, rec_box, counts[chunk])
        result[chunk, 0] = kept
        result[chunk, 1] = pieces
    return result


@parallel_kernel
def clipped_stage(faces, base, clip, codes, guard, width, height, cull, ccw_front, starts,
                  rec_face, rec_fx, rec_fy, rec_z, rec_box, counts):
    """Second setup pass (only when faces were clipped): chunk ``i`` writes the pieces of
    its clipped faces from slot ``starts[i]`` on. Returns the pieces kept."""
    m = faces.shape[0]
    n_chunks = counts.shape[0]
    kept = np.zeros(n_chunks, np.int64)
    poly = np.empty((n_chunks, MAX_POLY, 4))
    scratch = np.empty((n_chunks, MAX_POLY, 4))
    for chunk in prange(n_chunks):
        kept[chunk] = setup_clipped(faces, chunk * m // n_chunks, (chunk + 1) * m // n_chunks,
                                    base, starts[chunk], clip, codes, guard, width, height, cull,
                                    ccw_front, poly[chunk], scratch[chunk], rec_face, rec_fx,
                                    rec_fy, rec_z, rec_box, counts[chunk])
    return kept.sum()


@parallel_kernel
def bin_stage(rec_face, rec_box, n_slots, counts, items):
    """Band lists of the records in submission order into ``items`` (as many as ``counts``
    adds up to), from the band ``counts`` (chunks, bands) of the setup stage over slots
    ``0..n_slots-1``: returns band_start, where each band's list begins."""
    n_chunks, n_bands = counts.shape
    offsets = np.empty((n_chunks, n_bands), np.int64)
    band_start = np.empty(n_bands + 1, np.int64)
    bin_offsets(counts, offsets, band_start)
    for chunk in prange(n_chunks):
        fill_bins(rec_face, rec_box, chunk * n_slots // n_chunks,
                  (chunk + 1) * n_slots // n_chunks, offsets[chunk], items)
    return band_start


@parallel_kernel
def raster_stage_less(items, band_start, rec_face, rec_fx, rec_fy, rec_z, rec_box, depth_bits,
                      ids, width, height, vis, bounds):
    """Depth test "less" with depth writes, a draw in one batch: worker ``t`` takes bands
    t, t + T, ... (T = ``vis.shape[0]`` workers), each copied into the worker's visibility
    words ``vis[t]`` (segment bounds ``bounds[t]``), rasterized there and copied back into
    ``depth_bits`` (the float32 depth buffer viewed as int32) and ``ids`` (a band without
    records just gets ids -1). Returns the fragments that passed the depth test."""
    n_bands = band_start.shape[0] - 1
    n_workers = vis.shape[0]
    n_segments = bounds.shape[1] // BAND_ROWS
    passed = np.zeros(n_workers, np.int64)
    for t in prange(n_workers):
        for band in range(t, n_bands, n_workers):
            row_min = band * BAND_ROWS
            row_max = min(height - 1, row_min + BAND_ROWS - 1)
            p0 = row_min * width
            n = (row_max - row_min + 1) * width
            if band_start[band] == band_start[band + 1]:
                ids[p0:p0 + n] = -1
                continue
            pack_words(depth_bits, p0, n, vis[t], bounds[t])
            passed[t] += raster_band_less(row_min, row_max, items, band_start[band],
                                          band_start[band + 1], rec_face, rec_fx, rec_fy,
                                          rec_z, rec_box, vis[t], width, bounds[t],
                                          n_segments)
            unpack_words(vis[t], p0, n, depth_bits, ids)
    return passed.sum()


@parallel_kernel
def pack_stage(depth_bits, width, height, vis, bounds):
    """"less" with depth writes over several batches of faces: the visibility words of every
    band, band b into ``vis[b]`` (bands, BAND_ROWS·width + VIS_PAD) and its segment bounds
    ``bounds[b]``, once before the first batch."""
    for band in prange(vis.shape[0]):
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        pack_words(depth_bits, row_min * width, (row_max - row_min + 1) * width, vis[band],
                   bounds[band])


@parallel_kernel
def raster_stage_words(items, band_start, rec_face, rec_fx, rec_fy, rec_z, rec_box, width,
                       height, vis, bounds, n_workers):
    """One batch of a draw into the words ``pack_stage`` filled: worker ``t`` takes bands t,
    t + T, ... (T = ``n_workers``) that have records. The words carry the real face ids, so
    after all batches they hold what one pass over all records would. Returns the
    fragments that passed."""
    n_bands = band_start.shape[0] - 1
    n_segments = bounds.shape[1] // BAND_ROWS
    passed = np.zeros(n_workers, np.int64)
    for t in prange(n_workers):
        for band in range(t, n_bands, n_workers):
            if band_start[band] == band_start[band + 1]:
                continue
            row_min = band * BAND_ROWS
            row_max = min(height - 1, row_min + BAND_ROWS - 1)
            passed[t] += raster_band_less(row_min, row_max, items, band_start[band],
                                          band_start[band + 1], rec_face, rec_fx, rec_fy,
                                          rec_z, rec_box, vis[band], width, bounds[band],
                                          n_segments)
    return passed.sum()


@parallel_kernel
def unpack_stage(vis, depth_bits, ids, width, height):
    """After the last batch: every band's words back into ``depth_bits`` and ``ids``."""
    for band in prange(vis.shape[0]):
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        unpack_words(vis[band], row_min * width, (row_max - row_min + 1) * width, depth_bits,
                     ids)


@parallel_kernel
def raster_stage(items, band_start, rec_face, rec_fx, rec_fy, rec_z, rec_box, depth, ids,
                 width, height, depth_func, depth_write, first):
    """Any other depth state: every band in parallel (in the ``first`` batch of a draw each
    first clears its rows of ``ids`` to -1); returns the fragments that passed the depth
    test."""
    n_bands = band_start.shape[0] - 1
    passed = np.zeros(n_bands, np.int64)
    edges = np.empty((n_bands, 9), np.int64)
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        if first:
            for p in range(row_min * width, (row_max + 1) * width):
                ids[p] = -1
        passed[band] = raster_band_generic(row_min, row_max, items, band_start[band],
                                           band_start[band + 1], rec_face, rec_fx, rec_fy,
                                           rec_z, rec_box, depth, ids, width, depth_func,
                                           depth_write, edges[band])
    return passed.sum()


# One shading driver per kernel variant, so a draw compiles (cold cache) only the variant
# it runs: one driver holding them all compiled every variant, 21 s of a 35 s cold frame.
@parallel_kernel
def shade_stage_constant(ids, width, height, rgba_const, color):
    """Unlit without vertex colours: ``shade_rows_constant`` band by band."""
    for band in prange((height + BAND_ROWS - 1) // BAND_ROWS):
        row_min = band * BAND_ROWS
        shade_rows_constant(row_min, min(height - 1, row_min + BAND_ROWS - 1), ids, width,
                            rgba_const, color)


@parallel_kernel
def shade_stage_unlit_colors(ids, width, height, faces, clip, colors, color):
    """Unlit with vertex colours: ``shade_rows_unlit_colors`` band by band."""
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    adj = np.empty((n_bands, 3, 3))
    coef = np.empty((n_bands, 5, 3))
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        shade_rows_unlit_colors(row_min, min(height - 1, row_min + BAND_ROWS - 1), ids, width,
                                height, faces, clip, colors, color, adj[band], coef[band])


@parallel_kernel
def shade_stage_directional(ids, width, height, faces, clip, normals, ray, eye, dir_lights,
                            rgba_const, shininess, whole, color):
    """Phong with only directional lights (Lambert, and Blinn-Phong when ``ray`` or ``eye``
    is not None):
    ``shade_rows_directional`` band by band, each with its scratch."""
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    runs = np.empty((n_bands, 2, 2, width), np.int64)
    planes = np.empty((n_bands, 2, width, N_PLANES))
    attr = np.empty((n_bands, ATTR_ROWS, width))
    lit = np.empty((n_bands, 3, width), color.dtype)
    columns = np.empty((n_bands, width), np.int64)
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        shade_rows_directional(row_min, min(height - 1, row_min + BAND_ROWS - 1), ids, width,
                               height, faces, clip, normals, ray, eye, dir_lights, rgba_const,
                               shininess, whole, color, runs[band], planes[band], attr[band],
                               lit[band], columns[band])


@parallel_kernel
def shade_stage_phong_runs(ids, width, height, faces, clip, eye, normals, material, lights,
                           ambient, color):
    """Phong without vertex colours: ``shade_rows_phong_runs`` band by band."""
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    base = np.empty((n_bands, 4))
    rgba = np.empty((n_bands, 4))
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        shade_rows_phong_runs(row_min, min(height - 1, row_min + BAND_ROWS - 1), ids, width,
                              height, faces, clip, eye, normals, material, lights, ambient,
                              color, base[band], rgba[band])


@parallel_kernel
def shade_stage_flat(ids, width, height, faces, clip, eye, normals, colors, has_colors,
                     vertex_rgba, material, lights, ambient, color):
    """Flat shading with the general lighting: ``shade_rows_flat`` band by band."""
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    adj = np.empty((n_bands, 3, 3))
    base = np.empty((n_bands, 4))
    rgba = np.empty((n_bands, 4))
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        shade_rows_flat(row_min, min(height - 1, row_min + BAND_ROWS - 1), ids, width,
                        height, faces, clip, eye, normals, colors, has_colors, vertex_rgba,
                        material, lights, ambient, color, adj[band], base[band], rgba[band])


@parallel_kernel
def shade_stage_gouraud(ids, width, height, faces, clip, eye, normals, colors, has_colors,
                        vertex_rgba, material, lights, ambient, color):
    """Gouraud shading with the general lighting: ``shade_rows_gouraud`` band by band."""
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    adj = np.empty((n_bands, 3, 3))
    base = np.empty((n_bands, 4))
    rgba = np.empty((n_bands, 4))
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        shade_rows_gouraud(row_min, min(height - 1, row_min + BAND_ROWS - 1), ids, width,
                           height, faces, clip, eye, normals, colors, has_colors, vertex_rgba,
                           material, lights, ambient, color, adj[band], base[band], rgba[band])


@parallel_kernel
def shade_stage_phong(ids, width, height, faces, clip, eye, normals, colors, has_colors,
                      vertex_rgba, material, lights, ambient, color):
    """Phong shading with the general lighting: ``shade_rows_phong`` band by band."""
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    adj = np.empty((n_bands, 3, 3))
    base = np.empty((n_bands, 4))
    rgba = np.empty((n_bands, 4))
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        shade_rows_phong(row_min, min(height - 1, row_min + BAND_ROWS - 1), ids, width,
                         height, faces, clip, eye, normals, colors, has_colors, vertex_rgba,
                         material, lights, ambient, color, adj[band], base[band], rgba[band])


# --- textured, blended and alpha-tested draws (compiled only when such a draw runs) ------
from .forward import forward_band
from .fragment import shade_rows_general
from .shade import shade_rows_lambert_textured
from .texture import SPAN


@parallel_kernel
def shade_stage_lambert_textured(ids, width, height, faces, clip, normals, dir_lights,
                                 rgba_const, color, uvs, rest, texels, table, tex):
    """Lambert with a "modulate" texture (deferred): ``shade_rows_lambert_textured`` band
    by band; ``rest`` (4,) the lit colour without the diffuse part."""
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    planes = np.empty((n_bands, 3, 3))
    taps = np.empty((n_bands, 4, SPAN), np.int64)
    tap_w = np.empty((n_bands, 4, SPAN))
    trgba = np.empty((n_bands, 4, SPAN))
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        shade_rows_lambert_textured(row_min, min(height - 1, row_min + BAND_ROWS - 1), ids,
                                    width, height, faces, clip, normals, dir_lights,
                                    rgba_const, color, uvs, rest, texels, table, tex,
                                    planes[band], taps[band], tap_w[band], trgba[band])


@parallel_kernel
def shade_general_stage(ids, width, height, mode, faces, clip, eye, normals, colors,
                        has_colors, vertex_rgba, vertex_rest, uvs, material, lights, ambient,
                        texels, table, tex, color):
    """Deferred shading of the other textured draws: ``shade_rows_general`` for the shading
    mode ``mode``, band by band."""
    n_bands = (height + BAND_ROWS - 1) // BAND_ROWS
    adj = np.empty((n_bands, 3, 3))
    planes = np.empty((n_bands, 3, 3))
    lit = np.empty((n_bands, 2, 4))
    base = np.empty((n_bands, 4))
    rgba = np.empty((n_bands, 4))
    black = np.empty((n_bands, material.shape[0]))
    taps = np.empty((n_bands, 4, SPAN), np.int64)
    tap_w = np.empty((n_bands, 4, SPAN))
    trgba = np.empty((n_bands, 4, SPAN))
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        shade_rows_general(row_min, min(height - 1, row_min + BAND_ROWS - 1), ids, width,
                           height, mode, faces, clip, eye, normals, colors, has_colors,
                           vertex_rgba, vertex_rest, uvs, material, lights, ambient, texels,
                           table, tex, color, adj[band], planes[band], lit[band], base[band],
                           rgba[band], black[band], taps[band], tap_w[band], trgba[band])


@parallel_kernel
def forward_stage(items, band_start, rec_face, rec_fx, rec_fy, rec_z, rec_box, depth, color,
                  width, height, state, alpha_ref, mode, faces, clip, eye, normals, colors,
                  has_colors, vertex_rgba, vertex_rest, uvs, material, lights, ambient,
                  texels, table, tex):
    """Forward rendering (blending, alpha test) of every band in parallel, each band's
    records in submission order; returns the fragments written."""
    n_bands = band_start.shape[0] - 1
    written = np.zeros(n_bands, np.int64)
    edges = np.empty((n_bands, 9), np.int64)
    adj = np.empty((n_bands, 3, 3))
    planes = np.empty((n_bands, 3, 3))
    lit = np.empty((n_bands, 2, 4))
    base = np.empty((n_bands, 4))
    rgba = np.empty((n_bands, 4))
    black = np.empty((n_bands, material.shape[0]))
    taps = np.empty((n_bands, 4, SPAN), np.int64)
    tap_w = np.empty((n_bands, 4, SPAN))
    trgba = np.empty((n_bands, 4, SPAN))
    for band in prange(n_bands):
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        written[band] = forward_band(row_min, row_max, items, band_start[band],
                                     band_start[band + 1], rec_face, rec_fx, rec_fy, rec_z,
                                     rec_box, depth, color, width, height, state, alpha_ref,
                                     mode, faces, clip, eye, normals, colors, has_colors,
                                     vertex_rgba, vertex_rest, uvs, material, lights, ambient,
                                     texels, table, tex, edges[band], adj[band], planes[band],
                                     lit[band], base[band], rgba[band], black[band],
                                     taps[band], tap_w[band], trgba[band])
    return written.sum()
