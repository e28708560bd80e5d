"""Rasterization by triangle size, the depth test, each shading mode and blending, at
1920x1080 on both cores, with Mesa's llvmpipe timed in the same run where it can be.

* ``test_triangle_size``: the classic fill-rate test (``rasterjit.bench.SIZED``): random
  equilateral triangles from 1 px to the full screen (1M of 1 px down to 10 of about 2M
  px) at random depths, unlit with random vertex colours, depth test less. Each size is a
  group: rasterjit, then llvmpipe drawing the same clip-space triangles and colours
  (``glpeer.unlit_frame``) with ``speedup_alternating``, as in bench_pipeline.py. The
  triangles are scattered over the frame in random order, so a band's triangles are far
  apart in memory: the worst case for locality, unlike a mesh. ``fragments_per_s`` counts
  the fragments that passed the depth test (ours: the draw's count; llvmpipe's: an
  occlusion query).
* ``test_depth_test``: the fill case (100 large overlapping triangles, about 12 layers)
  unlit with each depth state: "less" with depth writes (the visibility-word kernels),
  "lequal", "greater" (a reversed depth range: the depth buffer cleared to 0 before each
  round), "always" and "less" without depth writes (the generic kernel).
* ``test_shading_mode``: the 1M-triangle sphere in every shading mode, and unlit with
  vertex colours.
* ``test_blending``: the fill case drawn fragment by fragment in submission order (the
  forward path): blended "over" at alpha 0.5 unlit (against llvmpipe blending the same),
  Lambert and Blinn-Phong, "add", and with an alpha test.

Rows carry ``stage_ms`` (the pipeline's per-stage timers of the last round).
Run: ``python -m pytest benchmarks/bench_raster.py --benchmark-only -q``.
"""
import numpy as np
import pytest

import rasterjit as rj
from rasterjit import bench
from rasterjit.bench import fill_mesh, fill_pipe, sphere_pipe

from bench_pipeline import run, run_llvmpipe, sphere

ROUNDS = 7
SIZES = list(bench.SIZED)
_MESHES = {}


def sized(name):
    if name not in _MESHES:
        area, n = bench.SIZED[name]
        _MESHES[name] = bench.sized_triangles(n, area)
    return _MESHES[name]


@pytest.mark.parametrize("renderer", ["rasterjit", "llvmpipe"])
@pytest.mark.parametrize("size", SIZES)
def test_triangle_size(benchmark, size, renderer):
    benchmark.group = f"triangles of {size}"
    mesh = sized(size)
    if renderer == "llvmpipe":
        ms, fragments = run_llvmpipe(benchmark, fill_pipe(), mesh, ROUNDS, shading="unlit")
    else:
        pipe = fill_pipe()
        ms = run(benchmark, pipe, mesh, "unlit", ROUNDS)
        fragments = pipe.stats["fragments"]
    benchmark.extra_info["triangles"] = mesh.n_faces
    benchmark.extra_info["fragments"] = int(fragments)
    benchmark.extra_info["fragments_per_s"] = fragments / ms * 1e3


@pytest.mark.parametrize("state", ["less", "lequal", "greater", "always",
                                   "less, no depth writes"])
def test_depth_test(benchmark, state):
    benchmark.group = "depth test: the fill case, unlit"
    pipe = fill_pipe()
    pipe.depth_func = state.split(",")[0]
    mesh = fill_mesh()
    write = "no depth writes" not in state
    pipe.clear_depth = 0.0 if state == "greater" else 1.0
    pipe.clear()
    pipe.draw(mesh, shading="unlit", depth_write=write)
    benchmark.pedantic(pipe.draw, args=(mesh,), kwargs={"shading": "unlit",
                                                        "depth_write": write},
                       setup=pipe.clear, rounds=15, iterations=1)
    ms = benchmark.stats.stats.median * 1e3
    benchmark.extra_info["ms"] = round(ms, 2)
    benchmark.extra_info["fragments_per_s"] = bench.fill_fragments() / ms * 1e3
    benchmark.extra_info["passed"] = pipe.stats["fragments"]
    benchmark.extra_info["stage_ms"] = {k: round(v, 2) for k, v in pipe.stats["ms"].items()}


@pytest.mark.parametrize("mode", ["unlit", "unlit, vertex colours", "flat", "gouraud", "phong"])
def test_shading_mode(benchmark, mode):
    benchmark.group = "shading modes: 1M sphere"
    mesh = sphere(1_000_000)
    if mode == "unlit, vertex colours":
        mesh = rj.Mesh(mesh.vertices, mesh.faces, normals=mesh.normals,
                       colors=np.abs(mesh.vertices) / 1.2)
    run(benchmark, sphere_pipe(), mesh, mode.split(",")[0], 8)


@pytest.mark.parametrize("case", ["unlit, vertex colours, over", "llvmpipe, the same",
                                  "Lambert, over", "Blinn-Phong, over", "unlit, add",
                                  "Lambert, alpha test"])
def test_blending(benchmark, case):
    """The fill case at alpha 0.5 drawn fragment by fragment in submission order (the
    forward path; without depth writes when blended, so every fragment is shaded and
    blended: ``fragments``). Unlit with grey vertex colours blended "over", against
    llvmpipe's glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE,
    ONE_MINUS_SRC_ALPHA) in the same run; Phong with the one directional light (Lambert:
    the deferred Lambert kernel's spans) and with a Blinn-Phong specular (those spans and
    the deferred Blinn-Phong kernel's ``blinn_run``); "add"; an alpha test (depth writes
    on)."""
    benchmark.group = "blending: the fill case, alpha 0.5"
    pipe = fill_pipe()
    mesh = fill_mesh()
    grey = rj.Mesh(mesh.vertices, mesh.faces,
                   colors=np.tile((0.8, 0.7, 0.6, 0.5), (mesh.n_vertices, 1)))
    if case == "llvmpipe, the same":
        ms, fragments = run_llvmpipe(benchmark, pipe, grey, 10, shading="unlit", blend="over")
        benchmark.extra_info["fragments_per_s"] = fragments / ms * 1e3
        return
    shading = "unlit" if case.startswith("unlit") else "phong"
    material = rj.Material(diffuse=(0.8, 0.8, 0.8, 0.5),
                           specular=0.4 if case.startswith("Blinn") else 0.0)
    kwargs = ({"alpha_test": 0.25} if case.endswith("alpha test")
              else {"blend": case.split(", ")[-1], "depth_write": False})
    drawn = grey if case.startswith("unlit") else mesh
    pipe.draw(drawn, material, shading=shading, **kwargs)
    benchmark.pedantic(pipe.draw, args=(drawn, material), kwargs={"shading": shading, **kwargs},
                       setup=pipe.clear, rounds=10, iterations=1)
    ms = benchmark.stats.stats.median * 1e3
    benchmark.extra_info["ms"] = round(ms, 2)
    benchmark.extra_info["fragments"] = pipe.stats["fragments"]
    benchmark.extra_info["fragments_per_s"] = pipe.stats["fragments"] / ms * 1e3
    benchmark.extra_info["stage_ms"] = {k: round(v, 2) for k, v in pipe.stats["ms"].items()}
