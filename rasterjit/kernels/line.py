"""Integer midpoint lines: the pixel set of a segment, and batches of segments drawn clipped.

Owns the line rule used everywhere in rasterjit (2-D ``draw.line``/``draw.lines`` and, later,
3-D wireframes). Does not own validation: callers pass int64 endpoints with
``|coordinate| <= 2**30`` (``rasterjit._validate.COORD_LIMIT``), which keeps every product
formed here below 2**63.

The rule (midpoint algorithm, Pitteway 1967 / Bresenham 1965; Foley & van Dam §3.2.2):
walk the major axis (x when ``|dx| >= |dy|``, else y) one pixel per step, endpoints
included, so a segment has ``max(|dx|, |dy|) + 1`` pixels. At major step ``i`` the minor
coordinate is the one nearest the true line; when the line passes exactly midway between
two pixels (the midpoint is on the line) the pixel with the *smaller* minor coordinate is
taken. That tie rule does not mention the walking direction, so both endpoint orders give
the same pixel set; internally every segment is walked from its endpoint with the smaller
major coordinate.

With ``da = |Δmajor|``, ``db = |Δminor|``, minor sign ``s`` and ``bias = 1 if s > 0 else 0``,
the minor offset at step ``i`` is ``q(i) = floor((2·i·db + da − bias) / (2·da))``; the
kernels keep the midpoint decision variable as the remainder of that division and update
it incrementally (add ``2·db`` per step, carry into ``q`` when it reaches ``2·da``). Because
``q`` is a closed form, a segment can start at any step: clipping to the image computes
the first and last steps whose pixel is inside, in O(1), so clipping never changes which
pixels inside the image are drawn and a segment far outside costs nothing.
"""
import numpy as np

from .._jit import kernel
from .clip import N_CLIP_PLANES, plane_distance, put_on_plane


@kernel
def line_params(x0, y0, x1, y1):
    """Canonical form of a segment: ``(x_major, a0, b0, da, db, s, bias)``.

    ``a`` is the major coordinate, ``b`` the minor; the walk starts at (a0, b0), the endpoint
    with the smaller major coordinate, and takes ``da`` steps.
    """
    x_major = abs(x1 - x0) >= abs(y1 - y0)
    if x_major:
        a0, b0, a1, b1 = x0, y0, x1, y1
    else:
        a0, b0, a1, b1 = y0, x0, y1, x1
    if a1 < a0:
        a0, b0, a1, b1 = a1, b1, a0, b0
    da = a1 - a0
    db = b1 - b0
    s = 1
    if db < 0:
        s = -1
        db = -db
    bias = 1 if s > 0 else 0
    return x_major, a0, b0, da, db, s, bias


@kernel
def first_step_at_least(q_target, da, db, bias):
    """Smallest step ``i >= 0`` with ``q(i) >= q_target`` (requires ``q_target <= db``)."""
    if q_target <= 0:
        return 0
    num = 2 * da * q_target - da + bias
    return (num + 2 * db - 1) // (2 * db)


@kernel
def last_step_at_most(q_target, da, db, bias):
    """Largest step ``i`` with ``q(i) <= q_target`` (``da`` if every step qualifies)."""
    if db == 0 or q_target >= db:
        return da
    return (2 * da * (q_target + 1) - da + bias - 1) // (2 * db)


@kernel
def clip_steps(a0, b0, da, db, s, bias, a_min, a_max, b_min, b_max):
    """First and last steps whose pixel lies in the box ``[a_min, a_max] x [b_min, b_max]``
    (inclusive, inside the image); ``lo > hi`` when there is none."""
    lo = max(0, a_min - a0)
    hi = min(da, a_max - a0)
    if s > 0:
        q_lo = b_min - b0
        q_hi = b_max - b0
    else:
        q_lo = b0 - b_max
        q_hi = b0 - b_min
    q_lo = max(q_lo, 0)
    q_hi = min(q_hi, db)
    if lo > hi or q_lo > q_hi:
        return 1, 0
    lo = max(lo, first_step_at_least(q_lo, da, db, bias))
    hi = min(hi, last_step_at_most(q_hi, da, db, bias))
    return lo, hi


@kernel
def line_pixels(x0, y0, x1, y1, out):
    """Write the segment's pixels into ``out`` ((n, 2) int32, n = max(|dx|,|dy|)+1), in order
    from (x0, y0) to (x1, y1). Returns n."""
    x_major, a0, b0, da, db, s, bias = line_params(x0, y0, x1, y1)
    two_da = 2 * da
    num = da - bias
    q = num // two_da if da > 0 else 0
    rem = num - q * two_da if da > 0 else 0
    forward = (x0 <= x1) if x_major else (y0 <= y1)
    for i in range(da + 1):
        k = i if forward else da - i
        a = a0 + i
        b = b0 + s * q
        if x_major:
            out[k, 0] = a
            out[k, 1] = b
        else:
            out[k, 0] = b
            out[k, 1] = a
        rem += 2 * db
        if rem >= two_da:
            rem -= two_da
            q += 1
    return da + 1


@kernel
def color_channels(color):
    """The (up to 4) values of ``color`` as scalars, padded by repeating the first."""
    n = color.shape[0]
    c0 = color[0]
    c1 = color[1] if n > 1 else c0
    c2 = color[2] if n > 2 else c0
    c3 = color[3] if n > 3 else c0
    return c0, c1, c2, c3


@kernel
def store_pixel(flat, offset, channels, c0, c1, c2, c3):
    """Write one pixel of ``channels`` values at ``offset``; the branches are the same for
    every pixel of a loop, so they predict perfectly and cost less than a channel loop."""
    flat[offset] = c0
    if channels > 1:
        flat[offset + 1] = c1
        if channels > 2:
            flat[offset + 2] = c2
            if channels > 3:
                flat[offset + 3] = c3


@kernel
def draw_segment(flat, width, channels, x0, y0, x1, y1, color, row_min, row_max):
    """Draw the part of one segment that lies in image rows ``row_min..row_max``.

    ``flat`` is the (H, W, C) image viewed as 1-D, ``color`` (C,); returns pixels written.
    The walk moves a flat offset by one major step per pixel and one minor step per carry
    of the decision variable.
    """
    x_major, a0, b0, da, db, s, bias = line_params(x0, y0, x1, y1)
    if x_major:
        lo, hi = clip_steps(a0, b0, da, db, s, bias, 0, width - 1, row_min, row_max)
        step_a = channels
        step_b = s * width * channels
    else:
        lo, hi = clip_steps(a0, b0, da, db, s, bias, row_min, row_max, 0, width - 1)
        step_a = width * channels
        step_b = s * channels
    if lo > hi:
        return 0
    two_da = 2 * da
    q = 0
    rem = da - bias
    if lo > 0:
        num = 2 * lo * db + da - bias
        q = num // two_da
        rem = num - q * two_da
    a = a0 + lo
    b = b0 + s * q
    offset = (b * width + a) * channels if x_major else (a * width + b) * channels
    c0, c1, c2, c3 = color_channels(color)
    for _ in range(hi - lo + 1):
        store_pixel(flat, offset, channels, c0, c1, c2, c3)
        # branch-free carry: the carry pattern of a random slope defeats branch prediction
        rem += 2 * db
        carry = np.int64(rem >= two_da)
        rem -= carry * two_da
        offset += step_a + carry * step_b
    return hi - lo + 1


@kernel
def draw_segments_in_rows(image, segments, colors, row_min, row_max):
    """Draw, in order, the part of every segment of ``segments`` (N, 4) int64 that lies in
    rows ``row_min..row_max`` of ``image`` (H, W, C). ``colors`` is (1, C) or (N, C).

    Returns the number of pixel writes. Segments whose rows or columns miss the box are
    rejected with four compares, before any division.
    """
    height, width, channels = image.shape
    flat = image.reshape(-1)
    per_segment = colors.shape[0] > 1
    total = 0
    for n in range(segments.shape[0]):
        x0 = segments[n, 0]
        y0 = segments[n, 1]
        x1 = segments[n, 2]
        y1 = segments[n, 3]
        if min(y0, y1) > row_max or max(y0, y1) < row_min:
            continue
        if min(x0, x1) >= width or max(x0, x1) < 0:
            continue
        c = n if per_segment else 0
        total += draw_segment(flat, width, channels, x0, y0, x1, y1, colors[c],
                              row_min, row_max)
    return total


@kernel
def clip_segment(p, q, guard, ends):
    """Liang–Barsky (1984) clipping of the clip-space segment p → q ((4,) each) against the
    near, far and guard-band planes (``clip.plane_distance``). The kept part's end points go
    to ``ends`` (2, 4), each set exactly onto the plane that cut it. Returns False when
    nothing remains."""
    t0 = 0.0
    t1 = 1.0
    plane0 = -1
    plane1 = -1
    for plane in range(N_CLIP_PLANES):
        dp = plane_distance(plane, guard, p[0], p[1], p[2], p[3])
        dq = plane_distance(plane, guard, q[0], q[1], q[2], q[3])
        if not (dp >= 0.0 or dq >= 0.0):
            return False
        if dp < 0.0:
            t = dp / (dp - dq)
            if t > t0:
                t0, plane0 = t, plane
        elif dq < 0.0:
            t = dp / (dp - dq)
            if t < t1:
                t1, plane1 = t, plane
    if t0 > t1:
        return False
    for k in range(4):
        ends[0, k] = p[k] + t0 * (q[k] - p[k])
        ends[1, k] = p[k] + t1 * (q[k] - p[k])
    if plane0 >= 0:
        put_on_plane(ends, 0, plane0, guard)
    if plane1 >= 0:
        put_on_plane(ends, 1, plane1, guard)
    return True


@kernel
def window_pixel(point, width, height):
    """The pixel (column, row) containing the window position of clip-space ``point``, and
    its window depth."""
    inv_w = 1.0 / point[3]
    sx = (point[0] * inv_w + 1.0) * 0.5 * width
    sy = (1.0 - point[1] * inv_w) * 0.5 * height
    return np.int64(np.floor(sx)), np.int64(np.floor(sy)), (point[2] * inv_w + 1.0) * 0.5


@kernel
def draw_segments_3d(clip, color, rgba, depth, width, height, guard, bias, depth_write,
                     reverse):
    """Depth-tested midpoint lines: segment n runs from ``clip[2n]`` to ``clip[2n+1]``
    ((2N, 4) clip coordinates). Each is clipped (``clip_segment``), its ends are taken to the
    pixels that contain them, and the pixels of the integer line between them are written
    into the flat RGBA ``color`` where ``z + bias <= depth`` (``reverse``: ``z + bias >=
    depth``, for a depth range where the larger depth wins; depth linear along the line in
    window space, as OpenGL interpolates it). Returns pixels written."""
    written = 0
    ends = np.empty((2, 4))
    for n in range(clip.shape[0] // 2):
        if not clip_segment(clip[2 * n], clip[2 * n + 1], guard, ends):
            continue
        x0, y0, z0 = window_pixel(ends[0], width, height)
        x1, y1, z1 = window_pixel(ends[1], width, height)
        x_major, a0, b0, da, db, s, bias_q = line_params(x0, y0, x1, y1)
        if x_major:
            lo, hi = clip_steps(a0, b0, da, db, s, bias_q, 0, width - 1, 0, height - 1)
        else:
            lo, hi = clip_steps(a0, b0, da, db, s, bias_q, 0, height - 1, 0, width - 1)
        forward = (x0 <= x1) if x_major else (y0 <= y1)
        za, zb = (z0, z1) if forward else (z1, z0)
        for i in range(lo, hi + 1):
            q_i = (2 * i * db + da - bias_q) // (2 * da) if da > 0 else 0
            a = a0 + i
            b = b0 + s * q_i
            col, row = (a, b) if x_major else (b, a)
            z = za + (zb - za) * (i / da if da > 0 else 0.0)
            pix = row * width + col
            if (z + bias >= depth[pix]) if reverse else (z + bias <= depth[pix]):
                for ch in range(4):
                    color[4 * pix + ch] = rgba[ch]
                if depth_write:
                    depth[pix] = z
                written += 1
    return written
