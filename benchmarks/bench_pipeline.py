"""The 3-D pipeline at 1920x1080: lit and unlit spheres of 10k to 4M triangles, a fill case of
100 large triangles, and one thread against two.

Reference: Mesa llvmpipe on a 2-core machine of this kind (DESIGN.md, "Reference data"):
14 / 36 / 137 / 392 ms for a Lambert-lit sphere of 10k / 100k / 1M / 4M triangles, and about
750 M fragments/s on large triangles (the fill case's reference time is its fragment count at
that rate). Our "phong" with one directional light and the default black specular is Lambert
per pixel. Run: ``python -m pytest benchmarks/bench_pipeline.py --benchmark-only -q``.
"""
import numba
import numpy as np
import pytest

import rasterjit as rj

W, H = 1920, 1080
LLVMPIPE_MS = {10_000: 14.0, 100_000: 36.0, 1_000_000: 137.0, 4_000_000: 392.0}
LLVMPIPE_FRAGMENTS_PER_S = 750e6
ROUNDS = {10_000: 20, 100_000: 15, 1_000_000: 8, 4_000_000: 5}
_SPHERES = {}


def sphere(n):
    if n not in _SPHERES:
        _SPHERES[n] = rj.shapes.sphere_with_triangles(n, radius=1.2)
    return _SPHERES[n]


def sphere_pipe():
    pipe = rj.Pipeline(W, H)
    pipe.view = rj.look_at((0, 0, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, W / H, 0.5, 10)
    pipe.lights = [rj.AmbientLight((0.1, 0.1, 0.1)), rj.DirectionalLight((-1, -1, -1), (1, 1, 1))]
    return pipe


def fill_mesh(n=100):
    """100 triangles of circumradius 466 px at random depths: ~25.7M fragments, ~12x the frame."""
    rng = np.random.default_rng(5)
    centre = rng.uniform((150, 100), (W - 150, H - 100), (n, 2))
    angle = rng.uniform(0, 2 * np.pi, (n, 1)) + np.array([0, 2, 4]) * np.pi / 3
    x = centre[:, :1] + 466 * np.cos(angle)
    y = centre[:, 1:] + 466 * np.sin(angle)
    z = np.repeat(rng.uniform(-0.9, 0.9, (n, 1)), 3, axis=1)
    return rj.Mesh(np.stack([x, y, z], axis=2).reshape(-1, 3), np.arange(3 * n).reshape(n, 3))


def fill_pipe():
    pipe = rj.Pipeline(W, H)
    pipe.projection = rj.ortho(0, W, H, 0, -1, 1)        # object x, y = pixels
    pipe.lights = [rj.AmbientLight((0.1, 0.1, 0.1)), rj.DirectionalLight((0, 0, -1), (1, 1, 1))]
    return pipe


def fill_fragments():
    """Fragments the fill case rasterizes (all of them pass with depth test "always")."""
    pipe = fill_pipe()
    pipe.depth_func = "always"
    return pipe.draw(fill_mesh(), shading="unlit")


def run(benchmark, pipe, mesh, shading, rounds):
    pipe.draw(mesh, shading=shading)                     # warm the JIT and the buffers
    benchmark.pedantic(pipe.draw, args=(mesh,), kwargs={"shading": shading},
                       setup=pipe.clear, rounds=rounds, iterations=1)
    ms = benchmark.stats.stats.median * 1e3
    benchmark.extra_info["ms"] = round(ms, 2)
    benchmark.extra_info["triangles_per_s"] = mesh.n_faces / ms * 1e3
    benchmark.extra_info["coverage"] = round(float((pipe.depth < 1).mean()), 4)
    benchmark.extra_info["stage_ms"] = {k: round(v, 2) for k, v in pipe.stats["ms"].items()}
    return ms


@pytest.mark.parametrize("shading", ["unlit", "phong"])
@pytest.mark.parametrize("n", [10_000, 100_000, 1_000_000, 4_000_000])
def test_sphere(benchmark, n, shading):
    benchmark.group = f"sphere {shading}"
    pipe = sphere_pipe()
    ms = run(benchmark, pipe, sphere(n), shading, ROUNDS[n])
    benchmark.extra_info["fragments_per_s"] = pipe.stats["fragments"] / ms * 1e3
    benchmark.extra_info["llvmpipe_ms"] = LLVMPIPE_MS[n]
    benchmark.extra_info["speedup_vs_llvmpipe"] = round(LLVMPIPE_MS[n] / ms, 2)


@pytest.mark.parametrize("shading", ["unlit", "phong"])
def test_fill_100_large_triangles(benchmark, shading):
    benchmark.group = "fill"
    fragments = fill_fragments()
    ms = run(benchmark, fill_pipe(), fill_mesh(), shading, 20)
    reference = fragments / LLVMPIPE_FRAGMENTS_PER_S * 1e3
    benchmark.extra_info["fragments"] = fragments
    benchmark.extra_info["fragments_per_s"] = fragments / ms * 1e3
    benchmark.extra_info["llvmpipe_ms"] = round(reference, 2)
    benchmark.extra_info["speedup_vs_llvmpipe"] = round(reference / ms, 2)


@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("case", ["sphere 1M phong", "fill phong"])
def test_threads(benchmark, case, threads):
    if threads > numba.config.NUMBA_NUM_THREADS:
        pytest.skip(f"only {numba.config.NUMBA_NUM_THREADS} thread(s) available")
    benchmark.group = f"threads: {case}"
    if case.startswith("sphere"):
        pipe = sphere_pipe()
        pipe.threads = threads
        run(benchmark, pipe, sphere(1_000_000), "phong", 8)
    else:
        pipe = fill_pipe()
        pipe.threads = threads
        run(benchmark, pipe, fill_mesh(), "phong", 15)
    benchmark.extra_info["threads"] = threads


@pytest.mark.parametrize("n_lights", [1, 4, 16])
def test_phong_lights(benchmark, n_lights):
    """Per-pixel Phong (Blinn-Phong specular on, so the general lighting path) with 1, 4 and
    16 point and directional lights on the 1M-triangle sphere, against unlit."""
    benchmark.group = "lights: 1M sphere, Phong with specular"
    pipe = sphere_pipe()
    rng = np.random.default_rng(n_lights)
    lights = [rj.AmbientLight(0.05)]
    for i in range(n_lights):
        if i % 2 == 0:
            lights.append(rj.DirectionalLight(rng.normal(size=3) - (0, 0, 2), 0.5))
        else:
            lights.append(rj.PointLight(rng.normal(size=3) * 3 + (0, 0, 3), 0.5,
                                        attenuation=(1, 0, 0.05)))
    pipe.lights = lights
    mesh = sphere(1_000_000)
    material = rj.Material(diffuse=0.7, specular=0.4, shininess=32)
    pipe.draw(mesh, material, shading="phong")
    benchmark.pedantic(pipe.draw, args=(mesh, material), kwargs={"shading": "phong"},
                       setup=pipe.clear, rounds=5, iterations=1)
    ms = benchmark.stats.stats.median * 1e3
    unlit = sphere_pipe()
    unlit.draw(mesh, shading="unlit")
    import time
    times = []
    for _ in range(5):
        unlit.clear()
        start = time.perf_counter()
        unlit.draw(mesh, shading="unlit")
        times.append(time.perf_counter() - start)
    unlit_ms = float(np.median(times)) * 1e3
    benchmark.extra_info["ms"] = round(ms, 2)
    benchmark.extra_info["lights"] = n_lights
    benchmark.extra_info["unlit_ms"] = round(unlit_ms, 2)
    benchmark.extra_info["vs_unlit"] = round(ms / unlit_ms, 2)
    benchmark.extra_info["stage_ms"] = {k: round(v, 2) for k, v in pipe.stats["ms"].items()}
