"""PLY (Stanford polygon file) reading and writing: ASCII, binary little- and big-endian.

Owns the PLY header grammar (elements, scalar and list properties of every PLY type) and the
body decoding. All-scalar elements (vertices) are one ``np.frombuffer`` with a structured
dtype; list elements (faces) try a structured dtype with the list length of the first record
and verify it, and otherwise fall back to the record walk in ``kernels/plyrecords.py``. Other
elements and properties are walked past and dropped. Polygons are fan-triangulated.
Vertex properties understood: x y z; nx ny nz (or normal_x ...); red green blue [alpha]
(also r g b a, diffuse_*; integer types scaled by the type maximum, floats clipped to 0..1);
u v, s t, texture_u texture_v or texture_s texture_t. Faces: ``vertex_indices`` or
``vertex_index`` (or the face element's only list property). An element declared twice, a
property declared twice in one element, and an ASCII value that its integer type cannot hold
(a uchar 300, -5 or 2.5) are MeshFileErrors.
"""
import numpy as np

from ..kernels import plyrecords as _walk
from . import _text
from .meshes import MeshFileError, build_mesh, fan_triangles, vertex_range

TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2",
         "int16": "i2", "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4",
         "uint": "u4", "uint32": "u4", "float": "f4", "float32": "f4", "double": "f8",
         "float64": "f8"}
INT_NAMES = {"i1": "char", "u1": "uchar", "i2": "short", "u2": "ushort", "i4": "int",
             "u4": "uint"}
FORMATS = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}
MAX_HEADER = 1 << 20
NORMALS = (("nx", "ny", "nz"), ("normal_x", "normal_y", "normal_z"))
COLORS = (("red", "green", "blue"), ("r", "g", "b"), ("diffuse_red", "diffuse_green",
                                                       "diffuse_blue"))
ALPHAS = ("alpha", "a", "diffuse_alpha")
UVS = (("u", "v"), ("s", "t"), ("texture_u", "texture_v"), ("texture_s", "texture_t"))
FACE_LISTS = ("vertex_indices", "vertex_index")


class _Element:
    def __init__(self, name, count, line):
        self.name, self.count, self.line = name, count, line    # line: in the header
        self.props = []          # (name, item code, count code or None)

    def has_lists(self):
        return any(c is not None for _, _, c in self.props)


# --- header ------------------------------------------------------------------------------
def _header(path, data):
    if not data.startswith(b"ply"):
        _text.text_bytes(path, data, "PLY", binary_ok=True)     # words empty and UTF-16 files
        raise MeshFileError(f"{path}: not a PLY file (does not start with 'ply')", path=path)
    end = data.find(b"end_header", 0, MAX_HEADER)
    if end < 0:
        raise MeshFileError(f"{path}: no 'end_header' within the first {MAX_HEADER} bytes",
                            path=path)
    body = end + len(b"end_header")
    body += 2 if data[body:body + 2] == b"\r\n" else (1 if data[body:body + 1] in b"\r\n" else 0)
    lines = data[:end].decode("ascii", "replace").replace("\r", "\n").split("\n")
    fmt, elements = None, []
    for no, line in enumerate(lines[1:], start=2):
        words = line.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        where = f"{path}, header line {no}"
        if words[0] == "format":
            if len(words) < 2 or words[1] not in FORMATS:
                raise MeshFileError(f"{where}: unknown format {line.strip()!r}",
                                    path=path, line=no)
            fmt = words[1]
        elif words[0] == "element":
            if len(words) != 3 or not words[2].isdigit():
                raise MeshFileError(f"{where}: expected 'element <name> <count>', got {line!r}",
                                    path=path, line=no)
            if any(el.name == words[1] for el in elements):
                raise MeshFileError(f"{where}: element '{words[1]}' is declared twice",
                                    path=path, line=no)
            elements.append(_Element(words[1], int(words[2]), no))
        elif words[0] == "property":
            if not elements:
                raise MeshFileError(f"{where}: property before any element", path=path, line=no)
            prop = _property(path, no, words, line)
            if any(name == prop[0] for name, _, _ in elements[-1].props):
                raise MeshFileError(f"{where}: element '{elements[-1].name}' declares "
                                    f"property '{prop[0]}' twice", path=path, line=no)
            elements[-1].props.append(prop)
        else:
            raise MeshFileError(f"{where}: unknown header keyword {words[0]!r}",
                                path=path, line=no)
    if fmt is None:
        raise MeshFileError(f"{path}: PLY header has no 'format' line", path=path)
    for el in elements:
        if el.count and not el.props:
            raise MeshFileError(f"{path}, header line {el.line}: element '{el.name}' claims "
                                f"{el.count} records but has no properties", path=path,
                                line=el.line)
    return fmt, elements, body


def _property(path, no, words, line):
    where = f"{path}, header line {no}"
    if len(words) == 5 and words[1] == "list":
        count, item = TYPES.get(words[2]), TYPES.get(words[3])
        if count is None or item is None or count[0] == "f":
            raise MeshFileError(f"{where}: bad list property types {line.strip()!r}",
                                path=path, line=no)
        return words[4], item, count
    if len(words) == 3 and words[1] in TYPES:
        return words[2], TYPES[words[1]], None
    raise MeshFileError(f"{where}: bad property line {line.strip()!r}", path=path, line=no)


# --- body --------------------------------------------------------------------------------
def _scalar_dtype(el, endian, list_lengths=None):
    fields = []
    for i, (name, item, count) in enumerate(el.props):
        if count is None:
            fields.append((f"p{i}", endian + item))
        else:
            fields.append((f"c{i}", endian + count))
            fields.append((f"p{i}", endian + item, (list_lengths[i],)))
    return np.dtype(fields)


def _binary_element(path, data, pos, el, endian):
    """{property name: values} (lists: (flat values, counts)) and the new position."""
    remaining = len(data) - pos
    if not el.has_lists():
        dt = _scalar_dtype(el, endian)
        if el.count * dt.itemsize > remaining:
            raise MeshFileError(f"{path}: element '{el.name}' claims {el.count} records "
                                f"({el.count * dt.itemsize} bytes) but only {remaining} "
                                f"bytes remain (truncated file or wrong count)", path=path)
        arr = np.frombuffer(data, dt, el.count, pos)
        return {n: arr[f"p{i}"] for i, (n, _, _) in enumerate(el.props)}, \
            pos + el.count * dt.itemsize
    fixed = _binary_fixed(data, pos, el, endian)
    if fixed is not None:
        return fixed
    return _binary_walk(path, data, pos, el, endian)


def _binary_fixed(data, pos, el, endian):
    """The element read with one structured dtype, when every record's lists have the
    lengths of the first record's; None otherwise."""
    if el.count == 0:
        return {n: (np.zeros(0), np.zeros(0, np.int64)) if c else np.zeros(0)
                for n, _, c in el.props}, pos
    lengths, p = {}, pos
    for i, (_, item, count) in enumerate(el.props):
        size_i = np.dtype(item).itemsize
        if count is None:
            p += size_i
            continue
        size_c = np.dtype(count).itemsize
        if p + size_c > len(data):
            return None
        lengths[i] = int(np.frombuffer(data, endian + count, 1, p)[0])
        if lengths[i] < 0:
            return None
        p += size_c + lengths[i] * size_i
        if p > len(data):            # the first record alone overruns: let the walk say so
            return None
    dt = _scalar_dtype(el, endian, lengths)
    if el.count * dt.itemsize > len(data) - pos:
        return None
    arr = np.frombuffer(data, dt, el.count, pos)
    for i in lengths:
        if not (arr[f"c{i}"] == lengths[i]).all():
            return None
    out = {}
    for i, (name, _, count) in enumerate(el.props):
        vals = arr[f"p{i}"]
        # a fixed-length list stays (records, length): faces need no flattening copy
        out[name] = vals if count is None else (vals, np.full(el.count, lengths[i], np.int64))
    return out, pos + el.count * dt.itemsize


def _min_record(el, sizes):
    """Bytes of the shortest possible record (every list empty)."""
    return sum(sizes[i] if c is None else np.dtype(c).itemsize
               for i, (_, _, c) in enumerate(el.props))


def _binary_walk(path, data, pos, el, endian):
    buf = np.frombuffer(data, np.uint8)
    sizes = [np.dtype(item).itemsize for _, item, _ in el.props]
    if el.count * _min_record(el, sizes) > len(data) - pos:
        raise MeshFileError(f"{path}: element '{el.name}' claims {el.count} records, more "
                            f"than the {len(data) - pos} remaining bytes can hold", path=path)
    n_props = len(el.props)
    count_size = np.array([0 if c is None else np.dtype(c).itemsize for _, _, c in el.props])
    signed = np.array([0 if c is None else int(c[0] == "i") for _, _, c in el.props])
    offsets = np.empty((el.count, n_props), np.int64)
    counts = np.empty((el.count, n_props), np.int64)
    end = _walk.binary_record_offsets(buf, pos, el.count, np.array(sizes, np.int64),
                                      count_size.astype(np.int64), signed.astype(np.int64),
                                      int(endian == ">"), offsets, counts)
    _walk_error(path, el, end)
    out = {}
    for i, (name, item, count) in enumerate(el.props):
        dt = np.dtype(endian + item)
        if count is None:
            idx = offsets[:, i, None] + np.arange(dt.itemsize)
            out[name] = buf[idx].view(dt).reshape(-1)
        else:
            c = counts[:, i]
            first = np.cumsum(c) - c
            item_pos = np.repeat(offsets[:, i] - first * dt.itemsize, c) + \
                np.arange(int(c.sum()), dtype=np.int64) * dt.itemsize
            vals = buf[item_pos[:, None] + np.arange(dt.itemsize)].view(dt).reshape(-1)
            out[name] = (vals, c)
    return out, end


def _walk_error(path, el, end):
    if end == _walk.TRUNCATED:
        raise MeshFileError(f"{path}: element '{el.name}' is truncated (the file ends "
                            f"inside its {el.count} records)", path=path)
    if end == _walk.BAD_COUNT:
        raise MeshFileError(f"{path}: element '{el.name}' has a list count that is negative, "
                            f"fractional or larger than its count type holds", path=path)


def _ascii_element(path, tokens, pos, el, where):
    remaining = tokens.size - pos
    n_props = len(el.props)
    if el.count * n_props > remaining:
        raise MeshFileError(f"{path}: element '{el.name}' claims {el.count} records but "
                            f"only {remaining} numbers remain (truncated or wrong count)",
                            path=path)
    if not el.has_lists():
        arr = tokens[pos:pos + el.count * n_props].reshape(el.count, n_props)
        for i, (name, item, _) in enumerate(el.props):
            _check_ascii_int(path, el, name, item, arr[:, i],
                             pos + np.arange(el.count) * n_props + i, where)
        return {n: arr[:, i] for i, (n, _, _) in enumerate(el.props)}, pos + arr.size
    # the largest count each list's count type holds (0: not a list), at most 2**40
    count_max = np.array([0 if c is None else min(int(np.iinfo(c).max), 1 << 40)
                          for _, _, c in el.props], np.int64)
    offsets = np.empty((el.count, n_props), np.int64)
    counts = np.empty((el.count, n_props), np.int64)
    end = _walk.ascii_record_offsets(tokens, pos, el.count, count_max, offsets, counts)
    _walk_error(path, el, end)
    out = {}
    for i, (name, item, count) in enumerate(el.props):
        if count is None:
            out[name] = tokens[offsets[:, i]]
            _check_ascii_int(path, el, name, item, out[name], offsets[:, i], where)
        else:
            c = counts[:, i]
            first = np.cumsum(c) - c
            idx = np.repeat(offsets[:, i] - first, c) + np.arange(int(c.sum()))
            out[name] = (tokens[idx], c)
    return out, end


def _check_ascii_int(path, el, name, item, values, token_index, where):
    """Refuse ASCII values of an integer-typed scalar property that its type cannot hold
    (a uchar colour of 300 or -5, or 2.5): they would be scaled or clipped silently. (List
    items, the face indices, are checked against the vertex count by ``_faces``.)"""
    if item[0] not in "iu" or not values.size:
        return
    info = np.iinfo(item)
    ok = (values >= info.min) & (values <= info.max) & (values == np.floor(values))
    if ok.all():
        return
    r = int(np.flatnonzero(~ok)[0])
    no = _ascii_line(*where, int(token_index[r]))
    raise MeshFileError(f"{path}{_text.at_line(no)}: element '{el.name}' record {r}: property "
                        f"'{name}' ({INT_NAMES[item]}) must be an integer "
                        f"{info.min}..{info.max}, got {values[r]:g}", path=path, line=no)


def _ascii_line(data, pos, sub, k):
    """The 1-based file line of token ``k`` of the ASCII body ``sub`` (which starts at byte
    ``pos`` of ``data``); for error messages only."""
    head = data[:pos + int(np.flatnonzero(_text.token_starts(sub))[k])]
    return 1 + head.count(b"\n") + head.count(b"\r") - head.count(b"\r\n")


def _body(path, data, fmt, elements, pos):
    values = {}
    if fmt == "ascii":
        sub = np.frombuffer(data, np.uint8, offset=pos).copy()
        sub[(sub == 9) | (sub == 13)] = _text.SPACE
        tokens = _text.numbers(sub)
        if tokens is None:
            raise MeshFileError(f"{path}: ASCII PLY body holds something that is not a number",
                                path=path)
        tpos = 0
        for el in elements:
            values[el.name], tpos = _ascii_element(path, tokens, tpos, el, (data, pos, sub))
        return values
    endian = FORMATS[fmt]
    for el in elements:
        values[el.name], pos = _binary_element(path, data, pos, el, endian)
    return values


# --- mesh ----------------------------------------------------------------------------------
def read(path, data):
    if data.startswith(_text.UTF8_BOM):
        data = data[len(_text.UTF8_BOM):]
    fmt, elements, pos = _header(path, data)
    types = {el.name: {n: t for n, t, _ in el.props} for el in elements}
    values = _body(path, data, fmt, elements, pos)
    vert = values.get("vertex")
    if vert is None:
        raise MeshFileError(f"{path}: PLY file has no 'vertex' element", path=path)
    for axis in "xyz":
        if axis not in vert or isinstance(vert[axis], tuple):
            raise MeshFileError(f"{path}: 'vertex' element has no scalar property {axis!r}",
                                path=path)
    positions = np.empty((vert["x"].shape[0], 3), np.float32)
    with np.errstate(over="ignore"):                 # float32 overflow: caught as non-finite
        for i, axis in enumerate("xyz"):
            positions[:, i] = vert[axis]
    normals = _group(vert, NORMALS)
    uvs = _group(vert, UVS)
    colors = _colors(vert, types["vertex"])
    faces = _faces(path, values.get("face"), positions.shape[0])
    return build_mesh(path, positions, faces, normals, uvs, colors), {}


def _group(vert, choices):
    for names in choices:
        if all(n in vert and not isinstance(vert[n], tuple) for n in names):
            return np.stack([vert[n] for n in names], axis=1)
    return None


def _colors(vert, types):
    for names in COLORS:
        if all(n in vert and not isinstance(vert[n], tuple) for n in names):
            alpha = [a for a in ALPHAS if a in vert and not isinstance(vert[a], tuple)][:1]
            cols = []
            for n in list(names) + alpha:
                col = vert[n].astype(np.float64)
                if types[n][0] in "iu":
                    col = col / np.iinfo(types[n]).max
                cols.append(col)
            return np.stack(cols, axis=1)
    return None


def _faces(path, face, n_vertices):
    if face is None:
        return np.zeros((0, 3), np.int64)
    lists = [n for n in FACE_LISTS if isinstance(face.get(n), tuple)] or \
        [n for n, v in face.items() if isinstance(v, tuple)]
    if not lists:
        raise MeshFileError(f"{path}: 'face' element has no vertex_indices list", path=path)
    flat, counts = face[lists[0]]
    if flat.ndim == 2 and flat.shape[1] == 3 and flat.dtype.kind in "iu" and (
            flat.dtype.itemsize < 4 or flat.dtype.kind == "i"):    # not uint32: it would wrap
        return flat.astype(np.int32)                 # uniform triangles; range checked later
    flat = flat.reshape(-1)
    fraction = np.flatnonzero(flat != np.floor(flat)) if flat.dtype.kind == "f" else ()
    outside = np.flatnonzero((flat < 0) | (flat >= n_vertices)) if flat.size else ()
    if len(fraction) or len(outside):
        corner = fraction[0] if len(fraction) else outside[0]
        f = int(np.searchsorted(np.cumsum(counts), corner, side="right"))
        problem = ("has a vertex index that is not an integer" if len(fraction) else
                   f"indexes a vertex outside {vertex_range(n_vertices)}")
        raise MeshFileError(f"{path}: face {f} {problem}: {flat[corner].item()}",
                            path=path)
    if counts.size and (counts == 3).all():
        return flat.reshape(-1, 3)
    short = np.flatnonzero(counts < 3)
    if short.size:
        raise MeshFileError(f"{path}: face {short[0]} has {counts[short[0]]} vertices "
                            f"(a face needs at least 3)", path=path)
    tri, _ = fan_triangles(counts)
    return flat[tri]


# --- writing -----------------------------------------------------------------------------
def _columns(mesh):
    """[(property name, ply type, (V,) values)] in file order."""
    cols = [(a, "float", mesh.vertices[:, i]) for i, a in enumerate("xyz")]
    if mesh.normals is not None:
        cols += [(a, "float", mesh.normals[:, i]) for i, a in enumerate(("nx", "ny", "nz"))]
    if mesh.uvs is not None:
        cols += [(a, "float", mesh.uvs[:, i]) for i, a in enumerate("st")]
    if mesh.colors is not None:
        c = mesh.colors
        as_bytes = np.rint(c.astype(np.float64) * 255.0)
        exact = bool((np.float32(as_bytes / 255.0) == c).all())
        names = ("red", "green", "blue", "alpha")[:c.shape[1]]
        if exact:
            cols += [(n, "uchar", as_bytes[:, i].astype(np.uint8)) for i, n in enumerate(names)]
        else:
            cols += [(n, "float", c[:, i]) for i, n in enumerate(names)]
    return cols


def write(path, mesh, ascii=False):
    cols = _columns(mesh)
    fmt = "ascii" if ascii else "binary_little_endian"
    head = ["ply", f"format {fmt} 1.0", "comment written by rasterjit",
            f"element vertex {mesh.n_vertices}"]
    head += [f"property {t} {n}" for n, t, _ in cols]
    head += [f"element face {mesh.n_faces}", "property list uchar int vertex_indices",
             "end_header"]
    with open(path, "wb") as fh:
        fh.write(("\n".join(head) + "\n").encode("ascii"))
        if ascii:
            _write_ascii(fh, mesh, cols)
            return
        vdt = np.dtype([(n, "<f4" if t == "float" else "u1") for n, t, _ in cols])
        verts = np.empty(mesh.n_vertices, vdt)
        for n, _, vals in cols:
            verts[n] = vals
        fh.write(verts.tobytes())
        faces = np.empty(mesh.n_faces, np.dtype([("n", "u1"), ("i", "<i4", (3,))]))
        faces["n"] = 3
        faces["i"] = mesh.faces
        fh.write(faces.tobytes())


def _write_ascii(fh, mesh, cols):
    fmts = " ".join("%.9g" if t == "float" else "%d" for _, t, _ in cols) + "\n"
    table = np.stack([np.asarray(v, np.float64) for _, _, v in cols], axis=1)
    step = 100_000
    for s in range(0, table.shape[0], step):
        chunk = table[s:s + step]
        fh.write(((fmts * chunk.shape[0]) % tuple(chunk.ravel().tolist())).encode("ascii"))
    f = mesh.faces.astype(np.int64)
    for s in range(0, f.shape[0], step):
        chunk = f[s:s + step]
        fh.write((("3 %d %d %d\n" * chunk.shape[0]) % tuple(chunk.ravel().tolist()))
                 .encode("ascii"))
