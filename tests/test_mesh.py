"""Mesh: validation of every argument, stored forms, bounds, face and vertex normals."""
import os

import numpy as np
import pytest

import rasterjit as rj
from rasterjit.mesh import Mesh

import reference as ref

TETRA_V = np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)], dtype=np.float64)
# counter-clockwise seen from outside
TETRA_F = np.array([(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)])


def shared_cube():
    """A unit cube with 8 shared corners and 12 outward triangles; every corner lies in
    one triangle of some faces and two of others, so area weights differ there."""
    verts = np.array([(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [f for a, b, c, d in quads for f in ((a, b, c), (a, c, d))]
    return verts, np.array(faces)


def random_mesh(rng, n_vertices=60, n_faces=150):
    verts = rng.normal(size=(n_vertices, 3))
    faces = rng.integers(0, n_vertices, size=(n_faces, 3))
    return verts, faces


# --- construction and stored form -------------------------------------------------------
def test_stored_dtypes_contiguous_and_copied():
    verts = np.asfortranarray(TETRA_V)
    faces = TETRA_F.astype(np.int64)
    colors = np.full((4, 4), 0.5)
    m = Mesh(verts, faces, normals=verts, uvs=verts[:, :2], colors=colors)
    for arr, dtype in ((m.vertices, np.float32), (m.faces, np.int32), (m.normals, np.float32),
                       (m.uvs, np.float32), (m.colors, np.float32)):
        assert arr.dtype == dtype and arr.flags.c_contiguous
    np.testing.assert_array_equal(m.vertices, TETRA_V)
    np.testing.assert_array_equal(m.faces, TETRA_F)
    verts[0, 0] = 99.0          # the mesh owns its arrays
    assert m.vertices[0, 0] == 0.0
    assert (m.n_vertices, m.n_faces) == (4, 4)
    assert m.colors.shape == (4, 4)


def test_float32_input_is_copied_too():
    verts = TETRA_V.astype(np.float32)
    m = Mesh(verts, TETRA_F)
    assert not np.shares_memory(m.vertices, verts)


def test_attributes_are_read_only_properties():
    m = Mesh(TETRA_V, TETRA_F)
    with pytest.raises(AttributeError):
        m.vertices = TETRA_V
    with pytest.raises(AttributeError):
        m.extra = 1


def test_arrays_are_read_only_and_callers_arrays_are_not_frozen():
    # an edit in place would bypass the index check: faces[0, 0] = 10**9 made draw segfault
    verts, faces, colors = TETRA_V.astype(np.float32), TETRA_F.copy(), np.full((4, 3), 0.5)
    m = Mesh(verts, faces, normals=verts, uvs=verts[:, :2], colors=colors)
    for name in ("vertices", "faces", "normals", "uvs", "colors"):
        arr = getattr(m, name)
        assert not arr.flags.writeable, name
        with pytest.raises(ValueError, match="read-only"):
            arr[0, 0] = 10 ** 9
    assert verts.flags.writeable and faces.flags.writeable and colors.flags.writeable
    faces[0, 0] = 3                             # the caller's arrays stay theirs
    assert m.faces[0, 0] == TETRA_F[0, 0]
    for derived in (m.with_uvs(verts[:, :2]), m.flipped(), m.normalized(), m.subdivide(),
                    m.submesh([0, 1]), Mesh.merge([m, m]), Mesh(m.vertices, m.faces).with_normals()):
        assert not derived.faces.flags.writeable and not derived.vertices.flags.writeable
    copy = m.vertices.copy()                    # the way to change one: copy, new Mesh
    copy[0] = 5
    assert Mesh(copy, m.faces).vertices[0, 0] == 5
    pipe = rj.Pipeline(8, 8)
    assert pipe.draw(Mesh(m.vertices, m.faces), shading="unlit") >= 0


def test_normals_are_stored_as_given_not_normalized():
    normals = np.tile((0.0, 0.0, 5.0), (4, 1))
    m = Mesh(TETRA_V, TETRA_F, normals=normals)
    np.testing.assert_array_equal(m.normals, normals)


def test_float_faces_with_integral_values_accepted():
    m = Mesh(TETRA_V, TETRA_F.astype(np.float64))
    assert m.faces.dtype == np.int32
    np.testing.assert_array_equal(m.faces, TETRA_F)


def test_unsigned_faces_accepted():
    m = Mesh(TETRA_V, TETRA_F.astype(np.uint16))
    np.testing.assert_array_equal(m.faces, TETRA_F)


@pytest.mark.parametrize("verts, faces", [
    (np.zeros((0, 3)), np.zeros((0, 3), int)),
    ([], []),
    (TETRA_V, np.zeros((0, 3), int)),
])
def test_empty_meshes(verts, faces):
    m = Mesh(verts, faces)
    assert m.n_faces == 0 and m.faces.shape == (0, 3) and m.vertices.shape[1] == 3
    assert m.face_normals().shape == (0, 3)
    vn = m.vertex_normals()
    assert vn.shape == (m.n_vertices, 3) and not vn.any()


def test_bounds():
    m = Mesh(TETRA_V * (2, -3, 4) + (1, 1, 1), TETRA_F)
    lo, hi = m.bounds()
    np.testing.assert_array_equal(lo, (1, -2, 1))
    np.testing.assert_array_equal(hi, (3, 1, 5))
    with pytest.raises(ValueError, match="empty mesh"):
        Mesh(np.zeros((0, 3)), np.zeros((0, 3), int)).bounds()


def test_repr():
    assert repr(Mesh(TETRA_V, TETRA_F)) == "Mesh(n_vertices=4, n_faces=4)"
    m = Mesh(TETRA_V, TETRA_F, uvs=TETRA_V[:, :2], colors=np.ones((4, 3)))
    assert repr(m) == "Mesh(n_vertices=4, n_faces=4, uvs, colors=RGB)"


# --- validation: each bad input -------------------------------------------------------------
BAD = [
    # (kwargs changes, error type, message fragment)
    (dict(vertices=np.zeros((4, 2))), ValueError, r"vertices must have shape \(N, 3\)"),
    (dict(vertices=np.zeros(12)), ValueError, r"vertices must have shape"),
    (dict(vertices=[[0, 0, 0], [1, 1]]), TypeError, "vertices"),
    (dict(vertices=np.array([(0, 0, 0), (1, 0, 0), (0, np.nan, 0), (0, 0, 1)])), ValueError,
     r"vertices must be finite.*vertices\[2, 1\]"),
    (dict(vertices=np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, np.inf)])), ValueError,
     "vertices must be finite"),
    (dict(vertices=np.array([(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1e300)])), ValueError,
     "vertices must be finite.*float32"),
    (dict(vertices=np.ones((4, 3), bool)), TypeError, "vertices must be numeric"),
    (dict(vertices="abc"), TypeError, "vertices"),
    (dict(faces=np.zeros((4, 4), int)), ValueError, r"faces must have shape \(N, 3\)"),
    (dict(faces=np.zeros(3, int)), ValueError, r"faces must have shape"),
    (dict(faces=TETRA_F.astype(bool)), TypeError, "faces must hold integer.*bool"),
    (dict(faces=TETRA_F + 0.5), ValueError, "faces must hold integer.*fractional"),
    (dict(faces=np.where(TETRA_F == 3, np.nan, TETRA_F)), ValueError, "faces.*NaN"),
    (dict(faces=np.where(TETRA_F == 3, 4, TETRA_F)), ValueError,
     r"faces index vertices 0\.\.3.*faces\[1, 2\] is 4"),
    (dict(faces=np.where(TETRA_F == 3, -1, TETRA_F)), ValueError,
     r"faces must not hold negative.*faces\[1, 2\] is -1"),
    (dict(faces=TETRA_F.astype(np.uint64) + np.uint64(2 ** 63)), ValueError, "faces index"),
    (dict(normals=np.zeros((3, 3))), ValueError, r"normals must have one row per vertex \(4\)"),
    (dict(normals=np.zeros((4, 2))), ValueError, r"normals must have shape \(N, 3\)"),
    (dict(normals=np.full((4, 3), np.nan)), ValueError, "normals must be finite"),
    (dict(uvs=np.zeros((5, 2))), ValueError, "uvs must have one row per vertex"),
    (dict(uvs=np.zeros((4, 3))), ValueError, r"uvs must have shape \(N, 2\)"),
    (dict(uvs=np.full((4, 2), np.inf)), ValueError, "uvs must be finite"),
    (dict(colors=np.zeros((4, 2))), ValueError, r"colors must have shape \(N, 3\) or \(N, 4\)"),
    (dict(colors=np.zeros((2, 3))), ValueError, "colors must have one row per vertex"),
    (dict(colors=np.full((4, 3), 255.0)), ValueError, r"colors must lie in 0\.\.1.*255"),
    (dict(colors=np.full((4, 4), -0.1)), ValueError, r"colors must lie in 0\.\.1"),
    (dict(colors=np.full((4, 3), np.nan)), ValueError, "colors must be finite"),
]


@pytest.mark.parametrize("change, error, message", BAD)
def test_bad_input_names_argument(change, error, message):
    kwargs = dict(vertices=TETRA_V, faces=TETRA_F)
    kwargs.update(change)
    with pytest.raises(error, match=message):
        Mesh(**kwargs)


def test_faces_into_a_mesh_without_vertices():
    with pytest.raises(ValueError, match="faces index vertices nothing"):
        Mesh(np.zeros((0, 3)), [(0, 1, 2)])


def test_bad_weighting():
    m = Mesh(TETRA_V, TETRA_F)
    with pytest.raises(ValueError, match="weighting must be one of 'area', 'angle'"):
        m.vertex_normals("uniform")
    with pytest.raises(ValueError, match="weighting"):
        m.with_normals(weighting=3)


# --- face normals ------------------------------------------------------------------------
def test_face_normals_match_numpy_cross_product():
    rng = np.random.default_rng(1)
    verts, faces = random_mesh(rng)
    m = Mesh(verts, faces)
    v = m.vertices.astype(np.float64)
    cross = np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
    length = np.linalg.norm(cross, axis=1)
    want = np.zeros_like(cross)
    nonzero = length > 0
    want[nonzero] = cross[nonzero] / length[nonzero, None]
    got = m.face_normals()
    assert got.dtype == np.float32 and got.shape == (len(faces), 3)
    np.testing.assert_allclose(got, want, atol=2e-6)
    # faces with a repeated index (random faces have some) are exactly zero
    repeated = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    assert repeated.any()
    assert not got[repeated].any()
    np.testing.assert_allclose(np.linalg.norm(got[~repeated], axis=1), 1, atol=1e-6)


def test_face_normals_right_hand_rule_and_zero_area():
    verts = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (2, 0, 0), (3, 0, 0)]
    m = Mesh(verts, [(0, 1, 2), (0, 2, 1), (0, 1, 3), (1, 3, 4)])   # two collinear faces
    np.testing.assert_array_equal(m.face_normals(),
                                  [(0, 0, 1), (0, 0, -1), (0, 0, 0), (0, 0, 0)])


def test_tetrahedron_face_normals_point_outward():
    m = Mesh(TETRA_V, TETRA_F)
    centroid = TETRA_V.mean(axis=0)
    face_centres = TETRA_V[TETRA_F].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", m.face_normals(), face_centres - centroid) > 0)


# --- vertex normals ------------------------------------------------------------------------
@pytest.mark.parametrize("weighting", ["area", "angle"])
def test_vertex_normals_match_reference(weighting):
    rng = np.random.default_rng(2)
    verts, faces = random_mesh(rng)
    verts[-5:] = verts[:5]          # unused-by-design is fine; repeated positions too
    m = Mesh(verts, faces)
    got = m.vertex_normals(weighting)
    want = ref.mesh_vertex_normals(m.vertices.astype(np.float64), faces, weighting)
    assert got.dtype == np.float32 and got.shape == (len(verts), 3)
    np.testing.assert_allclose(got, want, atol=1e-5)


def test_unused_vertex_gets_zero_normal():
    verts = np.vstack([TETRA_V, [(5, 5, 5)]])
    for weighting in ("area", "angle"):
        vn = Mesh(verts, TETRA_F).vertex_normals(weighting)
        assert not vn[4].any()
        np.testing.assert_allclose(np.linalg.norm(vn[:4], axis=1), 1, atol=1e-6)


def test_angle_weighting_equal_at_cube_corners():
    verts, faces = shared_cube()
    m = Mesh(verts, faces)
    outward = (verts - 0.5) / np.linalg.norm(verts - 0.5, axis=1, keepdims=True)
    np.testing.assert_allclose(m.vertex_normals("angle"), outward, atol=1e-6)
    # area weighting is not symmetric here: a corner in two triangles of one face and one
    # of another leans towards the first
    area = m.vertex_normals("area")
    assert np.abs(area - outward).max() > 0.05
    np.testing.assert_allclose(area, ref.mesh_vertex_normals(verts, faces, "area"), atol=1e-6)


def test_area_weighting_weights_by_area():
    # two faces at vertex 0: a big one in the xy plane, a small one in the xz plane
    verts = [(0, 0, 0), (3, 0, 0), (0, 3, 0), (1, 0, 0), (0, 0, -1)]
    m = Mesh(verts, [(0, 1, 2), (0, 3, 4)])
    want = np.array([0, 1, 9], float)      # cross products (0, 0, 9) and (0, 1, 0)
    np.testing.assert_allclose(m.vertex_normals("area")[0], want / np.linalg.norm(want),
                               atol=1e-6)
    np.testing.assert_allclose(m.vertex_normals("angle")[0], np.array([0, 1, 1]) / np.sqrt(2),
                               atol=1e-6)     # both corners are right angles


def test_with_normals():
    m = Mesh(TETRA_V, TETRA_F, uvs=TETRA_V[:, :2])
    n = m.with_normals()
    assert n is not m and m.normals is None
    np.testing.assert_array_equal(n.normals, m.vertex_normals())
    assert np.shares_memory(n.uvs, m.uvs) and np.shares_memory(n.vertices, m.vertices)
    np.testing.assert_array_equal(m.with_normals("angle").normals, m.vertex_normals("angle"))
    assert n.with_normals() is n
    assert m.with_normals() is n          # made once and kept: a lit draw asks every time
    assert m.with_normals("angle") is not m.with_normals("angle")


def test_sphere_vertex_normals_are_radial():
    from rasterjit.shapes import sphere
    segments, rings = 48, 24
    s = sphere(radius=2.0, segments=segments, rings=rings, center=(1, 2, 3))
    radial = (s.vertices - (1, 2, 3)) / 2.0
    # interior vertices (not on a pole or the uv seam) see all their faces
    col = (np.arange(s.n_vertices) - segments) % (segments + 1)
    ring = (np.arange(s.n_vertices) >= segments) & (np.arange(s.n_vertices) < s.n_vertices - segments)
    interior = ring & (col > 0) & (col < segments)
    # area weighting leans a little towards the larger cells of the asymmetric
    # triangulation, most next to the poles (tessellation error, ~1 - cos(dθ)/2)
    for weighting, tol in (("area", 5e-4), ("angle", 1e-5)):
        vn = s.vertex_normals(weighting)
        cos = np.einsum("ij,ij->i", vn, radial)
        assert cos[interior].min() > 1 - tol
        assert cos.min() > 0.95      # seam and pole duplicates see one side only


def test_large_mesh_is_fast_enough():
    """Half a million random (cache-hostile) faces: construction, vertex and face normals
    in well under the time a Python loop over the faces would take."""
    import time
    rng = np.random.default_rng(3)
    n = 1 << 19
    verts = rng.normal(size=(n // 2, 3)).astype(np.float32)
    faces = rng.integers(0, n // 2, size=(n, 3)).astype(np.int32)
    Mesh(verts[:10], faces[:4] % 10).vertex_normals()      # compile outside the timing
    start = time.perf_counter()
    m = Mesh(verts, faces)
    m.vertex_normals()
    m.face_normals()
    assert time.perf_counter() - start < 2.0


def test_flipped_reverses_winding_and_normals():
    from rasterjit import shapes
    cube = shapes.cube()
    flip = cube.flipped()
    assert np.array_equal(flip.faces, cube.faces[:, ::-1])
    assert np.allclose(flip.face_normals(), -cube.face_normals())
    assert np.array_equal(flip.normals, -cube.normals)
    assert np.array_equal(flip.flipped().faces, cube.faces)


def test_normalized_centres_and_scales():
    from rasterjit import shapes
    mesh = Mesh(shapes.torus().vertices * 7.0 + np.array([3.0, -2.0, 10.0], np.float32),
                shapes.torus().faces)
    unit = mesh.normalized(2.0)
    lo, hi = unit.bounds()
    assert np.allclose((lo + hi) / 2, 0, atol=1e-6) and np.isclose(np.max(hi - lo), 2.0)
    with pytest.raises(ValueError, match="size"):
        mesh.normalized(0)
    # a finite size whose result overflows float32 used to give inf vertices
    with pytest.raises(ValueError, match="size 1e\\+39 .*float32"):
        mesh.normalized(1e39)
    assert np.isfinite(mesh.normalized(3e38).vertices).all()


def test_merge_reindexes_and_keeps_common_attributes():
    from rasterjit import shapes
    a, b = shapes.cube(), shapes.sphere(1.0, 8, 4)
    m = Mesh.merge([a, b])
    assert m.n_vertices == a.n_vertices + b.n_vertices
    assert m.n_faces == a.n_faces + b.n_faces
    assert np.array_equal(m.faces[a.n_faces:], b.faces + a.n_vertices)
    assert m.normals is not None and m.uvs is not None and m.colors is None
    plain = Mesh(a.vertices, a.faces)
    assert Mesh.merge([a, plain]).normals is None
    with pytest.raises(TypeError, match=r"meshes\[1\]"):
        Mesh.merge([a, "b"])
    with pytest.raises(ValueError, match="meshes"):
        Mesh.merge([])


def test_trimesh_round_trip():
    trimesh = pytest.importorskip("trimesh")
    from rasterjit import shapes
    sphere = shapes.sphere(1.0, 16, 8)
    colored = Mesh(sphere.vertices, sphere.faces,
                   colors=np.full((sphere.n_vertices, 3), 0.5, np.float32))
    tm = colored.to_trimesh()
    assert isinstance(tm, trimesh.Trimesh)
    assert np.array_equal(tm.faces, sphere.faces) and np.allclose(tm.vertices, sphere.vertices)
    back = Mesh.from_trimesh(tm)
    assert np.array_equal(back.faces, sphere.faces) and np.allclose(back.vertices, sphere.vertices)
    assert back.colors is not None and np.allclose(back.colors[:, :3], 128 / 255)
    box = Mesh.from_trimesh(trimesh.creation.box())
    assert box.n_faces == 12


# --- subdivision ---------------------------------------------------------------------------
SHARED_MESHES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                             "..", "shared", "meshes")


def shared_mesh(name):
    path = os.path.join(SHARED_MESHES, name)
    if not os.path.exists(path):
        pytest.skip(f"../shared/meshes absent ({name})")
    from rasterjit.io import load_mesh
    return load_mesh(path)


def unique_edges(faces):
    """The undirected edges of ``faces`` as sorted (i, j) pairs, i < j, in order."""
    return sorted({tuple(sorted((int(f[a]), int(f[(a + 1) % 3])))) for f in faces
                   for a in range(3)})


@pytest.mark.parametrize("name", ["stanford_bunny_full.ply", "keenan_spot.obj",
                                  "blender_suzanne.obj", "stanford_dragon_res4.ply"])
def test_subdivide_matches_trimesh_on_real_meshes(name):
    """Faces (as corner positions, in order) and attributes (per corner) agree with
    trimesh.remesh.subdivide; the vertex counts too."""
    remesh = pytest.importorskip("trimesh.remesh")
    mesh = shared_mesh(name)
    if mesh.normals is None:
        mesh = mesh.with_normals()
    mesh = Mesh(mesh.vertices, mesh.faces, mesh.normals, mesh.uvs,
                np.random.default_rng(0).uniform(0, 1, (mesh.n_vertices, 4)))
    ours = mesh.subdivide()
    attrs = {"normals": mesh.normals.astype(np.float64),
             "colors": mesh.colors.astype(np.float64)}
    if mesh.uvs is not None:
        attrs["uvs"] = mesh.uvs.astype(np.float64)
    verts, faces, theirs = remesh.subdivide(mesh.vertices.astype(np.float64), mesh.faces,
                                            vertex_attributes=attrs)
    assert ours.n_faces == faces.shape[0] == 4 * mesh.n_faces
    assert ours.n_vertices == verts.shape[0]
    assert ours.faces.dtype == np.int32 and ours.faces.flags.c_contiguous
    np.testing.assert_array_equal(ours.vertices[ours.faces], verts[faces].astype(np.float32))
    length = np.linalg.norm(theirs["normals"], axis=1, keepdims=True)
    unit = np.divide(theirs["normals"], length, out=np.zeros_like(theirs["normals"]),
                     where=length > 0)                  # opposite normals average to (0, 0, 0)
    np.testing.assert_allclose(ours.normals[ours.faces], unit[faces], rtol=0, atol=2e-6)
    np.testing.assert_allclose(ours.colors[ours.faces], theirs["colors"][faces], rtol=0,
                               atol=1e-7)
    if mesh.uvs is not None:
        np.testing.assert_allclose(ours.uvs[ours.faces], theirs["uvs"][faces], rtol=0,
                                   atol=1e-7)
    else:
        assert ours.uvs is None


def test_subdivide_counts_midpoints_and_watertightness():
    """V + E vertices (the originals first, unchanged, then one midpoint per edge in edge
    order), 4F faces, and a closed mesh stays closed with the same Euler characteristic."""
    trimesh = pytest.importorskip("trimesh")
    ico = trimesh.creation.icosphere(2)
    mesh = Mesh(ico.vertices, ico.faces)
    edges = unique_edges(mesh.faces)
    sub = mesh.subdivide()
    assert sub.n_vertices == mesh.n_vertices + len(edges)
    assert sub.n_faces == 4 * mesh.n_faces
    np.testing.assert_array_equal(sub.vertices[:mesh.n_vertices], mesh.vertices)
    ends = np.array(edges)
    np.testing.assert_array_equal(
        sub.vertices[mesh.n_vertices:],
        ((mesh.vertices[ends[:, 0]].astype(np.float64) + mesh.vertices[ends[:, 1]]) / 2)
        .astype(np.float32))
    closed = trimesh.Trimesh(sub.vertices, sub.faces, process=False)
    assert closed.is_watertight and closed.is_winding_consistent
    assert closed.euler_number == ico.euler_number == 2
    assert len(unique_edges(sub.faces)) == 2 * len(edges) + 3 * mesh.n_faces
    # the winding of every child is its parent's: outward normals stay outward
    parent = np.repeat(mesh.face_normals(), 4, axis=0)
    assert (np.einsum("ij,ij->i", sub.face_normals(), parent) > 0.9).all()


def test_subdivide_preserves_area_of_flat_faces():
    rng = np.random.default_rng(4)
    verts = np.c_[rng.uniform(-1, 1, (40, 2)), np.zeros(40)]
    faces = rng.integers(0, 40, (70, 3))
    mesh = Mesh(verts, faces)
    for rounds in (1, 2):
        sub = mesh.subdivide(rounds)
        area = ref_areas(sub).reshape(mesh.n_faces, 4 ** rounds)
        np.testing.assert_allclose(area.sum(1), ref_areas(mesh), rtol=1e-5, atol=1e-12)
        quarter = np.broadcast_to(ref_areas(mesh)[:, None] / 4 ** rounds, area.shape)
        np.testing.assert_allclose(area, quarter, rtol=1e-4, atol=1e-12)


def ref_areas(mesh):
    p = mesh.vertices.astype(np.float64)[mesh.faces]
    return 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)


def test_subdivide_rounds_attributes_and_arguments(monkeypatch):
    from rasterjit import _validate
    from rasterjit.errors import ResourceLimitError
    m = Mesh(TETRA_V, TETRA_F, normals=np.array([(0, 0, 1), (0, 0, -1), (1, 0, 0), (0, 1, 0)]),
             colors=np.full((4, 3), 0.25))
    assert m.subdivide(0) is m
    twice = m.subdivide(2)
    again = m.subdivide().subdivide()
    for a, b in zip((twice.vertices, twice.faces, twice.normals, twice.colors),
                    (again.vertices, again.faces, again.normals, again.colors)):
        np.testing.assert_array_equal(a, b)
    assert twice.n_faces == 16 * m.n_faces and twice.uvs is None
    one = m.subdivide()
    # opposite normals (vertices 0 and 1) average to nothing: (0, 0, 0), not NaN
    k = m.n_vertices + unique_edges(m.faces).index((0, 1))
    np.testing.assert_array_equal(one.normals[k], 0.0)
    lengths = np.linalg.norm(one.normals, axis=1)
    assert np.allclose(lengths[lengths > 0], 1.0, atol=1e-6)
    np.testing.assert_array_equal(one.colors, 0.25)
    empty = Mesh(np.zeros((3, 3)), np.zeros((0, 3), int))
    assert empty.subdivide(3).n_faces == 0
    for bad, exc in ((-1, ValueError), (1.5, TypeError), (True, TypeError), ("2", TypeError)):
        with pytest.raises(exc, match="rounds"):
            m.subdivide(bad)
    sphere = shapes_sphere()
    monkeypatch.setenv(_validate.BUDGET_ENV, "1K")
    with pytest.raises(ResourceLimitError, match="subdividing 960 triangles"):
        sphere.subdivide()


def shapes_sphere():
    from rasterjit import shapes
    return shapes.sphere(1.0, 32, 16)
