"""Scene files: every key checked with the file and key named; the showcase renders right."""
import os

import numpy as np
import pytest
from PIL import Image

from rasterjit import cli
from rasterjit.io import SceneError, load_scene, parse_scene, render_scene

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PRIMITIVES = os.path.join(ROOT, "scenes", "primitives.toml")


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


MINIMAL = '[canvas]\nwidth = 20\nheight = 10\n'


@pytest.fixture(scope="module")
def showcase():
    return render_scene(PRIMITIVES)


def hexrgb(text):
    return np.array([int(text[i:i + 2], 16) / 255 for i in (1, 3, 5)], np.float32)


def test_showcase_renders_every_primitive(showcase):
    img = showcase
    assert img.shape == (480, 800, 3)
    bg = hexrgb("#14161c")
    star = hexrgb("#ef476f")
    # evenodd star: the centre pentagon is empty; nonzero star: it is filled
    assert np.allclose(img[125, 510], bg) and np.allclose(img[125, 690], star)
    assert np.allclose(img[60, 510], star) and np.allclose(img[60, 690], star)
    # rays meet at the centre; a pixel between rays stays background
    assert np.allclose(img[120, 100], hexrgb("#ffd166"))
    # convex and concave polygons; the arrow's notch stays empty
    assert np.allclose(img[70, 300], hexrgb("#06d6a0"))
    assert np.allclose(img[215, 340], hexrgb("#118ab2"))
    assert np.allclose(img[215, 250], bg)
    # outline then boundary fill: the house is filled, its door is not, the outline stays
    assert np.allclose(img[340, 100], hexrgb("#f78c6b"))
    assert np.allclose(img[420, 100], bg)
    assert np.allclose(img[440, 60], [1, 1, 1])
    # interpolated triangles: near each vertex that vertex's colour dominates
    assert img[445, 220].argmax() == 0 and img[300, 300].argmax() == 1
    assert img[445, 375].argmax() == 2
    # triangulated polygon with a hole: inside filled, the hole empty
    assert np.allclose(img[420, 700], hexrgb("#073b4c"))
    assert np.allclose(img[345, 670], bg)
    assert 0.2 < (img != bg).any(axis=2).mean() < 0.3


def test_cli_render_writes_png(tmp_path, showcase):
    out = tmp_path / "p.png"
    assert cli.main(["render", PRIMITIVES, "-o", str(out), "--quiet"]) == 0
    png = np.asarray(Image.open(out))
    assert png.shape == (480, 800, 3) and png.dtype == np.uint8
    assert np.array_equal(png, np.rint(np.clip(showcase, 0, 1) * 255).astype(np.uint8))


def test_cli_errors_exit_2(tmp_path, capsys):
    assert cli.main(["render", str(tmp_path / "missing.toml"), "-o", str(tmp_path / "x.png")]) == 2
    assert "missing.toml" in capsys.readouterr().err
    bad = write(tmp_path, MINIMAL + 'colour = 1\n')
    assert cli.main(["render", bad, "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "s.toml" in err and "colour" in err
    assert cli.main(["render", PRIMITIVES, "-o", str(tmp_path / "x.png"), "--width", "0"]) == 2


def test_size_override():
    img = render_scene(PRIMITIVES, width=100, height=50)
    assert img.shape == (50, 100, 3)
    assert (img != img[0, 0]).any()


@pytest.mark.parametrize("text,words", [
    (MINIMAL + "colour = 1\n", ["canvas", "colour"]),
    ('[canvas]\nwidth = 20\n', ["canvas", "height"]),
    ('[canvas]\nwidth = "20"\nheight = 5\n', ["canvas.width", "integer"]),
    ('[canvas]\nwidth = 0\nheight = 5\n', ["canvas.width", ">= 1"]),
    ('[canvs]\nwidth = 1\n', ["canvs"]),
    (MINIMAL + '[[layer]]\ntype = "blob"\n', ["layer[0].type", "blob"]),
    (MINIMAL + '[[layer]]\ncolor = 1\n', ["layer[0]", "type"]),
    (MINIMAL + '[[layer]]\ntype = "lines"\ncolor = 1\nsegments = [[0, 0, 1]]\n',
     ["layer[0]", "segments[0]"]),
    (MINIMAL + '[[layer]]\ntype = "lines"\ncolor = 1\nsegments = [[0, 0, 1, 1.5]]\n',
     ["segments[0][3]", "integer"]),
    (MINIMAL + '[[layer]]\ntype = "lines"\ncolor = [2, 0, 0]\nsegments = []\n', ["color", "0..1"]),
    (MINIMAL + '[[layer]]\ntype = "lines"\ncolor = "#12"\nsegments = []\n', ["color", "hex"]),
    (MINIMAL + '[[layer]]\ntype = "lines"\ncolor = 1\nsegments = []\nwidth = 3\n',
     ["layer[0]", "width"]),
    (MINIMAL + '[[layer]]\ntype = "polygon"\ncolor = 1\npoints = [[0, 0], [1, 1]]\n',
     ["points", "at least 3"]),
    (MINIMAL + '[[layer]]\ntype = "polygon"\ncolor = 1\n', ["polygon", "points", "rings"]),
    (MINIMAL + '[[layer]]\ntype = "polygon"\ncolor = 1\nrule = "odd"\n'
     'points = [[0, 0], [1, 1], [0, 1]]\n', ["rule", "evenodd"]),
    (MINIMAL + '[[layer]]\ntype = "flood"\ncolor = 1\nseed = [1, 1]\nconnectivity = 6\n',
     ["connectivity"]),
    (MINIMAL + '[[layer]]\ntype = "triangle"\ncolor = 1\npoints = [[0, 0], [1, 1]]\n',
     ["points", "3"]),
    (MINIMAL + '[[layer]]\ntype = "triangle"\npoints = [[0, 0], [1, 1], [1, 0]]\n',
     ["color", "colors"]),
    ("[canvas\nwidth=1", ["TOML"]),
])
def test_scene_errors_name_file_and_key(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(SceneError) as info:
        render_scene(load_scene(path))
    message = str(info.value)
    assert path in message
    for word in words:
        assert word in message


def test_drawing_errors_name_the_layer(tmp_path):
    # checked types, but a seed outside the canvas is found by the drawing call
    path = write(tmp_path, MINIMAL + '[[layer]]\ntype = "flood"\ncolor = 1\nseed = [50, 1]\n')
    with pytest.raises(SceneError, match=r"layer\[0\] \(flood\).*seed"):
        render_scene(path)


def test_triangulation_of_a_degenerate_polygon_draws_nothing():
    # collinear points triangulate to no triangles: the layer draws nothing, and the render
    # goes on (it used to abort on fill_triangles of zero triangles)
    scene = parse_scene({"canvas": {"width": 8, "height": 6},
                         "layer": [{"type": "triangulation", "points": [[0, 0], [1, 1], [2, 2]],
                                    "color": 1, "edges": 1},
                                   {"type": "lines", "color": [0.5], "segments": [[0, 0, 3, 0]]}]})
    img = render_scene(scene)
    assert np.allclose(img[0, :4], 0.5) and np.count_nonzero(img) == 4 * img.shape[2]


def test_missing_file():
    with pytest.raises(SceneError, match="nope.toml: scene file not found"):
        load_scene("nope.toml")


def test_colours_and_alpha_canvas():
    scene = parse_scene({"canvas": {"width": 4, "height": 3, "alpha": True, "background": "#ff000080"},
                         "layer": [{"type": "lines", "color": [0.5], "segments": [[0, 0, 3, 0]]}]})
    img = render_scene(scene)
    assert img.shape == (3, 4, 4)
    assert np.allclose(img[1, 0], [1, 0, 0, 128 / 255])
    assert np.allclose(img[0, 2], [0.5, 0.5, 0.5, 1.0])


def test_size_override_scales_the_picture(showcase):
    half = render_scene(PRIMITIVES, width=400, height=240)
    bg = hexrgb("#14161c")
    # same picture at half resolution: the stars' centres and the house keep their colours
    assert np.allclose(half[62, 255], bg) and np.allclose(half[62, 345], hexrgb("#ef476f"))
    assert np.allclose(half[170, 50], hexrgb("#f78c6b"))
    drawn_full = (showcase != bg).any(axis=2).mean()
    drawn_half = (half != bg).any(axis=2).mean()
    assert abs(drawn_full - drawn_half) < 0.03


SHAPES_SCENE = os.path.join(ROOT, "scenes", "shapes.toml")


def test_3d_scene_renders_lit_shapes():
    img = render_scene(SHAPES_SCENE, width=480, height=270)
    assert img.shape == (270, 480, 3)
    bg = hexrgb("#1b1f2a")
    sphere = img[145, 96]            # the Phong sphere, left of centre: red dominates
    assert sphere[0] > 2 * sphere[1] and sphere[0] > 0.3
    assert np.allclose(img[5, 240], bg)                  # sky above the floor is background
    floor = img[260, 240]
    assert 0.2 < floor.mean() < 0.9 and not np.allclose(floor, bg)
    # lighting varies across the sphere (a lit, not a flat, disc)
    disc = img[120:170, 70:120, 0]
    assert disc.max() - disc.min() > 0.3


def test_3d_scene_errors_name_the_key(tmp_path):
    base = MINIMAL + '[[mesh]]\nshape = "sphere"\n'
    cases = [
        (base + 'colour = 1\n', ["mesh[0]", "colour"]),
        (MINIMAL + '[[mesh]]\nshape = "blob"\n', ["mesh[0].shape", "blob"]),
        (MINIMAL + '[[mesh]]\nfile = "nope.ply"\n', ["mesh[0].file", "not found", "nope.ply"]),
        (MINIMAL + '[[mesh]]\n', ["mesh[0]", "shape", "file"]),
        (base + 'material = { diffuse = [2, 0, 0] }\n', ["mesh[0].material.diffuse"]),
        (base + 'params = { radius = -1.0 }\n', ["mesh[0]", "radius"]),
        (base + '[camera]\nfov = 0\n', ["camera.fov", "> 0"]),
        (base + '[camera]\neye = [0, 0, 0]\n', ["camera", "target"]),
        (base + '[[light]]\ntype = "laser"\n', ["light[0].type", "laser"]),
        (base + '[[light]]\ntype = "point"\n', ["light[0]", "position"]),
        (base + '[[light]]\ntype = "spot"\nposition = [0, 0, 1]\ncutoff = 120\n',
         ["light[0] (spot)", "cutoff"]),
    ]
    for text, words in cases:
        path = write(tmp_path, text)
        with pytest.raises(SceneError) as info:
            render_scene(path)
        for word in words:
            assert word in str(info.value), (text, str(info.value))


def test_mesh_files_are_relative_to_the_scene(tmp_path):
    from rasterjit import save_mesh, shapes
    sub = tmp_path / "models"
    sub.mkdir()
    save_mesh(str(sub / "cube.ply"), shapes.cube())
    path = write(tmp_path, MINIMAL + '[[mesh]]\nfile = "models/cube.ply"\nfit = 1.0\n'
                 'shading = "unlit"\nmaterial = { diffuse = [1, 0, 0] }\n'
                 '[camera]\neye = [0, 0, 3]\n')
    img = render_scene(path)
    assert np.allclose(img[5, 10], [1, 0, 0])


def test_cli_shading_override(tmp_path):
    out = tmp_path / "flat.png"
    assert cli.main(["render", SHAPES_SCENE, "-o", str(out), "--width", "240", "--height", "135",
                     "--shading", "unlit", "-q"]) == 0
    img = np.asarray(Image.open(out)).astype(int)
    # unlit: the sphere is one flat colour, the material's diffuse #d9482b
    disc = img[60:85, 35:60].reshape(-1, 3)
    assert (np.abs(disc - [0xd9, 0x48, 0x2b]).max(axis=1) <= 1).mean() > 0.9


def test_per_mesh_lights_and_the_lighting_demonstrations():
    img = render_scene(os.path.join(ROOT, "scenes", "lambert_angles.toml"), width=600, height=130)
    # six spheres lit from 0 to 150 degrees: the lit area shrinks sphere by sphere
    lit = [(img[:, i * 100:(i + 1) * 100, 0] > 0.06).mean() for i in range(6)]
    assert all(a > b for a, b in zip(lit, lit[1:])) and lit[0] > 0.4 and lit[-1] < 0.1
    # at 90 degrees the terminator runs through the middle of the disc
    row = img[65, 300:400, 0]
    assert row[35] < 0.02 and row[65] > 0.2
    spot = render_scene(os.path.join(ROOT, "scenes", "spotlight.toml"), width=400, height=250)
    assert spot[240, 5].max() < 0.05 and spot[200, 200].max() > 0.4   # outside vs inside the cone


def test_mesh_lights_are_checked(tmp_path):
    path = write(tmp_path, MINIMAL + '[[mesh]]\nshape = "cube"\nlights = [{ type = "laser" }]\n')
    with pytest.raises(SceneError, match=r"mesh\[0\]\.lights\[0\]\.type"):
        render_scene(path)
    path = write(tmp_path, MINIMAL + '[[mesh]]\nshape = "cube"\nlights = 3\n')
    with pytest.raises(SceneError, match=r"mesh\[0\]\.lights"):
        render_scene(path)


def test_mesh_copies_equal_one_mesh_entry_each(tmp_path):
    # copies = [...] draws the mesh once per copy (one draw, a stack of model matrices),
    # each placed by its own translate / rotate / scale (after the mesh's, here none): the
    # same image as one [[mesh]] entry per copy, wireframes included
    mesh = ('shape = "torus"\nmaterial = { diffuse = "#3a7bd5" }\n'
            'wireframe = "#ffffff"\n')
    copies = [("[-1.2, 0.4, 0.0]", "[[30.0, 0.0, 0.0, 1.0]]", "0.8"),
              ("[0.0, -0.3, 0.5]", "[]", "[1.0, 0.6, 1.0]"),
              ("[1.1, 0.2, -0.5]", "[[45.0, 0.0, 1.0, 0.0], [70.0, 1.0, 0.0, 0.0]]", "0.5")]
    scene = ('[canvas]\nwidth = 160\nheight = 90\n[camera]\neye = [0, 1, 4]\n'
             '[[light]]\ntype = "directional"\n')
    one = scene + "[[mesh]]\n" + mesh + "copies = [\n" + "".join(
        f"  {{ translate = {t}, rotate = {r}, scale = {s} }},\n" for t, r, s in copies) + "]\n"
    separate = scene + "".join(f"[[mesh]]\n{mesh}translate = {t}\nrotate = {r}\nscale = {s}\n"
                               for t, r, s in copies)
    a = render_scene(write(tmp_path, one, "one.toml"))
    b = render_scene(write(tmp_path, separate, "separate.toml"))
    assert (a != a[0, 0]).any(axis=2).mean() > 0.05            # the copies are drawn
    assert np.array_equal(a, b)
    bad = scene + "[[mesh]]\n" + mesh + 'copies = [{ translate = [1, 2] }]\n'
    with pytest.raises(SceneError, match=r"mesh\[0\]\.copies\[0\]\.translate"):
        render_scene(write(tmp_path, bad, "bad.toml"))


def test_depth_func_and_clear_depth_keys(tmp_path):
    # cleared to 0, "greater" keeps the larger window depth: the farther of two planes
    # (drawn first: "always" would keep the nearer); "less" (the default, cleared to 1)
    # the nearer (drawn first too)
    plane = ('[[mesh]]\nshape = "plane"\nshading = "unlit"\n{func}rotate = [[90, 1, 0, 0]]\n'
             'material = {{ diffuse = "{%s}" }}\ntranslate = [0, 0, {z%s}]\n')
    scene = ('[canvas]\nwidth = 64\nheight = 48\n{canvas}[camera]\neye = [0, 0, 5]\n'
             + plane % ("a", "a") + plane % ("b", "b"))
    far, near = "#ff0000", "#0000ff"
    reversed_ = render_scene(write(tmp_path, scene.format(      # the far plane first
        canvas="clear_depth = 0.0\n", func='depth_func = "greater"\n', a=far, za=-1.0, b=near,
        zb=1.0), "greater.toml"))
    usual = render_scene(write(tmp_path, scene.format(
        canvas="", func="", a=near, za=1.0, b=far, zb=-1.0), "less.toml"))
    assert np.allclose(reversed_[24, 32], hexrgb(far), atol=1 / 255)
    assert np.allclose(usual[24, 32], hexrgb(near), atol=1 / 255)
    # with the depth buffer at 1.0, "greater" passes nothing
    nothing = render_scene(write(tmp_path, scene.format(
        canvas="", func='depth_func = "greater"\n', a=near, za=1.0, b=far, zb=-1.0), "n.toml"))
    assert (nothing == 0).all()
    for text, key in [(MINIMAL + 'clear_depth = 2.0\n', "canvas.clear_depth"),
                      (MINIMAL + '[[mesh]]\nshape = "cube"\ndepth_func = "farther"\n',
                       "mesh[0].depth_func")]:
        with pytest.raises(SceneError, match=key.replace("[", r"\[").replace("]", r"\]")):
            render_scene(write(tmp_path, text, "bad.toml"))


def test_import_leaves_pillow_and_tomllib_until_they_are_used():
    # they cost 10-20 ms of `import rasterjit`; reading a scene loads tomllib, saving or
    # reading an image file Pillow
    import subprocess
    import sys
    code = ("import sys, rasterjit\n"
            "print(sorted(m for m in ('PIL', 'tomllib') if m in sys.modules))\n"
            "rasterjit.io.render_scene(sys.argv[1])\n"
            "print(sorted(m for m in ('PIL', 'tomllib') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code, PRIMITIVES], capture_output=True,
                         text=True, timeout=600, env=dict(os.environ, PYTHONPATH=ROOT))
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:2] == ["[]", "['tomllib']"]
