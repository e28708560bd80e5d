"""Mesh files in and out: format dispatch and the checks every reader shares.

Owns :func:`load_mesh` and :func:`save_mesh`, plus the helpers the format modules use to
read a file safely, fan-triangulate polygons and turn parsed arrays into a checked
:class:`~rasterjit.mesh.Mesh`. The formats themselves live in ``obj.py``, ``ply.py``,
``stl.py`` and ``off.py``; each exposes ``read(path, data) -> (Mesh, info)`` and (OBJ, PLY)
``write(path, mesh, ascii)``. Nothing here loops over vertices or faces in Python.

``info`` is the per-file extra data that the Mesh itself does not hold (see :func:`load_mesh`).
"""
import os

import numpy as np

from ..errors import InputError, InputTypeError, MeshFileError
from ..mesh import Mesh

FORMATS = ("obj", "ply", "stl", "off")
WRITABLE = ("obj", "ply")


def load_mesh(path, format=None, return_materials=False):
    """Read a triangle mesh from an OBJ, PLY, STL or OFF file.

    Parameters
    ----------
    path : str or os.PathLike.
    format : None (from the file extension) or one of "obj", "ply", "stl", "off".
    return_materials : if True, return ``(mesh, info)`` instead of ``mesh``.

    Polygons are fan-triangulated (corner 0 with each following pair). ``info`` is a dict:

    * ``"mtllib"``: list of material library file names (OBJ ``mtllib``; else empty);
    * ``"materials"``: list of material names in order of first ``usemtl`` (else empty);
    * ``"face_material"``: (M,) int32, for each triangle the index into ``"materials"`` of the
      ``usemtl`` in force, or -1 where none was;
    * ``"position_index"``: (V,) int64, for each mesh vertex the 0-based index of the file
      vertex (OBJ ``v`` line, PLY/OFF vertex, STL first occurrence) it was made from. OBJ corners
      that pair one position with different ``vt``/``vn`` become separate mesh vertices, so for
      OBJ the mesh may have more vertices than the file has ``v`` lines.

    Raises FileNotFoundError (naming the path), :class:`~rasterjit.errors.InputError` (a
    ValueError) for an unknown format, and :class:`~rasterjit.errors.MeshFileError` (an
    InputError) for truncated, malformed or inconsistent files, out-of-range indices,
    non-finite values or header counts the file cannot hold; its message names the file and,
    for text formats, the line (also in its ``path`` and ``line`` attributes).
    """
    fmt = _format_of(path, format)
    data = _read(path)
    mesh, info = _module(fmt).read(os.fspath(path), data)
    if not return_materials:
        return mesh
    info.setdefault("mtllib", [])
    info.setdefault("materials", [])
    info.setdefault("face_material", np.full(mesh.n_faces, -1, dtype=np.int32))
    info.setdefault("position_index", np.arange(mesh.n_vertices, dtype=np.int64))
    return mesh, info


def save_mesh(path, mesh, format=None, ascii=False):
    """Write ``mesh`` as PLY or OBJ (from the extension, or ``format`` "ply" / "obj").

    PLY is binary little-endian unless ``ascii=True``: float32 x, y, z, then nx, ny, nz and
    s, t when the mesh has normals / uvs, then red, green, blue [, alpha] as uchar when every
    colour is an exact multiple of 1/255 and as float otherwise (so a round trip is exact), and
    ``list uchar int vertex_indices``. OBJ is text: ``v`` (with ``r g b [a]`` appended when the
    mesh has colours), ``vt``, ``vn`` and ``f a/b/c`` lines using one index for all three, with
    9 significant digits so float32 values read back exactly. ``ascii`` is ignored for OBJ.
    """
    if not isinstance(mesh, Mesh):
        raise InputTypeError(f"mesh must be a rasterjit Mesh, got {type(mesh).__name__}")
    fmt = _format_of(path, format)
    if fmt not in WRITABLE:
        raise InputError(f"cannot write format {fmt!r}; writable formats: {', '.join(WRITABLE)}")
    _module(fmt).write(os.fspath(path), mesh, bool(ascii))


# --- shared helpers for the format modules ------------------------------------------------
def _format_of(path, format):
    if format is not None:
        if not isinstance(format, str) or format.lower().lstrip(".") not in FORMATS:
            raise InputError(f"format must be one of {', '.join(FORMATS)} or None, got {format!r}")
        return format.lower().lstrip(".")
    if not isinstance(path, (str, bytes, os.PathLike)):
        raise InputTypeError(f"path must be a str or os.PathLike, got {type(path).__name__}")
    ext = os.path.splitext(os.fsdecode(path))[1].lower().lstrip(".")
    if ext not in FORMATS:
        raise InputError(f"cannot tell the mesh format of {os.fsdecode(path)!r} from its "
                         f"extension {ext!r}; pass format= one of {', '.join(FORMATS)}")
    return ext


def _module(fmt):
    import importlib
    return importlib.import_module(f"{__package__}.{fmt}")


def _read(path):
    try:
        with open(path, "rb") as fh:
            return fh.read()
    except FileNotFoundError:
        raise FileNotFoundError(f"mesh file not found: {os.fsdecode(path)!r}") from None
    except IsADirectoryError:
        raise IsADirectoryError(f"mesh path is a directory, not a file: {os.fsdecode(path)!r}") \
            from None


def fan_triangles(counts):
    """Triangles of fan-triangulated polygons as (T, 3) int64 indices into the flat corner
    array, for polygons of ``counts[i] >= 3`` corners stored one after the other; also returns
    the polygon index of each triangle."""
    counts = np.asarray(counts, dtype=np.int64)
    first = np.cumsum(counts) - counts
    n_tri = counts - 2
    poly = np.repeat(np.arange(counts.size, dtype=np.int64), n_tri)
    tri_start = np.cumsum(n_tri) - n_tri
    k = np.arange(poly.size, dtype=np.int64) - tri_start[poly] + 1
    base = first[poly]
    return np.stack([base, base + k, base + k + 1], axis=1), poly


def check_index_range(path, faces, n_vertices, what="face"):
    """Raise MeshFileError if any index in faces (rows = records) is outside 0..V-1."""
    if faces.size == 0:
        return
    if faces.min() < 0 or faces.max() >= n_vertices:
        bad = np.flatnonzero(((faces < 0) | (faces >= n_vertices)).reshape(faces.shape[0], -1)
                             .any(axis=1))[0]
        raise MeshFileError(f"{path}: {what} {bad} indexes a vertex outside "
                            f"{vertex_range(n_vertices)} (values {faces[bad].tolist()})",
                            path=path)


def vertex_range(n_vertices):
    """The valid vertex indices for a message: "0..V-1", or a note that there are none."""
    return f"0..{n_vertices - 1}" if n_vertices else "0..-1 (the file has no vertices)"


def _finite_rows(path, arr, name, width):
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.ascontiguousarray(np.asarray(arr).reshape(-1, width), dtype=np.float32)
    ok = np.isfinite(out)
    if not ok.all():
        row = int(np.argwhere(~ok)[0][0])
        raise MeshFileError(f"{path}: {name} of vertex {row} is not finite (or does not fit "
                            f"float32): {np.asarray(arr).reshape(-1, width)[row].tolist()}",
                            path=path)
    return out


def build_mesh(path, vertices, faces, normals=None, uvs=None, colors=None):
    """A Mesh from parsed arrays: finiteness, index range and colour range are checked here
    (with MeshFileError naming the file); colours are clipped to 0..1."""
    verts = _finite_rows(path, vertices, "position", 3)
    faces = np.asarray(faces).reshape(-1, 3)
    check_index_range(path, faces, verts.shape[0])
    faces = np.ascontiguousarray(faces, dtype=np.int32)   # V < 2**31: it fits the file
    if normals is not None:
        normals = _finite_rows(path, normals, "normal", 3)
    if uvs is not None:
        uvs = _finite_rows(path, uvs, "texture coordinate", 2)
    if colors is not None:
        colors = np.asarray(colors)
        colors = _finite_rows(path, colors, "colour", colors.shape[-1])
        np.clip(colors, 0.0, 1.0, out=colors)
    return Mesh._trusted(verts, faces, normals, uvs, colors)
