"""Automatic views of meshes and the view / turntable / info commands."""
import numpy as np
import pytest
from PIL import Image

import rasterjit as rj
from rasterjit import cli, views


def test_fit_camera_frames_the_mesh():
    mesh = rj.shapes.torus(major_radius=3.0, minor_radius=1.0, segments=32, rings=16)
    pipe = views.render_view(rj.Mesh(mesh.vertices + 50.0, mesh.faces, mesh.normals), 160, 120)
    drawn = pipe.depth < 1
    rows, cols = np.nonzero(drawn)
    # visible, roughly centred, not cut off by the frame
    assert 0.15 < drawn.mean() < 0.8
    assert rows.min() > 0 and cols.min() > 0 and rows.max() < 119 and cols.max() < 159
    assert abs(cols.mean() - 80) < 16 and abs(rows.mean() - 60) < 16


def test_fit_camera_is_scale_free(tmp_path):
    # a triangle 1e-30 across used to render background only (the radius was clamped to 1e-12)
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float64)
    unit = views.render_view(rj.Mesh(tri, [[0, 1, 2]]), 64, 48)
    assert 0.05 < (unit.depth < 1).mean() < 0.9
    for size in (1e-30, 1e-20, 1e30):
        pipe = views.render_view(rj.Mesh(tri * size, [[0, 1, 2]]), 64, 48)
        np.testing.assert_array_equal(pipe.depth < 1, unit.depth < 1)
        np.testing.assert_array_equal(pipe.to_array(), unit.to_array())
    tiny = str(tmp_path / "tiny.obj")
    (tmp_path / "tiny.obj").write_text("v 0 0 0\nv 1e-30 0 0\nv 0 1e-30 0\nf 1 2 3\n")
    out = str(tmp_path / "tiny.png")
    assert cli.main(["view", tiny, "-o", out, "--width", "64", "--height", "48", "-q"]) == 0
    np.testing.assert_array_equal(np.asarray(Image.open(out)), unit.to_array())
    # without extent (one point) there is nothing to scale by: the stand-in radius as before
    point = views.render_view(rj.Mesh(np.zeros((3, 3)), [[0, 1, 2]]), 16, 12)
    assert not (point.depth < 1).any()
    for where in (1e3, 1e8, -1e20, 1e30):       # far from the origin too (the eye used to
        point = views.render_view(rj.Mesh(np.full((3, 3), where), [[0, 1, 2]]), 16, 12)
        assert not (point.depth < 1).any()      # land on the target: "target must be
                                                # different from eye")


def test_inside_out_meshes_are_flipped_for_viewing():
    sphere = rj.shapes.sphere(1.0, 32, 16)
    assert views.signed_volume(sphere) > 0
    inverted = rj.Mesh(sphere.vertices, sphere.faces[:, ::-1])
    assert views.signed_volume(inverted) < 0
    a = views.render_view(rj.Mesh(sphere.vertices, sphere.faces), 64, 48).to_array()
    b = views.render_view(inverted, 64, 48).to_array()
    assert np.array_equal(a, b) and a.mean() > 20


def test_mesh_info_counts_and_closedness():
    info = views.mesh_info(rj.shapes.sphere(1.0, 16, 8))
    assert info["triangles"] == 2 * 16 * 7 and info["closed"] and info["boundary_edges"] == 0
    assert info["normals"] and info["uvs"] and info["colors"] is None
    plane = views.mesh_info(rj.shapes.plane(1, 1, 2, 2))
    assert not plane["closed"] and plane["boundary_edges"] == 8
    assert abs(views.mesh_info(rj.shapes.cube(2.0))["signed_volume"] - 8.0) < 1e-9


@pytest.fixture
def cube_file(tmp_path):
    path = str(tmp_path / "cube.ply")
    rj.save_mesh(path, rj.shapes.cube())
    return path


def test_cli_view_info_and_turntable(tmp_path, cube_file, capsys):
    out = str(tmp_path / "view.png")
    assert cli.main(["view", cube_file, "-o", out, "--width", "96", "--height", "64",
                     "--wireframe", "#ff0000", "-q"]) == 0
    img = np.asarray(Image.open(out))
    assert img.shape == (64, 96, 3) and (img[:, :, 0] > 200).any()
    assert cli.main(["info", cube_file]) == 0
    text = capsys.readouterr().out
    assert "triangles  12" in text and "closed     yes" in text
    gif = str(tmp_path / "turn.gif")
    assert cli.main(["turntable", cube_file, "-o", gif, "--frames", "4", "--width", "48",
                     "--height", "32"]) == 0
    anim = Image.open(gif)
    assert anim.n_frames == 4
    assert "4/4" in capsys.readouterr().err
    apng = str(tmp_path / "turn.png")
    assert cli.main(["turntable", cube_file, "-o", apng, "--frames", "3", "--width", "40",
                     "--height", "30", "-q"]) == 0
    assert Image.open(apng).n_frames == 3


def test_cli_turntable_of_a_scene(tmp_path):
    scene = tmp_path / "s.toml"
    scene.write_text('[canvas]\nwidth = 40\nheight = 30\n[camera]\neye = [0, 0, 4]\n'
                     '[[mesh]]\nshape = "cube"\nshading = "unlit"\n')
    out = str(tmp_path / "s.gif")
    assert cli.main(["turntable", str(scene), "-o", out, "--frames", "3", "-q"]) == 0
    assert Image.open(out).n_frames == 3


def test_cli_turntable_refuses_frames_beyond_the_memory_budget(tmp_path, cube_file, capsys,
                                                               monkeypatch):
    monkeypatch.setenv("RASTERJIT_MEMORY_LIMIT", "1M")
    out = tmp_path / "big.gif"
    assert cli.main(["turntable", cube_file, "-o", str(out), "--frames", "1000", "--width", "40",
                     "--height", "30", "-q"]) == 2
    err = capsys.readouterr().err
    assert "turntable of 1000 frames of 40x30" in err and "memory budget" in err
    assert not out.exists()
    assert cli.main(["turntable", cube_file, "-o", str(out), "--frames", "2", "--width", "40",
                     "--height", "30", "--fps", "2000", "-q"]) == 0


def test_cli_errors(tmp_path, cube_file, capsys):
    assert cli.main(["view", str(tmp_path / "missing.ply"), "-o", str(tmp_path / "x.png")]) == 2
    assert "missing.ply" in capsys.readouterr().err
    assert cli.main(["turntable", cube_file, "-o", str(tmp_path / "x.mp4"), "-q"]) == 2
    assert ".gif" in capsys.readouterr().err
    assert cli.main(["turntable", cube_file, "-o", str(tmp_path / "x.gif"), "--frames", "0"]) == 2
    for fps in ("0", "-5", "nan", "inf"):          # tracebacks once (ZeroDivisionError, ...)
        capsys.readouterr()
        assert cli.main(["turntable", cube_file, "-o", str(tmp_path / "x.gif"), "--frames", "2",
                         "--fps", fps, "-q"]) == 2
        assert f"--fps must be a finite number > 0, got {float(fps)}" in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()
    bad = tmp_path / "bad.ply"
    bad.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 99999999999\nend_header\n")
    assert cli.main(["info", str(bad)]) == 2
    assert "bad.ply" in capsys.readouterr().err
