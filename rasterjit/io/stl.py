"""STL reading (binary and ASCII): triangle soups merged into indexed meshes.

Owns the STL layouts. A file is binary exactly when its size is 84 + 50·n for the n stored at
byte 80 (the "solid" prefix proves nothing: many binary files start with it); otherwise it must
be ASCII ``solid ... facet ... vertex x y z ... endsolid``. Bit-identical positions are merged
(``np.unique`` on rows, vertices kept in order of first appearance) so the mesh is indexed;
facet normals are ignored (compute them from the winding with ``Mesh.vertex_normals``).
"""
import numpy as np

from . import _text
from .meshes import MeshFileError, build_mesh

BINARY = np.dtype([("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attr", "<u2")])


def read(path, data):
    claim = ""
    if len(data) >= 84:
        n = int(np.frombuffer(data, "<u4", 1, 80)[0])
        if len(data) == 84 + 50 * n:
            corners = np.frombuffer(data, BINARY, n, 84)["corners"].reshape(-1, 3)
            return _indexed(path, corners), {}
        claim = f"; read as binary STL it claims {n} triangles ({84 + 50 * n} bytes)"
    text = data[len(_text.UTF8_BOM):] if data.startswith(_text.UTF8_BOM) else data
    if text.lstrip()[:5].lower() != b"solid":
        _text.text_bytes(path, data, "STL", binary_ok=True)    # words empty and UTF-16 files
        raise MeshFileError(f"{path}: not an STL file ({len(data)} bytes{claim}; no text "
                            f"'solid' header either): truncated or not STL", path=path)
    if b"\0" in text:
        raise MeshFileError(f"{path}: starts with 'solid' like ASCII STL but holds NUL bytes, "
                            f"and is no binary STL either ({len(data)} bytes{claim})",
                            path=path)
    return _indexed(path, _ascii_corners(path, text)), {}


def _ascii_corners(path, data):
    text = _text.TextLines(data.lower(), comments=False)
    lines = np.flatnonzero(text.keyword(b"vertex"))
    n_facets = int(text.keyword(b"facet").sum())
    if lines.size != 3 * n_facets or n_facets == 0:
        raise MeshFileError(f"{path}: ASCII STL has {n_facets} facets but {lines.size} "
                            f"vertex lines (need exactly 3 per facet)", path=path)
    sub = text.gather(lines, skip=len(b"vertex"))
    counts = _text.token_counts(sub, lines.size)
    values = _text.numbers(sub)
    if values is None or (counts != 3).any() or values.size != 3 * lines.size:
        bad = np.flatnonzero(counts != 3)
        k = bad[0] if bad.size else _text.first_bad_line(lines, text, float)
        no = None if k is None else int(lines[k]) + 1
        raise MeshFileError(f"{path}{_text.at_line(no)}: a 'vertex' line needs 3 numbers",
                            path=path, line=no)
    return values.reshape(-1, 3)


def _indexed(path, corners):
    """Merge bit-identical corners: (unique vertices in first-appearance order, faces)."""
    with np.errstate(over="ignore"):        # beyond float32: refused by build_mesh
        pts = np.ascontiguousarray(corners, dtype=np.float32) + np.float32(0.0)   # -0.0 -> 0
    if pts.shape[0] == 0:
        return build_mesh(path, pts, np.zeros((0, 3), np.int64))
    rows = pts.view(np.dtype((np.void, 12))).reshape(-1)
    _, first, inverse = np.unique(rows, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    return build_mesh(path, pts[first[order]], rank[inverse.reshape(-1)].reshape(-1, 3))
