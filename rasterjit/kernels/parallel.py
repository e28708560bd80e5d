"""The worker kernels: every loop that splits work between threads lives in this module.

Rendering on T threads runs T copies of one worker kernel at once (``_jit.run_workers``):
worker ``t`` of ``n_workers`` takes the regions t, t + T, t + 2T, ... of disjoint output
regions (row bands of the image, chunks of a vertex or triangle array), in order, and
returns a count. A worker writes only its own regions and visits items in submission
order, so results are bit-identical to a serial run whatever the thread count; there are
no shared writes. Scratch is allocated once per worker, before its loop. The per-region
work is a serial kernel from a sibling module.

Why workers and not ``prange``: Numba compiles a ``prange`` loop into a function of its
own into which it links and re-optimizes every kernel the loop calls (numba#9566), so each
parallel driver cost about as much compile time as the kernels it ran; a worker is a plain
loop around the same calls (a cold 64x48 Phong frame, the two versions taking turns:
27–33 s with ``prange`` drivers, 17–21 s with workers). Python threads over kernels that
release the GIL also work with any Numba threading layer and from several Python threads
at once. Handing a stage to the threads costs about 30 us (``_jit.run_workers``).
"""
import numpy as np

from .._jit import kernel
from .line import draw_segments_in_rows


@kernel
def draw_segments_worker(t, n_workers, image, segments, colors, n_bands):
    """Draw ``segments`` (N, 4) int64 into ``image`` (H, W, C), split into ``n_bands`` row
    bands. Returns the pixel writes."""
    height = image.shape[0]
    n_bands = max(1, min(n_bands, height))
    count = 0
    for band in range(t, n_bands, n_workers):
        row_min = band * height // n_bands
        row_max = (band + 1) * height // n_bands - 1
        count += draw_segments_in_rows(image, segments, colors, row_min, row_max)
    return count


# --- the 3-D frame ---------------------------------------------------------------------
# Band workers take bands t, t + T, ...; chunk workers take chunks t, t + T, ... of the
# ``n_chunks`` equal chunks of their array.
from .bin import BAND_ROWS, fill_bins
from .clip import MAX_POLY
from .raster import (band_columns, pack_columns, pack_words, raster_band_generic,
                     raster_band_words, unpack_columns, unpack_words)
from .setup import LANE_FLOAT_ROWS, LANE_ROWS, SETUP_LANES, setup_clipped, setup_faces
from .shade import (ATTR_ROWS, LANES, N_PLANES, shade_rows_constant, shade_rows_directional,
                    shade_rows_flat, shade_rows_gouraud, shade_rows_phong, shade_rows_phong_runs,
                    shade_rows_unlit_colors, vertex_lighting, vertex_lighting_lambert)
from .vertex import transform_eye, transform_normals, transform_positions


@kernel
def clear_stage(t, n_workers, color, rgba, depth, value, n_chunks):
    """Clear the flat (N·4) float32 ``color`` to ``rgba`` (4,) and the flat (N,) float32
    ``depth`` to ``value``, by chunks of pixels; an empty array is left alone (clearing
    colour or depth only)."""
    n = max(color.shape[0] // 4, depth.shape[0])
    for chunk in range(t, n_chunks, n_workers):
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
    return 0


@kernel
def vertex_stage(t, n_workers, positions, mvp, mv, guard, width, height, normals, nmat, clip,
                 screen, win_z, eye, eye_normals, n_chunks):
    """Clip positions, outcodes, snapped window positions and, when ``eye`` / ``normals``
    have rows, eye positions and eye normals, by chunks."""
    n = positions.shape[0]
    for chunk in range(t, n_chunks, n_workers):
        v0 = chunk * n // n_chunks
        v1 = (chunk + 1) * n // n_chunks
        transform_positions(positions[v0:v1], mvp, guard, width, height, clip[v0:v1],
                            screen[v0:v1], win_z[v0:v1])
        if eye.shape[0] == n:
            transform_eye(positions[v0:v1], mv, eye[v0:v1])
        if normals.shape[0] == n:
            transform_normals(normals[v0:v1], nmat, eye_normals[v0:v1])
    return 0


@kernel
def copies_vertex_stage(t, n_workers, positions, mvp, mv, guard, width, height, normals, nmat,
                        clip, screen, win_z, eye, eye_normals):
    """``vertex_stage`` for N copies of a mesh of V vertices (a draw with a stack of model
    matrices): copy i by ``mvp[i]``, ``mv[i]``, ``nmat[i]`` into rows i·V .. i·V + V − 1 of
    the outputs (N·V rows; ``eye`` / ``eye_normals`` none when not wanted), worker t taking
    copies t, t + n_workers, ... Writes nothing when an output is too short."""
    n = positions.shape[0]
    copies = mvp.shape[0]
    total = copies * n
    if clip.shape[0] < total or screen.shape[0] < total or win_z.shape[0] < total:
        return 0
    for i in range(t, copies, n_workers):
        r0 = i * n
        transform_positions(positions, mvp[i], guard, width, height, clip[r0:r0 + n],
                            screen[r0:r0 + n], win_z[r0:r0 + n])
        if eye.shape[0] >= total:
            transform_eye(positions, mv[i], eye[r0:r0 + n])
        if normals.shape[0] == n and eye_normals.shape[0] >= total:
            transform_normals(normals, nmat[i], eye_normals[r0:r0 + n])
    return 0


@kernel
def lighting_stage(t, n_workers, eye, normals, colors, has_colors, material, lights, ambient,
                   out, n_chunks, lambert):
    """Gouraud: lit rgba per vertex, by chunks (``lambert``: ``vertex_lighting_lambert``,
    for only directional lights and no specular)."""
    n = eye.shape[0]
    base = np.empty(4)
    for chunk in range(t, n_chunks, n_workers):
        v0, v1 = chunk * n // n_chunks, (chunk + 1) * n // n_chunks
        if lambert:
            vertex_lighting_lambert(v0, v1, eye, normals, colors, has_colors, material, lights,
                                    ambient, out)
        else:
            vertex_lighting(v0, v1, eye, normals, colors, has_colors, material, lights,
                            ambient, base, out)
    return 0


@kernel
def setup_stage(t, n_workers, faces, base, clip, screen, win_z, guard, width, height,
                cull, ccw_front, rec_face, rec_fx, rec_fy, rec_z, rec_box, rec_mask, counts,
                result):
    """First setup pass over ``faces`` (a batch: the mesh's faces from id ``base`` on):
    chunk ``i`` of the faces writes its slots (compacted from its first face's slot), its
    row of the band ``counts`` (chunks, bands) and ``result[i]`` = (slots taken, triangles
    kept, pieces of its clipped faces)."""
    m = faces.shape[0]
    n_chunks = counts.shape[0]
    poly = np.empty((MAX_POLY, 4))
    scratch = np.empty((MAX_POLY, 4))
    lanes_i = np.empty(LANE_ROWS * SETUP_LANES, np.int64)
    lanes_f = np.empty(LANE_FLOAT_ROWS * SETUP_LANES)
    for chunk in range(t, n_chunks, n_workers):
        counts[chunk, :] = 0
        slots, kept, pieces = setup_faces(faces, chunk * m // n_chunks,
                                          (chunk + 1) * m // n_chunks, base, clip, screen,
                                          win_z, guard, width, height, cull, ccw_front,
                                          poly, scratch, lanes_i, lanes_f, rec_face, rec_fx,
                                          rec_fy, rec_z, rec_box, rec_mask, counts[chunk])
        result[chunk, 0] = slots
        result[chunk, 1] = kept
        result[chunk, 2] = pieces
    return 0


@kernel
def clipped_stage(t, n_workers, faces, base, clip, screen, guard, width, height, cull,
                  ccw_front, slots, starts, rec_face, rec_fx, rec_fy, rec_z, rec_box, rec_mask,
                  counts):
    """Second setup pass (only when faces were clipped): chunk ``i`` (its ``slots[i]``
    slots) writes the pieces of its clipped faces from slot ``starts[i]`` on. Returns the
    pieces kept."""
    m = faces.shape[0]
    n_chunks = counts.shape[0]
    kept = 0
    poly = np.empty((MAX_POLY, 4))
    scratch = np.empty((MAX_POLY, 4))
    lanes_i = np.empty(LANE_ROWS * SETUP_LANES, np.int64)
    lanes_f = np.empty(LANE_FLOAT_ROWS * SETUP_LANES)
    for chunk in range(t, n_chunks, n_workers):
        k0 = chunk * m // n_chunks
        kept += setup_clipped(faces, k0, k0 + slots[chunk], base, starts[chunk], clip, screen,
                              guard, width, height, cull, ccw_front, poly, scratch, lanes_i,
                              lanes_f, rec_face, rec_fx, rec_fy, rec_z, rec_box, rec_mask,
                              counts[chunk])
    return kept


@kernel
def bin_stage(t, n_workers, rec_face, rec_box, n_faces, slots, offsets, items):
    """Band lists of the records of a batch of ``n_faces`` faces in submission order into
    ``items``: setup's chunk ``i`` (its ``slots[i]`` slots) writes from ``offsets[i]``
    (``bin.bin_offsets``)."""
    n_chunks = offsets.shape[0]
    for chunk in range(t, n_chunks, n_workers):
        k0 = chunk * n_faces // n_chunks
        fill_bins(rec_face, rec_box, k0, k0 + slots[chunk], offsets[chunk], items)
    return 0


@kernel
def raster_stage_band_words(t, n_workers, items, band_start, rec_face, rec_fx, rec_fy, rec_z,
                            rec_box, rec_mask, depth_bits, ids, width, height, vis, bounds, spans,
                            mode):
    """Depth test "less", "lequal", "greater" or "gequal" (word ``mode``: ``raster.
    WORD_MODES``) with depth writes, a draw in one batch: each band of worker t that has
    records is copied into its visibility words ``vis[t]`` (segment bounds ``bounds[t]``)
    over the columns its records can touch, rasterized there and copied back into
    ``depth_bits`` (the float32 depth buffer viewed as int32) and ``ids``; ``spans[band]``
    receives those columns (c0, c1), or (1, 0) for a band without records, which is left
    alone. The other ids are not this draw's: the shading skips them. Returns the
    fragments that passed the depth test."""
    n_bands = band_start.shape[0] - 1
    n_segments = bounds.shape[1] // BAND_ROWS
    vis = vis[t]
    bounds = bounds[t]
    passed = 0
    for band in range(t, n_bands, n_workers):
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        spans[band, 0] = 1
        spans[band, 1] = 0
        if band_start[band] == band_start[band + 1]:
            continue
        c0, c1 = band_columns(items, band_start[band], band_start[band + 1], rec_box)
        spans[band, 0] = c0
        spans[band, 1] = c1
        pack_columns(depth_bits, row_min, row_max, width, c0, c1, vis, bounds, mode)
        passed += raster_band_words(row_min, row_max, items, band_start[band],
                                    band_start[band + 1], rec_face, rec_fx, rec_fy, rec_z,
                                    rec_box, rec_mask, vis, width, bounds, n_segments, mode)
        unpack_columns(vis, row_min, row_max, width, c0, c1, depth_bits, ids, mode)
    return passed


@kernel
def pack_stage(t, n_workers, depth_bits, width, height, vis, bounds, mode):
    """The depth tests on words (``raster_stage_band_words``) over several batches of faces:
    the visibility words of every band, band b into ``vis[b]`` (bands, BAND_ROWS·width +
    VIS_PAD) and its segment bounds ``bounds[b]``, once before the first batch."""
    for band in range(t, vis.shape[0], n_workers):
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        pack_words(depth_bits, row_min * width, (row_max - row_min + 1) * width, vis[band],
                   bounds[band], mode)
    return 0


@kernel
def raster_stage_words(t, n_workers, items, band_start, rec_face, rec_fx, rec_fy, rec_z,
                       rec_box, rec_mask, width, height, vis, bounds, mode):
    """One batch of a draw into the words ``pack_stage`` filled (the worker's bands that
    have records). The words carry the real face ids, so after all batches they hold what
    one pass over all records would. Returns the fragments that passed."""
    n_bands = band_start.shape[0] - 1
    n_segments = bounds.shape[1] // BAND_ROWS
    passed = 0
    for band in range(t, n_bands, n_workers):
        if band_start[band] == band_start[band + 1]:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        passed += raster_band_words(row_min, row_max, items, band_start[band],
                                    band_start[band + 1], rec_face, rec_fx, rec_fy, rec_z,
                                    rec_box, rec_mask, vis[band], width, bounds[band],
                                    n_segments, mode)
    return passed


@kernel
def unpack_stage(t, n_workers, vis, depth_bits, ids, width, height, touched, mode):
    """After the last batch: the words of every band a batch had records in (``touched``)
    back into ``depth_bits`` and ``ids``."""
    for band in range(t, vis.shape[0], n_workers):
        if touched[band] == 0:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        unpack_words(vis[band], row_min * width, (row_max - row_min + 1) * width, depth_bits,
                     ids, mode)
    return 0


@kernel
def raster_stage(t, n_workers, items, band_start, rec_face, rec_fx, rec_fy, rec_z, rec_box,
                 depth, ids, width, height, depth_func, depth_write, touched):
    """Any other depth state: a band with records that no earlier batch of the draw had
    records in (``touched[band]`` 0) first clears its rows of ``ids`` to -1. Returns the
    fragments that passed the depth test."""
    n_bands = band_start.shape[0] - 1
    passed = 0
    edges = np.empty(9, np.int64)
    for band in range(t, n_bands, n_workers):
        if band_start[band] == band_start[band + 1]:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        if touched[band] == 0:
            for p in range(row_min * width, (row_max + 1) * width):
                ids[p] = -1
        passed += raster_band_generic(row_min, row_max, items, band_start[band],
                                      band_start[band + 1], rec_face, rec_fx, rec_fy, rec_z,
                                      rec_box, depth, ids, width, depth_func, depth_write,
                                      edges)
    return passed


# One shading worker per kernel variant, so a draw compiles (cold cache) only the variant
# it runs: one driver holding them all compiled every variant, 21 s of a 35 s cold frame.
# Each shades only the columns ``spans[band]`` (c0, c1) of each band whose ids the draw
# wrote (none where c0 > c1): the rest hold no pixel of the draw and their ids are not
# written (a small object in a large frame costs its own pixels, not the frame's).
@kernel
def shade_stage_constant(t, n_workers, ids, spans, width, height, rgba_const, color):
    """Unlit without vertex colours: ``shade_rows_constant`` band by band."""
    for band in range(t, (height + BAND_ROWS - 1) // BAND_ROWS, n_workers):
        c0, c1 = spans[band, 0], spans[band, 1]
        if c0 > c1:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        shade_rows_constant(row_min, row_max, c0, c1, ids, width, rgba_const, color)
    return 0


@kernel
def shade_stage_unlit_colors(t, n_workers, ids, spans, width, height, faces, clip, colors,
                             color):
    """Unlit with vertex colours: ``shade_rows_unlit_colors`` band by band."""
    adj = np.empty((3, 3))
    coef = np.empty((5, 3))
    starts = np.empty(width + 1, np.int64)
    for band in range(t, (height + BAND_ROWS - 1) // BAND_ROWS, n_workers):
        c0, c1 = spans[band, 0], spans[band, 1]
        if c0 > c1:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        shade_rows_unlit_colors(row_min, row_max, c0, c1, ids, width,
                                height, faces, clip, colors, color, adj, coef, starts)
    return 0


@kernel
def shade_stage_directional(t, n_workers, ids, spans, width, height, faces, clip, normals,
                            ray, eye, dir_lights, rgba_const, shininess, whole, color):
    """Phong with only directional lights (Lambert, and Blinn-Phong when ``ray`` or ``eye``
    is not None): ``shade_rows_directional`` band by band."""
    runs = np.empty((2, 2, width), np.int64)
    planes = np.empty((2, width, N_PLANES))
    attr = np.empty((ATTR_ROWS, width + LANES))
    lit = np.empty((3, width + LANES), color.dtype)
    columns = np.empty(width, np.int64)
    starts = np.empty(width + 1, np.int64)
    for band in range(t, (height + BAND_ROWS - 1) // BAND_ROWS, n_workers):
        c0, c1 = spans[band, 0], spans[band, 1]
        if c0 > c1:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        shade_rows_directional(row_min, row_max, c0, c1, ids, width,
                               height, faces, clip, normals, ray, eye, dir_lights, rgba_const,
                               shininess, whole, color, runs, planes, attr, lit, columns,
                               starts)
    return 0


@kernel
def shade_stage_phong_runs(t, n_workers, ids, spans, width, height, faces, clip, eye, normals,
                           material, lights, ambient, color):
    """Phong without vertex colours: ``shade_rows_phong_runs`` band by band."""
    base = np.empty(4)
    rgba = np.empty(4)
    starts = np.empty(width + 1, np.int64)
    for band in range(t, (height + BAND_ROWS - 1) // BAND_ROWS, n_workers):
        c0, c1 = spans[band, 0], spans[band, 1]
        if c0 > c1:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        shade_rows_phong_runs(row_min, row_max, c0, c1, ids, width,
                              height, faces, clip, eye, normals, material, lights, ambient,
                              color, base, rgba, starts)
    return 0


@kernel
def shade_stage_flat(t, n_workers, ids, spans, width, height, faces, eye, colors, has_colors,
                     material, lights, ambient, color):
    """Flat shading with the general lighting: ``shade_rows_flat`` band by band."""
    base = np.empty(4)
    starts = np.empty(width + 1, np.int64)
    runs = np.empty((2, 2, width), np.int64)
    run_rgba = np.empty((2, width, 4))
    for band in range(t, (height + BAND_ROWS - 1) // BAND_ROWS, n_workers):
        c0, c1 = spans[band, 0], spans[band, 1]
        if c0 > c1:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        shade_rows_flat(row_min, row_max, c0, c1, ids, width, faces, eye, colors, has_colors,
                        material, lights, ambient, color, base, starts, runs, run_rgba)
    return 0


@kernel
def shade_stage_gouraud(t, n_workers, ids, spans, width, height, faces, clip, eye, normals,
                        colors, has_colors, vertex_rgba, material, lights, ambient, color):
    """Gouraud shading with the general lighting: ``shade_rows_gouraud`` band by band."""
    adj = np.empty((3, 3))
    base = np.empty(4)
    rgba = np.empty(4)
    starts = np.empty(width + 1, np.int64)
    for band in range(t, (height + BAND_ROWS - 1) // BAND_ROWS, n_workers):
        c0, c1 = spans[band, 0], spans[band, 1]
        if c0 > c1:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        shade_rows_gouraud(row_min, row_max, c0, c1, ids, width,
                           height, faces, clip, eye, normals, colors, has_colors, vertex_rgba,
                           material, lights, ambient, color, adj, base, rgba, starts)
    return 0


@kernel
def shade_stage_phong(t, n_workers, ids, spans, width, height, faces, clip, eye, normals, colors,
                      has_colors, vertex_rgba, material, lights, ambient, color):
    """Phong shading with the general lighting: ``shade_rows_phong`` band by band."""
    adj = np.empty((3, 3))
    base = np.empty(4)
    rgba = np.empty(4)
    starts = np.empty(width + 1, np.int64)
    for band in range(t, (height + BAND_ROWS - 1) // BAND_ROWS, n_workers):
        c0, c1 = spans[band, 0], spans[band, 1]
        if c0 > c1:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        shade_rows_phong(row_min, row_max, c0, c1, ids, width,
                         height, faces, clip, eye, normals, colors, has_colors, vertex_rgba,
                         material, lights, ambient, color, adj, base, rgba, starts)
    return 0


# --- textured, blended and alpha-tested draws (compiled only when such a draw runs) ------
from .forward import forward_band
from .fragment import shade_rows_general
from .shade import shade_rows_lambert_textured
from .texture import SPAN


@kernel
def shade_stage_lambert_textured(t, n_workers, ids, spans, width, height, faces, clip, normals,
                                 dir_lights, rgba_const, color, uvs, rest, texels, table, tex):
    """Lambert with a "modulate" texture (deferred): ``shade_rows_lambert_textured`` band
    by band; ``rest`` (4,) the lit colour without the diffuse part."""
    planes = np.empty((3, 3))
    taps = np.empty((4, SPAN), np.int64)
    tap_w = np.empty((4, SPAN))
    trgba = np.empty((4, SPAN))
    lit = np.empty((3, width + LANES), color.dtype)
    starts = np.empty(width + 1, np.int64)
    for band in range(t, (height + BAND_ROWS - 1) // BAND_ROWS, n_workers):
        c0, c1 = spans[band, 0], spans[band, 1]
        if c0 > c1:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        shade_rows_lambert_textured(row_min, row_max, c0, c1, ids,
                                    width, height, faces, clip, normals, dir_lights,
                                    rgba_const, color, uvs, rest, texels, table, tex,
                                    planes, taps, tap_w, trgba, lit, starts)
    return 0


@kernel
def shade_general_stage(t, n_workers, ids, spans, width, height, mode, faces, clip, eye, normals,
                        colors, has_colors, vertex_rgba, vertex_rest, uvs, material, lights,
                        ambient, texels, table, tex, color):
    """Deferred shading of the other textured draws: ``shade_rows_general`` for the shading
    mode ``mode``, band by band."""
    adj = np.empty((3, 3))
    planes = np.empty((3, 3))
    lit = np.empty((2, 4))
    base = np.empty(4)
    rgba = np.empty(4)
    black = np.empty(material.shape[0])
    taps = np.empty((4, SPAN), np.int64)
    tap_w = np.empty((4, SPAN))
    trgba = np.empty((4, SPAN))
    starts = np.empty(width + 1, np.int64)
    for band in range(t, (height + BAND_ROWS - 1) // BAND_ROWS, n_workers):
        c0, c1 = spans[band, 0], spans[band, 1]
        if c0 > c1:
            continue
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        shade_rows_general(row_min, row_max, c0, c1, ids, width,
                           height, mode, faces, clip, eye, normals, colors, has_colors,
                           vertex_rgba, vertex_rest, uvs, material, lights, ambient, texels,
                           table, tex, color, adj, planes, lit, base, rgba, black, taps, tap_w,
                           trgba, starts)
    return 0


@kernel
def forward_stage(t, n_workers, items, band_start, rec_face, rec_fx, rec_fy, rec_z, rec_box,
                  depth, color, width, height, state, alpha_ref, mode, faces, clip, eye,
                  normals, colors, has_colors, vertex_rgba, vertex_rest, uvs, material, lights,
                  ambient, texels, table, tex, dir_lights, directional_rgba, specular, ray,
                  shininess, whole):
    """Forward rendering (blending, alpha test), each band's records in submission order;
    returns the fragments written. ``texels``, ``vertex_rgba``, ``vertex_rest`` and
    ``dir_lights`` may be None: that chooses ``forward_band``'s way of colouring, and what
    is compiled."""
    n_bands = band_start.shape[0] - 1
    written = 0
    edges = np.empty(9, np.int64)
    adj = np.empty((3, 3))
    planes = np.empty((3, 3))
    lit = np.empty((2, 4))
    base = np.empty(4)
    rgba = np.empty(4)
    black = np.empty(material.shape[0])
    taps = np.empty((4, SPAN), np.int64)
    tap_w = np.empty((4, SPAN))
    trgba = np.empty((4, SPAN))
    srgba = np.zeros((4, SPAN), np.float32)     # finish_span blends every lane: no garbage
    band_rgba = np.empty((4, BAND_ROWS * width), np.float32)      # (denormals)
    span_rgba = np.empty((4, SPAN), np.float32)
    zs = np.empty(SPAN, np.float32)
    ok = np.empty(SPAN, np.bool_)
    face_planes = np.empty(N_PLANES)
    lit32 = np.empty((3, SPAN + LANES), color.dtype)
    spec = np.empty(SPAN + LANES)
    coef = np.empty((5, 3))
    for band in range(t, n_bands, n_workers):
        row_min = band * BAND_ROWS
        row_max = min(height - 1, row_min + BAND_ROWS - 1)
        written += forward_band(row_min, row_max, items, band_start[band], band_start[band + 1],
                                rec_face, rec_fx, rec_fy, rec_z, rec_box, depth, color, width,
                                height, state, alpha_ref, mode, faces, clip, eye, normals,
                                colors, has_colors, vertex_rgba, vertex_rest, uvs, material,
                                lights, ambient, texels, table, tex, edges, adj, planes, lit,
                                base, rgba, black, taps, tap_w, trgba, srgba, zs, ok,
                                dir_lights, directional_rgba, specular, ray, shininess, whole,
                                face_planes, lit32, spec, coef, band_rgba, span_rgba)
    return written
