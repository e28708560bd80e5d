"""Generate the malformed-file corpus: ``python tests/data/make_malformed.py``.

Writes ``tests/data/malformed/`` (files every reader must refuse with a clear error) and
``tests/data/quirks/`` (odd but valid files every reader must load: byte-order marks, CR
line ends, Latin-1 comments). ``tests/test_malformed.py`` reads the committed files and
checks that they still equal what this script makes, so edit the cases here and re-run.

Each case is ``(file name, bytes, pattern)``: the error message must contain the file name
and match ``pattern`` (a regular expression naming the problem). Quirk cases are
``(file name, bytes, (vertices, faces))``. Every file is small (< 8 KiB), many lie about
their size: counts of 10**12 in a 200-byte file must be refused before anything is allocated.
"""
import hashlib
import os
import struct

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
MALFORMED = os.path.join(HERE, "malformed")
QUIRKS = os.path.join(HERE, "quirks")

HUGE = 10 ** 12
SQUARE = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
TRIS = [(0, 1, 2), (0, 2, 3)]


def garbage(seed, size, nul=True):
    """``size`` pseudo-random bytes (SHA-256 in counter mode: the same on every platform);
    ``nul=False`` maps zero bytes to 1."""
    out = b"".join(hashlib.sha256(b"%d:%d" % (seed, i)).digest() for i in range(size // 32 + 1))
    out = out[:size]
    return out if nul else out.replace(b"\0", b"\1")


# --- OBJ --------------------------------------------------------------------------------------
OBJ = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
OBJ_UV = OBJ + "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"


def obj_cases():
    good = OBJ + "f 1 2 3\nf 1 3 4\n"
    return [
        ("obj_empty.obj", b"", "empty"),
        ("obj_comments_only.obj", b"# nothing here\n\n   \n", "no vertex"),
        ("obj_truncated_vertex.obj", good[:22].encode(), "line 3.*'v' needs"),
        ("obj_truncated_face.obj", good[:-3].encode(), "line 6.*at least 3 corners"),
        ("obj_truncated_number.obj", b"v 0 0 0\nv 1 0 0\nv 1 1 1e", "line 3.*malformed number"),
        ("obj_index_past_end.obj", (OBJ + "f 1 2 99\n").encode(), "line 5.*v index 99.*out of range"),
        ("obj_index_zero.obj", (OBJ + "f 0 1 2\n").encode(), "line 5.*v index 0.*out of range"),
        ("obj_index_negative.obj", (OBJ + "f -9 1 2\n").encode(), "line 5.*v index -9"),
        ("obj_index_huge.obj", (OBJ + "f 1 2 " + "9" * 30 + "\n").encode(),
         "line 5.*(out of range|too large)"),
        ("obj_index_huge_negative.obj", (OBJ + "f 1 2 -" + "9" * 30 + "\n").encode(),
         "line 5.*(out of range|too large)"),
        ("obj_index_fraction.obj", (OBJ + "f 1 2.5 3\n").encode(), "line 5.*malformed face corner"),
        ("obj_index_bare_sign.obj", (OBJ + "f 1 - 2 3\n").encode(), "line 5.*malformed face corner"),
        ("obj_index_sign_only_vt.obj", (OBJ_UV + "f 1/- 2/- 3/-\n").encode(),
         "line 9.*malformed face corner"),
        ("obj_index_trailing_sign.obj", (OBJ + "f 1 2 3-\n").encode(), "line 5.*malformed face corner"),
        ("obj_vt_out_of_range.obj", (OBJ_UV + "f 1/1 2/2 3/7\n").encode(), "line 9.*vt index 7"),
        ("obj_vn_out_of_range.obj", (OBJ_UV + "f 1//1 2//1 3//2\n").encode(), "line 9.*vn index 2"),
        ("obj_vn_without_normals.obj", (OBJ + "f 1//1 2//1 3//1\n").encode(), "line 5.*vn index 1"),
        ("obj_corner_four_parts.obj", (OBJ + "f 1/1/1/1 2 3\n").encode(), "line 5.*malformed face"),
        ("obj_corner_empty_vt.obj", (OBJ + "f 1/ 2/ 3/\n").encode(), "line 5.*malformed face"),
        ("obj_nan_vertex.obj", b"v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 0 is not finite"),
        ("obj_inf_vertex.obj", b"v 0 0 0\nv -inf 0 0\nv 0 1 0\nf 1 2 3\n", "vertex 1 is not finite"),
        ("obj_float32_overflow.obj", b"v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n",
         "vertex 1 is not finite.*float32"),
        ("obj_nan_uv.obj", (OBJ + "vt nan 0\nf 1/1 2/1 3/1\n").encode(), "texture coordinate.*not finite"),
        ("obj_inf_normal.obj", (OBJ + "vn 0 0 inf\nf 1//1 2//1 3//1\n").encode(), "normal.*not finite"),
        ("obj_nan_color.obj", b"v 0 0 0 1 nan 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\nf 1 2 3\n",
         "colour.*not finite"),
        ("obj_word_in_vertex.obj", b"v 0 zero 0\n", "line 1.*malformed number"),
        ("obj_vertex_five_numbers.obj", b"v 0 0 0 0 0\n", "line 1.*'v' needs"),
        ("obj_vt_four_numbers.obj", (OBJ + "vt 0 0 0 0\n").encode(), "line 5.*'vt' needs"),
        ("obj_vn_two_numbers.obj", (OBJ + "vn 0 1\n").encode(), "line 5.*'vn' needs"),
        ("obj_utf16le_bom.obj", "\ufeff".encode("utf-16-le") + good.encode("utf-16-le"), "UTF-16"),
        ("obj_utf16be.obj", good.encode("utf-16-be"), "UTF-16"),
        ("obj_latin1_in_number.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 1\xb0\nf 1 2 3\n",
         "line 3.*malformed number"),
        ("obj_garbage.obj", garbage(1, 3000), "not an OBJ"),
        ("obj_garbage_no_nul.obj", garbage(2, 3000, nul=False), "no vertex|line"),
        ("obj_binary_ply_renamed.obj", ply_binary("<", SQUARE, TRIS), "not an OBJ"),
    ]


# --- PLY --------------------------------------------------------------------------------------
def ply_head(fmt, n_v=4, n_f=2, vprops=("float x", "float y", "float z"),
             fprops=("list uchar int vertex_indices",), extra=""):
    head = f"ply\nformat {fmt} 1.0\ncomment corpus\n{extra}element vertex {n_v}\n"
    head += "".join(f"property {p}\n" for p in vprops)
    if n_f is not None:
        head += f"element face {n_f}\n" + "".join(f"property {p}\n" for p in fprops)
    return (head + "end_header\n").encode()


def ply_binary(e, verts, faces, count="B", index="i", fmt=None, **head):
    fmt = fmt or {"<": "binary_little_endian", ">": "binary_big_endian"}[e]
    body = b"".join(struct.pack(e + "3f", *p) for p in verts)
    body += b"".join(struct.pack(e + count + index * len(f), len(f), *f) for f in faces)
    return ply_head(fmt, len(verts), len(faces), **head) + body


def ply_ascii_body(verts, faces):
    text = "".join(" ".join(map(str, p)) + "\n" for p in verts)
    text += "".join(f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in faces)
    return text.encode()


def ply_ascii_cases():
    good = ply_head("ascii") + ply_ascii_body(SQUARE, TRIS)
    head = ply_head("ascii")
    verts = ply_ascii_body(SQUARE, [])
    return [
        ("ply_empty.ply", b"", "empty"),
        ("ply_magic_only.ply", b"ply\n", "no 'end_header'"),
        ("ply_no_format.ply", good.replace(b"format ascii 1.0\n", b""), "no 'format'"),
        ("ply_ascii_truncated.ply", good[:-4], "truncated|remain"),
        ("ply_ascii_truncated_header.ply", good[:40], "no 'end_header'"),
        ("ply_ascii_huge_vertex_count.ply", good.replace(b"vertex 4", b"vertex %d" % HUGE),
         "claims 1000000000000"),
        ("ply_ascii_huge_face_count.ply", good.replace(b"face 2", b"face %d" % HUGE),
         "claims 1000000000000"),
        ("ply_ascii_count_float.ply", good.replace(b"vertex 4", b"vertex 4.0"),
         "header line 4.*element <name> <count>"),
        ("ply_ascii_count_negative.ply", good.replace(b"vertex 4", b"vertex -4"),
         "header line 4.*element <name> <count>"),
        ("ply_ascii_word_in_body.ply", good.replace(b"1 1 0", b"1 one 0"), "not a number"),
        ("ply_ascii_list_count_fraction.ply", head + verts + b"3 0 1 2\n2.5 0 2 3\n",
         "face.*(list count|non-integer)"),
        ("ply_ascii_list_count_negative.ply", head + verts + b"3 0 1 2\n-3 0 2 3\n",
         "face.*negative"),
        ("ply_ascii_list_count_huge.ply", head + verts + b"3 0 1 2\n1e30 0 2 3\n",
         "face.*(list count|truncated)"),
        ("ply_ascii_index_past_end.ply", head + verts + b"3 0 1 2\n3 0 2 4\n", "face 1.*outside 0..3"),
        ("ply_ascii_index_negative.ply", head + verts + b"3 0 1 2\n3 0 -2 3\n", "face 1.*outside"),
        ("ply_ascii_index_fraction.ply", head + verts + b"3 0 1 2\n3 0 2.5 3\n", "face 1 has a vertex index that is not an integer"),
        ("ply_ascii_index_nan.ply", head + verts + b"3 0 1 2\n3 0 nan 3\n", "face 1 has a vertex index that is not an integer"),
        ("ply_ascii_index_inf.ply", head + verts + b"3 0 1 2\n3 0 inf 3\n", "face 1.*outside"),
        ("ply_ascii_nan_vertex.ply", good.replace(b"1 1 0", b"1 nan 0"), "vertex 2 is not finite"),
        ("ply_ascii_inf_vertex.ply", good.replace(b"1 1 0", b"1 -inf 0"), "vertex 2 is not finite"),
        ("ply_ascii_no_vertices_but_faces.ply", ply_head("ascii", 0, 1) + b"3 0 1 2\n",
         "face 0.*outside|no vertices"),
        ("ply_ascii_property_first.ply", good.replace(b"comment corpus\n",
                                                      b"property float w\n"),
         "header line 3.*property before"),
        ("ply_ascii_bad_type.ply", good.replace(b"float z", b"flot z"), "header line 7.*bad property"),
        ("ply_ascii_float_list_count.ply", good.replace(b"list uchar int", b"list float int"),
         "header line 9.*bad list property types"),
        ("ply_ascii_unknown_keyword.ply", good.replace(b"comment corpus", b"colour red"),
         "header line 3.*unknown header keyword"),
        ("ply_ascii_missing_z.ply", good.replace(b"float z", b"float w"), "no scalar property 'z'"),
        ("ply_ascii_x_is_list.ply", ply_head("ascii", 1, 0, vprops=("list uchar float x",
                                                                    "float y", "float z"))
         + b"1 0 0 0\n", "no scalar property 'x'"),
        ("ply_ascii_no_vertex_element.ply", b"ply\nformat ascii 1.0\nelement face 0\n"
         b"property list uchar int vertex_indices\nend_header\n", "no 'vertex' element"),
        ("ply_ascii_face_without_list.ply", ply_head("ascii", 4, 1, fprops=("int a",))
         + verts + b"7\n", "no vertex_indices list"),
        ("ply_ascii_two_corner_face.ply", head + verts + b"3 0 1 2\n2 0 2\n",
         "face 1 has 2 vertices"),
        ("ply_ascii_blank_body.ply", ply_head("ascii", 0, 1) + b" \n", "truncated|claims|remain"),
        ("ply_ascii_latin1_in_body.ply", good.replace(b"1 1 0", b"1 1\xb0 0"), "not a number"),
        ("ply_ascii_utf16.ply", good.decode().encode("utf-16"), "UTF-16"),
        ("ply_ascii_binary_body.ply", ply_head("ascii") + garbage(3, 200), "not a number|UTF"),
        ("ply_garbage.ply", b"ply\n" + garbage(4, 2000), "end_header|header line"),
    ]


def ply_binary_cases(e):
    tag = {"<": "le", ">": "be"}[e]
    fmt = {"<": "binary_little_endian", ">": "binary_big_endian"}[e]
    good = ply_binary(e, SQUARE, TRIS)
    body_at = good.index(b"end_header\n") + len(b"end_header\n")
    verts = good[body_at:body_at + 48]
    head = ply_head(fmt)
    var_head = ply_head(fmt, 4, 2, fprops=("list uchar int vertex_indices", "uchar flags"))
    other = ">" if e == "<" else "<"

    def faces(*items, count="B", index="i"):
        return b"".join(struct.pack(e + count + index * len(f), len(f), *f) for f in items)

    def name(n):
        return f"ply_{tag}_{n}.ply"

    return [
        (name("truncated_vertices"), good[:body_at + 30], "truncated|remain"),
        (name("truncated_faces"), good[:-5], "truncated|remain"),
        (name("truncated_header"), good[:body_at - 6], "no 'end_header'"),
        (name("huge_vertex_count"), good.replace(b"vertex 4", b"vertex %d" % HUGE),
         "claims 1000000000000"),
        (name("huge_face_count"), good.replace(b"face 2", b"face %d" % HUGE),
         "claims 1000000000000"),
        (name("huge_list_count"), head + verts + faces((0, 1, 2)) + struct.pack("B", 255)
         + struct.pack(e + "3i", 0, 2, 3), "truncated"),
        (name("huge_uint_list_count"),
         ply_head(fmt, fprops=("list uint int vertex_indices",)) + verts
         + struct.pack(e + "I3i", 0xFFFFFFFF, 0, 1, 2) + struct.pack(e + "I3i", 3, 0, 2, 3),
         "truncated"),
        (name("huge_list_count_first"),
         ply_head(fmt, fprops=("list int double vertex_indices",)) + verts
         + struct.pack(e + "i", 0x7FFFFFFF) + b"\0" * 40, "truncated"),
        (name("negative_list_count"), ply_head(fmt, fprops=("list int int vertex_indices",))
         + verts + faces((0, 1, 2), count="i") + struct.pack(e + "i3i", -3, 0, 2, 3), "negative"),
        (name("negative_char_count"), ply_head(fmt, fprops=("list char int vertex_indices",))
         + verts + faces((0, 1, 2), count="b") + struct.pack(e + "b3i", -128, 0, 2, 3),
         "negative"),
        (name("index_past_end"), head + verts + faces((0, 1, 2), (0, 2, 4)),
         "face 1 indexes.*outside 0..3"),
        (name("index_negative"), head + verts + faces((0, 1, 2), (0, -1, 3)),
         "face 1 indexes.*outside"),
        (name("index_uint_wraps"), ply_head(fmt, fprops=("list uchar uint vertex_indices",))
         + verts + faces((0, 1, 2), (0, 2, 0xFFFFFFFF), index="I"), "face 1.*outside"),
        (name("index_variable_past_end"), var_head + verts
         + faces((0, 1, 2))[:13] + b"\x00" + faces((0, 2, 3, 9)) + b"\x00",
         "face 1.*outside 0..3"),
        (name("index_float_nan"), ply_head(fmt, fprops=("list uchar float vertex_indices",))
         + verts + faces((0, 1, 2), (0, float("nan"), 3), index="f"), "face 1 has a vertex index that is not an integer"),
        (name("index_float_fraction"), ply_head(fmt, fprops=("list uchar float vertex_indices",))
         + verts + faces((0, 1, 2), (0, 2.5, 3), index="f"), "face 1 has a vertex index that is not an integer"),
        (name("nan_vertex"), ply_binary(e, [(0, 0, 0), (1, float("nan"), 0), (0, 1, 0)],
                                        [(0, 1, 2)]), "vertex 1 is not finite"),
        (name("inf_vertex"), ply_binary(e, [(0, 0, 0), (1, 0, 0), (float("inf"), 1, 0)],
                                        [(0, 1, 2)]), "vertex 2 is not finite"),
        (name("double_overflow"), ply_head(fmt, 1, 0, vprops=("double x", "double y",
                                                              "double z"))
         + struct.pack(e + "3d", 0, 1e300, 0), "vertex 0 is not finite.*float32"),
        (name("empty_element_huge"), ply_head(fmt, extra=f"element nothing {HUGE}\n") + good[body_at:],
         "nothing.*(no properties|claims)"),
        (name("wrong_endianness"), ply_binary(other, SQUARE, TRIS, fmt=fmt),
         "outside|not finite|truncated"),
        (name("ascii_body"), ply_head(fmt) + ply_ascii_body(SQUARE, TRIS),
         "outside|not finite|truncated|remain"),
        (name("garbage_body"), ply_head(fmt) + garbage(5 + len(tag), 120),
         "outside|not finite|truncated|remain|negative"),
        (name("list_vertex_huge"), ply_head(fmt, 2, 0, vprops=("float x", "float y", "float z",
                                                              "list ushort float tags"))
         + struct.pack(e + "3fH", 0, 0, 0, 0xFFFF) + b"\0" * 16, "vertex.*truncated"),
    ]


# --- STL --------------------------------------------------------------------------------------
def stl_binary(tris, count=None, header=b"binary corpus"):
    out = header.ljust(80, b" ") + struct.pack("<I", len(tris) if count is None else count)
    for t in tris:
        out += struct.pack("<12fH", 0, 0, 1, *np.ravel(t), 0)
    return out


def stl_ascii(tris):
    return ("solid corpus\n" + "".join(
        "  facet normal 0 0 1\n    outer loop\n"
        + "".join(f"      vertex {x} {y} {z}\n" for x, y, z in t)
        + "    endloop\n  endfacet\n" for t in tris) + "endsolid corpus\n").encode()


STL_TRIS = [[SQUARE[a] for a in f] for f in TRIS]


def stl_cases():
    text = stl_ascii(STL_TRIS)
    binary = stl_binary(STL_TRIS)
    return [
        ("stl_empty.stl", b"", "empty"),
        ("stl_solid_only.stl", b"solid nothing\nendsolid nothing\n", "0 facets"),
        ("stl_ascii_truncated.stl", text[:150], "facets but .* vertex lines"),
        ("stl_ascii_two_numbers.stl", text.replace(b"vertex 1 1 0", b"vertex 1 1", 1),
         "line 6.*'vertex' line needs 3 numbers"),
        ("stl_ascii_word.stl", text.replace(b"vertex 1 1 0", b"vertex 1 one 0", 1),
         "line 6.*'vertex' line needs 3 numbers"),
        ("stl_ascii_four_vertices.stl", text.replace(b"endloop", b"vertex 5 5 5\n    endloop", 1),
         "2 facets but 7 vertex lines"),
        ("stl_ascii_nan.stl", text.replace(b"vertex 1 1 0", b"vertex 1 nan 0", 1),
         "vertex 2 is not finite"),
        ("stl_ascii_inf.stl", text.replace(b"vertex 1 0 0", b"vertex inf 0 0", 1),
         "vertex 1 is not finite"),
        ("stl_ascii_float32_overflow.stl", text.replace(b"vertex 1 0 0", b"vertex 1e39 0 0", 1),
         "vertex 1 is not finite.*float32"),
        ("stl_ascii_latin1_in_number.stl", text.replace(b"vertex 1 1 0", b"vertex 1 1\xb0 0", 1),
         "line 6.*'vertex' line needs 3 numbers"),
        ("stl_ascii_utf16.stl", text.decode().encode("utf-16"), "UTF-16"),
        ("stl_solid_then_garbage.stl", b"solid x\n" + garbage(6, 300), "NUL|binary"),
        ("stl_binary_header_only_huge.stl", stl_binary([], count=0xFFFFFFFF), "claims 4294967295"),
        ("stl_binary_truncated.stl", binary[:-7], "claims 2 triangles"),
        ("stl_binary_short.stl", binary[:60], "not an STL|60 bytes"),
        ("stl_binary_extra_bytes.stl", binary + b"\0" * 13, "claims 2 triangles"),
        ("stl_binary_count_zero_with_data.stl", stl_binary(STL_TRIS, count=0), "claims 0 triangles"),
        ("stl_binary_nan.stl", stl_binary([[(0, 0, 0), (1, float("nan"), 0), (0, 1, 0)]]),
         "vertex 1 is not finite"),
        ("stl_binary_inf.stl", stl_binary([[(0, 0, 0), (1, 0, 0), (0, float("-inf"), 0)]]),
         "vertex 2 is not finite"),
        ("stl_garbage.stl", garbage(7, 3000), "not an STL"),
    ]


# --- OFF --------------------------------------------------------------------------------------
OFF_V = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n"


def off_cases():
    good = "OFF\n4 2 0\n" + OFF_V + "3 0 1 2\n3 0 2 3\n"
    return [
        ("off_empty.off", b"", "empty"),
        ("off_keyword_only.off", b"OFF\n", "no vertex/face counts"),
        ("off_counts_word.off", b"OFF\nfour 2 0\n" + OFF_V.encode(), "counts"),
        ("off_counts_one_number.off", b"OFF\n4\n" + OFF_V.encode(), "counts"),
        ("off_counts_negative.off", good.replace("4 2 0", "-4 2 0").encode(), "claims|negative"),
        ("off_huge_vertex_count.off", good.replace("4 2 0", f"{HUGE} 2 0").encode(),
         "claims 1000000000000 vertices"),
        ("off_huge_face_count.off", good.replace("4 2 0", f"4 {HUGE} 0").encode(),
         "1000000000000 faces"),
        ("off_truncated.off", good[:-8].encode(), "truncated"),
        ("off_truncated_mid_line.off", good[:-3].encode(), "line 8.*face"),
        ("off_vertex_two_numbers.off", good.replace("1 1 0", "1 1").encode(), "line 5.*vertex"),
        ("off_vertex_word.off", good.replace("1 1 0", "1 one 0").encode(), "line 5.*malformed vertex"),
        ("off_nan_vertex.off", good.replace("1 1 0", "1 nan 0").encode(), "vertex 2 is not finite"),
        ("off_inf_vertex.off", good.replace("1 0 0", "inf 0 0").encode(), "vertex 1 is not finite"),
        ("off_face_two_corners.off", good.replace("3 0 2 3", "2 0 2").encode(), "line 8.*n >= 3"),
        ("off_face_count_too_big.off", good.replace("3 0 2 3", "5 0 2 3").encode(), "line 8"),
        ("off_face_count_fraction.off", good.replace("3 0 2 3", "3.5 0 2 3").encode(), "line 8"),
        ("off_face_count_nan.off", good.replace("3 0 2 3", "nan 0 2 3").encode(), "line 8"),
        ("off_face_count_huge.off", good.replace("3 0 2 3", "1e30 0 2 3").encode(), "line 8"),
        ("off_index_past_end.off", good.replace("3 0 2 3", "3 0 2 4").encode(), "face 1.*outside"),
        ("off_index_negative.off", good.replace("3 0 2 3", "3 0 -2 3").encode(), "face 1.*outside"),
        ("off_index_fraction.off", good.replace("3 0 2 3", "3 0 2.5 3").encode(),
         "line 8.*integers"),
        ("off_index_nan.off", good.replace("3 0 2 3", "3 0 nan 3").encode(), "line 8.*integers"),
        ("off_index_huge.off", good.replace("3 0 2 3", "3 0 1e30 3").encode(), "face 1.*outside"),
        ("off_binary.off", b"OFF BINARY\n" + struct.pack(">3i", 4, 2, 0) + b"\0" * 48,
         "binary OFF"),
        ("off_wrong_keyword.off", good.replace("OFF", "OFX").encode(), "line 1.*OFF header"),
        ("off_four_d.off", good.replace("OFF", "4OFF").encode(), "line 1.*OFF header"),
        ("off_coff_nan_color.off", b"COFF\n3 1 0\n0 0 0 1 0 0 1\n1 0 0 nan 0 0 1\n0 1 0 0 0 1 1\n"
         b"3 0 1 2\n", "colour of vertex 1 is not finite"),
        ("off_utf16.off", good.encode("utf-16"), "UTF-16"),
        ("off_latin1_in_number.off", good.replace("1 1 0", "1 1\xb0 0").encode("latin-1"),
         "line 5.*malformed vertex"),
        ("off_garbage.off", garbage(8, 3000), "not an OFF"),
    ]


# --- scene TOML -------------------------------------------------------------------------------
SCENE = """[canvas]
width = 32
height = 24

[camera]
eye = [0, 0, 4]

[[light]]
type = "directional"
direction = [0, 0, -1]

[[mesh]]
shape = "sphere"
"""


def scene_cases():
    return [
        ("scene_empty.toml", b"", "missing required table \\[canvas\\]"),
        ("scene_truncated.toml", SCENE[:75].encode(), "not valid TOML"),
        ("scene_unclosed_string.toml", (SCENE + 'file = "m.obj\n').encode(), "not valid TOML.*line"),
        ("scene_duplicate_key.toml", SCENE.replace("height = 24", "height = 24\nheight = 25")
         .encode(), "not valid TOML"),
        ("scene_garbage.toml", garbage(9, 400), "not valid (UTF-8|TOML)"),
        ("scene_utf16.toml", SCENE.encode("utf-16"), "not valid UTF-8"),
        ("scene_latin1.toml", (SCENE + 'wireframe = "#ff0000" # caf\xe9\n').encode("latin-1"),
         "not valid UTF-8"),
        ("scene_width_huge.toml", SCENE.replace("width = 32", "width = 1000000000").encode(),
         "canvas.width.*65536"),
        ("scene_canvas_too_big.toml", SCENE.replace("width = 32", "width = 65536")
         .replace("height = 24", "height = 65536").encode(), "canvas.*memory budget"),
        ("scene_width_zero.toml", SCENE.replace("width = 32", "width = 0").encode(),
         "canvas.width.*>= 1"),
        ("scene_width_float.toml", SCENE.replace("width = 32", "width = 32.5").encode(),
         "canvas.width.*integer"),
        ("scene_width_string.toml", SCENE.replace("width = 32", 'width = "32"').encode(),
         "canvas.width.*integer"),
        ("scene_nan_translate.toml", (SCENE + "translate = [nan, 0, 0]\n").encode(),
         "mesh\\[0\\].translate\\[0\\].*finite"),
        ("scene_inf_fov.toml", SCENE.replace("eye = [0, 0, 4]", "eye = [0, 0, 4]\nfov = inf")
         .encode(), "camera.fov.*finite"),
        ("scene_missing_mesh_file.toml", SCENE.replace('shape = "sphere"', 'file = "absent.obj"')
         .encode(), "mesh\\[0\\].file.*not found"),
        ("scene_malformed_mesh_file.toml", SCENE.replace('shape = "sphere"',
                                                         'file = "obj_index_zero.obj"').encode(),
         "mesh\\[0\\].*obj_index_zero.obj.*out of range"),
        ("scene_huge_shape.toml", (SCENE + "params = { segments = 1000000000, rings = 1000000000 }\n")
         .encode(), "mesh\\[0\\].*sphere.*memory budget"),
        ("scene_shape_bad_param.toml", (SCENE + "params = { segments = 2 }\n").encode(),
         "mesh\\[0\\].*segments"),
        ("scene_shape_unknown_param.toml", (SCENE + "params = { spikes = 3 }\n").encode(),
         "mesh\\[0\\].*spikes"),
        ("scene_unknown_key.toml", SCENE.replace("[camera]", "[camera]\nzoom = 2").encode(),
         "camera: unknown key 'zoom'"),
        ("scene_light_wrong_type.toml", SCENE.replace('"directional"', '"laser"').encode(),
         "light\\[0\\].type"),
        ("scene_light_zero_direction.toml", SCENE.replace("direction = [0, 0, -1]",
                                                          "direction = [0, 0, 0]").encode(),
         "light\\[0\\].*direction"),
        ("scene_layer_huge_coordinates.toml", (SCENE + "[[layer]]\ntype = \"lines\"\n"
                                               "segments = [[0, 0, 9000000000000000000, 5]]\n"
                                               "color = [1, 1, 1]\n").encode(),
         "layer\\[0\\].*segments.*2\\*\\*30"),
        ("scene_layer_huge_polygon.toml", (SCENE + "[[layer]]\ntype = \"polygon\"\n"
                                           "points = [[0, 0], [1e300, 0], [0, 1e300]]\n"
                                           "color = [1, 1, 1]\n").encode(),
         "layer\\[0\\].*points.*within"),
        ("scene_mesh_is_string.toml", b"mesh = \"x\"\n[canvas]\nwidth = 8\nheight = 8\n",
         "mesh: expected an array"),
    ]


# --- quirks: odd but valid, must load -------------------------------------------------------
def quirk_cases():
    obj = OBJ + "f 1 2 3\nf 1 3 4\n"
    off = "OFF\n4 2 0\n" + OFF_V + "3 0 1 2\n3 0 2 3\n"
    ply = ply_head("ascii") + ply_ascii_body(SQUARE, TRIS)
    stl = stl_ascii(STL_TRIS)
    bom = b"\xef\xbb\xbf"
    shape = (4, 2)
    return [
        ("obj_bom.obj", bom + obj.encode(), shape),
        ("obj_crlf.obj", obj.replace("\n", "\r\n").encode(), shape),
        ("obj_cr_only.obj", obj.replace("\n", "\r").encode(), shape),
        ("obj_latin1_comment.obj", b"# caf\xe9 na\xefve\n" + obj.encode(), shape),
        ("obj_latin1_material.obj", b"usemtl caf\xe9\n" + obj.encode(), shape),
        ("obj_no_final_newline.obj", obj.rstrip("\n").encode(), shape),
        ("off_bom.off", bom + off.encode(), shape),
        ("off_cr_only.off", off.replace("\n", "\r").encode(), shape),
        ("off_counts_on_keyword_line.off", off.replace("OFF\n", "OFF ").encode(), shape),
        ("ply_bom.ply", bom + ply, shape),
        ("ply_crlf.ply", ply.replace(b"\n", b"\r\n"), shape),
        ("ply_latin1_comment.ply", ply.replace(b"comment corpus", b"comment caf\xe9"), shape),
        ("stl_bom.stl", bom + stl, shape),
        ("stl_crlf.stl", stl.replace(b"\n", b"\r\n"), shape),
        ("stl_binary_starts_with_solid.stl", stl_binary(STL_TRIS, header=b"solid binary"), shape),
        ("scene_bom.toml", bom + SCENE.encode(), None),
        ("scene_crlf.toml", SCENE.replace("\n", "\r\n").encode(), None),
    ]


def malformed_cases():
    return (obj_cases() + ply_ascii_cases() + ply_binary_cases("<") + ply_binary_cases(">")
            + stl_cases() + off_cases() + scene_cases())


def write_all():
    """Write both folders from scratch; returns the number of files written."""
    n = 0
    for folder, cases in ((MALFORMED, malformed_cases()), (QUIRKS, quirk_cases())):
        os.makedirs(folder, exist_ok=True)
        for old in os.listdir(folder):
            os.remove(os.path.join(folder, old))
        for name, data, _ in cases:
            with open(os.path.join(folder, name), "wb") as f:
                f.write(data)
            n += 1
    return n


if __name__ == "__main__":
    print(f"wrote {write_all()} files under {HERE}")
