"""OFF (Object File Format) reading: OFF, COFF, NOFF, CNOFF, STOFF and their combinations.

Owns the OFF grammar: a header keyword ``[ST][C][N]OFF`` (on its own line or followed by the
counts), ``V F E``, then one vertex per line (x y z [nx ny nz] [r g b [a]] [s t]; colours as
0..255 integers or 0..1 floats) and one face per line (``n i1 .. in`` with optional face colour
values, which are ignored). ``#`` comments and blank lines are allowed anywhere. Polygons are
fan-triangulated. Parsing is vectorized over lines (see ``_text.py``).
"""
import numpy as np

from . import _text
from .meshes import MeshFileError, build_mesh, fan_triangles


def read(path, data):
    end = data.find(b"\n", 0, 256)
    if b"BINARY" in data[:end if end >= 0 else 256].upper().split()[:2]:
        raise MeshFileError(f"{path}: binary OFF is not supported (only the text form)",
                            path=path, line=1)
    text = _text.TextLines(_text.text_bytes(path, data, "OFF"))
    lines = np.flatnonzero(text.nonblank())
    if lines.size == 0:
        raise MeshFileError(f"{path}: no OFF header (only comments)", path=path)
    words = text.line_text(lines[0]).split()
    kind = words[0].upper()
    if not kind.endswith("OFF") or set(kind[:-3]) - set("STCN") or kind[:-3].startswith("4"):
        raise MeshFileError(f"{path}, line {lines[0] + 1}: expected an OFF header keyword, "
                            f"got {words[0]!r}", path=path, line=lines[0] + 1)
    counts_words, body = words[1:], lines[1:]
    if not counts_words:
        if body.size == 0:
            raise MeshFileError(f"{path}: OFF header has no vertex/face counts", path=path)
        counts_words, body = text.line_text(body[0]).split(), body[1:]
    try:
        n_v, n_f = int(counts_words[0]), int(counts_words[1])
    except (ValueError, IndexError):
        raise MeshFileError(f"{path}: bad OFF counts line {' '.join(counts_words)!r} "
                            f"(expected 'V F E')", path=path) from None
    if n_v < 0 or n_f < 0 or n_v + n_f > body.size:
        raise MeshFileError(f"{path}: OFF header claims {n_v} vertices and {n_f} faces but the "
                            f"file has {body.size} data lines (truncated or wrong counts)",
                            path=path)
    return _mesh(path, text, kind, body[:n_v], body[n_v:n_v + n_f]), {}


def _numbers(path, text, lines, what):
    sub = text.gather(lines)
    counts = _text.token_counts(sub, lines.size)
    values = _text.numbers(sub)
    if values is None or values.size != counts.sum():
        k = _text.first_bad_line(lines, text, float)
        k = 0 if k is None else k
        raise MeshFileError(f"{path}, line {lines[k] + 1}: malformed {what} "
                            f"{text.line_text(lines[k])!r}", path=path, line=lines[k] + 1)
    return values, counts, np.cumsum(counts) - counts


def _mesh(path, text, kind, v_lines, f_lines):
    values, counts, offset = _numbers(path, text, v_lines, "vertex")
    need = 3 + 3 * ("N" in kind) + 2 * ("ST" in kind) + 3 * ("C" in kind)
    short = np.flatnonzero(counts < need)
    if short.size:
        i = v_lines[short[0]]
        raise MeshFileError(f"{path}, line {i + 1}: each {kind} vertex needs {need} numbers, "
                            f"got {text.line_text(i)!r}", path=path, line=i + 1)
    col = offset[:, None]
    positions = values[col + np.arange(3)]
    at = 3
    normals = colors = uvs = None
    if "N" in kind:
        normals = values[col + np.arange(at, at + 3)]
        at += 3
    if "C" in kind:
        n_c = 4 if (counts > need).all() else 3          # RGBA when every line has alpha
        colors = values[col + np.arange(at, at + n_c)]
        if colors.size and colors.max() > 1.0:
            colors = colors / 255.0
        at += n_c
    if "ST" in kind:
        uvs = values[col + np.arange(at, at + 2)]
    faces = _faces(path, text, f_lines)
    return build_mesh(path, positions, faces, normals, uvs, colors)


def _faces(path, text, f_lines):
    if f_lines.size == 0:
        return np.zeros((0, 3), np.int64)
    values, counts, offset = _numbers(path, text, f_lines, "face")
    n = values[offset]
    bad = np.flatnonzero((n < 3) | (n != np.floor(n)) | (n > counts - 1))
    if bad.size:
        i = f_lines[bad[0]]
        raise MeshFileError(f"{path}, line {i + 1}: a face is 'n i1 .. in' with n >= 3, got "
                            f"{text.line_text(i)!r}", path=path, line=i + 1)
    n = n.astype(np.int64)
    idx = np.repeat(offset + 1 - (np.cumsum(n) - n), n) + np.arange(int(n.sum()))
    flat = values[idx]
    fraction = np.flatnonzero(flat != np.floor(flat))
    if fraction.size:
        i = f_lines[np.searchsorted(np.cumsum(n), fraction[0], side="right")]
        raise MeshFileError(f"{path}, line {i + 1}: face vertex indices must be integers, got "
                            f"{text.line_text(i)!r}", path=path, line=i + 1)
    if (n == 3).all():
        return flat.reshape(-1, 3)
    tri, _ = fan_triangles(n)
    return flat[tri]
