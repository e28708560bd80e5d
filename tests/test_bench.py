"""``rasterjit bench`` and the benchmark scenes of ``rasterjit.bench``, at tiny sizes."""
import json

import numpy as np
import pytest

import rasterjit as rj
from rasterjit import bench, cli, glpeer

import reference as ref


def test_fill_scene_fragments_match_the_reference():
    pipe = bench.fill_pipe(32, 24)
    mesh = bench.fill_mesh(32, 24)
    tris = mesh.vertices[mesh.faces][:, :, :2].astype(np.float64)   # ortho: pixels
    expected = sum(int(ref.triangle_coverage(t, 24, 32).sum()) for t in tris)
    assert bench.fill_fragments(32, 24) == expected > 8 * 32 * 24      # ~10x the frame
    assert pipe.draw(mesh, shading="unlit") < expected               # depth "less" rejects


def test_sphere_scene_covers_about_58_percent():
    pipe = bench.sphere_pipe(160, 90)
    pipe.draw(bench.sphere(2000))
    assert 0.55 < (pipe.depth < 1).mean() < 0.61


def test_sized_triangles_have_their_areas_inside_the_frame():
    for area, n in bench.SIZED.values():
        mesh = bench.sized_triangles(min(n, 2000), area, seed=1)
        tri = mesh.vertices[mesh.faces].astype(np.float64)
        got = np.abs(ref.triangle_areas(tri[:, :, :2].reshape(-1, 2),
                                        np.arange(tri.shape[0] * 3).reshape(-1, 3)))
        if np.ndim(area) == 0:
            np.testing.assert_allclose(got, area, rtol=1e-4, atol=2e-3)   # float32 vertices
        else:
            assert area[0] * 0.9999 < got.min() < got.max() < area[1] * 1.0001
            assert got.max() - got.min() > 0.9 * (area[1] - area[0])     # drawn over the range
        x, y = tri[:, :, 0], tri[:, :, 1]
        if np.ndim(area) == 0 and area >= 1e5:          # too large to fit: centred on it
            centre = tri[:, :, :2].mean(1)
            assert np.all((centre > 0) & (centre < (bench.W, bench.H)))
        else:
            assert x.min() >= 0 and y.min() >= 0 and x.max() <= bench.W and y.max() <= bench.H
        assert np.all(tri[:, :, 2] == tri[:, :1, 2]) and np.ptp(tri[:, 0, 2]) > 0.5
    small = bench.sized_triangles(10, 500, 192, 108)     # a tenth of the frame each way
    tri = small.vertices[small.faces].astype(np.float64)
    np.testing.assert_allclose(np.abs(ref.triangle_areas(tri[:, :, :2].reshape(-1, 2),
                                                          np.arange(30).reshape(-1, 3))), 5.0,
                               rtol=1e-4)


@pytest.mark.parametrize("channels", [3, 4])
def test_sized_triangles_unlit_image_matches_the_reference(channels):
    """Overlapping random triangles with random vertex colours, depth test less: each
    pixel's winner (``render_depth_ids``) and its colour interpolated from the vertices
    (``triangle_colors``; the pipeline interpolates on the vertices, not the snapped
    ones); ortho, so screen-linear."""
    width, height = 64, 48
    pipe = bench.fill_pipe(width, height)
    scene = bench.sized_triangles(120, (3000, 200_000), width, height, seed=7)  # 4-300 px
    rng = np.random.default_rng(channels)
    colors = rng.uniform(0, 1, (scene.n_vertices, channels))
    mesh = rj.Mesh(scene.vertices, scene.faces, colors=colors)
    pipe.draw(mesh, shading="unlit")
    tri = mesh.vertices[mesh.faces].astype(np.float64)
    clip = np.c_[tri.reshape(-1, 3), np.ones(len(tri) * 3)] @ pipe.projection.T
    depth, ids = ref.render_depth_ids(clip.reshape(-1, 3, 4), width, height)
    assert (ids >= 0).mean() > 0.6 and len(np.unique(ids)) > 60
    want = np.zeros((height, width, 4))
    want[:, :, 3] = 1.0                                 # rgb colours: opaque
    for face in np.unique(ids[ids >= 0]):
        at = ids == face
        want[at, :channels] = ref.triangle_colors(tri[face, :, :2], colors[mesh.faces[face]],
                                                  height, width, snap=False)[at]
    np.testing.assert_array_equal(pipe.depth < 1, ids >= 0)
    np.testing.assert_allclose(pipe.color[ids >= 0], want[ids >= 0], atol=2e-5)


def test_cli_bench_quick_table_and_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert cli.main(["bench", "--quick", "--width", "64", "--height", "48", "--rounds", "1",
                     "--json", str(out)]) == 0
    text = capsys.readouterr().out
    assert "ms/frame" in text and "Mfrags/s" in text
    data = json.loads(out.read_text())
    rows = {row["case"]: row for row in data["cases"]}
    assert list(rows) == ["sphere 10k lit", "sphere 100k lit", "fill 100 large", "lines 10k",
                          "polygons 100 stars"]
    assert rows["fill 100 large"]["fragments"] == bench.fill_fragments(64, 48)
    assert rows["sphere 100k lit"]["triangles"] == bench.sphere(100_000).n_faces
    for name, row in rows.items():
        assert row["case"] in text and row["ms"] > 0
        assert np.isclose(row["mfrags_per_s"], row["fragments"] / row["ms"] / 1e3)
    peer = glpeer.available() is None
    assert ("llvmpipe_ms" in rows["sphere 10k lit"]) == peer
    if peer:
        row = rows["fill 100 large"]
        assert np.isclose(row["speedup_vs_llvmpipe"], row["llvmpipe_ms"] / row["ms"])
        assert "llvmpipe" in data["llvmpipe"]
    assert "lines 10k" in text and "llvmpipe_ms" not in rows["lines 10k"]


def test_cli_bench_no_peer_and_bad_rounds(capsys):
    assert cli.main(["bench", "--quick", "--width", "32", "--height", "24", "--rounds", "1",
                     "--no-peer"]) == 0
    assert "llvmpipe not timed: --no-peer" in capsys.readouterr().out
    assert cli.main(["bench", "--rounds", "0"]) == 2
    assert "--rounds must be >= 1" in capsys.readouterr().err
