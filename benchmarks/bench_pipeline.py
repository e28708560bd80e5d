"""The 3-D pipeline at 1920x1080: lit and unlit spheres of 10k to 4M triangles, a fill case of
100 large triangles, and one thread against two, with Mesa's llvmpipe timed in the same run.

The scenes are ``rasterjit.bench``'s (the ``rasterjit bench`` command times the same
frames). Each size of sphere is one group ("sphere 100k": rasterjit unlit, rasterjit Phong
and llvmpipe, run one after the other), and so is the fill case, so summarize.py's "vs
slowest" column is the ratio to the peer measured in the same run. Our "phong" with one
directional light and the default black specular is Lambert per pixel; llvmpipe runs the
same Lambert per pixel in GLSL (rasterjit.glpeer, checked against us in
tests/test_opengl.py).

What is timed: rasterjit rows, ``Pipeline.draw`` (``pipe.clear()`` runs untimed before each
round); llvmpipe rows, a complete frame: clear colour and depth, draw, glFinish and
glReadPixels of the RGBA8 colour buffer into host memory (mesh and uniforms uploaded once).
The machine is shared, so llvmpipe rows also carry ``speedup_alternating``: both frames
timed again taking turns round by round, which keeps bursts of outside load out of the ratio.

Where llvmpipe cannot run here (no moderngl or no EGL), its rows are skipped with the reason
and rasterjit rows carry ``llvmpipe_ms_reference``: DESIGN.md's figures for this machine
kind (14 / 36 / 137 / 392 ms; fill: its fragments at 750 M fragments/s), not measured.
Run: ``python -m pytest benchmarks/bench_pipeline.py --benchmark-only -q``.
"""
import numba
import numpy as np
import pytest

import rasterjit as rj
from rasterjit import bench, glpeer
from rasterjit.bench import fill_mesh, fill_pipe, sphere_pipe

W, H = bench.W, bench.H
SIZES = (10_000, 100_000, 1_000_000, 4_000_000)
LABELS = {10_000: "10k", 100_000: "100k", 1_000_000: "1M", 4_000_000: "4M"}
LLVMPIPE_MS_REFERENCE = {10_000: 14.0, 100_000: 36.0, 1_000_000: 137.0, 4_000_000: 392.0}
LLVMPIPE_FRAGMENTS_PER_S_REFERENCE = 750e6
ROUNDS = {10_000: 20, 100_000: 15, 1_000_000: 8, 4_000_000: 5}
GL_MISSING = glpeer.available()        # None when llvmpipe runs here
_CACHE = {}                            # spheres by size, and the fill case's fragment count


def sphere(n):
    if n not in _CACHE:
        _CACHE[n] = bench.sphere(n)
    return _CACHE[n]


def fill_fragments():
    """Fragments the fill case rasterizes (all of them pass with depth test "always")."""
    if "fill" not in _CACHE:
        _CACHE["fill"] = bench.fill_fragments()
    return _CACHE["fill"]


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


def reference_fallback(benchmark, ms, reference_ms):
    """DESIGN.md's llvmpipe figure, labelled as such, only where llvmpipe was not measured."""
    if GL_MISSING:
        benchmark.extra_info["llvmpipe_ms_reference"] = round(reference_ms, 2)
        benchmark.extra_info["speedup_vs_reference"] = round(reference_ms / ms, 2)


def run_llvmpipe(benchmark, pipe, mesh, rounds, shading="phong", blend=None):
    """Time complete llvmpipe frames of the scene ``pipe`` draws with ``shading`` ("phong":
    ``glpeer.lit_frame``; "unlit", vertex colours: ``glpeer.unlit_frame``, blended "over"
    without depth writes when ``blend`` is "over"); returns the
    median ms and the fragments that passed llvmpipe's depth test (an occlusion query over
    the warm-up frame). ``pixels_differing``: pixels whose 8-bit colour differs by more
    than 1 from rasterjit's frame of the same scene (the peers must draw the same picture).
    ``speedup_alternating``: llvmpipe ms / rasterjit ms with the two frames taking turns
    (``rasterjit.bench.median_ms``)."""
    if GL_MISSING:
        pytest.skip(f"llvmpipe peer not measured: {GL_MISSING}")
    frame = (glpeer.lit_frame(pipe, mesh) if shading == "phong"
             else glpeer.unlit_frame(pipe, mesh, blend))
    state = {"blend": blend, "depth_write": False} if blend else {}
    query = frame.target.ctx.query(samples=True)
    frame.target.begin(frame.background)
    with query:
        frame.draw()
    frame.target.finish_and_read()                       # also compiles the shader variant
    pipe.clear()
    pipe.draw(mesh, shading=shading, **state)
    diff = np.abs(frame.target.color_array()[:, :, :3].astype(int) - pipe.to_array()).max(2)
    benchmark.pedantic(frame.run, rounds=rounds, iterations=1, warmup_rounds=1)
    ms = benchmark.stats.stats.median * 1e3
    benchmark.extra_info["ms"] = round(ms, 2)
    benchmark.extra_info["triangles_per_s"] = mesh.n_faces / ms * 1e3
    benchmark.extra_info["coverage"] = round(float((frame.target.depth_array() < 1).mean()), 4)
    benchmark.extra_info["pixels_differing"] = int((diff > 1).sum())
    benchmark.extra_info["renderer"] = glpeer.renderer()
    # the machine is shared: also time both frames taking turns round by round, so a burst
    # of load hits both alike; the ratio of these medians is the robust comparison
    ours, theirs = bench.median_ms([(lambda: pipe.draw(mesh, shading=shading, **state),
                                     pipe.clear),
                                    (frame.run, None)], rounds)
    benchmark.extra_info["alternating_ms"] = {f"rasterjit {shading}": round(ours, 2),
                                              "llvmpipe": round(theirs, 2)}
    benchmark.extra_info["speedup_alternating"] = round(theirs / ours, 2)
    return ms, query.samples


@pytest.mark.parametrize("renderer", ["unlit", "phong", "llvmpipe"])
@pytest.mark.parametrize("n", SIZES)
def test_sphere(benchmark, n, renderer):
    """rasterjit unlit and Phong (Lambert per pixel here), then llvmpipe with Lambert per
    pixel in GLSL (depth test less, no culling), one size after the other."""
    benchmark.group = f"sphere {LABELS[n]}"
    pipe = sphere_pipe()
    if renderer == "llvmpipe":
        ms, fragments = run_llvmpipe(benchmark, pipe, sphere(n), ROUNDS[n])
    else:
        ms = run(benchmark, pipe, sphere(n), renderer, ROUNDS[n])
        fragments = pipe.stats["fragments"]
        reference_fallback(benchmark, ms, LLVMPIPE_MS_REFERENCE[n])
    benchmark.extra_info["fragments_per_s"] = fragments / ms * 1e3


@pytest.mark.parametrize("renderer", ["unlit", "phong", "llvmpipe"])
def test_fill_100_large_triangles(benchmark, renderer):
    """Fragments are the ones rasterized (depth test "always" counts them), for all rows."""
    benchmark.group = "fill"
    fragments = fill_fragments()
    if renderer == "llvmpipe":
        ms, _ = run_llvmpipe(benchmark, fill_pipe(), fill_mesh(), 20)
    else:
        ms = run(benchmark, fill_pipe(), fill_mesh(), renderer, 20)
        reference_fallback(benchmark, ms, fragments / LLVMPIPE_FRAGMENTS_PER_S_REFERENCE * 1e3)
    benchmark.extra_info["fragments"] = fragments
    benchmark.extra_info["fragments_per_s"] = fragments / ms * 1e3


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


def small_objects():
    """100 spheres of 200 triangles (radius 0.1, about 100 px across) on a 10x10 grid in the
    sphere scene's frame: their model matrices, and the same triangles as one mesh."""
    ball = rj.shapes.sphere_with_triangles(200, radius=0.1)
    models = [rj.translate(x, y, 0.0) for x in np.linspace(-1.8, 1.8, 10)
              for y in np.linspace(-0.95, 0.95, 10)]
    n = ball.n_vertices
    merged = rj.Mesh(np.concatenate([ball.vertices + m[:3, 3] for m in models]),
                     np.concatenate([ball.faces + i * n for i in range(len(models))]),
                     normals=np.tile(ball.normals, (len(models), 1)))
    return ball, models, merged


def llvmpipe_draws(pipe, ball, models):
    """The llvmpipe twin of the 100 draws: one uploaded mesh drawn once per model matrix
    (the matrices are uniforms set before each draw, as a GL application sets them per
    object), in a complete frame (clear, draws, glFinish, readback)."""
    frame = glpeer.lit_frame(pipe, ball)

    def run():
        frame.target.begin(frame.background)
        for model in models:
            frame.mesh.set_camera(pipe.projection, pipe.view, model)
            frame.mesh.draw()
        frame.target.finish_and_read()
    return frame, run


@pytest.mark.parametrize("draws", ["100 draws", "100 copies, one draw", "one merged draw",
                                   "llvmpipe, 100 draws"])
def test_many_small_objects(benchmark, draws):
    """A scene of many small objects, Phong: one draw per object (placed by its model
    matrix); one draw of the 100 copies (``model`` an (N, 4, 4) stack, the same image); the
    same 20k triangles merged into one mesh, so the difference is what 100 draws cost beyond
    their triangles (a draw works on the bands of rows its triangles touch, not on the whole
    1920x1080 frame); and llvmpipe's 100 draws in the same run (``speedup_alternating``:
    llvmpipe ms / our 100 draws, and / our one draw of the copies, the frames taking
    turns)."""
    benchmark.group = "many small objects: 100 spheres of 200 triangles"
    pipe = sphere_pipe()
    ball, models, merged = small_objects()

    def ours():
        for model in models:
            pipe.draw(ball, model=model, shading="phong")
    if draws == "llvmpipe, 100 draws":
        if GL_MISSING:
            pytest.skip(f"llvmpipe peer not measured: {GL_MISSING}")
        frame, run_gl = llvmpipe_draws(pipe, ball, models)
        run_gl()
        pipe.clear()
        ours()
        diff = np.abs(frame.target.color_array()[:, :, :3].astype(int) - pipe.to_array()).max(2)
        benchmark.pedantic(run_gl, rounds=15, iterations=1, warmup_rounds=1)
        stack = np.array(models)
        mine, copies, theirs = bench.median_ms(
            [(ours, pipe.clear), (lambda: pipe.draw(ball, model=stack, shading="phong"),
                                  pipe.clear), (run_gl, None)], 15)
        benchmark.extra_info["pixels_differing"] = int((diff > 1).sum())
        benchmark.extra_info["renderer"] = glpeer.renderer()
        benchmark.extra_info["alternating_ms"] = {"rasterjit 100 draws": round(mine, 2),
                                                  "rasterjit 100 copies, one draw":
                                                  round(copies, 2), "llvmpipe": round(theirs, 2)}
        benchmark.extra_info["speedup_alternating"] = round(theirs / mine, 2)
        benchmark.extra_info["speedup_alternating_copies"] = round(theirs / copies, 2)
        benchmark.extra_info["ms"] = round(benchmark.stats.stats.median * 1e3, 2)
        benchmark.extra_info["coverage"] = round(float((frame.target.depth_array() < 1).mean()),
                                                 4)
        return
    if draws == "100 draws":
        frame = ours
    elif draws == "100 copies, one draw":
        stack = np.array(models)

        def frame():
            pipe.draw(ball, model=stack, shading="phong")
        frame()
        image = pipe.color.copy()
        pipe.clear()
        ours()
        assert np.array_equal(image, pipe.color)       # the same image as the 100 draws
    else:
        def frame():
            pipe.draw(merged, shading="phong")
    frame()
    benchmark.pedantic(frame, setup=pipe.clear, rounds=15, iterations=1)
    ms = benchmark.stats.stats.median * 1e3
    benchmark.extra_info["ms"] = round(ms, 2)
    benchmark.extra_info["draws"] = len(models) if draws == "100 draws" else 1
    benchmark.extra_info["triangles_per_s"] = merged.n_faces / ms * 1e3
    benchmark.extra_info["coverage"] = round(float((pipe.depth < 1).mean()), 4)


def test_draw_overhead(benchmark):
    """The fixed cost of a draw: 100 draws of one triangle a few pixels across, each at its
    own place in the 1920x1080 sphere scene (Phong, two threads), so almost all of it is
    the per-draw set-up (Python, kernel dispatch) and not pixels. ``us_per_draw`` is the
    median frame over 100."""
    benchmark.group = "draw overhead"
    pipe = sphere_pipe()
    tri = rj.Mesh([[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0]], [[0, 1, 2]],
                  normals=[[0, 0, 1]] * 3)
    models = [rj.translate(x, y, 0.0) for x in np.linspace(-1.8, 1.8, 10)
              for y in np.linspace(-0.95, 0.95, 10)]

    def frame():
        for model in models:
            pipe.draw(tri, model=model, shading="phong")
    frame()
    assert (pipe.depth < 1).sum() >= len(models)        # every triangle reached pixels
    benchmark.pedantic(frame, setup=pipe.clear, rounds=30, iterations=1)
    benchmark.extra_info["us_per_draw"] = round(benchmark.stats.stats.median * 1e4, 1)
