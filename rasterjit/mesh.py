"""The triangle mesh container: checked arrays, bounds and normals.

Owns :class:`Mesh`, the one form in which geometry reaches the pipeline, and the checks
that make its arrays safe for kernels. Does not own file formats (``rasterjit.io``),
procedural shapes (``rasterjit.shapes``) or transforms; the normal kernels live in
``rasterjit.kernels.normals``. Nothing here loops over faces or vertices in Python, so
meshes of many millions of triangles cost only array passes.
"""
import numpy as np

from . import _validate as v
from .errors import InputError, InputTypeError
from .kernels import normals as _normals

# Faces are stored as int32 unless the vertex count needs wider indices.
INT32_VERTEX_LIMIT = 2 ** 31
WEIGHTINGS = ("area", "angle")


class Mesh:
    """A triangle mesh: positions, triangles and optional per-vertex attributes.

    Parameters
    ----------
    vertices : (V, 3) numbers, finite. Stored as float32.
    faces : (M, 3) integer vertex indices in 0..V−1 (float arrays holding integral values
        are accepted; booleans are refused). Stored as int32, or int64 when V >= 2**31.
        A face ``(a, b, c)`` is front-facing where its corners appear counter-clockwise,
        so closed meshes should wind counter-clockwise seen from outside.
    normals : optional (V, 3) finite per-vertex normals, float32, stored as given (they need
        not be unit length; the pipeline normalizes after transforming).
    uvs : optional (V, 2) finite texture coordinates, float32; (0, 0) is the bottom-left of
        the image (OpenGL convention).
    colors : optional (V, 3) RGB or (V, 4) RGBA per-vertex colours, float32 in 0..1 (linear).

    An empty mesh (V = 0 or M = 0) is allowed. Every array is copied on construction, made
    C-contiguous and set once: the attributes are read-only properties returning read-only
    views (``m.faces[0, 0] = 7`` raises numpy's ValueError: an edit would bypass the checks
    above, and kernels do not check bounds), and methods that change something
    (:meth:`with_normals`) return a new Mesh. Copy an array (``m.vertices.copy()``) to
    change it and build a new Mesh from the copy. The Mesh's own arrays stay writable, so
    the kernels they are passed to (through :meth:`_kernel_arrays`) see one array type:
    Numba compiles a read-only array as a different type, another signature of each kernel.
    """

    __slots__ = ("_vertices", "_faces", "_normals", "_uvs", "_colors", "_with_area_normals")

    def __init__(self, vertices, faces, normals=None, uvs=None, colors=None):
        verts = _float_rows(vertices, "vertices", (3,))
        n = verts.shape[0]
        self._vertices = verts
        self._faces = _face_indices(faces, n)
        self._normals = None if normals is None else _float_rows(normals, "normals", (3,), n)
        self._uvs = None if uvs is None else _float_rows(uvs, "uvs", (2,), n)
        self._colors = None if colors is None else _unit_colors(colors, n)
        self._with_area_normals = None

    @classmethod
    def _trusted(cls, vertices, faces, normals=None, uvs=None, colors=None):
        """A Mesh from arrays already in stored form (no checks, no copies)."""
        mesh = cls.__new__(cls)
        mesh._vertices, mesh._faces = vertices, faces
        mesh._normals, mesh._uvs, mesh._colors = normals, uvs, colors
        mesh._with_area_normals = None
        return mesh

    # --- stored arrays (read-only views of the Mesh's own arrays) ------------------------
    @property
    def vertices(self):
        """(V, 3) float32 positions (read-only)."""
        return _read_only(self._vertices)

    @property
    def faces(self):
        """(M, 3) int32 (int64 when V >= 2**31) vertex indices (read-only)."""
        return _read_only(self._faces)

    @property
    def normals(self):
        """(V, 3) float32 per-vertex normals as given (read-only), or None."""
        return _read_only(self._normals)

    @property
    def uvs(self):
        """(V, 2) float32 texture coordinates (read-only), or None."""
        return _read_only(self._uvs)

    @property
    def colors(self):
        """(V, 3) or (V, 4) float32 colours in 0..1 (read-only), or None."""
        return _read_only(self._colors)

    def _kernel_arrays(self):
        """The same mesh with its own (writable) arrays as attributes, for the pipeline to
        hand to kernels: one compiled signature whatever the caller holds. Package use only;
        nothing may write into them."""
        return _KernelArrays(self)

    @property
    def n_vertices(self):
        """V, the number of vertices."""
        return self._vertices.shape[0]

    @property
    def n_faces(self):
        """M, the number of triangles."""
        return self._faces.shape[0]

    # --- derived quantities ----------------------------------------------------------
    def bounds(self):
        """``(lo, hi)``: the per-axis minimum and maximum of all vertices (used or not) as
        (3,) float64 arrays. Raises ValueError for a mesh without vertices."""
        if self.n_vertices == 0:
            raise InputError("bounds of an empty mesh (0 vertices) are undefined")
        return (self._vertices.min(axis=0).astype(np.float64),
                self._vertices.max(axis=0).astype(np.float64))

    def face_normals(self):
        """(M, 3) float32 unit geometric normals ``normalize((b − a) × (c − a))``: they point
        to the side from which the face winds counter-clockwise. Zero-area faces give
        (0, 0, 0)."""
        out = np.empty((self.n_faces, 3), dtype=np.float32)
        _normals.face_normals(self._vertices, self._faces, out)
        return out

    def vertex_normals(self, weighting="area"):
        """(V, 3) float32 unit vertex normals computed from the faces (stored normals are
        ignored).

        ``weighting="area"`` sums the unnormalized face cross products (each face weighted
        by its area); ``"angle"`` weights each unit face normal by the face's corner angle at
        the vertex (Thürmer & Wüthrich 1998), which does not depend on how a flat region is
        triangulated. Vertices in no face, or only in zero-area faces, get (0, 0, 0).
        """
        v.choice(weighting, "weighting", WEIGHTINGS)
        acc = np.empty((self.n_vertices, 3), dtype=np.float64)
        if weighting == "area":
            _normals.area_weighted_sums(self._vertices, self._faces, acc)
        else:
            _normals.angle_weighted_sums(self._vertices, self._faces, acc)
        out = np.empty((self.n_vertices, 3), dtype=np.float32)
        _normals.normalize_rows(acc, out)
        return out

    def with_normals(self, weighting="area"):
        """This mesh if it has normals, else a new Mesh sharing its arrays plus
        :meth:`vertex_normals` computed with ``weighting``. A Mesh never changes, so the
        one with area-weighted normals (what a lit draw of a mesh without normals uses) is
        made once and kept with this mesh: later draws do not compute the normals again."""
        v.choice(weighting, "weighting", WEIGHTINGS)
        if self._normals is not None:
            return self
        if weighting == "area" and self._with_area_normals is not None:
            return self._with_area_normals
        mesh = Mesh._trusted(self._vertices, self._faces, self.vertex_normals(weighting),
                             self._uvs, self._colors)
        if weighting == "area":
            self._with_area_normals = mesh
        return mesh

    def with_uvs(self, uvs):
        """A new Mesh sharing this one's arrays, with texture coordinates ``uvs`` (V, 2)
        (None removes them)."""
        uvs = None if uvs is None else _float_rows(uvs, "uvs", (2,), self.n_vertices)
        return Mesh._trusted(self._vertices, self._faces, self._normals, uvs, self._colors)

    def normalized(self, size=1.0):
        """A new Mesh centred on the origin (its bounding box's centre) and scaled uniformly
        so that its largest extent is ``size``; normals are unchanged (uniform scale).
        InputError when the scaled vertices would not fit float32 (``size`` above about
        3e38)."""
        size = v.positive_number(size, "size")
        if self.n_vertices == 0:
            return self
        lo, hi = self.bounds()
        extent = float(np.max(hi - lo))
        factor = size / extent if extent > 0 else 1.0
        scaled = (self._vertices - (lo + hi) / 2) * factor          # float64
        if not np.all(np.abs(scaled) <= v.FLOAT32_MAX):
            raise InputError(f"size {size:g} scales the vertices beyond float32's range "
                             f"(|value| <= {v.FLOAT32_MAX:.7g})")
        verts = scaled.astype(np.float32)
        return Mesh._trusted(np.ascontiguousarray(verts), self._faces, self._normals,
                             self._uvs, self._colors)

    def submesh(self, faces):
        """A new Mesh of the triangles ``faces`` (indices, or a boolean mask over the faces),
        in that order, keeping only the vertices they use (with their attributes)."""
        idx = np.asarray(faces)
        if idx.dtype == bool:
            if idx.shape != (self.n_faces,):
                raise InputError(f"faces as a mask must have shape ({self.n_faces},), "
                                 f"got {idx.shape}")
            idx = np.flatnonzero(idx)
        if idx.ndim != 1 or (idx.size and idx.dtype.kind not in "iu"):
            raise InputTypeError(f"faces must be a 1-D array of face indices or a boolean mask, "
                            f"got {idx.dtype} with shape {idx.shape}")
        if idx.size and (idx.min() < -self.n_faces or idx.max() >= self.n_faces):
            raise InputError(f"faces indices must lie in 0..{self.n_faces - 1}")
        tris = self._faces[idx]
        used, inverse = np.unique(tris, return_inverse=True)

        def keep(arr):
            return None if arr is None else np.ascontiguousarray(arr[used])
        return Mesh._trusted(keep(self._vertices), inverse.reshape(-1, 3).astype(np.int32),
                             keep(self._normals), keep(self._uvs), keep(self._colors))

    @staticmethod
    def merge(meshes):
        """One Mesh holding all of ``meshes`` (a sequence of Mesh), faces re-indexed in order.
        An attribute is kept only when every mesh has it (colours: with the same width)."""
        meshes = list(meshes)
        for i, mesh in enumerate(meshes):
            if not isinstance(mesh, Mesh):
                raise InputTypeError(f"meshes[{i}] must be a rasterjit.Mesh, "
                                     f"got {type(mesh).__name__}")
        if not meshes:
            raise InputError("meshes must hold at least one Mesh")
        offsets = np.cumsum([0] + [m.n_vertices for m in meshes[:-1]])
        faces = np.concatenate([m.faces.astype(np.int64) + off for m, off in zip(meshes, offsets)])

        def joined(name):
            parts = [getattr(m, name) for m in meshes]
            if any(p is None for p in parts) or len({p.shape[1] for p in parts}) != 1:
                return None
            return np.concatenate(parts)

        return Mesh(np.concatenate([m.vertices for m in meshes]), faces, joined("normals"),
                    joined("uvs"), joined("colors"))

    def to_trimesh(self):
        """This mesh as a ``trimesh.Trimesh`` (needs trimesh installed; not required else)."""
        try:
            import trimesh
        except ImportError:
            raise ImportError("to_trimesh needs the trimesh package (pip install trimesh)") from None
        kwargs = {"process": False}
        if self._normals is not None:
            kwargs["vertex_normals"] = self._normals
        if self._colors is not None:
            kwargs["vertex_colors"] = np.rint(self._colors * 255).astype(np.uint8)
        return trimesh.Trimesh(self._vertices.copy(), self._faces.copy(), **kwargs)

    @staticmethod
    def from_trimesh(mesh):
        """A Mesh from a ``trimesh.Trimesh`` (positions, faces; vertex normals, uvs and vertex
        colours when it has them)."""
        verts = np.asarray(mesh.vertices)
        faces = np.asarray(mesh.faces)
        normals = uvs = colors = None
        cache = getattr(mesh, "_cache", None)
        if cache is not None and "vertex_normals" in cache:
            normals = np.asarray(mesh.vertex_normals)
        visual = getattr(mesh, "visual", None)
        if getattr(visual, "kind", None) == "texture" and getattr(visual, "uv", None) is not None:
            uvs = np.asarray(visual.uv)
        elif getattr(visual, "kind", None) == "vertex":
            colors = np.asarray(visual.vertex_colors, np.float64) / 255.0
        return Mesh(verts, faces, normals, uvs, colors)

    def subdivide(self, rounds=1):
        """A new Mesh with every triangle split into four, ``rounds`` times (midpoint, or
        1-to-4, subdivision: positions are not smoothed).

        Each edge gets one new vertex at its midpoint, shared by the faces on both sides,
        so a watertight mesh stays watertight. Face (a, b, c) with edge midpoints ab, bc,
        ca becomes (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca), in that order and
        with the same winding; the original vertices keep their indices and the midpoints
        follow, ordered by edge (smaller vertex index, then larger). Normals, uvs and
        colours are averaged over the edge (normals renormalized; a midpoint of opposite
        normals gets (0, 0, 0)). Each round has V + E vertices and 4·M faces (E edges).
        """
        rounds = v.integer(rounds, "rounds", minimum=0)
        mesh = self
        for _ in range(rounds):
            mesh = mesh._subdivided_once()
        return mesh

    def _subdivided_once(self):
        n, m = self.n_vertices, self.n_faces
        if m == 0:
            return self
        # budget: the result (vertices at most V + 3M, faces 4M) and the edge temporaries
        per_vertex = 4 * (3 + sum(a.shape[1] for a in (self._normals, self._uvs, self._colors)
                                  if a is not None))
        index = 8 if n + 3 * m >= INT32_VERTEX_LIMIT else 4
        v.check_memory((n + 3 * m) * per_vertex + 12 * m * index + 3 * m * 8 * 4,
                       f"subdividing {m} triangles into {4 * m}")
        faces = self._faces
        lo = np.empty((m, 3), np.int64)          # edges ab, bc, ca as (smaller, larger)
        hi = np.empty((m, 3), np.int64)
        for j in range(3):
            a, b = faces[:, j], faces[:, (j + 1) % 3]
            np.minimum(a, b, out=lo[:, j])
            np.maximum(a, b, out=hi[:, j])
        key = lo.reshape(-1)
        key *= n
        key += hi.reshape(-1)                    # < V**2 < 2**63
        del lo, hi
        edges, inverse = np.unique(key, return_inverse=True)
        del key
        ends = np.empty((edges.shape[0], 2), np.int64)
        np.floor_divide(edges, n, out=ends[:, 0])
        np.subtract(edges, ends[:, 0] * n, out=ends[:, 1])
        del edges
        n_new = n + ends.shape[0]
        dtype = np.int32 if n_new < INT32_VERTEX_LIMIT else np.int64
        mid = (inverse.reshape(m, 3) + n).astype(dtype)   # the midpoints of ab, bc, ca
        del inverse
        f = faces.astype(dtype, copy=False)
        out = np.empty((m, 4, 3), dtype)
        out[:, 0, 0], out[:, 0, 1], out[:, 0, 2] = f[:, 0], mid[:, 0], mid[:, 2]
        out[:, 1, 0], out[:, 1, 1], out[:, 1, 2] = mid[:, 0], f[:, 1], mid[:, 1]
        out[:, 2, 0], out[:, 2, 1], out[:, 2, 2] = mid[:, 2], mid[:, 1], f[:, 2]
        out[:, 3] = mid
        del mid

        def midpoints(arr, unit=False):
            if arr is None:
                return None
            res = np.empty((n_new, arr.shape[1]), np.float32)
            res[:n] = arr
            half = res[n:]
            np.add(arr[ends[:, 0]], arr[ends[:, 1]], out=half)
            if unit:
                length = np.sqrt(np.einsum("ij,ij->i", half, half))
                np.divide(half, length[:, None], out=half, where=length[:, None] > 0)
                half[length == 0] = 0.0
            else:
                half *= np.float32(0.5)
            return res

        return Mesh._trusted(midpoints(self._vertices), out.reshape(4 * m, 3),
                             midpoints(self._normals, unit=True), midpoints(self._uvs),
                             midpoints(self._colors))

    def flipped(self):
        """A new Mesh with every face's winding reversed and stored normals negated: for
        models whose faces wind clockwise seen from outside (their normals point in)."""
        normals = None if self._normals is None else np.ascontiguousarray(-self._normals)
        return Mesh._trusted(self._vertices, np.ascontiguousarray(self._faces[:, ::-1]),
                             normals, self._uvs, self._colors)

    def __repr__(self):
        extras = [name for name in ("normals", "uvs") if getattr(self, name) is not None]
        if self._colors is not None:
            extras.append("colors=" + ("RGB" if self._colors.shape[1] == 3 else "RGBA"))
        text = f"Mesh(n_vertices={self.n_vertices}, n_faces={self.n_faces}"
        return text + "".join(", " + e for e in extras) + ")"


def _read_only(arr):
    """A read-only view of ``arr`` (None stays None)."""
    if arr is None:
        return None
    view = arr.view()
    view.flags.writeable = False
    return view


class _KernelArrays:
    """A Mesh's arrays as plain attributes (writable, not copied): what the pipeline's
    stages read (``Mesh._kernel_arrays``)."""

    __slots__ = ("vertices", "faces", "normals", "uvs", "colors", "n_vertices", "n_faces")

    def __init__(self, mesh):
        self.vertices, self.faces = mesh._vertices, mesh._faces
        self.normals, self.uvs, self.colors = mesh._normals, mesh._uvs, mesh._colors
        self.n_vertices, self.n_faces = mesh.n_vertices, mesh.n_faces

    def instanced(self, n, with_uvs=True):
        """These arrays for ``n`` copies of the mesh drawn as one (``Pipeline.draw`` with a
        stack of model matrices): copy i's vertices are numbers i·V .. i·V + V − 1 of the
        draw, so its faces are the mesh's plus i·V, in copy order, and its uvs (unless not
        ``with_uvs``: an untextured draw reads none) and colours are the mesh's again.
        ``vertices`` and ``normals`` stay the mesh's: the vertex stage transforms them once
        per copy (``n_vertices`` = n·V)."""
        out = _KernelArrays.__new__(_KernelArrays)
        v_count = self.n_vertices
        out.vertices, out.normals = self.vertices, self.normals
        out.n_vertices, out.n_faces = n * v_count, n * self.n_faces
        index = np.int32 if n * v_count < 2 ** 31 else np.int64
        base = (np.arange(n, dtype=np.int64) * v_count).astype(index)
        faces = self.faces.astype(index, copy=False)
        out.faces = (faces[None] + base[:, None, None]).reshape(-1, 3)
        out.uvs = None if self.uvs is None or not with_uvs else np.tile(self.uvs, (n, 1))
        out.colors = None if self.colors is None else np.tile(self.colors, (n, 1))
        return out


# --- checks ------------------------------------------------------------------------------
def _as_rows(values, name, widths):
    """``values`` as a numeric 2-D array whose width is one of ``widths``; an empty 1-D
    input counts as zero rows."""
    arr = v.numeric_array(values, name)
    if arr.ndim == 1 and arr.size == 0:
        arr = arr.reshape(0, widths[0])
    if arr.ndim != 2 or arr.shape[1] not in widths:
        shape = " or ".join(f"(N, {w})" for w in widths)
        raise InputError(f"{name} must have shape {shape}, got {arr.shape}")
    return arr


def _check_rows(arr, name, n_rows):
    if n_rows is not None and arr.shape[0] != n_rows:
        raise InputError(f"{name} must have one row per vertex ({n_rows}), got {arr.shape[0]}")


def _float_rows(values, name, widths, n_rows=None):
    """A C-contiguous float32 copy of a finite (N, width) array (N = n_rows if given)."""
    arr = _as_rows(values, name, widths)
    _check_rows(arr, name, n_rows)
    v.check_memory(arr.size * 4, f"{name} of {arr.shape[0]} rows as float32")
    with np.errstate(over="ignore"):        # too large for float32: caught just below
        out = np.array(arr, dtype=np.float32, order="C", copy=True)
    finite = np.isfinite(out)
    if not finite.all():
        row, col = np.argwhere(~finite)[0]
        raise InputError(f"{name} must be finite (and fit float32); {name}[{row}, {col}] "
                         f"is {arr[row, col]}")
    return out


def _unit_colors(values, n_rows):
    """Per-vertex colours as a float32 (V, 3) or (V, 4) copy, finite and in 0..1."""
    out = _float_rows(values, "colors", (3, 4), n_rows)
    if out.size and (out.min() < 0.0 or out.max() > 1.0):
        raise InputError(f"colors must lie in 0..1, got values in [{out.min():g}, "
                         f"{out.max():g}] (divide 8-bit colours by 255)")
    return out


def _face_indices(values, n_vertices):
    """Faces as a C-contiguous (M, 3) int32 (int64 when V >= 2**31) copy of valid indices."""
    try:
        kind = np.asarray(values).dtype.kind
    except (TypeError, ValueError):
        kind = "O"
    if kind == "b":
        raise InputTypeError("faces must hold integer vertex indices, got dtype bool")
    arr = _as_rows(values, "faces", (3,))
    dtype = np.int32 if n_vertices < INT32_VERTEX_LIMIT else np.int64
    v.check_memory(arr.size * np.dtype(dtype).itemsize, f"faces of {arr.shape[0]} rows")
    if arr.dtype.kind == "f":
        if not np.isfinite(arr).all():
            raise InputError("faces must hold integer vertex indices, found NaN or inf")
        if not (arr == np.floor(arr)).all():
            raise InputError("faces must hold integer vertex indices, found fractional values")
    if arr.size:
        low, high = arr.min(), arr.max()
        if low < 0:
            row, col = np.argwhere(arr < 0)[0]
            raise InputError(f"faces must not hold negative indices; faces[{row}, {col}] is "
                             f"{arr[row, col]}")
        if high >= n_vertices:
            row, col = np.argwhere(arr >= n_vertices)[0]
            valid = f"0..{n_vertices - 1}" if n_vertices else "nothing (no vertices)"
            raise InputError(f"faces index vertices {valid}, V = {n_vertices}; "
                             f"faces[{row}, {col}] is {arr[row, col]} (out of range)")
    return np.array(arr, dtype=dtype, order="C", copy=True)
