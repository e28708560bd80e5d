"""Interpolated 2-D triangles: coverage by exact integer edge functions, colour two ways.

Owns the 2-D triangle coverage rule and the two classic ways of interpolating vertex
colours across a triangle:

* barycentric (Möbius 1827; Foley & van Dam §3.6, Pineda 1988 for edge functions): each
  covered pixel's colour is ``α·c0 + β·c1 + γ·c2`` with the weights the ratios of
  sub-triangle areas, i.e. of edge functions, to the whole;
* scanline, i.e. bilinear (Gouraud 1971): the colour is interpolated along the left and the
  right edge as a function of y, then across the span as a function of x.

Both cover exactly the same pixels: vertices are snapped to 1/256 pixel (8 sub-pixel bits),
and a pixel is covered when its centre (c + 0.5, r + 0.5) is inside. A centre exactly on an
edge is covered when that edge is a left edge or a bottom edge of the y-down image (the
rule of DESIGN.md), so triangles that share an edge cover each pixel on it once. Snapped
coordinates are int64 with ``|x| <= 2**28`` (callers keep vertices within ±2**20 pixels),
so every edge-function product stays below 2**60. Colours are float64 (K, C) arrays in the
image's units; ``quantize`` rounds and clamps to 0..255 for uint8 images.
"""
import math

import numpy as np

from .._jit import inline_kernel, kernel

SUBPIXEL_BITS = 8   # sub-pixel bits
SUBPIXEL = 1 << SUBPIXEL_BITS
HALF = SUBPIXEL // 2


@inline_kernel
def snap(value):
    """A pixel coordinate as a fixed-point integer in 1/256 pixel, nearest, ties up."""
    return np.int64(math.floor(value * SUBPIXEL + 0.5))


@inline_kernel
def edge_bias(x0, y0, x1, y1):
    """0 for an edge whose centres belong to the triangle (left or bottom edge of a triangle
    with positive area in y-down coordinates), 1 otherwise: ``inside ⟺ E − bias ≥ 0``.
    Bitwise, without branches (it runs in setup's vectorized loop)."""
    dy = y1 - y0
    dx = x1 - x0
    return 1 - (np.int64(dy > 0) | (np.int64(dy == 0) & np.int64(dx > 0)))


@inline_kernel
def edge_value(x0, y0, x1, y1, px, py):
    """Edge function of the directed edge (x0, y0) → (x1, y1) at (px, py), all fixed point;
    positive on the side where a positive-area triangle's interior lies (y-down)."""
    return (px - x0) * (y1 - y0) - (py - y0) * (x1 - x0)


@kernel
def setup(tri, colors_in, fx, fy, colors):
    """Snap ``tri`` (3, 2) float64 into ``fx``, ``fy`` (3,) int64 with positive doubled area,
    copying ``colors_in`` (3, C) into ``colors`` in the same vertex order. Returns the doubled
    area in fixed point squared (0 for a degenerate triangle)."""
    for i in range(3):
        fx[i] = snap(tri[i, 0])
        fy[i] = snap(tri[i, 1])
        colors[i, :] = colors_in[i, :]
    area2 = edge_value(fx[0], fy[0], fx[1], fy[1], fx[2], fy[2])
    if area2 < 0:
        fx[1], fx[2] = fx[2], fx[1]
        fy[1], fy[2] = fy[2], fy[1]
        for ch in range(colors.shape[1]):
            colors[1, ch], colors[2, ch] = colors[2, ch], colors[1, ch]
        area2 = -area2
    return area2


@kernel
def pixel_box(fx, fy, height, width):
    """Rows and columns whose centres can be inside, clipped to the image: (r0, r1, c0, c1),
    inclusive; empty when r0 > r1 or c0 > c1."""
    c0 = max(0, (min(fx[0], fx[1], fx[2]) - HALF) // SUBPIXEL)
    c1 = min(width - 1, (max(fx[0], fx[1], fx[2]) - HALF) // SUBPIXEL + 1)
    r0 = max(0, (min(fy[0], fy[1], fy[2]) - HALF) // SUBPIXEL)
    r1 = min(height - 1, (max(fy[0], fy[1], fy[2]) - HALF) // SUBPIXEL + 1)
    return r0, r1, c0, c1


@kernel
def store(image, r, c, values, quantize):
    """Write ``values`` (C,) float64 to pixel (r, c), rounded and clamped for uint8 images."""
    for ch in range(image.shape[2]):
        value = values[ch]
        if quantize:
            value = min(max(math.floor(value + 0.5), 0.0), 255.0)
        image[r, c, ch] = value


@inline_kernel
def span_limits(fx, fy, r, c_lo, c_hi):
    """The columns ``c_lo..c_hi`` of row ``r`` whose centres pass all three edge tests, as
    exact integer bounds solved from the edge functions (empty when lo > hi)."""
    py = np.int64(r) * SUBPIXEL + HALF
    for i in range(3):
        j = (i + 1) % 3
        bias = edge_bias(fx[i], fy[i], fx[j], fy[j])
        a = fy[j] - fy[i]                       # E = a·px + k, px = c·256 + 128
        k = edge_value(fx[i], fy[i], fx[j], fy[j], 0, py)
        if a == 0:
            if k - bias < 0:
                return 1, 0
        elif a > 0:                             # a·(256c + 128) + k − bias ≥ 0
            num = bias - k - HALF * a
            den = SUBPIXEL * a
            c_lo = max(c_lo, -((-num) // den))  # ceil
        else:
            num = k - bias + HALF * a
            den = -SUBPIXEL * a
            c_hi = min(c_hi, num // den)        # floor of (k − bias + 128a) / (−256a)
    return c_lo, c_hi


@kernel
def fill_barycentric(image, fx, fy, colors, area2, quantize, values):
    """Fill one set-up triangle, colour by barycentric weights; returns pixels written.

    The three edge functions are evaluated at the first centre of each row and stepped by
    their x increments, so the inner loop adds three integers per pixel.
    """
    height, width, channels = image.shape
    r0, r1, c0, c1 = pixel_box(fx, fy, height, width)
    b0 = edge_bias(fx[1], fy[1], fx[2], fy[2])
    b1 = edge_bias(fx[2], fy[2], fx[0], fy[0])
    b2 = edge_bias(fx[0], fy[0], fx[1], fy[1])
    inv_area = 1.0 / area2
    count = 0
    for r in range(r0, r1 + 1):
        py = np.int64(r) * SUBPIXEL + HALF
        px = np.int64(c0) * SUBPIXEL + HALF
        w0 = edge_value(fx[1], fy[1], fx[2], fy[2], px, py)   # weight of vertex 0
        w1 = edge_value(fx[2], fy[2], fx[0], fy[0], px, py)
        w2 = edge_value(fx[0], fy[0], fx[1], fy[1], px, py)
        s0 = (fy[2] - fy[1]) * SUBPIXEL
        s1 = (fy[0] - fy[2]) * SUBPIXEL
        s2 = (fy[1] - fy[0]) * SUBPIXEL
        for c in range(c0, c1 + 1):
            if w0 - b0 >= 0 and w1 - b1 >= 0 and w2 - b2 >= 0:
                alpha = w0 * inv_area
                beta = w1 * inv_area
                gamma = w2 * inv_area
                for ch in range(channels):
                    values[ch] = (alpha * colors[0, ch] + beta * colors[1, ch]
                                  + gamma * colors[2, ch])
                store(image, r, c, values, quantize)
                count += 1
            w0 += s0
            w1 += s1
            w2 += s2
    return count


@kernel
def edge_at_row(fx, fy, py, side):
    """Index i of the edge i → i+1 that crosses scanline ``py`` on ``side`` (+1 left, −1 right),
    or -1; an edge crosses when its y-range contains ``py``."""
    for i in range(3):
        j = (i + 1) % 3
        a = fy[j] - fy[i]
        if a * side > 0 and min(fy[i], fy[j]) <= py <= max(fy[i], fy[j]):
            return i
    return -1


@kernel
def edge_point(fx, fy, colors, i, py, values):
    """x (in pixels) where edge i → i+1 crosses scanline ``py`` (fixed point); the colour
    there, interpolated linearly along the edge in y, goes to ``values``."""
    j = (i + 1) % 3
    t = (py - fy[i]) / (fy[j] - fy[i])
    for ch in range(values.shape[0]):
        values[ch] = colors[i, ch] + t * (colors[j, ch] - colors[i, ch])
    return (fx[i] + t * (fx[j] - fx[i])) / SUBPIXEL


@kernel
def fill_scanline(image, fx, fy, colors, quantize, left, right, values):
    """Fill one set-up triangle row by row, colour bilinear: along the left and right edges,
    then across the span; returns pixels written. ``left``, ``right``, ``values`` (C,) scratch."""
    height, width, channels = image.shape
    r0, r1, c0, c1 = pixel_box(fx, fy, height, width)
    count = 0
    for r in range(r0, r1 + 1):
        lo, hi = span_limits(fx, fy, r, c0, c1)
        if lo > hi:
            continue
        py = np.int64(r) * SUBPIXEL + HALF
        il = edge_at_row(fx, fy, py, 1)
        ir = edge_at_row(fx, fy, py, -1)
        xl = edge_point(fx, fy, colors, il, py, left)
        xr = edge_point(fx, fy, colors, ir, py, right)
        inv_span = 1.0 / (xr - xl)
        for c in range(lo, hi + 1):
            s = (c + 0.5 - xl) * inv_span
            for ch in range(channels):
                values[ch] = left[ch] + s * (right[ch] - left[ch])
            store(image, r, c, values, quantize)
        count += hi - lo + 1
    return count


@kernel
def fill_triangles(image, triangles, colors, scanline, quantize):
    """Fill ``triangles`` (N, 3, 2) float64 with ``colors`` (N, 3, C) float64 in order, by the
    scanline (bilinear) method when ``scanline`` else barycentric. Returns pixels written."""
    channels = image.shape[2]
    fx = np.empty(3, np.int64)
    fy = np.empty(3, np.int64)
    tri_colors = np.empty((3, channels), np.float64)
    left = np.empty(channels, np.float64)
    right = np.empty(channels, np.float64)
    values = np.empty(channels, np.float64)
    count = 0
    for n in range(triangles.shape[0]):
        area2 = setup(triangles[n], colors[n], fx, fy, tri_colors)
        if area2 == 0:
            continue
        if scanline:
            count += fill_scanline(image, fx, fy, tri_colors, quantize, left, right, values)
        else:
            count += fill_barycentric(image, fx, fy, tri_colors, area2, quantize, values)
    return count
