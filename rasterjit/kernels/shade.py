"""Shading: the colour of every visible pixel, and OpenGL's fixed-function lighting.

Owns the lighting formula (OpenGL 2.1 spec §2.14.1, local viewer, lights in eye space):
``c = e + a_m·a_scene + Σ att·spot·(max(n·l, 0)·d_m·d_l + [n·l > 0]·max(n·h, 0)^s·s_m·s_l)``
with ``h = normalize(l + v)``, and the shading modes built on it: unlit (material or vertex
colour), flat (one geometric normal per face, lit at the face centroid), Gouraud (lit per
vertex, colours interpolated) and Phong (normals and positions interpolated, renormalized,
lit per pixel). Attributes are interpolated perspective-correctly with barycentric weights
recovered from the clip-space vertices at each pixel centre (homogeneous rasterization,
Olano & Greer 1997), so clipped triangles need no new vertices.

Reflectance models other than OpenGL's Blinn-Phong replace the per-light diffuse and
specular terms (``light_rgb``; each helper cites its source): Phong (Phong 1975), Oren-Nayar
(Oren & Nayar 1994) and Cook-Torrance with GGX (Cook & Torrance 1982; Walter et al. 2007;
Schlick 1994; Heitz 2014). Two-sided lighting (GL_LIGHT_MODEL_TWO_SIDE) flips the normal of
a point that faces away from the viewer (n·v < 0) before it is lit; per vertex in Gouraud,
per pixel in Phong, by the face normal in flat shading.

Packed inputs (see ``rasterjit.material`` and ``rasterjit.lights``):
``material`` (17,): ambient rgb [0:3], diffuse rgba [3:7], specular rgb [7:10],
shininess [10], emission rgb [11:14], [14] = 1 when the ambient colour follows the diffuse
(vertex) colour, reflectance model [15] (index into ``REFLECTANCE_MODELS``), roughness [16]
in 0..1. ``lights`` (L, 16), eye space: kind [0] (1 directional, 2 point, 3 spot),
position, or unit direction towards a directional light [1:4], colour [4:7], attenuation
kc, kl, kq [7:10], unit spot direction [10:13], cos(cutoff) [13] (-2 for no cone), spot
exponent [14]. ``ambient`` (4,), the light model: the scene ambient rgb [0:3] (the sum of
the AmbientLights), [3] = 1 for two-sided lighting.
"""
import math

import numpy as np

from .._jit import fragment_kernel, inline_kernel, kernel, prefetch
from .texture import SPAN, sample_span

UNLIT = 0
FLAT = 1
GOURAUD = 2
PHONG = 3
SHADING_MODES = ("unlit", "flat", "gouraud", "phong")
# kernel variants beyond the four modes, chosen once per draw (DESIGN.md: variants are
# separate kernels): unlit without vertex colours is one constant colour, unlit with them
# an interpolation; one-sided Phong with only directional lights, a black specular, no
# vertex colours and the Blinn-Phong or Phong model is Lambert per pixel and needs neither
# eye positions nor a view vector.
CONSTANT = 4
UNLIT_COLORS = 5
LAMBERT = 6
LAMBERT_TEXTURED = 7        # LAMBERT with a "modulate" texture (deferred draws)
PHONG_RUNS = 8              # Phong without vertex colours: the general lighting per pixel,
                            # the normal and position from attribute planes set up per run
BLINN = 9                   # LAMBERT with a Blinn-Phong specular (directional lights only);
                            # both run shade_rows_directional (deferred) and lambert_rows,
                            # with blinn_lights for BLINN, in forward.forward_band
# reflectance models (``material[15]``), read once per lit point: the branches are uniform
# over a draw
REFLECTANCE_MODELS = ("blinn-phong", "phong", "oren-nayar", "cook-torrance")
BLINN_PHONG = 0
PHONG_MODEL = 1
OREN_NAYAR = 2
COOK_TORRANCE = 3
GGX_MIN_ALPHA = 1e-3    # roughness 0 would make the GGX lobe a delta (0/0 at n·h = 1)


@kernel
def oren_nayar_factor(nx, ny, nz, lx, ly, lz, vx, vy, vz, ndotl, on_a, on_b):
    """Oren & Nayar 1994 ("Generalization of Lambert's reflectance model", SIGGRAPH), the
    qualitative model: ``A + B·max(0, cos(φr − φi))·sin α·tan β`` with α = max(θi, θr),
    β = min(θi, θr) (θi, θr the angles of l and v to n; φ their azimuths about n). The
    viewer's cosine is clamped at 0 (a grazing view); ``ndotl`` > 0."""
    cos_v = nx * vx + ny * vy + nz * vz
    ndotv = min(max(cos_v, 0.0), 1.0)
    ci = min(ndotl, 1.0)
    # azimuth difference: l and v projected onto the tangent plane
    tlx, tly, tlz = lx - ndotl * nx, ly - ndotl * ny, lz - ndotl * nz
    tvx, tvy, tvz = vx - cos_v * nx, vy - cos_v * ny, vz - cos_v * nz
    tl2 = tlx * tlx + tly * tly + tlz * tlz
    tv2 = tvx * tvx + tvy * tvy + tvz * tvz
    cos_phi = 0.0
    if tl2 > 1e-24 and tv2 > 1e-24:
        cos_phi = max((tlx * tvx + tly * tvy + tlz * tvz) / math.sqrt(tl2 * tv2), 0.0)
    cos_alpha = min(ci, ndotv)              # the larger angle has the smaller cosine
    cos_beta = max(ci, ndotv)               # >= ndotl > 0
    sin_alpha = math.sqrt(max(1.0 - cos_alpha * cos_alpha, 0.0))
    tan_beta = math.sqrt(max(1.0 - cos_beta * cos_beta, 0.0)) / cos_beta
    return on_a + on_b * cos_phi * sin_alpha * tan_beta


@kernel
def phong_specular(nx, ny, nz, lx, ly, lz, vx, vy, vz, ndotl, shininess):
    """Phong 1975 ("Illumination for computer generated pictures", CACM 18(6)):
    ``max(r·v, 0)^s`` with the mirror direction ``r = 2(n·l)n − l`` (0^0 = 1, as OpenGL's
    ``max(n·h, 0)^s``)."""
    rx = 2.0 * ndotl * nx - lx
    ry = 2.0 * ndotl * ny - ly
    rz = 2.0 * ndotl * nz - lz
    rdotv = max(rx * vx + ry * vy + rz * vz, 0.0)
    return rdotv ** shininess if rdotv > 0.0 or shininess != 0.0 else 1.0


@kernel
def cook_torrance_specular(nx, ny, nz, lx, ly, lz, vx, vy, vz, ndotl, alpha, f0r, f0g, f0b):
    """Microfacet specular (Cook & Torrance 1982, "A reflectance model for computer
    graphics", ACM TOG 1(1)) ``D·G·F / (4 (n·l)(n·v)) · (n·l)`` per rgb channel, with the
    GGX / Trowbridge-Reitz distribution ``D = α² / (π ((n·h)²(α² − 1) + 1)²)`` (Walter et
    al. 2007, "Microfacet models for refraction through rough surfaces", EGSR), the
    height-correlated Smith masking-shadowing ``G = 1 / (1 + Λ(l) + Λ(v))`` (Heitz 2014,
    "Understanding the masking-shadowing function in microfacet-based BRDFs", JCGT 3(2)),
    folded with the 1/(4 (n·l)(n·v)) into ``0.5 / ((n·l)·√((n·v)²(1 − α²) + α²) +
    (n·v)·√((n·l)²(1 − α²) + α²))``, and Schlick's Fresnel ``F = F0 + (1 − F0)(1 − v·h)^5``
    (Schlick 1994, "An inexpensive BRDF model for physically-based rendering", CGF 13(3)).
    Zero when the viewer is below the surface (n·v <= 0); ``ndotl`` > 0, ``alpha`` > 0."""
    ndotv = nx * vx + ny * vy + nz * vz
    if ndotv <= 0.0:
        return 0.0, 0.0, 0.0
    hx, hy, hz = lx + vx, ly + vy, lz + vz
    hlen = math.sqrt(hx * hx + hy * hy + hz * hz)
    if hlen <= 0.0:
        return 0.0, 0.0, 0.0
    ndoth = max((nx * hx + ny * hy + nz * hz) / hlen, 0.0)
    vdoth = min(max((vx * hx + vy * hy + vz * hz) / hlen, 0.0), 1.0)
    a2 = alpha * alpha
    t = ndoth * ndoth * (a2 - 1.0) + 1.0
    d = a2 / (math.pi * t * t)
    vis = 0.5 / (ndotl * math.sqrt(ndotv * ndotv * (1.0 - a2) + a2)
                 + ndotv * math.sqrt(ndotl * ndotl * (1.0 - a2) + a2))
    k = d * vis * ndotl
    fw = (1.0 - vdoth) ** 5
    return (k * (f0r + (1.0 - f0r) * fw), k * (f0g + (1.0 - f0g) * fw),
            k * (f0b + (1.0 - f0b) * fw))


@inline_kernel
def light_rgb(nx, ny, nz, px, py, pz, material, dr, dg, db, ar, ag, ab, lights, ambient):
    """OpenGL lighting at eye-space point p with unit normal n, diffuse colour d and
    ambient colour a of the material (already resolved for vertex colours). Returns rgb.
    The material's reflectance model (``material[15]``) chooses the diffuse and specular
    terms; it is the same for every point of a draw."""
    r = material[11] + ar * ambient[0]
    g = material[12] + ag * ambient[1]
    b = material[13] + ab * ambient[2]
    shininess = material[10]
    model = material[15]
    rough = material[16]
    s2 = rough * rough
    on_a = 1.0 - 0.5 * s2 / (s2 + 0.33)
    on_b = 0.45 * s2 / (s2 + 0.09)
    alpha = max(s2, GGX_MIN_ALPHA)
    specular = material[7] != 0.0 or material[8] != 0.0 or material[9] != 0.0
    vlen = math.sqrt(px * px + py * py + pz * pz)
    vx, vy, vz = (-px / vlen, -py / vlen, -pz / vlen) if vlen > 0.0 else (0.0, 0.0, 1.0)
    for i in range(lights.shape[0]):
        kind = lights[i, 0]
        if kind == 1.0:
            lx, ly, lz = lights[i, 1], lights[i, 2], lights[i, 3]
            att = 1.0
        else:
            lx = lights[i, 1] - px
            ly = lights[i, 2] - py
            lz = lights[i, 3] - pz
            d = math.sqrt(lx * lx + ly * ly + lz * lz)
            if d > 0.0:
                lx, ly, lz = lx / d, ly / d, lz / d
            att = 1.0 / (lights[i, 7] + lights[i, 8] * d + lights[i, 9] * d * d)
            if kind == 3.0:
                cos_angle = -(lx * lights[i, 10] + ly * lights[i, 11] + lz * lights[i, 12])
                if cos_angle < lights[i, 13]:
                    continue
                if lights[i, 14] != 0.0:
                    att *= max(cos_angle, 0.0) ** lights[i, 14]
        ndotl = nx * lx + ny * ly + nz * lz
        if ndotl <= 0.0:
            continue
        diffuse = att * ndotl
        if model == OREN_NAYAR:
            diffuse *= oren_nayar_factor(nx, ny, nz, lx, ly, lz, vx, vy, vz, ndotl, on_a, on_b)
        r += diffuse * dr * lights[i, 4]
        g += diffuse * dg * lights[i, 5]
        b += diffuse * db * lights[i, 6]
        if not specular:                # a black specular adds nothing (and pow is dear)
            continue
        if model == COOK_TORRANCE:
            sr, sg, sb = cook_torrance_specular(nx, ny, nz, lx, ly, lz, vx, vy, vz, ndotl,
                                                alpha, material[7], material[8], material[9])
            r += att * sr * lights[i, 4]
            g += att * sg * lights[i, 5]
            b += att * sb * lights[i, 6]
            continue
        if model == PHONG_MODEL:
            spec = att * phong_specular(nx, ny, nz, lx, ly, lz, vx, vy, vz, ndotl, shininess)
        else:
            hx, hy, hz = lx + vx, ly + vy, lz + vz
            hlen = math.sqrt(hx * hx + hy * hy + hz * hz)
            if hlen <= 0.0:
                continue
            ndoth = max((nx * hx + ny * hy + nz * hz) / hlen, 0.0)
            spec = att * (ndoth ** shininess if ndoth > 0.0 or shininess != 0.0 else 1.0)
        r += spec * material[7] * lights[i, 4]
        g += spec * material[8] * lights[i, 5]
        b += spec * material[9] * lights[i, 6]
    return r, g, b


@inline_kernel
def base_colors(material, colors, has_colors, i0, i1, i2, w0, w1, w2, out):
    """The diffuse rgba at a point with vertex weights w (vertex colours interpolated, or
    the material's) into ``out`` (4,)."""
    if has_colors:
        n = colors.shape[1]
        for ch in range(3):
            out[ch] = w0 * colors[i0, ch] + w1 * colors[i1, ch] + w2 * colors[i2, ch]
        out[3] = (w0 * colors[i0, 3] + w1 * colors[i1, 3] + w2 * colors[i2, 3]) if n > 3 else 1.0
    else:
        for ch in range(4):
            out[ch] = material[3 + ch]


@inline_kernel
def lit_point(material, lights, ambient, nx, ny, nz, px, py, pz, base, out):
    """Light a point with the diffuse rgba ``base``; rgba into ``out``. With two-sided
    lighting (``ambient[3]``) a normal facing away from the viewer (n·v < 0, v towards the
    eye at the origin) is flipped first."""
    if ambient[3] != 0.0 and nx * px + ny * py + nz * pz > 0.0:
        nx, ny, nz = -nx, -ny, -nz
    if material[14] != 0.0:
        ar, ag, ab = base[0], base[1], base[2]
    else:
        ar, ag, ab = material[0], material[1], material[2]
    r, g, b = light_rgb(nx, ny, nz, px, py, pz, material, base[0], base[1], base[2],
                        ar, ag, ab, lights, ambient)
    out[0] = r
    out[1] = g
    out[2] = b
    out[3] = base[3]


@kernel
def light_points(normals, positions, material, lights, ambient, out):
    """Lit rgba of eye-space points ``positions`` (N, 3) with unit ``normals`` (N, 3) and the
    material's own colours into ``out`` (N, 4), as the lit shading modes light a point (a
    testing aid for ``light_rgb``). Returns N."""
    n = min(normals.shape[0], positions.shape[0], out.shape[0])
    base = np.empty(4)
    for i in range(n):
        for ch in range(4):
            base[ch] = material[3 + ch]
        lit_point(material, lights, ambient, normals[i, 0], normals[i, 1], normals[i, 2],
                  positions[i, 0], positions[i, 1], positions[i, 2], base, out[i])
    return n


@fragment_kernel
def vertex_lighting(v0, v1, eye, normals, colors, has_colors, material, lights, ambient,
                    base, out):
    """Gouraud's first half: lit rgba of vertices ``v0..v1-1`` into ``out`` (V, 4)."""
    for i in range(v0, v1):
        base_colors(material, colors, has_colors, i, i, i, 1.0, 0.0, 0.0, base)
        lit_point(material, lights, ambient, normals[i, 0], normals[i, 1], normals[i, 2],
                  eye[i, 0], eye[i, 1], eye[i, 2], base, out[i])


@inline_kernel
def vertex_diffuse(material, colors, has_colors, i):
    """Vertex ``i``'s diffuse rgba as ``base_colors`` gives it with weights (1, 0, 0) (its
    colour, the same operations), or the material's, as scalars."""
    if not has_colors:
        return material[3], material[4], material[5], material[6]
    c0, c1, c2 = colors[i, 0], colors[i, 1], colors[i, 2]
    four = colors.shape[1] > 3
    c3 = colors[i, 3] if four else c0
    return (1.0 * c0 + 0.0 * c0 + 0.0 * c0, 1.0 * c1 + 0.0 * c1 + 0.0 * c1,
            1.0 * c2 + 0.0 * c2 + 0.0 * c2, (1.0 * c3 + 0.0 * c3 + 0.0 * c3) if four else 1.0)


@fragment_kernel
def vertex_lighting_lambert(v0, v1, eye, normals, colors, has_colors, material, lights,
                            ambient, out):
    """``vertex_lighting`` for only directional lights, a black specular and the
    Blinn-Phong or Phong model (Lambert: what ``light_rgb`` then does, the same operations
    in the same order, bit-identical), lights outside and vertices inside, so the loops
    over vertices have no branch and vectorize: the general kernel's view vector, its
    constants and its branch per light cost most of Gouraud's vertex stage."""
    follow = material[14] != 0.0
    two_sided = ambient[3] != 0.0
    for i in range(v0, v1):                     # the diffuse colour, then emission + ambient
        dr, dg, db, da = vertex_diffuse(material, colors, has_colors, i)
        ar = dr if follow else material[0]
        ag = dg if follow else material[1]
        ab = db if follow else material[2]
        out[i, 0] = material[11] + ar * ambient[0]
        out[i, 1] = material[12] + ag * ambient[1]
        out[i, 2] = material[13] + ab * ambient[2]
        out[i, 3] = da
    for k in range(lights.shape[0]):
        lx, ly, lz = lights[k, 1], lights[k, 2], lights[k, 3]
        ir, ig, ib = lights[k, 4], lights[k, 5], lights[k, 6]
        for i in range(v0, v1):
            nx, ny, nz = normals[i, 0], normals[i, 1], normals[i, 2]
            flip = two_sided and nx * eye[i, 0] + ny * eye[i, 1] + nz * eye[i, 2] > 0.0
            ndotl = nx * lx + ny * ly + nz * lz
            ndotl = -ndotl if flip else ndotl   # (−n)·l, exactly
            dr, dg, db, _ = vertex_diffuse(material, colors, has_colors, i)
            diffuse = 1.0 * ndotl               # att · n·l with att = 1
            lit = ndotl > 0.0
            out[i, 0] = out[i, 0] + diffuse * dr * ir if lit else out[i, 0]
            out[i, 1] = out[i, 1] + diffuse * dg * ig if lit else out[i, 1]
            out[i, 2] = out[i, 2] + diffuse * db * ib if lit else out[i, 2]


@inline_kernel
def face_adjugate(clip, i0, i1, i2):
    """The rows of the adjugate of [V0 V1 V2] (V = (x, y, w) in clip space) as a 9-tuple,
    vertex 0's three coefficients first: scalars, so a per-run set-up stays in registers
    (``face_weights_setup`` stores them in an array)."""
    x0, y0, w0 = clip[i0, 0], clip[i0, 1], clip[i0, 3]
    x1, y1, w1 = clip[i1, 0], clip[i1, 1], clip[i1, 3]
    x2, y2, w2 = clip[i2, 0], clip[i2, 1], clip[i2, 3]
    return (y1 * w2 - w1 * y2, w1 * x2 - x1 * w2, x1 * y2 - y1 * x2,
            y2 * w0 - w2 * y0, w2 * x0 - x2 * w0, x2 * y0 - y2 * x0,
            y0 * w1 - w0 * y1, w0 * x1 - x0 * w1, x0 * y1 - y0 * x1)


@inline_kernel
def face_weights_setup(clip, i0, i1, i2, adj):
    """Rows of the adjugate of [V0 V1 V2] (V = (x, y, w) in clip space) into ``adj`` (3, 3):
    the perspective-correct weights at NDC (x, y) are ``adj @ (x, y, 1)``, normalized
    (``face_adjugate``, stored)."""
    a = face_adjugate(clip, i0, i1, i2)
    adj[0, 0], adj[0, 1], adj[0, 2] = a[0], a[1], a[2]
    adj[1, 0], adj[1, 1], adj[1, 2] = a[3], a[4], a[5]
    adj[2, 0], adj[2, 1], adj[2, 2] = a[6], a[7], a[8]


@kernel
def face_flat_color(faces, f, eye, colors, has_colors, material, lights, ambient, base, out):
    """Flat shading: the face's geometric eye-space normal, lit at its centroid."""
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    ux = eye[i1, 0] - eye[i0, 0]
    uy = eye[i1, 1] - eye[i0, 1]
    uz = eye[i1, 2] - eye[i0, 2]
    wx = eye[i2, 0] - eye[i0, 0]
    wy = eye[i2, 1] - eye[i0, 1]
    wz = eye[i2, 2] - eye[i0, 2]
    nx, ny, nz = uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx
    length = math.sqrt(nx * nx + ny * ny + nz * nz)
    if length > 0.0:
        nx, ny, nz = nx / length, ny / length, nz / length
    third = 1.0 / 3.0
    base_colors(material, colors, has_colors, i0, i1, i2, third, third, third, base)
    cx = (eye[i0, 0] + eye[i1, 0] + eye[i2, 0]) * third
    cy = (eye[i0, 1] + eye[i1, 1] + eye[i2, 1]) * third
    cz = (eye[i0, 2] + eye[i1, 2] + eye[i2, 2]) * third
    lit_point(material, lights, ambient, nx, ny, nz, cx, cy, cz, base, out)


@inline_kernel
def shade_pixel(mode, faces, f, w0, w1, w2, eye, normals, colors, has_colors, vertex_rgba,
                material, lights, ambient, base, out):
    """Colour of one pixel of face ``f`` with perspective-correct weights w (Gouraud and
    Phong; flat colours are per face)."""
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    if mode == GOURAUD:
        for ch in range(4):
            out[ch] = w0 * vertex_rgba[i0, ch] + w1 * vertex_rgba[i1, ch] + w2 * vertex_rgba[i2, ch]
        return
    base_colors(material, colors, has_colors, i0, i1, i2, w0, w1, w2, base)
    phong_point(i0, i1, i2, w0, w1, w2, eye, normals, material, lights, ambient, base, out)


@inline_kernel
def phong_point(i0, i1, i2, w0, w1, w2, eye, normals, material, lights, ambient, base, out):
    """Phong's per-pixel half: the normal and eye position interpolated with weights w
    (the normal renormalized), lit with the diffuse rgba ``base``; rgba into ``out``."""
    nx = w0 * normals[i0, 0] + w1 * normals[i1, 0] + w2 * normals[i2, 0]
    ny = w0 * normals[i0, 1] + w1 * normals[i1, 1] + w2 * normals[i2, 1]
    nz = w0 * normals[i0, 2] + w1 * normals[i1, 2] + w2 * normals[i2, 2]
    length = math.sqrt(nx * nx + ny * ny + nz * nz)
    if length > 0.0:
        nx, ny, nz = nx / length, ny / length, nz / length
    px = w0 * eye[i0, 0] + w1 * eye[i1, 0] + w2 * eye[i2, 0]
    py = w0 * eye[i0, 1] + w1 * eye[i1, 1] + w2 * eye[i2, 1]
    pz = w0 * eye[i0, 2] + w1 * eye[i1, 2] + w2 * eye[i2, 2]
    lit_point(material, lights, ambient, nx, ny, nz, px, py, pz, base, out)


@inline_kernel
def shade_rows(row_min, row_max, col_min, col_max, ids, width, height, mode, faces, clip, eye,
               normals, colors, has_colors, vertex_rgba, material, lights, ambient, color, adj,
               base, rgba, starts):
    """Colour every pixel of rows ``row_min..row_max``, columns ``col_min..col_max``, whose
    id is a face (>= 0) into the flat (H·W·4) float32 ``color`` (Gouraud and Phong; flat
    shading has its own kernel). Per-face set-up (weights) is done once per run of pixels
    of the same face; the vertices of a row's faces are prefetched first
    (``prefetch_runs``). ``adj`` (3, 3), ``base`` (4,), ``rgba`` (4,) and ``starts``
    (width + 1,) int64 are scratch.

    Inlined into one top-level kernel per shading mode (below), where ``mode`` is a
    constant and the branches of the other modes fold away: a mode tested per pixel made
    the loop thirty times slower.
    """
    last = -1
    for r in range(row_min, row_max + 1):
        yn = 1.0 - 2.0 * (r + 0.5) / height
        row_ids = ids[r * width:(r + 1) * width]
        n_row = row_runs(row_ids, col_min, col_max, starts)
        if mode == GOURAUD:
            prefetch_runs(row_ids, starts, n_row, faces, clip, vertex_rgba)
        else:
            prefetch_runs(row_ids, starts, n_row, faces, clip, normals)
        for c in range(col_min, col_max + 1):
            p = r * width + c
            f = ids[p]
            if f < 0:
                continue
            if f != last:
                last = f
                face_weights_setup(clip, faces[f, 0], faces[f, 1], faces[f, 2], adj)
            xn = 2.0 * (c + 0.5) / width - 1.0
            w0 = adj[0, 0] * xn + adj[0, 1] * yn + adj[0, 2]
            w1 = adj[1, 0] * xn + adj[1, 1] * yn + adj[1, 2]
            w2 = adj[2, 0] * xn + adj[2, 1] * yn + adj[2, 2]
            total = w0 + w1 + w2
            if total != 0.0:
                w0, w1, w2 = w0 / total, w1 / total, w2 / total
            shade_pixel(mode, faces, f, w0, w1, w2, eye, normals, colors, has_colors,
                        vertex_rgba, material, lights, ambient, base, rgba)
            for ch in range(4):
                color[4 * p + ch] = rgba[ch]


@fragment_kernel
def shade_rows_flat(row_min, row_max, col_min, col_max, ids, width, faces, eye, colors,
                    has_colors, material, lights, ambient, color, base, starts, runs, run_rgba):
    """Flat shading of rows ``row_min..row_max``, columns ``col_min..col_max``, run by run
    (``row_runs``): a run's colour is its face's (``face_flat_color``), copied from the
    previous row's runs when the face is among them (``previous_run``, as
    ``cached_planes`` does for Phong's planes: a face spans a few rows, and lighting it
    again per row was most of the time), then stored along the run. Scratch: ``base``
    (4,), ``starts`` (width + 1,) int64, ``runs`` (2, 2, width) int64 and ``run_rgba``
    (2, width, 4): the run lists (face, end column) and colours of this row and the
    previous one."""
    n_prev = 0
    for r in range(row_min, row_max + 1):
        row_ids = ids[r * width:(r + 1) * width]
        row_color = color[4 * r * width:4 * (r + 1) * width]
        cur = (r - row_min) & 1
        this = runs[cur]
        n_runs = 0
        k = 0
        n_row = row_runs(row_ids, col_min, col_max, starts)
        prefetch_runs(row_ids, starts, n_row, faces, eye, colors)
        for j in range(n_row):
            c, end = starts[j], starts[j + 1]
            f = row_ids[c]
            if f < 0:
                continue
            out = run_rgba[cur, n_runs]
            k, q = previous_run(runs[1 - cur], n_prev, k, f, c)
            if q >= 0:
                for ch in range(4):
                    out[ch] = run_rgba[1 - cur, q, ch]
            else:
                face_flat_color(faces, f, eye, colors, has_colors, material, lights, ambient,
                                base, out)
            this[0, n_runs] = f
            this[1, n_runs] = end
            n_runs += 1
            for i in range(c, end):
                for ch in range(4):
                    row_color[4 * i + ch] = out[ch]
        n_prev = n_runs


@fragment_kernel
def shade_rows_gouraud(row_min, row_max, col_min, col_max, ids, width, height, faces, clip,
                       eye, normals, colors, has_colors, vertex_rgba, material, lights,
                       ambient, color, adj, base, rgba, starts):
    """``shade_rows`` for Gouraud shading."""
    shade_rows(row_min, row_max, col_min, col_max, ids, width, height, GOURAUD, faces, clip,
               eye, normals, colors, has_colors, vertex_rgba, material, lights, ambient, color,
               adj, base, rgba, starts)


@fragment_kernel
def shade_rows_phong(row_min, row_max, col_min, col_max, ids, width, height, faces, clip,
                     eye, normals, colors, has_colors, vertex_rgba, material, lights,
                     ambient, color, adj, base, rgba, starts):
    """``shade_rows`` for Phong shading."""
    shade_rows(row_min, row_max, col_min, col_max, ids, width, height, PHONG, faces, clip,
               eye, normals, colors, has_colors, vertex_rgba, material, lights, ambient, color,
               adj, base, rgba, starts)


@fragment_kernel
def shade_rows_constant(row_min, row_max, col_min, col_max, ids, width, rgba, color):
    """Unlit without vertex colours: ``rgba`` (4,) float32 into every pixel of rows
    ``row_min..row_max``, columns ``col_min..col_max``, whose id is a face."""
    n = col_max - col_min + 1
    for r in range(row_min, row_max + 1):
        p0 = r * width + col_min
        row_ids = ids[p0:p0 + n]                    # views indexed from 0: no
        row_color = color[4 * p0:4 * (p0 + n)]      # wraparound checks
        for p in range(n):
            if row_ids[p] >= 0:
                for ch in range(4):
                    row_color[4 * p + ch] = rgba[ch]


@inline_kernel
def face_attribute_planes(clip, i0, i1, i2, values, n_values, adj, coef):
    """Per face: ``coef[a] = (cx, cy, c1)`` with Σ_v w_v·values[i_v, a] = cx·xn + cy·yn + c1
    for the first ``n_values`` columns of ``values``, and ``coef[n_values]`` the plane of
    Σ_v w_v (the perspective-correct weights before normalization, ``face_weights_setup``).
    An attribute at a pixel is then the ratio of two planes: no per-pixel weights."""
    face_weights_setup(clip, i0, i1, i2, adj)
    weighted_planes(adj, values, n_values, i0, i1, i2, coef)


@inline_kernel
def weighted_planes(adj, values, n_values, i0, i1, i2, coef):
    """``face_attribute_planes`` after its weights: ``coef`` from the weight rows ``adj``
    (``face_weights_setup``) of a face with vertices ``i0``, ``i1``, ``i2``."""
    for j in range(3):
        for a in range(n_values):
            coef[a, j] = (adj[0, j] * values[i0, a] + adj[1, j] * values[i1, a]
                          + adj[2, j] * values[i2, a])
        coef[n_values, j] = adj[0, j] + adj[1, j] + adj[2, j]


@inline_kernel
def attribute_plane(adj, values, col, i0, i1, i2):
    """The plane (cx, cy, c1) of column ``col`` of ``values`` over a face with adjugate
    ``adj`` (``face_adjugate``): one row of ``face_attribute_planes``, same operations in
    the same order (bit-identical)."""
    u0, u1, u2 = values[i0, col], values[i1, col], values[i2, col]
    return (adj[0] * u0 + adj[3] * u1 + adj[6] * u2, adj[1] * u0 + adj[4] * u1 + adj[7] * u2,
            adj[2] * u0 + adj[5] * u1 + adj[8] * u2)


@inline_kernel
def face_planes3(adj, values, i0, i1, i2):
    """``face_attribute_planes`` for three columns of ``values`` in scalars: the planes of
    the three attributes, then of the weight sum, as a 12-tuple."""
    return (attribute_plane(adj, values, 0, i0, i1, i2)
            + attribute_plane(adj, values, 1, i0, i1, i2)
            + attribute_plane(adj, values, 2, i0, i1, i2)
            + (adj[0] + adj[3] + adj[6], adj[1] + adj[4] + adj[7], adj[2] + adj[5] + adj[8]))


@kernel
def color_planes_row(coef, n, yn):
    """The planes of an unlit face's vertex colours (``face_attribute_planes`` of n = 3 or 4
    columns: ``coef`` (5, 3)) on the row at NDC ``yn``: per channel and for the weight sum,
    the x coefficient, the y term and the constant, the products with yn done once a
    row (a 15-tuple for ``plane_rgba``)."""
    return (coef[0, 0], coef[0, 1] * yn, coef[0, 2], coef[1, 0], coef[1, 1] * yn, coef[1, 2],
            coef[2, 0], coef[2, 1] * yn, coef[2, 2], coef[3, 0], coef[3, 1] * yn, coef[3, 2],
            coef[n, 0], coef[n, 1] * yn, coef[n, 2])        # row 3: the weights if n = 3


@kernel
def plane_rgba(p, xn, four):
    """The unlit vertex colour at NDC x ``xn`` of a row (``p``: ``color_planes_row``): each
    channel the ratio of its plane to the weight sum's, summed in the order of a pixel's
    formula c0·xn + c1·yn + c2; alpha 1 unless ``four``. Selects only: loops of it
    vectorize."""
    total = p[12] * xn + p[13] + p[14]
    scale = 1.0 / total if total != 0.0 else 1.0
    return ((p[0] * xn + p[1] + p[2]) * scale, (p[3] * xn + p[4] + p[5]) * scale,
            (p[6] * xn + p[7] + p[8]) * scale,
            (p[9] * xn + p[10] + p[11]) * scale if four else 1.0)


@fragment_kernel
def shade_rows_unlit_colors(row_min, row_max, col_min, col_max, ids, width, height, faces, clip,
                            colors, color, adj, coef, starts):
    """Unlit with vertex colours ((V, 3) or (V, 4)), interpolated perspective-correctly;
    rows ``row_min..row_max``, columns ``col_min..col_max``. Run by run (``row_runs``): the
    planes of a run's face once (``face_attribute_planes``), then a straight loop over its
    pixels (``plane_rgba``); a row's vertices are prefetched first (``prefetch_runs``).
    ``adj`` (3, 3), ``coef`` (5, 3) and ``starts`` (width + 1,) int64 are scratch."""
    n = colors.shape[1]
    sx = 2.0 / width
    for r in range(row_min, row_max + 1):
        yn = 1.0 - 2.0 * (r + 0.5) / height
        row_ids = ids[r * width:(r + 1) * width]
        n_row = row_runs(row_ids, col_min, col_max, starts)
        prefetch_runs(row_ids, starts, n_row, faces, clip, colors)
        for j in range(n_row):
            c0 = starts[j]
            c1 = starts[j + 1]
            f = row_ids[c0]
            if f < 0:
                continue
            face_attribute_planes(clip, faces[f, 0], faces[f, 1], faces[f, 2], colors, n,
                                  adj, coef)
            p = color_planes_row(coef, n, yn)
            run = color[4 * (r * width + c0):4 * (r * width + c1)]     # indexed from 0
            for i in range(c1 - c0):
                cr, cg, cb, ca = plane_rgba(p, (c0 + i + 0.5) * sx - 1.0, n == 4)
                run[4 * i] = cr
                run[4 * i + 1] = cg
                run[4 * i + 2] = cb
                run[4 * i + 3] = ca


@inline_kernel
def row_runs(row_ids, col_min, col_max, starts):
    """The runs of columns ``col_min..col_max`` of one row of the id buffer, pixels of one id
    (a face, or -1), the unit the run-based shading kernels set up once: run j covers
    columns ``starts[j]`` to ``starts[j + 1] - 1``; returns how many. One branch-free pass
    (every column stores its index, a new id moves on): a scan that stopped at each run's
    end took 4 ms of the 10k sphere's frame on one thread, mostly mispredicted loop exits,
    this 1 ms."""
    prev = row_ids[col_min]
    starts[0] = col_min
    n = 1
    for c in range(col_min + 1, col_max + 1):
        f = row_ids[c]
        starts[n] = c
        n += f != prev
        prev = f
    starts[n] = col_max + 1
    return n


@kernel
def normal_scale(nx, ny, nz, total):
    """The factor that makes an interpolated normal ``(nx, ny, nz)`` (the numerators of its
    perspective-correct ratio, whose denominator is the weight sum ``total``) unit length
    and turns it the right way (dividing by a negative weight sum flips it); 0 for a zero
    normal. Selects, no branches, so a loop of it vectorizes the square root and division."""
    length2 = nx * nx + ny * ny + nz * nz
    scale = 1.0 / math.sqrt(length2 if length2 > 0.0 else 1.0)
    scale = scale if length2 > 0.0 else 0.0
    return -scale if total < 0.0 else scale


@inline_kernel
def lambert_rows(lit, c0, c1, sx, yn, planes, dir_lights, rgba):
    """The run of columns ``c0..c1-1`` of one face lit by the directional lights into
    ``lit[:, :c1 - c0]`` (red, green, blue rows of the colour buffer's dtype, so each sum
    rounds as it would there): ``rgba``'s rgb, then per light ``max(n·l, 0)·Kd·I`` with the
    interpolated normal (``planes``: ``face_planes3`` of the normals) renormalized
    (``normal_scale``). Unit-stride rows vectorize (the same sums on the interleaved RGBA
    row took a gather and a scatter per channel and step), and the run is lit in whole
    steps of ``LANES`` pixels (``lit`` has ``LANES`` spare columns), so the short runs of
    a mesh of small triangles never fall to the scalar remainder loop (the 10k sphere's
    shading pass on one thread, with ``row_runs``: 16.2 -> 12.2 ms)."""
    n = (c1 - c0 + LANES - 1) & -LANES
    red, green, blue = lit[0, :n], lit[1, :n], lit[2, :n]
    real = lit.dtype.type
    r0, g0, b0 = real(rgba[0]), real(rgba[1]), real(rgba[2])
    if dir_lights.shape[0] == 0:
        red[:] = r0
        green[:] = g0
        blue[:] = b0
    ax, bx = planes[0], planes[1] * yn + planes[2]
    ay, by = planes[3], planes[4] * yn + planes[5]
    az, bz = planes[6], planes[7] * yn + planes[8]
    at, bt = planes[9], planes[10] * yn + planes[11]
    for k in range(dir_lights.shape[0]):
        lx, ly, lz = dir_lights[k, 0], dir_lights[k, 1], dir_lights[k, 2]
        kr, kg, kb = dir_lights[k, 3], dir_lights[k, 4], dir_lights[k, 5]
        for i in range(n):
            xn = (c0 + i + 0.5) * sx - 1.0
            nx = ax * xn + bx
            ny = ay * xn + by
            nz = az * xn + bz
            ndotl = (nx * lx + ny * ly + nz * lz) * normal_scale(nx, ny, nz, at * xn + bt)
            ndotl = ndotl if ndotl > 0.0 else 0.0
            red[i] = (r0 if k == 0 else red[i]) + ndotl * kr     # the first light starts
            green[i] = (g0 if k == 0 else green[i]) + ndotl * kg     # from rgba: no
            blue[i] = (b0 if k == 0 else blue[i]) + ndotl * kb       # separate fill loop


@inline_kernel
def store_run(row_color, c0, n, lit, alpha):
    """``lit[:, :n]`` (``lambert_rows``) and ``alpha`` into the RGBA pixels ``c0..c0+n-1``
    of ``row_color``."""
    red, green, blue = lit[0], lit[1], lit[2]
    a = row_color.dtype.type(alpha)
    base = np.uint64(4 * c0)                    # unsigned: no negative-index fix-ups
    for i in range(n):
        q = base + np.uint64(4 * i)
        row_color[q] = red[i]
        row_color[q + np.uint64(1)] = green[i]
        row_color[q + np.uint64(2)] = blue[i]
        row_color[q + np.uint64(3)] = a


@kernel
def whole_power(x, e):
    """``x ** e`` for a whole exponent 0 <= e < 256 by squaring, as selects (no branches,
    no libm call), so a loop of it vectorizes; 0 ** 0 is 1, as OpenGL's specular term has
    it. Within a few ulps of ``pow``."""
    result = 1.0
    for bit in range(8):
        result = result * x if (e >> bit) & 1 else result
        x = x * x
    return result


@kernel
def view_vector(px, py, pz, total):
    """The unit vector v = −p/|p| from eye-space point p towards the eye at the origin, p
    given by the numerators ``(px, py, pz)`` of its perspective-correct ratio over the
    weight sum ``total`` (only the sign of which matters); (0, 0, 1) at the eye."""
    plen2 = px * px + py * py + pz * pz
    vscale = 1.0 / math.sqrt(plen2 if plen2 > 0.0 else 1.0)
    vscale = vscale if total < 0.0 else -vscale
    return (px * vscale if plen2 > 0.0 else 0.0, py * vscale if plen2 > 0.0 else 0.0,
            pz * vscale if plen2 > 0.0 else 1.0)


@kernel
def ray_view(gx, hx, ry, xn):
    """The unit view vector v = −p/|p| at NDC x ``xn`` of a row, for a perspective
    projection (``shade_rows_directional``'s ``ray``): every eye-space point p seen
    through the pixel lies on its ray, so v ∝ (gx·xn + hx, ry, 1) with ``ry`` = gy·yn + hy
    for the row, whatever the surface."""
    rx = gx * xn + hx
    inv = 1.0 / math.sqrt(rx * rx + ry * ry + 1.0)
    return rx * inv, ry * inv, inv


@kernel
def blinn_cosine(nx, ny, nz, vx, vy, vz, lx, ly, lz):
    """``max(n·h, 0)`` of Blinn-Phong (OpenGL 2.1 §2.14.1) at a point with unit normal ``n``
    (or zero), unit view vector ``v`` and unit direction ``l`` towards a directional
    light: h = l + v normalized. −1 where there is no specular: the light behind the
    surface (n·l <= 0), or h zero. Selects only, so a loop of it vectorizes."""
    hx, hy, hz = lx + vx, ly + vy, lz + vz
    hlen2 = hx * hx + hy * hy + hz * hz
    ndoth = (nx * hx + ny * hy + nz * hz) / math.sqrt(hlen2 if hlen2 > 0.0 else 1.0)
    ndoth = ndoth if ndoth > 0.0 else 0.0
    facing = (nx * lx + ny * ly + nz * lz) > 0.0 and hlen2 > 0.0
    return ndoth if facing else -1.0


@inline_kernel
def specular_power(spec, n, shininess, whole):
    """``spec[i]^s`` in place for ``n`` Blinn-Phong cosines (``blinn_cosine``; −1, no
    specular, becomes 0): by squaring for a whole shininess ``whole`` >= 0 (vectorized),
    else one ``pow`` a pixel."""
    if whole >= 0:
        for i in range(n):
            x = spec[i]
            spec[i] = whole_power(x, whole) if x >= 0.0 else 0.0
    else:
        for i in range(n):
            x = spec[i]
            spec[i] = x ** shininess if x >= 0.0 else 0.0


@inline_kernel
def blinn_run(lit, c0, c1, sx, yn, planes, ray, eye, lx, ly, lz, sr, sg, sb, shininess,
              whole, spec):
    """Blinn-Phong specular of one directional light over the run ``c0..c1-1`` of one face
    (``planes``, ``run_planes``; the view vector from ``ray``, ``ray_view``, or when
    ``eye`` is not None from the position planes, ``view_vector``; one of them is None),
    added to its ``lambert_rows`` in ``lit``: the cosines in a straight-line loop, then
    their power (``specular_power``) times Ks·I; ``spec`` is scratch. Like
    ``lambert_rows`` it works in whole steps of ``LANES`` (``spec`` and ``lit`` have the
    spare columns). Each branch tests the argument that is None in the other version:
    Numba prunes a branch on a None argument, not on an array one."""
    ax, bx = planes[0], planes[1] * yn + planes[2]
    ay, by = planes[3], planes[4] * yn + planes[5]
    az, bz = planes[6], planes[7] * yn + planes[8]
    at, bt = planes[9], planes[10] * yn + planes[11]
    if ray is not None:
        gx, hx, ry = ray[0], ray[1], ray[2] * yn + ray[3]
    if eye is not None:
        pxa, pxb = planes[12], planes[13] * yn + planes[14]
        pya, pyb = planes[15], planes[16] * yn + planes[17]
        pza, pzb = planes[18], planes[19] * yn + planes[20]
    n = (c1 - c0 + LANES - 1) & -LANES
    for i in range(n):
        xn = (c0 + i + 0.5) * sx - 1.0
        nx, ny, nz, total = ax * xn + bx, ay * xn + by, az * xn + bz, at * xn + bt
        scale = normal_scale(nx, ny, nz, total)
        if ray is not None:
            vx, vy, vz = ray_view(gx, hx, ry, xn)
        if eye is not None:
            vx, vy, vz = view_vector(pxa * xn + pxb, pya * xn + pyb, pza * xn + pzb, total)
        spec[i] = blinn_cosine(nx * scale, ny * scale, nz * scale, vx, vy, vz, lx, ly, lz)
    specular_power(spec, n, shininess, whole)
    red, green, blue = lit[0], lit[1], lit[2]
    for i in range(n):
        red[i] += spec[i] * sr
        green[i] += spec[i] * sg
        blue[i] += spec[i] * sb


@inline_kernel
def blinn_lights(lit, c0, c1, sx, yn, planes, ray, eye, dir_lights, shininess, whole, spec):
    """``blinn_run`` for each of the directional lights ``dir_lights`` (L, 9), in order,
    unless ``ray`` and ``eye`` are both None (Lambert: no specular)."""
    if ray is not None or eye is not None:
        for i in range(dir_lights.shape[0]):
            blinn_run(lit, c0, c1, sx, yn, planes, ray, eye, dir_lights[i, 0],
                      dir_lights[i, 1], dir_lights[i, 2], dir_lights[i, 6], dir_lights[i, 7],
                      dir_lights[i, 8], shininess, whole, spec)


RUN_WINDOW = 3      # how many of the previous row's runs, from a run's column on, it
                    # searches for its face (a wider window finds almost nothing more)
LONG_RUN = 8        # runs at least this long are lit on their own, vectorized along the run
LANES = 8           # in whole steps of this many pixels (scratch rows have LANES spare)
N_PLANES = 21       # per run: face_planes3 of the normals (12), of the eye positions (9,
                    # the eye version only)
ATTR_ROWS = 9       # per gathered pixel: normal, weight sum, position (eye version) then
                    # view vector, normal scale, specular


@inline_kernel
def prefetch_runs(row_ids, starts, n_runs, faces, a, b):
    """Prefetch rows ``a[i]`` and ``b[i]`` (per-vertex arrays) of the vertices of the faces
    of a row's ``n_runs`` runs (``row_runs``; a run of id -1 prefetches face 0's). A run's
    set-up loads its id, then the face, then its vertices, one after another, and while it
    also computes and lights the run the CPU cannot get ahead to the next runs' loads; in
    this short loop the cache misses of many runs overlap. The 14M dragon's visible faces
    are a pixel each and far apart in memory: its Phong shading took 56-60 ms on two
    threads, 29-32 ms with this (the 871k dragon's 17.4-17.6 -> 12.6-13.0 ms)."""
    use_a = a.shape[0] > 0                              # not for an array without rows
    use_b = b.shape[0] > 0
    for j in range(n_runs):
        f = np.uint64(max(row_ids[starts[j]], 0))      # unsigned: no negative-index checks
        for v in range(3):
            i = np.uint64(faces[f, v])
            if use_a:
                prefetch(a, i)
            if use_b:
                prefetch(b, i)


@inline_kernel
def run_planes(faces, clip, normals, eye, f, out):
    """The attribute planes of face ``f`` into ``out`` (N_PLANES,): ``face_planes3`` of the
    normals [0:12] and, unless ``eye`` is None, of the eye-space positions [12:21] (their
    weight-sum plane is the normals')."""
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    weights = face_adjugate(clip, i0, i1, i2)
    n3 = face_planes3(weights, normals, i0, i1, i2)
    for m in range(12):
        out[m] = n3[m]
    if eye is not None:
        e3 = face_planes3(weights, eye, i0, i1, i2)
        for m in range(9):
            out[12 + m] = e3[m]


@inline_kernel
def cached_planes(faces, clip, normals, eye, f, c, prev_runs, n_prev, k, prev_planes,
                  out):
    """``run_planes`` of face ``f`` for its run from column ``c`` into ``out``. A face spans
    a few rows, so it is first looked for among the previous row's runs (``prev_runs``:
    face and end column of ``n_prev`` runs, ``prev_planes`` theirs): the next RUN_WINDOW
    of them that end after ``c``, from run ``k`` on. Found, its planes are copied: the
    same numbers (bit-identical) without the 18 vertex loads. Returns where the next run's
    search starts."""
    k, j = previous_run(prev_runs, n_prev, k, f, c)
    if j >= 0:
        for m in range(12 if eye is None else N_PLANES):
            out[m] = prev_planes[np.uint64(j), m]
    else:
        run_planes(faces, clip, normals, eye, f, out)
    return k


@inline_kernel
def previous_run(prev_runs, n_prev, k, f, c):
    """Face ``f``'s run from column ``c`` looked for among the previous row's runs
    (``prev_runs``: face and end column of ``n_prev`` runs): the next RUN_WINDOW of them
    that end after ``c``, from run ``k`` on. Returns (where the next run's search starts,
    the index of the run found or -1)."""
    while k < n_prev and prev_runs[1, np.uint64(k)] <= c:
        k += 1
    stop = min(k + RUN_WINDOW, n_prev)
    j = k
    while j < stop and prev_runs[0, np.uint64(j)] != f:
        j += 1
    return k, (j if j < stop else -1)


@inline_kernel
def gather_run(planes, c0, c1, sx, yn, eye, attr, columns, at):
    """A short run's pixels, columns ``c0..c1-1``, into the gathered slots ``at..``: their
    column ``columns``, the numerators of the perspective-correct normal ``attr[0:3]``,
    the weight sum ``attr[3]`` and, unless ``eye`` is None, the position ``attr[4:7]``
    (``planes``, ``run_planes``)."""
    bx, by = planes[1] * yn + planes[2], planes[4] * yn + planes[5]
    bz, bt = planes[7] * yn + planes[8], planes[10] * yn + planes[11]
    for q in range(c1 - c0):
        xn = (c0 + q + 0.5) * sx - 1.0
        slot = np.uint64(at + q)                # unsigned: no negative-index fix-ups
        columns[slot] = c0 + q
        attr[0, slot] = planes[0] * xn + bx
        attr[1, slot] = planes[3] * xn + by
        attr[2, slot] = planes[6] * xn + bz
        attr[3, slot] = planes[9] * xn + bt
    if eye is not None:
        ex, ey, ez = planes[13] * yn + planes[14], planes[16] * yn + planes[17], planes[19] * yn + planes[20]
        for q in range(c1 - c0):
            xn = (c0 + q + 0.5) * sx - 1.0
            slot = np.uint64(at + q)
            attr[4, slot] = planes[12] * xn + ex
            attr[5, slot] = planes[15] * xn + ey
            attr[6, slot] = planes[18] * xn + ez


@inline_kernel
def light_gathered(attr, columns, n, sx, yn, dir_lights, rgba, ray, eye, shininess, whole,
                   lit):
    """The ``n`` gathered pixels of a row (at NDC ``yn``; their columns ``columns``) lit at
    once (every loop vectorized, whatever the runs they came from): ``rgba`` + each
    light's Lambert term, then, unless ``ray`` and ``eye`` are None, each light's
    Blinn-Phong term (the view vector from the pixel's column, ``ray_view``, or from the
    gathered position, ``view_vector``), into ``lit`` (3, >= n) (red, green, blue rows:
    unit-stride loops vectorize, interleaved ones did not). The same operations in the
    same order as ``lambert_rows`` and ``blinn_run`` (bit-identical); ``attr`` is
    overwritten."""
    nx, ny, nz, total = attr[0, :n], attr[1, :n], attr[2, :n], attr[3, :n]
    scale, spec = attr[7, :n], attr[8, :n]
    red, green, blue = lit[0, :n], lit[1, :n], lit[2, :n]
    for i in range(n):
        scale[i] = normal_scale(nx[i], ny[i], nz[i], total[i])
    red[:] = rgba[0]
    green[:] = rgba[1]
    blue[:] = rgba[2]
    for k in range(dir_lights.shape[0]):
        lx, ly, lz = dir_lights[k, 0], dir_lights[k, 1], dir_lights[k, 2]
        kr, kg, kb = dir_lights[k, 3], dir_lights[k, 4], dir_lights[k, 5]
        for i in range(n):
            ndotl = (nx[i] * lx + ny[i] * ly + nz[i] * lz) * scale[i]
            ndotl = ndotl if ndotl > 0.0 else 0.0
            red[i] += ndotl * kr
            green[i] += ndotl * kg
            blue[i] += ndotl * kb
    vx, vy, vz = attr[4, :n], attr[5, :n], attr[6, :n]
    if ray is not None:
        gx, hx, ry = ray[0], ray[1], ray[2] * yn + ray[3]
        for i in range(n):              # unit view vectors, once for all lights
            ux, uy, uz = ray_view(gx, hx, ry, (columns[i] + 0.5) * sx - 1.0)
            vx[i] = ux
            vy[i] = uy
            vz[i] = uz
        gathered_specular(attr, n, dir_lights, shininess, whole, lit)
    if eye is not None:
        for i in range(n):
            ux, uy, uz = view_vector(vx[i], vy[i], vz[i], total[i])
            vx[i] = ux
            vy[i] = uy
            vz[i] = uz
        gathered_specular(attr, n, dir_lights, shininess, whole, lit)


@inline_kernel
def gathered_specular(attr, n, dir_lights, shininess, whole, lit):
    """``light_gathered``'s Blinn-Phong terms, added to ``lit``: the ``n`` gathered normals
    made unit once for all lights, then per light the cosines with the unit view vectors
    ``attr[4:7]``, their power and Ks·I."""
    nx, ny, nz = attr[0, :n], attr[1, :n], attr[2, :n]
    vx, vy, vz = attr[4, :n], attr[5, :n], attr[6, :n]
    scale, spec = attr[7, :n], attr[8, :n]
    red, green, blue = lit[0, :n], lit[1, :n], lit[2, :n]
    for i in range(n):
        nx[i] *= scale[i]
        ny[i] *= scale[i]
        nz[i] *= scale[i]
    for k in range(dir_lights.shape[0]):
        lx, ly, lz = dir_lights[k, 0], dir_lights[k, 1], dir_lights[k, 2]
        for i in range(n):
            spec[i] = blinn_cosine(nx[i], ny[i], nz[i], vx[i], vy[i], vz[i], lx, ly, lz)
        specular_power(spec, n, shininess, whole)
        sr, sg, sb = dir_lights[k, 6], dir_lights[k, 7], dir_lights[k, 8]
        for i in range(n):
            red[i] += spec[i] * sr
            green[i] += spec[i] * sg
            blue[i] += spec[i] * sb


@fragment_kernel
def shade_rows_directional(row_min, row_max, col_min, col_max, ids, width, height, faces, clip,
                           normals, ray, eye, dir_lights, rgba, shininess, whole, color, runs,
                           planes, attr, lit, columns, starts):
    """One-sided Phong shading with only directional lights and material colours (OpenGL
    2.1 §2.14.1), rows ``row_min..row_max``, columns ``col_min..col_max``:
    ``rgba[:3] + Σ max(n·l, 0)·Kd·I`` with the interpolated normal renormalized, plus, when
    ``ray`` or ``eye`` is not None, each light's Blinn-Phong term. ``ray`` (4,) (gx, hx, gy,
    hy) gives a perspective projection's pixel rays: the view vector at NDC (xn, yn) is
    (gx·xn + hx, gy·yn + hy, 1) normalized (``ray_view``), so no eye-space position is
    interpolated. For other projections ``eye``, the eye-space vertices, gives it (their planes, interpolated per
    pixel: ``view_vector``). Each combination (both None: Lambert; ``ray``; ``eye``) is
    its own compiled version (never both set: the specular would be added twice): Numba
    prunes the ``is None`` branches as it compiles, so the Lambert one holds no specular
    code (a third less to compile). ``dir_lights``
    (L, 6), or (L, 9) with a specular: unit direction towards the light, Kd·I, Ks·I;
    ``rgba`` (4,) the emission + ambient term and the alpha; ``shininess`` the exponent,
    ``whole`` it as an integer when it is one below 256 (else −1).

    Each run of one face's pixels in a row gets its planes (``cached_planes``). A long run
    is lit on its own (``lambert_rows``, ``blinn_run``: vectorized along the run). The
    runs of small triangles are a pixel or two, too short for a vectorized loop, so their
    pixels are gathered (``gather_run``), lit together (``light_gathered``) and copied
    back. Scratch: ``runs`` (2, 2, width) and ``planes`` (2, width, N_PLANES), the run
    lists of this row and the previous one (face, end column); ``attr`` (ATTR_ROWS,
    width + LANES), ``lit`` (3, width + LANES) of the colour's dtype (so each sum rounds
    as it does in the colour buffer) and ``columns`` (width,) int64, per gathered pixel;
    ``starts`` (width + 1,) int64, a row's runs (``row_runs``)."""
    sx = 2.0 / width
    n_prev = 0
    for r in range(row_min, row_max + 1):
        yn = 1.0 - 2.0 * (r + 0.5) / height
        row_ids = ids[r * width:(r + 1) * width]
        row_color = color[4 * r * width:4 * (r + 1) * width]
        cur = (r - row_min) & 1
        this = runs[cur]
        n_runs = 0
        gathered = 0
        k = 0
        n_row = row_runs(row_ids, col_min, col_max, starts)
        prefetch_runs(row_ids, starts, n_row, faces, clip, normals)
        for j in range(n_row):
            c, end = starts[j], starts[j + 1]
            f = row_ids[c]
            if f >= 0:
                p = planes[cur, n_runs]
                k = cached_planes(faces, clip, normals, eye, f, c, runs[1 - cur], n_prev, k,
                                  planes[1 - cur], p)
                this[0, n_runs] = f
                this[1, n_runs] = end
                if end - c >= LONG_RUN:        # lit now, in ``lit`` (free until the
                    lambert_rows(lit, c, end, sx, yn, p, dir_lights, rgba)   # gathered)
                    blinn_lights(lit, c, end, sx, yn, p, ray, eye, dir_lights, shininess,
                                 whole, attr[8])
                    store_run(row_color, c, end - c, lit, rgba[3])
                else:
                    gather_run(p, c, end, sx, yn, eye, attr, columns, gathered)
                    gathered += end - c
                n_runs += 1
        n_prev = n_runs
        if gathered == 0:
            continue
        light_gathered(attr, columns, gathered, sx, yn, dir_lights, rgba, ray, eye,
                       shininess, whole, lit)
        red, green, blue = lit[0], lit[1], lit[2]
        a = row_color.dtype.type(rgba[3])
        for i in range(gathered):
            q = np.uint64(4 * columns[i])       # unsigned: no negative-index fix-ups
            row_color[q] = red[i]
            row_color[q + np.uint64(1)] = green[i]
            row_color[q + np.uint64(2)] = blue[i]
            row_color[q + np.uint64(3)] = a


@fragment_kernel
def shade_rows_lambert_textured(row_min, row_max, col_min, col_max, ids, width, height, faces,
                                clip, normals, dir_lights, rgba, color, uvs, rest, texels, table,
                                tex, planes, taps, tap_w, trgba, lit, starts):
    """Lambert shading (``shade_rows_directional`` without specular) with a texture
    modulating the diffuse colour, run by run: ``uvs`` (V, 2),
    ``rest`` (4,) the lit colour without the diffuse part (emission, and the ambient term
    when the ambient colour does not follow the diffuse), the packed texture and its codes
    ``tex`` (``fragment.py``); ``planes`` (3, 3), ``taps``, ``tap_w``, ``trgba``
    (4, SPAN), ``lit`` (3, width + LANES) of the colour's dtype and ``starts``
    (width + 1,) int64 scratch. Per run of one face, ``lambert_rows`` and ``store_run``,
    then each pixel becomes ``rest + t·(lit − rest)`` with t the texture's rgba
    (``fragment.py``: lighting is affine in the diffuse colour)."""
    sx = 2.0 / width
    for r in range(row_min, row_max + 1):
        yn = 1.0 - 2.0 * (r + 0.5) / height
        row_ids = ids[r * width:(r + 1) * width]
        row_color = color[4 * r * width:4 * (r + 1) * width]
        n_row = row_runs(row_ids, col_min, col_max, starts)
        prefetch_runs(row_ids, starts, n_row, faces, clip, normals)
        for j in range(n_row):
            c, end = starts[j], starts[j + 1]
            f = row_ids[c]
            if f >= 0:
                i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
                weights = face_adjugate(clip, i0, i1, i2)
                planes3 = face_planes3(weights, normals, i0, i1, i2)
                lambert_rows(lit, c, end, sx, yn, planes3, dir_lights, rgba)
                store_run(row_color, c, end - c, lit, rgba[3])
                planes[0, 0], planes[0, 1], planes[0, 2] = attribute_plane(weights, uvs, 0,
                                                                           i0, i1, i2)
                planes[1, 0], planes[1, 1], planes[1, 2] = attribute_plane(weights, uvs, 1,
                                                                           i0, i1, i2)
                planes[2, 0], planes[2, 1], planes[2, 2] = planes3[9], planes3[10], planes3[11]
                for q0 in range(c, end, SPAN):
                    n = min(SPAN, end - q0)
                    sample_span(texels, table, tex, planes, q0, n, sx, yn, width, height,
                                taps, tap_w, trgba)
                    for k in range(n):
                        q = 4 * (q0 + k)
                        row_color[q] = rest[0] + trgba[0, k] * (row_color[q] - rest[0])
                        row_color[q + 1] = rest[1] + trgba[1, k] * (row_color[q + 1] - rest[1])
                        row_color[q + 2] = rest[2] + trgba[2, k] * (row_color[q + 2] - rest[2])
                        row_color[q + 3] *= trgba[3, k]


@fragment_kernel
def shade_rows_phong_runs(row_min, row_max, col_min, col_max, ids, width, height, faces, clip,
                          eye, normals, material, lights, ambient, color, base, rgba, starts):
    """Phong shading without vertex colours, any lights and reflectance model: per run of
    one face's pixels in a row, the attribute planes of the eye-space normal and position
    (``face_planes3``), then per pixel the
    perspective-correct normal (renormalized) and position as ratios of planes, lit by
    ``lit_point`` with the material's diffuse colour. The same lighting as
    ``shade_rows_phong``, without per-pixel weights and vertex gathers. ``base``, ``rgba``
    (4,) and ``starts`` (width + 1,) int64 (``row_runs``) are scratch."""
    sx = 2.0 / width
    for ch in range(4):
        base[ch] = material[3 + ch]
    for r in range(row_min, row_max + 1):
        yn = 1.0 - 2.0 * (r + 0.5) / height
        row_ids = ids[r * width:(r + 1) * width]
        row_color = color[4 * r * width:4 * (r + 1) * width]
        n_row = row_runs(row_ids, col_min, col_max, starts)
        prefetch_runs(row_ids, starts, n_row, faces, clip, normals)
        for j in range(n_row):
            c, end = starts[j], starts[j + 1]
            f = row_ids[c]
            if f >= 0:
                i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
                weights = face_adjugate(clip, i0, i1, i2)
                n = face_planes3(weights, normals, i0, i1, i2)
                e = face_planes3(weights, eye, i0, i1, i2)
                for q in range(c, end):
                    xn = (q + 0.5) * sx - 1.0
                    total = n[9] * xn + n[10] * yn + n[11]
                    scale = 1.0 / total if total != 0.0 else 1.0
                    nx = (n[0] * xn + n[1] * yn + n[2]) * scale
                    ny = (n[3] * xn + n[4] * yn + n[5]) * scale
                    nz = (n[6] * xn + n[7] * yn + n[8]) * scale
                    length = math.sqrt(nx * nx + ny * ny + nz * nz)
                    if length > 0.0:
                        nx, ny, nz = nx / length, ny / length, nz / length
                    px = (e[0] * xn + e[1] * yn + e[2]) * scale
                    py = (e[3] * xn + e[4] * yn + e[5]) * scale
                    pz = (e[6] * xn + e[7] * yn + e[8]) * scale
                    lit_point(material, lights, ambient, nx, ny, nz, px, py, pz, base, rgba)
                    for ch in range(4):
                        row_color[4 * q + ch] = rgba[ch]
