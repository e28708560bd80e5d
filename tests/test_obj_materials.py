"""OBJ material libraries (MTL) and textured models in scenes: values read against what the
files say, parts split by ``usemtl``, textures rendering with the model's uvs, and errors."""
import os

import numpy as np
import pytest
from PIL import Image

import rasterjit as rj
from rasterjit.errors import MeshFileError as MeshFormatError
from rasterjit.io.scene import SceneError, load_scene, parse_scene, render_scene

SCENES = os.path.join(os.path.dirname(__file__), "..", "scenes")

OBJ = """mtllib m.mtl
v -1 -1 0
v 1 -1 0
v 1 1 0
v -1 1 0
v 1.2 -1 0
v 2 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
f 1/1 2/2 3/3
usemtl textured
f 1/1 3/3 4/4
usemtl glass
f 2/1 5/2 6/3
usemtl missing
f 4/1 5/2 6/3
"""

MTL = """# two materials
newmtl textured
Ka 1 1 1
Kd 1 1 1
Ks 0.5 0.4 0.3
Ns 50
map_Kd -clamp on -s 1 1 1 halves.png
newmtl glass
Ka 0.1 0.2 0.3
Kd 0 1 0
Ke 0.1 0 0
Tr 0.75
illum 1
Ks 1 1 1
"""


@pytest.fixture
def model(tmp_path):
    img = np.zeros((4, 4, 3), np.uint8)
    img[:, :2] = (255, 0, 0)        # left half red (u < 0.5), right half blue
    img[:, 2:] = (0, 0, 255)
    Image.fromarray(img).save(tmp_path / "halves.png")
    (tmp_path / "m.mtl").write_text(MTL)
    (tmp_path / "m.obj").write_text(OBJ)
    return tmp_path


def test_read_mtl_maps_the_statements_onto_materials(model):
    mats = rj.read_mtl(model / "m.mtl")
    assert list(mats) == ["textured", "glass"]
    tex = mats["textured"]
    assert np.allclose(tex.diffuse, [1, 1, 1, 1]) and tex.ambient is None    # Ka == Kd
    assert np.allclose(tex.specular[:3], [0.5, 0.4, 0.3]) and tex.shininess == 50
    assert tex.texture is not None and tex.texture.wrap == ("clamp", "clamp")
    assert tex.texture.srgb and tex.texture.filter == "trilinear"
    assert np.allclose(tex.texture.texels[0, 0], [1, 0, 0, 1])
    glass = mats["glass"]
    assert np.allclose(glass.diffuse, [0, 1, 0, 0.25])          # Tr 0.75 -> opacity 0.25
    assert np.allclose(glass.ambient[:3], [0.1, 0.2, 0.3])
    assert np.allclose(glass.emission[:3], [0.1, 0, 0])
    assert np.allclose(glass.specular[:3], 0)                   # illum 1: no specular
    assert glass.texture is None


def test_load_parts_splits_by_usemtl_and_keeps_file_order(model):
    parts = rj.load_parts(model / "m.obj")
    assert [mesh.n_faces for mesh, _ in parts] == [1, 1, 1, 1]
    names = [None if mat is None else mat.texture is not None for _, mat in parts]
    # faces before any usemtl, "textured", "glass", and "missing" (not in the library)
    assert names == [None, True, False, None]
    whole = rj.load_mesh(model / "m.obj")
    assert sum(m.n_faces for m, _ in parts) == whole.n_faces
    for mesh, _ in parts:
        assert mesh.uvs is not None and mesh.faces.max() < mesh.n_vertices


def test_a_model_with_its_mtl_renders_its_texture(model):
    pipe = rj.Pipeline(40, 40)
    pipe.projection = rj.ortho(-1, 1, -1, 1, -1, 1)
    for mesh, mat in rj.load_parts(model / "m.obj")[:2]:
        pipe.draw(mesh, mat, shading="unlit")
    img = pipe.color
    # the textured triangle (upper left half of the square): red where u < 0.5, blue beyond
    assert np.allclose(img[5, 8][:3], [1, 0, 0])
    assert np.allclose(img[5, 30][:3], [0, 0, 1])
    # the untextured triangle below the diagonal has the default material
    assert np.allclose(img[35, 30][:3], 0.8)


def test_mtl_errors_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.mtl"
    bad.write_text("newmtl a\nKd 1 x 1\n")
    with pytest.raises(MeshFormatError, match=r"bad.mtl:2: Kd needs numbers"):
        rj.read_mtl(bad)
    bad.write_text("Kd 1 1 1\n")
    with pytest.raises(MeshFormatError, match=r"bad.mtl:1: 'Kd' before any newmtl"):
        rj.read_mtl(bad)
    bad.write_text("newmtl a\nKd 1 inf 1\n")
    with pytest.raises(MeshFormatError, match="finite"):
        rj.read_mtl(bad)
    bad.write_text("newmtl a\nmap_Kd nowhere.png\n")
    with pytest.raises(MeshFormatError, match="nowhere.png"):
        rj.read_mtl(bad)
    with pytest.raises(FileNotFoundError, match="absent.mtl"):
        rj.read_mtl(tmp_path / "absent.mtl")
    (tmp_path / "x.obj").write_text("mtllib absent.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(FileNotFoundError, match="absent.mtl"):
        rj.load_parts(tmp_path / "x.obj")


# --- scenes ----------------------------------------------------------------------------------
def scene(material, **mesh):
    return {"canvas": {"width": 32, "height": 32},
            "camera": {"projection": "ortho", "ortho_height": 2.0, "eye": [0, 0, 2]},
            "mesh": [{"shape": "plane", "rotate": [90, 1, 0, 0], "params": {"width": 2.0,
                      "depth": 2.0}, "shading": "unlit", "material": material, **mesh}]}


def test_scene_checker_texture_and_uv_scale():
    mat = {"diffuse": 1.0, "texture": {"checker": 2, "size": 2, "colors": [[1, 0, 0], [0, 0, 1]],
                                       "filter": "nearest"}}
    one = render_scene(parse_scene(scene(mat)))
    assert np.allclose(one[24, 8], [1, 0, 0]) and np.allclose(one[24, 24], [0, 0, 1])
    four = render_scene(parse_scene(scene(mat, uv_scale=[2.0, 2.0])))
    assert np.allclose(four[28, 4], [1, 0, 0]) and np.allclose(four[28, 12], [0, 0, 1])
    assert np.allclose(four[28, 20], [1, 0, 0])


def test_scene_blend_and_alpha_test_keys():
    base = scene({"diffuse": [1, 0, 0, 0.5]}, blend="over")
    base["canvas"]["background"] = [0, 0, 1]
    img = render_scene(parse_scene(base))
    assert np.allclose(img[16, 16], [0.5, 0, 0.5])
    cut = scene({"diffuse": [1, 1, 1, 0.4]}, alpha_test=0.5)
    assert np.allclose(render_scene(parse_scene(cut))[16, 16], 0)     # discarded


def test_scene_image_texture_path_is_relative_and_checked(tmp_path):
    Image.fromarray(np.full((2, 2, 3), 255, np.uint8)).save(tmp_path / "white.png")
    doc = scene({"diffuse": [0.5, 0.5, 0.5], "texture": "white.png"})
    img = render_scene(parse_scene(doc, base_dir=str(tmp_path)))
    assert np.allclose(img[16, 16], 0.5)
    with pytest.raises(SceneError, match=r"material.texture: image file not found"):
        parse_scene(scene({"texture": "nope.png"}), base_dir=str(tmp_path))
    with pytest.raises(SceneError, match="exactly one of 'file' or 'checker'"):
        parse_scene(scene({"texture": {"filter": "nearest"}}))
    with pytest.raises(SceneError, match=r"texture.wrap"):
        parse_scene(scene({"texture": {"checker": 2, "wrap": "tile"}}))
    with pytest.raises(SceneError, match=r"alpha_test"):
        parse_scene(scene({}, alpha_test=2))
    with pytest.raises(SceneError, match=r"blend"):
        parse_scene(scene({}, blend="screen"))
    with pytest.raises(SceneError, match=r"uv_scale"):
        parse_scene(scene({}, uv_scale=[1.0, 0.0]))


def test_scene_obj_uses_its_own_materials_unless_the_scene_gives_one(model):
    doc = {"canvas": {"width": 40, "height": 40},
           "camera": {"projection": "ortho", "ortho_height": 2.0, "eye": [0, 0, 2]},
           "mesh": [{"file": "m.obj", "shading": "unlit"}]}
    img = render_scene(parse_scene(doc, base_dir=str(model)))
    assert np.allclose(img[5, 8], [1, 0, 0])          # map_Kd of "textured"
    doc["mesh"][0]["material"] = {"diffuse": [0, 1, 0]}
    img = render_scene(parse_scene(doc, base_dir=str(model)))
    assert np.allclose(img[5, 8], [0, 1, 0])


@pytest.mark.parametrize("name", ["textures", "transparency"])
def test_shipped_texture_scenes_render(name):
    img = render_scene(load_scene(os.path.join(SCENES, f"{name}.toml")), 200, 100)
    assert img.shape == (100, 200, 3)
    assert img.std() > 0.1                      # not a flat image
    assert len(np.unique(np.rint(img * 255).reshape(-1, 3), axis=0)) > 50


def test_submesh_keeps_the_used_vertices_with_their_attributes():
    sphere = rj.shapes.sphere(segments=8, rings=4)
    picked = np.array([5, 2, 9])
    part = sphere.submesh(picked)
    assert part.n_faces == 3
    assert np.array_equal(part.vertices[part.faces], sphere.vertices[sphere.faces[picked]])
    assert np.array_equal(part.uvs[part.faces], sphere.uvs[sphere.faces[picked]])
    assert np.array_equal(part.normals[part.faces], sphere.normals[sphere.faces[picked]])
    assert part.n_vertices == len(np.unique(sphere.faces[picked]))
    mask = np.zeros(sphere.n_faces, bool)
    mask[picked] = True
    assert np.array_equal(sphere.submesh(mask).faces.shape, (3, 3))
    assert sphere.submesh(np.array([], np.int64)).n_faces == 0
    with pytest.raises(ValueError, match="faces"):
        sphere.submesh([sphere.n_faces])
    with pytest.raises(ValueError, match="mask"):
        sphere.submesh(np.zeros(3, bool))
    with pytest.raises(TypeError, match="faces"):
        sphere.submesh(np.array([0.5]))


def test_with_uvs_replaces_and_checks_the_uvs():
    cube = rj.shapes.cube()
    scaled = cube.with_uvs(cube.uvs * 2)
    assert np.array_equal(scaled.uvs, cube.uvs * 2) and np.shares_memory(scaled.vertices, cube.vertices)
    assert cube.with_uvs(None).uvs is None
    with pytest.raises(ValueError, match="uvs"):
        cube.with_uvs(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="uvs"):
        cube.with_uvs(np.full((cube.n_vertices, 2), np.nan))
