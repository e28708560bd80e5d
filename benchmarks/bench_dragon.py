"""The Stanford dragon at 1920x1080: the full 871k-triangle scan, and a 14M-triangle version
of it (two rounds of ``Mesh.subdivide``), frame time and the memory one draw needs.

Scene: ``rasterjit.bench.sphere_pipe()`` (camera at z = 3, 40° field of view, ambient 0.1,
one white directional light) with the dragon normalized to size 2 at the origin, shaded
"phong" with the default black specular (Lambert per pixel), depth test "less", no culling,
both cores. The mesh carries its vertex normals (computed once, untimed, part of the mesh).

Timed: ``Pipeline.draw`` (``pipe.clear()`` untimed before each round), after one warm-up
draw; ``extra_info`` has the median and fastest ms and the stage times of the fastest
frame (``pipe.stats["ms"]``).

Memory (``memory`` rows): one draw in a fresh subprocess (``python bench_dragon.py
ROUNDS``), after a warm-up draw on a small mesh in another pipeline (so the compiled code is
loaded): the peak resident set during the draw minus the resident set before it (Linux:
VmHWM reset through /proc/self/clear_refs), i.e. everything the draw allocates beyond the
mesh, the framebuffer and the code: the pipeline's kept work buffers
(``Pipeline._draw_buffers``) and the temporaries inside kernels, which tracemalloc does not
see (Numba allocates them itself). ``tracemalloc_peak`` (NumPy's allocations only) and the
kept buffers are reported too. Bytes per triangle = extra peak / triangles.

Skipped, with the reason, when ../shared/meshes/stanford_dragon_full.ply is missing.
Run: ``python -m pytest benchmarks/bench_dragon.py --benchmark-only -q``.
"""
import json
import os
import subprocess
import sys
import time

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
DRAGON = os.path.normpath(os.path.join(HERE, "..", "..", "shared", "meshes",
                                       "stanford_dragon_full.ply"))
LABELS = {0: "871k", 2: "14M"}
ROUNDS = {0: 9, 2: 7}
_CACHE = {}


def dragon(rounds=0):
    """The dragon with vertex normals, normalized to size 2, subdivided ``rounds`` times."""
    from rasterjit.io import load_mesh
    if rounds not in _CACHE:
        mesh = load_mesh(DRAGON).normalized(2.0).with_normals()
        _CACHE[rounds] = mesh.subdivide(rounds)
    return _CACHE[rounds]


def dragon_pipe():
    from rasterjit import bench
    return bench.sphere_pipe()


def _status(field):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) * 1024
    raise RuntimeError(f"no {field} in /proc/self/status")


def measure_memory(rounds):
    """One draw of the dragon subdivided ``rounds`` times in this (fresh) process: a dict of
    resident-set and tracemalloc figures in bytes."""
    import tracemalloc
    import rasterjit as rj
    mesh = dragon(rounds)
    warm = dragon_pipe()
    warm.draw(rj.shapes.sphere_with_triangles(20_000, radius=1.2), shading="phong")
    del warm
    pipe = dragon_pipe()
    pipe.clear()
    mesh_bytes = sum(a.nbytes for a in (mesh.vertices, mesh.faces, mesh.normals))
    tracemalloc.start()
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")                     # reset the peak resident set (VmHWM) to now
    rss_before = _status("VmRSS")
    traced_before = tracemalloc.get_traced_memory()[0]
    pipe.draw(mesh, shading="phong")
    peak = _status("VmHWM")
    traced_peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    kept = sum(b.nbytes for b in pipe._draw_buffers.values())
    n = mesh.n_faces
    return {"triangles": n, "vertices": mesh.n_vertices, "mesh_bytes": mesh_bytes,
            "rss_before": rss_before, "rss_peak_extra": peak - rss_before,
            "bytes_per_triangle": (peak - rss_before) / n,
            "tracemalloc_peak_extra": traced_peak - traced_before,
            "kept_buffers": kept, "kept_bytes_per_triangle": kept / n,
            "coverage": float((pipe.depth < 1).mean()), "stats": pipe.stats}


def memory_in_subprocess(rounds):
    out = subprocess.run([sys.executable, os.path.abspath(__file__), str(rounds)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


needs_dragon = pytest.mark.skipif(not os.path.exists(DRAGON),
                                  reason=f"the dragon mesh is not here: {DRAGON}")


@needs_dragon
@pytest.mark.parametrize("rounds", [0, 2])
def test_dragon_frame(benchmark, rounds):
    """Frame time of the dragon (871k) and of it subdivided twice (14M)."""
    benchmark.group = f"dragon {LABELS[rounds]}"
    mesh = dragon(rounds)
    pipe = dragon_pipe()
    pipe.draw(mesh, shading="phong")                 # warm the JIT and the buffers
    fastest = {}

    def draw_timed():
        start = time.perf_counter()
        pipe.draw(mesh, shading="phong")
        ms = dict(pipe.stats["ms"], total=(time.perf_counter() - start) * 1e3)
        if not fastest or ms["total"] < fastest["total"]:
            fastest.clear()
            fastest.update(ms)

    benchmark.pedantic(draw_timed, setup=pipe.clear, rounds=ROUNDS[rounds], iterations=1)
    stats = benchmark.stats.stats
    benchmark.extra_info["triangles"] = mesh.n_faces
    benchmark.extra_info["median_ms"] = round(stats.median * 1e3, 2)
    benchmark.extra_info["fastest_ms"] = round(stats.min * 1e3, 2)
    benchmark.extra_info["stage_ms_fastest"] = {k: round(v, 2) for k, v in fastest.items()}
    benchmark.extra_info["coverage"] = round(float((pipe.depth < 1).mean()), 4)
    benchmark.extra_info["load_average"] = os.getloadavg()


@needs_dragon
@pytest.mark.parametrize("rounds", [0, 2])
def test_dragon_memory(benchmark, rounds):
    """Peak memory of one draw beyond the mesh, in a fresh subprocess (timed: the whole
    subprocess, once; the figures are in extra_info)."""
    benchmark.group = f"dragon {LABELS[rounds]} memory"
    result = benchmark.pedantic(memory_in_subprocess, args=(rounds,), rounds=1, iterations=1)
    for key in ("triangles", "rss_peak_extra", "bytes_per_triangle", "tracemalloc_peak_extra",
                "kept_buffers", "kept_bytes_per_triangle", "mesh_bytes"):
        benchmark.extra_info[key] = (round(result[key], 2) if isinstance(result[key], float)
                                     else result[key])
    benchmark.extra_info["peak_extra_mb"] = round(result["rss_peak_extra"] / 1e6, 1)


if __name__ == "__main__":
    # python bench_dragon.py ROUNDS [BATCH_FACES]: the memory figures as one line of JSON
    if len(sys.argv) > 2:
        from rasterjit import pipeline
        pipeline._BATCH_FACES = int(sys.argv[2])
        pipeline._ONE_BATCH_MAX = 0          # batch even meshes that would run in one go
    print(json.dumps(measure_memory(int(sys.argv[1]) if len(sys.argv) > 1 else 0)))
