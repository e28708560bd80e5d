"""Wavefront OBJ reading and writing (polygonal subset: v, vt, vn, f, mtllib, usemtl).

Owns the OBJ grammar: positions (with the common ``v x y z r g b [a]`` colour extension;
a 4th value ``w`` is ignored), texture coordinates (``vt u [v [w]]``), normals, faces of any
size in the ``v``, ``v/vt``, ``v//vn`` and ``v/vt/vn`` forms (one form for every corner of
a face) with 1-based or negative (relative) indices, and the material names. Groups, objects,
smoothing groups, lines, points and free-form geometry are ignored. Corners that pair one
position with another ``vt`` / ``vn`` become separate vertices (identical ``(v, vt, vn)``
triples are merged, ordered by position), so the renderer sees per-vertex attributes.
Everything is parsed with NumPy array passes over the whole file (see ``_text.py``), never
line by line in Python.
"""
import numpy as np

from . import _text
from .meshes import MeshFileError, build_mesh, fan_triangles

MISSING = np.iinfo(np.int64).min
HUGE_INDEX = 10 ** 18         # no file has that many elements; np.fromstring clamps beyond


def read(path, data):
    text = _text.TextLines(_text.text_bytes(path, data, "OBJ"))
    v_lines = np.flatnonzero(text.keyword(b"v"))
    if v_lines.size == 0:
        raise MeshFileError(f"{path}: no vertex ('v') lines found; not an OBJ file?", path=path)
    positions, colors = _vertices(path, text, v_lines)
    uv_lines = np.flatnonzero(text.keyword(b"vt"))
    vn_lines = np.flatnonzero(text.keyword(b"vn"))
    uvs = _rows(path, text, uv_lines, b"vt", (1, 2, 3), 2) if uv_lines.size else None
    normals = _rows(path, text, vn_lines, b"vn", (3,), 3) if vn_lines.size else None
    f_lines = np.flatnonzero(text.keyword(b"f"))
    corners, counts = _corners(path, text, f_lines, (v_lines, uv_lines, vn_lines))
    tri, poly = fan_triangles(counts)
    info = _materials(text, f_lines)
    info["face_material"] = info["face_material"][poly]
    mesh, pos_index = _split(path, corners[tri], positions, colors, uvs, normals)
    info["position_index"] = pos_index
    return mesh, info


# --- attribute lines ------------------------------------------------------------------
def _parse_lines(path, text, lines, word, widths):
    """Numbers of the given lines as a flat float64 array, with per-line token counts."""
    sub = text.gather(lines, skip=len(word))
    counts = _text.token_counts(sub, lines.size)
    values = _text.numbers(sub)
    bad = np.flatnonzero(~np.isin(counts, widths))
    if bad.size:
        i = lines[bad[0]]
        raise MeshFileError(f"{path}, line {i + 1}: '{word.decode()}' needs "
                            f"{' or '.join(map(str, widths))} numbers, got "
                            f"{text.line_text(i)!r}", path=path, line=i + 1)
    if values is None or values.size != counts.sum():
        k = _text.first_bad_line(lines, text, float)
        no = None if k is None else int(lines[k]) + 1
        raise MeshFileError(f"{path}{_text.at_line(no)}: malformed number in a "
                            f"'{word.decode()}' line"
                            + (f": {text.line_text(lines[k])!r}" if k is not None else ""),
                            path=path, line=no)
    return values, counts


def _take(values, counts, width, fill=0.0):
    """(N, width) rows: the first ``width`` numbers of each line (``fill`` where short)."""
    if (counts == width).all():
        return values.reshape(-1, width)
    offset = np.cumsum(counts) - counts
    col = np.arange(width)
    idx = offset[:, None] + col
    have = col < counts[:, None]
    return np.where(have, values[np.where(have, idx, 0)], fill)


def _rows(path, text, lines, word, widths, width):
    values, counts = _parse_lines(path, text, lines, word, widths)
    return _take(values, counts, width)


def _vertices(path, text, lines):
    values, counts = _parse_lines(path, text, lines, b"v", (3, 4, 6, 7))
    positions = _take(values, counts, 3)
    colors = None
    n = counts[0]
    if n in (6, 7) and (counts == n).all():
        colors = _unit_colors(path, text, values.reshape(-1, n)[:, 3:], lines)
    return positions, colors


def _unit_colors(path, text, rows, lines):
    """Vertex colours in 0..1. Colours are read as 8-bit (divided by 255) only when every
    value is an integer in 0..255 and some exceed 1; otherwise a value outside 0..1 is a
    MeshFileError naming its line (so one stray value does not rescale the whole file)."""
    if not rows.size or not np.isfinite(rows).all() or (rows.min() >= 0.0 and rows.max() <= 1.0):
        return rows                 # (NaN or inf: refused, and worded, by build_mesh)
    if rows.min() >= 0.0 and rows.max() <= 255.0 and (rows == np.floor(rows)).all():
        return rows / 255.0
    bad = np.argwhere(~((rows >= 0.0) & (rows <= 1.0)))[0]
    no = int(lines[bad[0]]) + 1
    raise MeshFileError(f"{path}{_text.at_line(no)}: vertex colour {rows[tuple(bad)]:g} is "
                        f"outside 0..1 (8-bit colours are read only when every colour value "
                        f"in the file is an integer 0..255): {text.line_text(lines[bad[0]])!r}",
                        path=path, line=no)


# --- faces -------------------------------------------------------------------------------
def _corners(path, text, f_lines, defined):
    """(C, 3) int64 0-based (v, vt, vn) per face corner (MISSING where absent) and the corner
    count of each face."""
    if f_lines.size == 0:
        return np.zeros((0, 3), dtype=np.int64), np.zeros(0, dtype=np.int64)
    sub = text.gather(f_lines, skip=1)
    starts = _text.token_starts(sub)
    counts = _text.token_counts(sub, f_lines.size)
    short = np.flatnonzero(counts < 3)
    if short.size:
        i = f_lines[short[0]]
        raise MeshFileError(f"{path}, line {i + 1}: a face needs at least 3 corners, got "
                            f"{text.line_text(i)!r}", path=path, line=i + 1)
    start_at = np.flatnonzero(starts)
    n_tok = int(counts.sum())
    _check_signs(path, text, f_lines, sub)
    slash = sub == ord("/")
    slash_at = np.flatnonzero(slash)
    n_slash = np.bincount(np.searchsorted(start_at, slash_at, "right") - 1, minlength=n_tok)
    double = slash_at[:-1][np.diff(slash_at) == 1]
    n_double = np.bincount(np.searchsorted(start_at, double, "right") - 1, minlength=n_tok)
    form = 2 * n_slash + n_double       # 0: v, 2: v/vt, 4: v/vt/vn, 5: v//vn
    n_num = n_slash + 1 - n_double
    sub = sub.copy()
    sub[slash] = _text.SPACE
    nums = _text.numbers(sub, np.int64)
    face_of = np.repeat(np.arange(f_lines.size), counts)
    bad = ~np.isin(form, (0, 2, 4, 5))
    if nums is None or nums.size != n_num.sum() or bad.any():
        _bad_face(path, text, f_lines, face_of, bad)
    _check_uniform_forms(path, text, f_lines, form, counts, face_of)
    if nums.size and (nums.max() >= HUGE_INDEX or nums.min() <= -HUGE_INDEX):
        k = np.flatnonzero(np.abs(nums) >= HUGE_INDEX)[0]        # (int64 clamps beyond)
        i = f_lines[face_of[np.searchsorted(np.cumsum(n_num), k, side="right")]]
        raise MeshFileError(f"{path}, line {i + 1}: an index too large for any file: "
                            f"{text.line_text(i)!r}", path=path, line=i + 1)
    offset = np.cumsum(n_num) - n_num
    v = nums[offset]
    vt = np.where((form == 2) | (form == 4), nums[np.minimum(offset + 1, nums.size - 1)], 0)
    vn = np.where(form == 4, nums[np.minimum(offset + 2, nums.size - 1)],
                  np.where(form == 5, nums[np.minimum(offset + 1, nums.size - 1)], 0))
    has = (np.ones(n_tok, dtype=bool), vt != 0, vn != 0)
    out = np.full((n_tok, 3), MISSING, dtype=np.int64)
    names = ("v", "vt", "vn")
    for k, (idx, lines, present) in enumerate(zip((v, vt, vn), defined, has)):
        before = np.searchsorted(lines, f_lines)[face_of]    # elements defined before the face
        resolved = np.where(idx > 0, idx - 1, before + idx)
        wrong = present & ((idx == 0) | (resolved < 0) | (resolved >= lines.size))
        if wrong.any():
            t = np.flatnonzero(wrong)[0]
            i = f_lines[face_of[t]]
            raise MeshFileError(f"{path}, line {i + 1}: {names[k]} index {idx[t]} is out of "
                                f"range (file has {lines.size} '{names[k]}' lines, "
                                f"{before[t]} before this face): {text.line_text(i)!r}",
                                path=path, line=i + 1)
        out[present, k] = resolved[present]
    return out, counts


FORM_NAMES = {0: "v", 2: "v/vt", 4: "v/vt/vn", 5: "v//vn"}


def _check_uniform_forms(path, text, f_lines, form, counts, face_of):
    """Refuse a face whose corners mix forms (``f 1/1 2 3/2``): like OpenGL-style OBJ
    readers, every corner of one face must have the same form, or the bare corners would
    silently get uv (0, 0) / a computed normal. Different faces may use different forms."""
    first = form[np.cumsum(counts) - counts][face_of]
    odd = np.flatnonzero(form != first)
    if odd.size:
        t = odd[0]
        i = f_lines[face_of[t]]
        corner = t - (np.cumsum(counts) - counts)[face_of[t]] + 1
        raise MeshFileError(f"{path}, line {i + 1}: face corners mix forms (corner 1 is "
                            f"{FORM_NAMES[int(first[t])]}, corner {corner} is "
                            f"{FORM_NAMES[int(form[t])]}; every corner of a face needs the "
                            f"same form): {text.line_text(i)!r}", path=path, line=i + 1)


def _check_signs(path, text, f_lines, sub):
    """Refuse a sign not between a separator and a digit: ``np.fromstring`` would read a
    lone '-' or '+' as 0, or join it to the number after the blank."""
    signs = np.flatnonzero((sub == ord("-")) | (sub == ord("+")))
    if not signs.size:
        return
    after = sub[np.minimum(signs + 1, sub.size - 1)]
    before = sub[signs - 1]                     # sub starts with the blank after "f"
    ok = (after >= ord("0")) & (after <= ord("9")) & (signs + 1 < sub.size) & (
        (before == _text.SPACE) | (before == _text.NEWLINE) | (before == ord("/")))
    if not ok.all():
        i = f_lines[np.searchsorted(np.flatnonzero(sub == _text.NEWLINE), signs[~ok][0])]
        raise MeshFileError(f"{path}, line {i + 1}: malformed face corner (expected v, v/vt, "
                            f"v//vn or v/vt/vn integers): {text.line_text(i)!r}",
                            path=path, line=i + 1)


def _bad_face(path, text, f_lines, face_of, bad):
    if bad.any():
        i = f_lines[face_of[np.flatnonzero(bad)[0]]]
    else:
        def parse(tok):
            parts = tok.split("/")
            if not 1 <= len(parts) <= 3 or not parts[0] or (len(parts) == 2 and not parts[1]):
                raise ValueError(tok)
            for p in parts:
                if p:
                    int(p)
        k = _text.first_bad_line(f_lines, text, parse)
        i = f_lines[k] if k is not None else f_lines[0]
    raise MeshFileError(f"{path}, line {i + 1}: malformed face corner (expected v, v/vt, "
                        f"v//vn or v/vt/vn integers): {text.line_text(i)!r}",
                        path=path, line=i + 1)


# --- vertex splitting --------------------------------------------------------------------
def _split(path, tri, positions, colors, uvs, normals):
    """Mesh vertices from (T, 3, 3) corner triples: merge identical (v, vt, vn) triples."""
    flat = tri.reshape(-1, 3)
    has_vt = uvs is not None and (flat[:, 1] != MISSING).any()
    has_vn = normals is not None and (flat[:, 2] != MISSING).any()
    n_pos = positions.shape[0]
    if not has_vt and not has_vn:
        mesh = build_mesh(path, positions, flat[:, 0].reshape(-1, 3), colors=colors)
        return mesh, np.arange(n_pos, dtype=np.int64)
    vt = np.where(flat[:, 1] == MISSING, -1, flat[:, 1]) + 1 if has_vt else 0 * flat[:, 0]
    vn = np.where(flat[:, 2] == MISSING, -1, flat[:, 2]) + 1 if has_vn else 0 * flat[:, 0]
    n_vt = uvs.shape[0] + 1 if has_vt else 1
    n_vn = normals.shape[0] + 1 if has_vn else 1
    if n_pos * n_vt * n_vn < 2 ** 62:
        key = (flat[:, 0] * n_vt + vt) * n_vn + vn
        _, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    else:
        _, first, inverse = np.unique(np.stack([flat[:, 0], vt, vn], axis=1), axis=0,
                                      return_index=True, return_inverse=True)
    pos_index = flat[first, 0]
    faces = inverse.reshape(-1, 3)
    out_uv = out_n = None
    if has_vt:
        t = vt[first] - 1
        out_uv = np.where((t >= 0)[:, None], uvs[np.maximum(t, 0)], 0.0)
    if has_vn:
        t = vn[first] - 1
        out_n = normals[np.maximum(t, 0)]
    out_c = None if colors is None else colors[pos_index]
    mesh = build_mesh(path, positions[pos_index], faces, out_n, out_uv, out_c)
    if has_vn and (vn[first] == 0).any():          # corners without vn: computed normals
        missing = vn[first] == 0
        mesh._normals[missing] = mesh.vertex_normals()[missing]   # new, not yet shared
    return mesh, pos_index.astype(np.int64)


# --- materials ---------------------------------------------------------------------------
def _materials(text, f_lines):
    mtllib = []
    for i in np.flatnonzero(text.keyword(b"mtllib")):
        mtllib.extend(text.line_text(i).split()[1:])
    use = np.flatnonzero(text.keyword(b"usemtl"))
    names, index = [], []
    for i in use:
        parts = text.line_text(i).split(None, 1)
        name = parts[1].strip() if len(parts) > 1 else ""
        if name not in names:
            names.append(name)
        index.append(names.index(name))
    index = np.array(index + [-1], dtype=np.int32)   # last entry: "no usemtl yet"
    which = np.searchsorted(use, f_lines) - 1
    return {"mtllib": mtllib, "materials": names, "face_material": index[which]}


# --- writing -----------------------------------------------------------------------------
def _lines(prefix, rows):
    """Text lines ``prefix v0 v1 ...`` for a (N, k) array, 9 significant digits."""
    if rows.shape[0] == 0:
        return ""
    row = prefix + " %.9g" * rows.shape[1] + "\n"
    out = []
    step = 100_000
    for s in range(0, rows.shape[0], step):
        chunk = rows[s:s + step].astype(np.float64)
        out.append((row * chunk.shape[0]) % tuple(chunk.ravel().tolist()))
    return "".join(out)


def write(path, mesh, ascii=True):
    verts = mesh.vertices
    if mesh.colors is not None:
        verts = np.hstack([verts, mesh.colors])
    parts = ["# written by rasterjit\n", _lines("v", verts)]
    if mesh.uvs is not None:
        parts.append(_lines("vt", mesh.uvs))
    if mesh.normals is not None:
        parts.append(_lines("vn", mesh.normals))
    f = mesh.faces.astype(np.int64) + 1
    if mesh.uvs is not None and mesh.normals is not None:
        rows, fmt = np.repeat(f, 3, axis=1), " %d/%d/%d"
    elif mesh.uvs is not None:
        rows, fmt = np.repeat(f, 2, axis=1), " %d/%d"
    elif mesh.normals is not None:
        rows, fmt = np.repeat(f, 2, axis=1), " %d//%d"
    else:
        rows, fmt = f, " %d"
    line = "f" + fmt * 3 + "\n"
    for s in range(0, rows.shape[0], 100_000):
        chunk = rows[s:s + 100_000]
        parts.append((line * chunk.shape[0]) % tuple(chunk.ravel().tolist()))
    with open(path, "w", encoding="ascii", newline="\n") as fh:
        fh.write("".join(parts))
