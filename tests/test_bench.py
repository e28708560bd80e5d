"""``rasterjit bench`` and the benchmark scenes of ``rasterjit.bench``, at tiny sizes."""
import json

import numpy as np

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
