"""Mesh file I/O (rasterjit.io.meshes and the OBJ / PLY / STL / OFF modules).

The shared real-world meshes load with the counts of ../shared/meshes/MANIFEST.md (for OBJ
the manifest's V counts `v` lines, i.e. distinct positions: info["position_index"]; the mesh
may have more vertices where one position carries several uvs/normals); hand-written files in
every variant; writer round trips; malformed files give MeshFormatError quickly; trimesh agrees.
"""
import os
import re
import struct

import numpy as np
import pytest

from rasterjit.io import MeshFormatError, load_mesh, save_mesh
from rasterjit.mesh import Mesh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(ROOT, "..", "shared", "meshes")


def manifest():
    path = os.path.join(SHARED, "MANIFEST.md")
    if not os.path.exists(path):
        return []
    rows = re.findall(r"^\| `([^`]+)` \| (\d+) \| (\d+) \|", open(path).read(), re.M)
    return [(name, int(v), int(t)) for name, v, t in rows]


CASES = manifest()


def write(tmp_path, name, content):
    path = tmp_path / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    return str(path)


# --- shared meshes ---------------------------------------------------------------------------
@pytest.mark.parametrize("name,n_v,n_t", CASES or [pytest.param("", 0, 0, marks=pytest.mark.skip(
    reason="../shared/meshes absent"))])
def test_shared_mesh_counts(name, n_v, n_t):
    mesh, info = load_mesh(os.path.join(SHARED, name), return_materials=True)
    assert mesh.n_faces == n_t
    assert np.unique(info["position_index"]).size == n_v
    if not name.endswith(".obj"):
        assert mesh.n_vertices == n_v
    assert mesh.vertices.dtype == np.float32 and mesh.faces.dtype == np.int32
    assert info["face_material"].shape == (n_t,)


@pytest.mark.parametrize("name", ["blender_suzanne.obj", "keenan_spot.obj", "newell_teapot.obj",
                                  "cgal_elephant.off", "stanford_bunny_npm.ply",
                                  "stanford_dragon_res4.ply"])
def test_matches_trimesh(name):
    trimesh = pytest.importorskip("trimesh")
    path = os.path.join(SHARED, name)
    if not os.path.exists(path):
        pytest.skip("../shared/meshes absent")
    ours = load_mesh(path)
    theirs = trimesh.load(path, process=False, force="mesh")
    np.testing.assert_array_equal(np.unique(ours.vertices, axis=0),
                                  np.unique(theirs.vertices.astype(np.float32), axis=0))
    if name == "blender_suzanne.obj":   # quads: trimesh splits along the other diagonal
        area = [np.linalg.norm(np.cross(
            m.vertices[m.faces[:, 1]] - m.vertices[m.faces[:, 0]],
            m.vertices[m.faces[:, 2]] - m.vertices[m.faces[:, 0]]), axis=1).sum()
            for m in (ours, theirs)]
        np.testing.assert_allclose(area[0], area[1], rtol=1e-3)
        return
    # same triangles corner by corner (vertex order may differ after uv/normal splitting)
    np.testing.assert_array_equal(ours.vertices[ours.faces],
                                  theirs.vertices[theirs.faces].astype(np.float32))
    if not name.endswith(".obj"):
        np.testing.assert_array_equal(ours.faces, theirs.faces)
    if name == "keenan_spot.obj":
        np.testing.assert_allclose(ours.uvs[ours.faces], theirs.visual.uv[theirs.faces],
                                   atol=1e-6)


# --- round trips -----------------------------------------------------------------------------
def sample_mesh(normals=False, uvs=False, colors=None, seed=0):
    rng = np.random.default_rng(seed)
    v = rng.standard_normal((40, 3)).astype(np.float32)
    f = rng.integers(0, 40, (60, 3))
    kw = {}
    if normals:
        kw["normals"] = rng.standard_normal((40, 3))
    if uvs:
        kw["uvs"] = rng.random((40, 2))
    if colors == "bytes":
        kw["colors"] = rng.integers(0, 256, (40, 4)) / 255.0
    elif colors == "float":
        kw["colors"] = rng.random((40, 3))
    return Mesh(v, f, **kw)


@pytest.mark.parametrize("ext,ascii", [("ply", False), ("ply", True), ("obj", False)])
@pytest.mark.parametrize("attrs", [{}, {"normals": True}, {"uvs": True},
                                   {"normals": True, "uvs": True, "colors": "bytes"},
                                   {"colors": "float"}])
def test_round_trip(tmp_path, ext, ascii, attrs):
    mesh = sample_mesh(**attrs)
    path = str(tmp_path / f"m.{ext}")
    save_mesh(path, mesh, ascii=ascii)
    back = load_mesh(path)
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(back.faces, mesh.faces)
    for name in ("normals", "uvs", "colors"):
        a, b = getattr(mesh, name), getattr(back, name)
        assert (a is None) == (b is None), name
        if a is not None:
            np.testing.assert_array_equal(b, a)


def test_round_trip_empty(tmp_path):
    mesh = Mesh(np.zeros((0, 3)), np.zeros((0, 3), int))
    for ext in ("ply", "obj"):
        path = str(tmp_path / f"e.{ext}")
        save_mesh(path, mesh)
        if ext == "obj":        # an OBJ without 'v' lines is refused on reading
            with pytest.raises(MeshFormatError, match="no vertex"):
                load_mesh(path)
        else:
            assert load_mesh(path).n_vertices == 0


# --- OBJ ------------------------------------------------------------------------------------
SQUARE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


def test_obj_quad_negative_indices_and_comments(tmp_path):
    path = write(tmp_path, "q.obj", "# square\n" + SQUARE + "  f -4 -3 -2 -1  # quad\r\n"
                 "v 2 0 0\nf 2 5 3\n")
    mesh = load_mesh(path)
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [1, 4, 2]])
    assert mesh.n_vertices == 5 and mesh.normals is None and mesh.uvs is None


def test_obj_mixed_polygon_sizes_fan(tmp_path):
    verts = "".join(f"v {i} {i * i} 0\n" for i in range(9))
    path = write(tmp_path, "m.obj", verts + "f 1 2 3 4 5\nf 6 7 8\nf 9 1 2 3\n")
    np.testing.assert_array_equal(load_mesh(path).faces,
                                  [[0, 1, 2], [0, 2, 3], [0, 3, 4], [5, 6, 7],
                                   [8, 0, 1], [8, 1, 2]])


def test_obj_split_by_uv_and_index_forms(tmp_path):
    # corner 1 of face 2 uses position 1 with another uv: it becomes its own vertex
    text = (SQUARE + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\nvn 0 0 1\n"
            "f 1/1/1 2/2/1 3/3/1\nf 1/4/1 3/3/1 4/4/1\n")
    mesh, info = load_mesh(write(tmp_path, "s.obj", text), return_materials=True)
    assert mesh.n_vertices == 5
    np.testing.assert_array_equal(info["position_index"], [0, 0, 1, 2, 3])
    corners_uv = mesh.uvs[mesh.faces]
    np.testing.assert_array_equal(corners_uv, [[[0, 0], [1, 0], [1, 1]],
                                               [[.5, .5], [1, 1], [.5, .5]]])
    np.testing.assert_array_equal(mesh.vertices[mesh.faces][1], [[0, 0, 0], [1, 1, 0], [0, 1, 0]])
    assert (mesh.normals == [0, 0, 1]).all()
    # v//vn and v/vt forms, and faces mixing forms
    mixed = write(tmp_path, "f.obj", SQUARE + "vt 0 0\nvn 0 0 1\nf 1//1 2//1 3//1\n"
                  "f 1/1 3/1 4/1\nf 1 2 4\n")
    m = load_mesh(mixed)
    assert m.n_faces == 3 and m.uvs is not None and m.normals is not None
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1, atol=1e-6)


def test_obj_vertex_colors_and_materials(tmp_path):
    text = ("mtllib a.mtl b.mtl\nv 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\n"
            "g part\nf 1 2 3\nusemtl red\nf 1 3 4\nusemtl blue\no obj\nf 1 2 4\n"
            "usemtl red\nf 2 3 4\n")
    mesh, info = load_mesh(write(tmp_path, "c.obj", text), return_materials=True)
    np.testing.assert_array_equal(mesh.colors, [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]])
    assert info["mtllib"] == ["a.mtl", "b.mtl"] and info["materials"] == ["red", "blue"]
    np.testing.assert_array_equal(info["face_material"], [-1, 0, 1, 0])
    assert isinstance(load_mesh(write(tmp_path, "d.obj", text)), Mesh)


def test_obj_vertex_colours_8_bit_only_when_every_value_is_a_byte(tmp_path):
    # one value above 1 used to divide every colour of the file by 255
    tri = "f 1 2 3\n"
    bytes_ = load_mesh(write(tmp_path, "b.obj", "v 0 0 0 255 0 0\nv 1 0 0 1 0 0\n"
                             "v 0 1 0 0 128 0\n" + tri))
    np.testing.assert_allclose(bytes_.colors, [[1, 0, 0], [1 / 255, 0, 0], [0, 128 / 255, 0]])
    unit = load_mesh(write(tmp_path, "u.obj", "v 0 0 0 1 0 0\nv 1 0 0 0.5 0 0\nv 0 1 0 0 0 1\n"
                           + tri))
    np.testing.assert_allclose(unit.colors, [[1, 0, 0], [0.5, 0, 0], [0, 0, 1]])
    for name, text, line, value in [
            ("f.obj", "v 0 0 0 0.5 0 0\nv 1 0 0 1.5 0 0\nv 0 1 0 1 0 0\n", 2, "1.5"),
            ("n.obj", "v 0 0 0 -1 0 0\nv 1 0 0 1 0 0\nv 0 1 0 1 0 0\n", 1, "-1"),
            ("h.obj", "# big\nv 0 0 0 1 0 0\nv 1 0 0 256 0 0\nv 0 1 0 1 0 0\n", 3, "256")]:
        with pytest.raises(MeshFormatError, match=rf"{name}, line {line}: vertex colour "
                                                  rf"{value} is outside 0\.\.1") as info:
            load_mesh(write(tmp_path, name, text + tri))
        assert info.value.line == line


@pytest.mark.parametrize("text,match", [
    (SQUARE + "f 1 2 9\n", "line 5.*out of range"),
    (SQUARE + "f 1 2 0\n", "out of range"),
    (SQUARE + "f -5 1 2\n", "out of range"),
    (SQUARE + "f 1 2\n", "line 5.*at least 3"),
    (SQUARE + "f 1 2 x\n", "line 5"),
    (SQUARE + "f 1/ 2/ 3/\n", "line 5"),
    (SQUARE + "f 1/1/1/1 2 3\n", "line 5"),
    ("v 0 0\n", "line 1"),
    ("v 0 0 zz\n", "line 1"),
    ("v 0 0 nan\nf 1 1 1\n", "not finite"),
    ("v 0 0 1e39\nf 1 1 1\n", "not finite"),
    ("hello world\n", "no vertex"),
    (SQUARE + "vt 0 0\nf 1/2 2/1 3/1\n", "vt index 2"),
    # corners of one face mixing forms: the bare corners used to get uv (0, 0) silently
    (SQUARE + "vt 0 0\nvt 1 0\nf 1/1 2 3/2\n", r"line 7: face corners mix forms "
                                                r"\(corner 1 is v/vt, corner 2 is v;"),
    (SQUARE + "vn 0 0 1\nf 1//1 2 3//1\n", r"line 6: face corners mix forms "
                                           r"\(corner 1 is v//vn, corner 2 is v;"),
    (SQUARE + "vt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1\n", r"line 7: .*corner 3 is v/vt;"),
    (SQUARE + "vt 0 0\nvn 0 0 1\nf 1 2 3\nf 1/1/1 2//1 3//1\n", r"line 8: .*corner 2 is v//vn;"),
])
def test_obj_malformed(tmp_path, text, match):
    with pytest.raises(MeshFormatError, match=match):
        load_mesh(write(tmp_path, "bad.obj", text))


# --- PLY ------------------------------------------------------------------------------------
def ply_header(fmt, n_v, n_f, vprops, fprops, extra=""):
    head = f"ply\nformat {fmt} 1.0\ncomment hi\n{extra}element vertex {n_v}\n"
    head += "".join(f"property {p}\n" for p in vprops)
    head += f"element face {n_f}\n" + "".join(f"property {p}\n" for p in fprops)
    return (head + "end_header\n").encode()


PTS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
RGB = np.array([[255, 0, 0], [0, 255, 0], [0, 0, 255], [10, 20, 30]], np.uint8)


@pytest.mark.parametrize("endian", ["<", ">"])
def test_ply_binary_lists_extra_elements(tmp_path, endian):
    fmt = {"<": "binary_little_endian", ">": "binary_big_endian"}[endian]
    extra = "element camera 2\nproperty double k\nproperty list uchar float tags\n"
    head = ply_header(fmt, 4, 2, ["float x", "float y", "float z", "uchar red", "uchar green",
                                  "uchar blue", "short junk", "float u", "float v"],
                      ["list int uint vertex_indices", "list uchar short extra",
                       "uchar flags"], extra)
    cam = struct.pack(endian + "dB2f", 1.5, 2, 7, 8) + struct.pack(endian + "dB", 2.5, 0)
    vert = b"".join(struct.pack(endian + "3f3Bh2f", *PTS[i], *RGB[i], -7, i / 4, 1 - i / 4)
                    for i in range(4))
    face = struct.pack(endian + "i4IB2hB", 4, 0, 1, 2, 3, 2, 9, 9, 1) + \
        struct.pack(endian + "i3IBB", 3, 3, 1, 2, 0, 5)
    mesh = load_mesh(write(tmp_path, "b.ply", head + cam + vert + face))
    np.testing.assert_array_equal(mesh.vertices, PTS)
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [3, 1, 2]])
    np.testing.assert_allclose(mesh.colors, RGB / 255.0, rtol=1e-6)
    np.testing.assert_allclose(mesh.uvs[:, 0], np.arange(4) / 4)


def test_ply_binary_uniform_quads_and_normals(tmp_path):
    head = ply_header("binary_little_endian", 4, 1, ["double x", "double y", "double z",
                                                     "float nx", "float ny", "float nz"],
                      ["list uchar int vertex_index"])
    vert = b"".join(struct.pack("<3d3f", *PTS[i], 0, 0, 1) for i in range(4))
    mesh = load_mesh(write(tmp_path, "q.ply", head + vert + struct.pack("<B4i", 4, 0, 1, 2, 3)))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3]])
    assert (mesh.normals == [0, 0, 1]).all()


def test_ply_ascii_variants(tmp_path):
    head = ply_header("ascii", 4, 2, ["float x", "float y", "float z", "float red",
                                      "float green", "float blue", "float s", "float t"],
                      ["uchar kind", "list uchar int vertex_indices"],
                      "element note 1\nproperty list int int words\n")
    body = "3 1 2 3\n" + "".join(f"{x} {y} {z} 0.5 0.25 1 {i} 0\n"
                                 for i, (x, y, z) in enumerate(PTS))
    body += "7 4 0 1 2 3\n7 3 3 1 2\n"
    mesh = load_mesh(write(tmp_path, "a.ply", head + body.encode()))
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [3, 1, 2]])
    np.testing.assert_array_equal(mesh.colors[0], [0.5, 0.25, 1])
    np.testing.assert_array_equal(mesh.uvs[:, 0], [0, 1, 2, 3])


def good_ply():
    head = ply_header("binary_little_endian", 4, 2, ["float x", "float y", "float z"],
                      ["list uchar int vertex_indices"])
    return head + PTS.tobytes() + struct.pack("<B3iB3i", 3, 0, 1, 2, 3, 0, 2, 3)


@pytest.mark.parametrize("mutate,match", [
    (lambda d: d[:-5], "truncated"),
    (lambda d: d[:-30], "truncated|remain"),
    (lambda d: d.replace(b"vertex 4", b"vertex 4000000000000"), "claims"),
    (lambda d: d.replace(b"face 2", b"face 999999999999"), "claims|remain|truncated"),
    (lambda d: d.replace(b"face 2", b"face 3"), "truncated|remain"),
    (lambda d: d.replace(b"end_header", b"end_hexder"), "end_header"),
    (lambda d: d.replace(b"binary_little", b"binary_middle"), "format"),
    (lambda d: d.replace(b"property float z", b"property flot z"), "header line"),
    (lambda d: d[:-4] + struct.pack("<i", 7), "face 1 indexes"),
    (lambda d: d.replace(b"ply", b"plz", 1), "not a PLY"),
    (lambda d: d.replace(b"float z", b"float w"), "'z'"),
])
def test_ply_malformed(tmp_path, mutate, match):
    assert load_mesh(write(tmp_path, "ok.ply", good_ply())).n_faces == 2
    with pytest.raises(MeshFormatError, match=match):
        load_mesh(write(tmp_path, "bad.ply", mutate(good_ply())))


def test_ply_variable_lists_truncated_and_negative_count(tmp_path):
    head = ply_header("binary_little_endian", 4, 2, ["float x", "float y", "float z"],
                      ["list char int vertex_indices"])
    ok = head + PTS.tobytes() + struct.pack("<b4ib3i", 4, 0, 1, 2, 3, 3, 0, 1, 2)
    assert load_mesh(write(tmp_path, "v.ply", ok)).n_faces == 3
    with pytest.raises(MeshFormatError, match="truncated"):
        load_mesh(write(tmp_path, "t.ply", ok[:-3]))
    neg = head + PTS.tobytes() + struct.pack("<b4ib3i", 4, 0, 1, 2, 3, -3, 0, 1, 2)
    with pytest.raises(MeshFormatError, match="negative"):
        load_mesh(write(tmp_path, "n.ply", neg))
    two = head + PTS.tobytes() + struct.pack("<b4ib2i", 4, 0, 1, 2, 3, 2, 0, 1)
    with pytest.raises(MeshFormatError, match="face 1 has 2 vertices"):
        load_mesh(write(tmp_path, "2.ply", two))


def test_ply_ascii_malformed(tmp_path):
    head = ply_header("ascii", 3, 1, ["float x", "float y", "float z"],
                      ["list uchar int vertex_indices"])
    with pytest.raises(MeshFormatError, match="not a number"):
        load_mesh(write(tmp_path, "a.ply", head + b"0 0 0\n1 0 0\n0 x 0\n3 0 1 2\n"))
    with pytest.raises(MeshFormatError, match="truncated"):
        load_mesh(write(tmp_path, "b.ply", head + b"0 0 0\n1 0 0\n0 1 0\n3 0 1\n"))
    # a count its uchar type cannot hold is named as such, not taken for a truncated file
    with pytest.raises(MeshFormatError, match="larger than its count type holds"):
        load_mesh(write(tmp_path, "d.ply", head + b"0 0 0\n1 0 0\n0 1 0\n256 0 1 2\n"))
    with pytest.raises(MeshFormatError, match="negative, fractional"):
        load_mesh(write(tmp_path, "e.ply", head + b"0 0 0\n1 0 0\n0 1 0\n2.5 0 1 2\n"))
    with pytest.raises(MeshFormatError, match="claims"):
        load_mesh(write(tmp_path, "c.ply", head.replace(b"vertex 3", b"vertex 9") +
                        b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))


def test_ply_ascii_integer_values_outside_their_type(tmp_path):
    # uchar colours of 300 and -5 used to be clipped silently
    head = ply_header("ascii", 3, 1, ["float x", "float y", "float z", "uchar red",
                                      "uchar green", "uchar blue"],
                      ["list uchar int vertex_indices"])
    faces = b"3 0 1 2\n"
    ok = load_mesh(write(tmp_path, "ok.ply", head + b"0 0 0 255 0 0\n1 0 0 0 255 0\n"
                         b"0 1 0 0 0 255.0\n" + faces))
    np.testing.assert_array_equal(ok.colors, np.eye(3))
    for name, rows, line, match in [
            ("big.ply", b"0 0 0 300 0 0\n1 0 0 0 0 0\n0 1 0 0 0 0\n", 14,
             r"record 0: property 'red' \(uchar\) must be an integer 0\.\.255, got 300"),
            ("neg.ply", b"0 0 0 0 0 0\n1 0 0 0 -5 0\n0 1 0 0 0 0\n", 15,
             r"record 1: property 'green' \(uchar\) must be an integer 0\.\.255, got -5"),
            ("frac.ply", b"0 0 0 0 0 0\n1 0 0 0 0 0\n0 1 0 0 0 2.5\n", 16,
             r"record 2: property 'blue' \(uchar\) .* got 2\.5")]:
        with pytest.raises(MeshFormatError, match=rf"{name}, line {line}: element 'vertex' "
                                                  + match) as info:
            load_mesh(write(tmp_path, name, head + rows + faces))
        assert info.value.line == line
    # also in elements with lists, and in elements the reader then drops
    extra = head.replace(b"element face", b"element note 1\nproperty short k\n"
                         b"property list uchar int w\nelement face")
    with pytest.raises(MeshFormatError, match=r"line 20: element 'note' record 0: property 'k' "
                                              r"\(short\) must be an integer -32768\.\.32767"):
        load_mesh(write(tmp_path, "note.ply", extra + b"0 0 0 0 0 0\n1 0 0 0 0 0\n"
                        b"0 1 0 0 0 0\n40000 2 1 1\n" + faces))


@pytest.mark.parametrize("header,match", [
    (ply_header("ascii", 3, 1, ["float x", "float x", "float y", "float z"],
                ["list uchar int vertex_indices"]),
     r"header line 6: element 'vertex' declares property 'x' twice"),
    (ply_header("ascii", 3, 1, ["float x", "float y", "float z"],
                ["list uchar int vertex_indices", "list uchar int vertex_indices"]),
     r"header line 10: element 'face' declares property 'vertex_indices' twice"),
    (ply_header("ascii", 3, 1, ["float x", "float y", "float z"],
                ["list uchar int vertex_indices"], "element vertex 1\nproperty float x\n"),
     r"header line 6: element 'vertex' is declared twice"),
])
def test_ply_duplicate_declarations(tmp_path, header, match):
    with pytest.raises(MeshFormatError, match=match) as info:
        load_mesh(write(tmp_path, "dup.ply", header + b"0 0 0\n" * 4 + b"3 0 1 2\n"))
    assert info.value.line == int(re.search(r"line (\d+)", match).group(1))


# --- STL ------------------------------------------------------------------------------------
def stl_binary(tris, header=b"solid looks like ascii"):
    out = header.ljust(80, b" ") + struct.pack("<I", len(tris))
    for t in tris:
        out += struct.pack("<12fH", 0, 0, 1, *np.ravel(t), 0)
    return out


def test_stl_binary_and_ascii_merge_vertices(tmp_path):
    tris = [PTS[[0, 1, 2]], PTS[[0, 2, 3]]]
    binary = load_mesh(write(tmp_path, "b.stl", stl_binary(tris)))   # starts with "solid"
    np.testing.assert_array_equal(binary.vertices, PTS)
    np.testing.assert_array_equal(binary.faces, [[0, 1, 2], [0, 2, 3]])
    text = "solid sq\n" + "".join(
        "  facet normal 0 0 1\n    outer loop\n" + "".join(f"      vertex {x} {y} {z}\n"
                                                          for x, y, z in t)
        + "    endloop\n  endfacet\n" for t in tris) + "endsolid sq\n"
    ascii_mesh = load_mesh(write(tmp_path, "a.stl", text.upper()))
    np.testing.assert_array_equal(ascii_mesh.vertices, binary.vertices)
    np.testing.assert_array_equal(ascii_mesh.faces, binary.faces)
    neg_zero = load_mesh(write(tmp_path, "z.stl", stl_binary([np.array(
        [[-0.0, 0, 0], [1, 0, 0], [0, 1, 0]]), np.array([[0.0, 0, 0], [0, 1, 0], [1, 0, 0]])])))
    assert neg_zero.n_vertices == 3


@pytest.mark.parametrize("data,match", [
    (stl_binary([PTS[:3]] * 3)[:-7], "claims 3 triangles"),
    (b"\x00\xff" * 100, "not an STL"),
    (b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n"
     b"endfacet\n", "1 facets but 2 vertex"),
    (b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 q 0\n"
     b"endloop\nendfacet\n", "line 6"),
])
def test_stl_malformed(tmp_path, data, match):
    with pytest.raises(MeshFormatError, match=match):
        load_mesh(write(tmp_path, "bad.stl", data))


# --- OFF ------------------------------------------------------------------------------------
def test_off_and_coff(tmp_path):
    text = "OFF\n# comment\n4 2 0\n\n0 0 0\n1 0 0\n1 1 0 # corner\n0 1 0\n4 0 1 2 3\n3 3 1 2 " \
           "255 0 0\n"
    mesh = load_mesh(write(tmp_path, "a.off", text))
    np.testing.assert_array_equal(mesh.vertices, PTS)
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [3, 1, 2]])
    coff = "COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 0\n3 0 1 2\n"
    c = load_mesh(write(tmp_path, "c.off", coff))
    np.testing.assert_array_equal(c.colors, [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 0]])
    rgb = load_mesh(write(tmp_path, "d.off", "COFF\n3 1 0\n0 0 0 1 0 0\n1 0 0 0 1 0\n"
                          "0 1 0 0 0 .5\n3 0 1 2\n"))
    np.testing.assert_array_equal(rgb.colors[2], [0, 0, 0.5])


@pytest.mark.parametrize("text,match", [
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n", "truncated"),
    ("OFF\n3 9999999999999 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "claims"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", "outside"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n3 0 1 2\n", "line 5"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "line 6"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", "line 6"),
    ("OFX\n3 1 0\n", "header"),
    ("OFF\nthree 1 0\n", "counts"),
])
def test_off_malformed(tmp_path, text, match):
    with pytest.raises(MeshFormatError, match=match):
        load_mesh(write(tmp_path, "bad.off", text))


# --- dispatch and arguments ------------------------------------------------------------------
def test_dispatch_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.ply"):
        load_mesh(str(tmp_path / "nope.ply"))
    with pytest.raises(ValueError, match="extension"):
        load_mesh(write(tmp_path, "m.xyz", SQUARE))
    with pytest.raises(ValueError, match="format"):
        load_mesh(write(tmp_path, "m.obj", SQUARE), format="fbx")
    path = write(tmp_path, "m.txt", SQUARE + "f 1 2 3\n")
    assert load_mesh(path, format="OBJ").n_faces == 1
    with pytest.raises(ValueError, match="cannot write"):
        save_mesh(str(tmp_path / "m.stl"), load_mesh(path, format="obj"))
    with pytest.raises(TypeError, match="Mesh"):
        save_mesh(str(tmp_path / "m.ply"), "not a mesh")


@pytest.mark.parametrize("ext", ["obj", "ply", "stl", "off"])
def test_garbage_bytes(tmp_path, ext):
    rng = np.random.default_rng(1)
    data = rng.integers(0, 256, 5000, dtype=np.uint8).tobytes()
    with pytest.raises(MeshFormatError):
        load_mesh(write(tmp_path, f"g.{ext}", data))
