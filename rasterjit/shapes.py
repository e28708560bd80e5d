"""Procedural meshes: sphere, cube, plane, grid, torus, cylinder.

Owns the construction of simple parametric shapes as :class:`rasterjit.mesh.Mesh` objects.
Does not own normals of arbitrary meshes (``Mesh.vertex_normals``) or transforms: each shape
is built at the origin-centred pose documented on it (or at ``center``) and is moved with
the ``model`` matrix when drawn. All arrays are built by vectorized NumPy, no Python loop
over vertices or faces, so ``sphere_with_triangles(4_000_000)`` takes a fraction of a second.

Every shape has unit outward normals and uvs with (0, 0) at the bottom-left of the image
(OpenGL convention), oriented so a texture reads unmirrored seen from outside (u to the
right, v up). Faces wind counter-clockwise seen from outside (front faces). Closed shapes
(sphere, cube, torus, capped cylinder) are watertight by position: where a uv seam, a pole
or a crease needs different uvs or normals the vertex is duplicated, but the duplicates have
bit-identical positions, so merging equal positions leaves every edge shared by exactly two
faces with opposite directions. Quads are split along their bottom-left to top-right
diagonal (in uv).
"""
import numpy as np

from . import _validate as v
from .errors import InputError, InputTypeError
from .mesh import INT32_VERTEX_LIMIT, Mesh

TWO_PI = 2.0 * np.pi
# Bytes a shape takes per vertex and per triangle while it is built (float32 positions,
# normals and uvs plus float64 working copies; int32 faces plus a cast copy): checked against
# the memory budget before anything is allocated.
VERTEX_BYTES, FACE_BYTES = 80, 24


# --- building blocks ---------------------------------------------------------------------
def _index_dtype(n_vertices):
    return np.int32 if n_vertices < INT32_VERTEX_LIMIT else np.int64


def _lattice_faces(rows, cols, offset=0, out=None, dtype=np.int32):
    """Triangles of a (rows + 1) x (cols + 1) vertex lattice stored row by row from
    ``offset``, row k + 1 above row k and column j + 1 right of column j (seen from the
    front): two counter-clockwise triangles per cell, split bottom-left to top-right.
    Written into ``out`` ((2 * rows * cols, 3)) when given; one row's pattern plus a
    per-row offset, so the big array is written once, contiguously."""
    j = np.arange(cols, dtype=np.int64) + offset
    cell = np.empty((cols, 2, 3), dtype=np.int64)
    cell[:, 0, 0] = j
    cell[:, 0, 1] = j + 1
    cell[:, 0, 2] = j + cols + 2
    cell[:, 1, 0] = j
    cell[:, 1, 1] = j + cols + 2
    cell[:, 1, 2] = j + cols + 1
    if out is None:
        out = np.empty((2 * rows * cols, 3), dtype=dtype)
    row_start = (np.arange(rows, dtype=np.int64) * (cols + 1))[:, None, None, None]
    np.add(cell.astype(out.dtype)[None], row_start.astype(out.dtype),
           out=out.reshape(rows, cols, 2, 3))
    return out


def _lattice_uvs(rows, cols):
    """uvs (u = j/cols, v = k/rows) of the lattice of :func:`_lattice_faces`, float32."""
    uv = np.empty((rows + 1, cols + 1, 2), dtype=np.float32)
    uv[:, :, 0] = (np.arange(cols + 1) / cols)[None, :]
    uv[:, :, 1] = (np.arange(rows + 1) / rows)[:, None]
    return uv.reshape(-1, 2)


def _circle(segments):
    """``sin φ``, ``cos φ`` for φ = 2π j / segments, j = 0..segments, with the last entry an
    exact copy of the first so the seam closes bit for bit."""
    phi = TWO_PI * np.arange(segments + 1) / segments
    sin, cos = np.sin(phi), np.cos(phi)
    sin[-1], cos[-1] = sin[0], cos[0]
    return sin, cos


def _mesh(positions, normals, uvs, faces, center):
    """The Mesh of float64 ``positions`` (moved by ``center``) and normals, already in
    stored form otherwise. Shapes build valid arrays by construction, so they skip the
    constructor's checks and copies (tests re-check them through ``Mesh(...)``)."""
    f32 = np.float32
    return Mesh._trusted(np.ascontiguousarray(positions + center, dtype=f32),
                         np.ascontiguousarray(faces, dtype=_index_dtype(len(positions))),
                         np.ascontiguousarray(normals, dtype=f32),
                         np.ascontiguousarray(uvs, dtype=f32))


def _center(center):
    return v.float_point(center, "center", dims=3)


def _check_size(name, n_vertices, n_faces):
    """ResourceLimitError when building ``n_vertices`` and ``n_faces`` would not fit."""
    v.check_memory(n_vertices * VERTEX_BYTES + n_faces * FACE_BYTES,
                   f"shapes.{name} with {n_vertices} vertices and {n_faces} triangles")


# --- shapes ------------------------------------------------------------------------------
def sphere(radius=1.0, segments=64, rings=32, center=(0, 0, 0)):
    """A UV sphere: ``segments`` (>= 3) slices around the y axis, ``rings`` (>= 2) bands from
    pole to pole.

    Triangles: ``2 * segments * (rings - 1)`` (one per slice in each polar band, two in the
    others). Vertices: ``(rings - 1) * (segments + 1) + 2 * segments``: the ``rings - 1``
    inner latitude circles each repeat their first vertex at u = 1 (the seam), and each pole
    has one vertex per slice (u at the slice's middle), all at the same position. The
    direction at longitude φ, polar angle θ is ``(sin θ sin φ, cos θ, sin θ cos φ)``: u = φ/2π
    grows eastward (counter-clockwise seen from +y, starting at +z), v = 1 − θ/π is 1 at the
    north pole (+y). Normals are the exact radial directions.
    """
    radius = v.positive_number(radius, "radius")
    segments = v.integer(segments, "segments", minimum=3)
    rings = v.integer(rings, "rings", minimum=2)
    center = _center(center)
    n_ring = (rings - 1) * (segments + 1)
    first, north = segments, segments + n_ring          # lowest inner ring, north pole
    n_vertices = north + segments
    n_faces = 2 * segments * (rings - 1)
    _check_size("sphere", n_vertices, n_faces)
    positions = np.empty((n_vertices, 3), dtype=np.float32)
    normals = np.empty((n_vertices, 3), dtype=np.float32)
    uvs = np.empty((n_vertices, 2), dtype=np.float32)

    sin_p, cos_p = _circle(segments)
    theta = np.pi * (1.0 - np.arange(1, rings) / rings)          # south to north
    sin_t, cos_t = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring_dirs = (sin_t * sin_p, np.broadcast_to(cos_t, (rings - 1, segments + 1)), sin_t * cos_p)
    ring_pos = positions[first:north].reshape(rings - 1, segments + 1, 3)
    ring_nrm = normals[first:north].reshape(rings - 1, segments + 1, 3)
    for axis in range(3):
        ring_nrm[:, :, axis] = ring_dirs[axis]
        ring_pos[:, :, axis] = radius * ring_dirs[axis] + center[axis]
    uvs[first:north] = _lattice_uvs(rings, segments)[segments + 1:-(segments + 1)]
    for start, y in ((0, -1.0), (north, 1.0)):                    # one vertex per slice
        normals[start:start + segments] = (0.0, y, 0.0)
        positions[start:start + segments] = center + (0.0, radius * y, 0.0)
        uvs[start:start + segments, 0] = (np.arange(segments) + 0.5) / segments
        uvs[start:start + segments, 1] = (y + 1.0) / 2.0

    faces = np.empty((n_faces, 3), dtype=_index_dtype(n_vertices))
    j = np.arange(segments)
    last = north - (segments + 1)                                 # highest inner ring
    faces[:segments] = np.stack([j, first + j + 1, first + j], axis=1)          # south cap
    _lattice_faces(rings - 2, segments, offset=first, out=faces[segments:n_faces - segments])
    faces[n_faces - segments:] = np.stack([last + j, last + j + 1, north + j], axis=1)
    return Mesh._trusted(positions, faces, normals, uvs)


def sphere_with_triangles(n, radius=1.0, center=(0, 0, 0)):
    """A UV sphere with close to ``n`` (>= 12) triangles, for benchmarks.

    Picks ``rings ≈ (1 + sqrt(1 + n)) / 2`` and ``segments = round(n / (2 (rings − 1)))``
    (about twice as many slices as bands, so cells are roughly square near the equator);
    the count ``2 * segments * (rings − 1)`` is then within ``rings − 1 ≈ sqrt(n)/2`` of
    ``n``: exactly 10_000 for 10k, 99_856 for 100k, 1_000_000 for 1M, 4_000_000 for 4M.
    """
    n = v.integer(n, "n", minimum=12)
    rings = max(2, int(round((1.0 + np.sqrt(1.0 + n)) / 2.0)))
    segments = max(3, int(round(n / (2.0 * (rings - 1)))))
    return sphere(radius, segments, rings, center)


# (normal, right, up) of each cube face seen from outside: right x up = normal, so corners
# listed bottom-left, bottom-right, top-right, top-left wind counter-clockwise.
_CUBE_FACES = np.array([
    [(1, 0, 0), (0, 0, -1), (0, 1, 0)],     # +x
    [(-1, 0, 0), (0, 0, 1), (0, 1, 0)],     # -x
    [(0, 1, 0), (1, 0, 0), (0, 0, -1)],     # +y (top of the image towards -z)
    [(0, -1, 0), (1, 0, 0), (0, 0, 1)],     # -y (top of the image towards +z)
    [(0, 0, 1), (1, 0, 0), (0, 1, 0)],      # +z
    [(0, 0, -1), (-1, 0, 0), (0, 1, 0)],    # -z
], dtype=np.float64)
_QUAD_UV = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], dtype=np.float64)


def cube(size=1.0, center=(0, 0, 0)):
    """An axis-aligned cube of edge ``size``: 24 vertices (4 per face, so each face has its
    own normal and the full [0, 1]² uv square, upright seen from outside with +y up for the
    side faces, −z up on the top face and +z up on the bottom face) and 12 triangles.
    Faces in order +x, −x, +y, −y, +z, −z, two triangles each."""
    size = v.positive_number(size, "size")
    center = _center(center)
    normal, right, up = _CUBE_FACES[:, 0], _CUBE_FACES[:, 1], _CUBE_FACES[:, 2]
    signs = 2.0 * _QUAD_UV - 1.0                                     # (4, 2) in ±1
    corners = (normal[:, None, :] + signs[None, :, 0:1] * right[:, None, :]
               + signs[None, :, 1:2] * up[:, None, :])               # (6, 4, 3)
    normals = np.repeat(normal, 4, axis=0)
    uvs = np.tile(_QUAD_UV, (6, 1))
    base = 4 * np.arange(6)[:, None]
    faces = np.concatenate([base + (0, 1, 2), base + (0, 2, 3)], axis=1).reshape(-1, 3)
    return _mesh(0.5 * size * corners.reshape(-1, 3), normals, uvs, faces, center)


def _flat_grid(extent_u, extent_v, nu, nv, center, axes, normal):
    """A flat lattice of nu x nv cells, u along ``axes[0]`` and v along ``axes[1]`` (unit
    vectors with axes[0] x axes[1] = normal), centred on ``center``."""
    uvs = _lattice_uvs(nv, nu)
    axes = np.asarray(axes, dtype=np.float64)
    u = np.tile(np.arange(nu + 1) / nu - 0.5, nv + 1)[:, None]
    w = np.repeat(np.arange(nv + 1) / nv - 0.5, nu + 1)[:, None]
    positions = u * extent_u * axes[0] + w * extent_v * axes[1]
    normals = np.broadcast_to(np.asarray(normal, dtype=np.float64), positions.shape)
    return _mesh(positions, normals, uvs, _lattice_faces(nv, nu), center)


def plane(width=1.0, depth=1.0, nx=1, nz=1, center=(0, 0, 0)):
    """A flat grid in the XZ plane facing +y: x in ±width/2, z in ±depth/2 around
    ``center``, ``nx`` x ``nz`` cells, ``2 * nx * nz`` triangles, ``(nx + 1) * (nz + 1)``
    vertices. u grows with x; v grows towards −z (seen from above with −z up, as a floor
    seen from a camera at +z), so the vertex at (−width/2, 0, +depth/2) has uv (0, 0)."""
    width = v.positive_number(width, "width")
    depth = v.positive_number(depth, "depth")
    nx = v.integer(nx, "nx", minimum=1)
    nz = v.integer(nz, "nz", minimum=1)
    _check_size("plane", (nx + 1) * (nz + 1), 2 * nx * nz)
    return _flat_grid(width, depth, nx, nz, _center(center),
                      ((1, 0, 0), (0, 0, -1)), (0, 1, 0))


def grid(width, height, nx, ny, center=(0, 0, 0)):
    """A flat grid in the XY plane facing +z: x in ±width/2, y in ±height/2 around
    ``center``, ``nx`` x ``ny`` cells, ``2 * nx * ny`` triangles sharing their vertices
    (``(nx + 1) * (ny + 1)``), uv (x, y) scaled to [0, 1]. Meant for watertightness tests:
    every interior edge is shared by two triangles."""
    width = v.positive_number(width, "width")
    height = v.positive_number(height, "height")
    nx = v.integer(nx, "nx", minimum=1)
    ny = v.integer(ny, "ny", minimum=1)
    _check_size("grid", (nx + 1) * (ny + 1), 2 * nx * ny)
    return _flat_grid(width, height, nx, ny, _center(center),
                      ((1, 0, 0), (0, 1, 0)), (0, 0, 1))


def torus(major_radius=1.0, minor_radius=0.25, segments=64, rings=32, center=(0, 0, 0)):
    """A ring torus around the y axis: ``segments`` (>= 3) steps around the axis, ``rings``
    (>= 3) around the tube, ``0 < minor_radius < major_radius``.

    Triangles ``2 * segments * rings``; vertices ``(segments + 1) * (rings + 1)`` (both uv
    seams duplicated, bit-identical positions). The point at angles (φ, ψ) is
    ``(R + r cos ψ) (sin φ, 0, cos φ) + r sin ψ (0, 1, 0)``; u = φ/2π, v = ψ/2π with ψ = 0
    on the outer equator and growing upwards there.
    """
    major = v.positive_number(major_radius, "major_radius")
    minor = v.positive_number(minor_radius, "minor_radius")
    if minor >= major:
        raise InputError(f"minor_radius must be smaller than major_radius ({major!r}) for a "
                         f"ring torus, got {minor!r}")
    segments = v.integer(segments, "segments", minimum=3)
    rings = v.integer(rings, "rings", minimum=3)
    center = _center(center)
    _check_size("torus", (segments + 1) * (rings + 1), 2 * segments * rings)
    sin_p, cos_p = _circle(segments)                  # around the axis (columns)
    sin_s, cos_s = _circle(rings)                     # around the tube (rows)
    normals = np.empty((rings + 1, segments + 1, 3), dtype=np.float64)
    normals[:, :, 0] = cos_s[:, None] * sin_p[None, :]
    normals[:, :, 1] = sin_s[:, None]
    normals[:, :, 2] = cos_s[:, None] * cos_p[None, :]
    radial = np.stack([sin_p, np.zeros_like(sin_p), cos_p], axis=1)
    positions = major * radial[None, :, :] + minor * normals
    return _mesh(positions.reshape(-1, 3), normals.reshape(-1, 3),
                 _lattice_uvs(rings, segments), _lattice_faces(rings, segments), center)


def cylinder(radius=1.0, height=2.0, segments=64, caps=True, center=(0, 0, 0)):
    """A cylinder with its axis along y, y in ±height/2 around ``center``, ``segments``
    (>= 3) sides.

    Side: ``2 * (segments + 1)`` vertices (seam duplicated), radial normals, u = φ/2π around
    (point ``(r sin φ, y, r cos φ)``), v = 0 at the bottom and 1 at the top; ``2 * segments``
    triangles. With ``caps`` each cap adds a centre vertex and ``segments`` rim vertices
    (normals ±y, uv the disc mapped onto [0, 1]², upright seen from outside as on
    :func:`cube`) and ``segments`` triangles: ``4 * segments`` triangles in all, closed.
    Without caps the tube is open at both ends.
    """
    radius = v.positive_number(radius, "radius")
    height = v.positive_number(height, "height")
    segments = v.integer(segments, "segments", minimum=3)
    if not isinstance(caps, (bool, np.bool_)):
        raise InputTypeError(f"caps must be True or False, got {type(caps).__name__} {caps!r}")
    center = _center(center)
    _check_size("cylinder", 4 * (segments + 1), 4 * segments)
    sin_p, cos_p = _circle(segments)
    radial = np.stack([sin_p, np.zeros_like(sin_p), cos_p], axis=1)      # (s + 1, 3)
    half = 0.5 * height
    positions = [np.concatenate([radius * radial - (0, half, 0), radius * radial + (0, half, 0)])]
    normals = [np.concatenate([radial, radial])]
    uvs = [_lattice_uvs(1, segments)]
    faces = [_lattice_faces(1, segments)]
    if caps:
        j = np.arange(segments)
        for k, side in enumerate((-1.0, 1.0)):
            start = 2 * (segments + 1) + k * (segments + 1)           # centre, then rim
            rim = radius * radial[:segments] + (0, side * half, 0)
            positions.append(np.concatenate([[(0, side * half, 0)], rim]))
            normals.append(np.tile((0, side, 0), (segments + 1, 1)))
            disc = np.stack([sin_p[:segments], -side * cos_p[:segments]], axis=1)
            uvs.append(0.5 + 0.5 * np.concatenate([[(0, 0)], disc]))
            a, b = start + 1 + j, start + 1 + (j + 1) % segments
            if side > 0:
                faces.append(np.stack([np.full(segments, start), a, b], axis=1))
            else:
                faces.append(np.stack([np.full(segments, start), b, a], axis=1))
    return _mesh(np.concatenate(positions), np.concatenate(normals), np.concatenate(uvs),
                 np.concatenate(faces), center)
