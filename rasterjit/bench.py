"""The standard benchmark scenes, and the compact speed table ``rasterjit bench`` prints.

Owns the scenes the project's speed figures are measured on (``benchmarks/`` imports them,
so the CLI and the pytest-benchmark suite time the same frames): a Lambert-lit sphere of n
triangles covering about 58 % of the frame; the fill case, 100 large overlapping triangles
at random depths covering the frame about 12 times; random short lines; random stars for
the polygon fill. Sizes scale with the frame and are the suite's at 1920x1080.

``run`` times a compact set of them in this process, with Mesa's llvmpipe (``glpeer``)
measured in the same run where moderngl and EGL are available, its frames alternating with
ours round by round; ``TIMED`` says what one frame is (it goes into the JSON too). Figures
are medians over the rounds, after one untimed warm-up frame.
"""
import json
import os
import platform
import time

import numpy as np

W, H = 1920, 1080
TIMED = {
    "rasterjit": "Pipeline.draw of the whole mesh, the image left in pipe.color (host memory); "
                 "pipe.clear() runs before each frame, untimed (as in benchmarks/)",
    "llvmpipe": "clear colour and depth, draw, glFinish, glReadPixels of the RGBA8 colour "
                "buffer into host memory; mesh, matrices and uniforms uploaded once, untimed",
    "lines, polygons": "the rasterjit.draw calls over all segments or stars",
}


# --- scenes ---------------------------------------------------------------------------------
def sphere_pipe(width=W, height=H):
    """The sphere scene's pipeline: camera at z = 3, 40° field of view, scene ambient 0.1
    and one white directional light."""
    from . import AmbientLight, DirectionalLight, Pipeline, look_at, perspective
    pipe = Pipeline(width, height)
    pipe.view = look_at((0, 0, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = perspective(40, width / height, 0.5, 10)
    pipe.lights = [AmbientLight((0.1, 0.1, 0.1)), DirectionalLight((-1, -1, -1), (1, 1, 1))]
    return pipe


def sphere(n):
    """The UV sphere of about ``n`` triangles (radius 1.2) the sphere scene draws."""
    from .shapes import sphere_with_triangles
    return sphere_with_triangles(n, radius=1.2)


def fill_pipe(width=W, height=H):
    """The fill scene's pipeline: object x, y in pixels (ortho), lit as the sphere scene
    but with the light along the view axis."""
    from . import AmbientLight, DirectionalLight, Pipeline, ortho
    pipe = Pipeline(width, height)
    pipe.projection = ortho(0, width, height, 0, -1, 1)
    pipe.lights = [AmbientLight((0.1, 0.1, 0.1)), DirectionalLight((0, 0, -1), (1, 1, 1))]
    return pipe


def fill_mesh(width=W, height=H, n=100):
    """``n`` triangles of circumradius 466 px (at 1920 wide) at random depths: at
    1920x1080, ~25.7M fragments, ~12x the frame."""
    from . import Mesh
    s = width / W
    rng = np.random.default_rng(5)
    centre = rng.uniform((150 * s, 100 * height / H), (width - 150 * s, height - 100 * height / H),
                         (n, 2))
    angle = rng.uniform(0, 2 * np.pi, (n, 1)) + np.array([0, 2, 4]) * np.pi / 3
    x = centre[:, :1] + 466 * s * np.cos(angle)
    y = centre[:, 1:] + 466 * s * np.sin(angle)
    z = np.repeat(rng.uniform(-0.9, 0.9, (n, 1)), 3, axis=1)
    return Mesh(np.stack([x, y, z], axis=2).reshape(-1, 3), np.arange(3 * n).reshape(n, 3))


SIZED = {                  # the triangle-size cases: name -> (area in px at 1920x1080, count)
    "1 px": (1, 1_000_000),
    "10 px": (10, 1_000_000),
    "50 px": (50, 200_000),
    "10-500 px": ((10, 500), 40_000),
    "500 px": (500, 20_000),
    "5000 px": (5000, 2000),
    "100k px": (100_000, 100),
    "full screen": (2_000_000, 10),
}


def sized_triangles(n, area, width=W, height=H, seed=0):
    """The classic fill-rate test (Mesa's trispd, the "random triangles of 10-500 px" of
    the benchmark suites): ``n`` equilateral triangles of ``area`` px each (at 1920x1080;
    scaled with the frame), or of areas drawn uniformly from ``area = (lo, hi)``, at random
    orientations, centres and constant depths, with random opaque vertex colours, in
    pixel coordinates for ``fill_pipe``. A triangle lies inside the frame where its size
    allows; larger ones are centred so that they cover most of it."""
    from . import Mesh
    rng = np.random.default_rng(seed)
    scale = width * height / (W * H)
    if np.ndim(area) == 0:
        areas = np.full(n, float(area) * scale)
    else:
        areas = rng.uniform(area[0] * scale, area[1] * scale, n)
    radius = np.sqrt(areas * 4 / (3 * np.sqrt(3)))[:, None]   # circumradius of that area
    margin_x = np.minimum(radius, width / 2)
    margin_y = np.minimum(radius, height / 2)
    cx = margin_x + rng.uniform(0, 1, (n, 1)) * (width - 2 * margin_x)
    cy = margin_y + rng.uniform(0, 1, (n, 1)) * (height - 2 * margin_y)
    angle = rng.uniform(0, 2 * np.pi, (n, 1)) + np.array([0, 2, 4]) * np.pi / 3
    x = cx + radius * np.cos(angle)
    y = cy + radius * np.sin(angle)
    z = np.repeat(rng.uniform(-0.9, 0.9, (n, 1)), 3, axis=1)
    colors = np.c_[rng.uniform(0, 1, (3 * n, 3)), np.ones(3 * n)]
    return Mesh(np.stack([x, y, z], axis=2).reshape(-1, 3), np.arange(3 * n).reshape(n, 3),
                colors=colors)


def fill_fragments(width=W, height=H):
    """Fragments the fill scene rasterizes (every one, counted with depth test "always")."""
    pipe = fill_pipe(width, height)
    pipe.depth_func = "always"
    return pipe.draw(fill_mesh(width, height), shading="unlit")


def random_segments(width=W, height=H, n=100_000, length=50, seed=0):
    """(n, 4) int64 segments from random points, ``length`` px in random directions."""
    rng = np.random.default_rng(seed)
    x0 = rng.integers(0, width, n)
    y0 = rng.integers(0, height, n)
    angle = rng.uniform(0, 2 * np.pi, n)
    x1 = np.rint(x0 + length * np.cos(angle)).astype(np.int64)
    y1 = np.rint(y0 + length * np.sin(angle)).astype(np.int64)
    return np.stack([x0, y0, x1, y1], axis=1)


def random_stars(width=W, height=H, n=1000, vertices=32, seed=0):
    """``n`` stars of ``vertices`` points, outer radius R in [20, 120) px (at 1920 wide)
    alternating with R / 2."""
    rng = np.random.default_rng(seed)
    k = np.arange(vertices)
    s = width / W
    stars = []
    for _ in range(n):
        cx, cy = rng.uniform(0, width), rng.uniform(0, height)
        outer = rng.uniform(20, 120) * s
        angle = rng.uniform(0, 2 * np.pi) + k * 2 * np.pi / vertices
        radius = np.where(k % 2 == 0, outer, 0.5 * outer)
        stars.append(np.stack([cx + radius * np.cos(angle), cy + radius * np.sin(angle)], 1))
    return stars


# --- timing ---------------------------------------------------------------------------------
def median_ms(frames, rounds):
    """Median wall time in ms of each of ``frames`` ((frame, setup) pairs; ``setup`` may be
    None and runs untimed before its frame) over ``rounds``, after one warm-up call each.
    The frames take turns within every round, so on a shared machine a burst of load
    falls on all of them alike and the ratios stay fair."""
    for frame, setup in frames:
        if setup:
            setup()
        frame()
    times = [[] for _ in frames]
    for _ in range(rounds):
        for (frame, setup), out in zip(frames, times):
            if setup:
                setup()
            start = time.perf_counter()
            frame()
            out.append(time.perf_counter() - start)
    return [float(np.median(t)) * 1e3 for t in times]


def _mesh_case(name, pipe, mesh, fragments, rounds, peer):
    """Time ``pipe.draw(mesh)`` (Phong, i.e. Lambert per pixel here) and, with ``peer``,
    its llvmpipe twin, round by round in turn."""
    frames = [(lambda: pipe.draw(mesh, shading="phong"), pipe.clear)]
    if peer:
        from . import glpeer
        frames.append((glpeer.lit_frame(pipe, mesh).run, None))
    times = median_ms(frames, rounds)
    if fragments is None:
        fragments = pipe.stats["fragments"]    # passed the depth test in the last frame
    row = {"case": name, "ms": times[0], "triangles": mesh.n_faces, "fragments": int(fragments)}
    if peer:
        row["llvmpipe_ms"] = times[1]
    return row


def _draw_case(name, frame, rounds):
    written = frame()
    return {"case": name, "ms": median_ms([(frame, None)], rounds)[0], "triangles": 0,
            "fragments": int(written)}


def default_rounds(quick):
    """Frames timed per case unless told: 3 for ``quick``, else 7."""
    return 3 if quick else 7


def run(quick=False, width=W, height=H, rounds=None, peer=True):
    """Time the built-in cases; returns a list of rows (dicts): case, ms (median per
    frame), triangles, fragments, Mtris/s, Mfrags/s and, where llvmpipe ran, llvmpipe_ms
    and the speed-up. ``quick``: smaller meshes and line/star counts."""
    from . import draw
    rounds = rounds or default_rounds(quick)
    sizes = (10_000, 100_000) if quick else (100_000, 1_000_000)
    rows = []
    for n in sizes:
        label = f"{n // 1_000_000}M" if n >= 1_000_000 else f"{n // 1000}k"
        rows.append(_mesh_case(f"sphere {label} lit", sphere_pipe(width, height), sphere(n),
                               None, rounds, peer))
    rows.append(_mesh_case("fill 100 large", fill_pipe(width, height),
                           fill_mesh(width, height), fill_fragments(width, height), rounds, peer))
    n_lines = 10_000 if quick else 100_000
    segments = random_segments(width, height, n_lines)
    image = np.zeros((height, width, 3), np.uint8)
    rows.append(_draw_case(f"lines {n_lines // 1000}k", lambda: draw.lines(image, segments,
                                                                         (255, 255, 255)),
                           rounds))
    n_stars = 100 if quick else 1000
    stars = random_stars(width, height, n_stars)
    rows.append(_draw_case(f"polygons {n_stars} stars",
                           lambda: sum(draw.fill_polygon(image, s, (255, 128, 0)) for s in stars),
                           rounds))
    for row in rows:
        seconds = row["ms"] / 1e3
        row["mtris_per_s"] = row["triangles"] / seconds / 1e6 if row["triangles"] else None
        row["mfrags_per_s"] = row["fragments"] / seconds / 1e6
        if "llvmpipe_ms" in row:
            row["speedup_vs_llvmpipe"] = row["llvmpipe_ms"] / row["ms"]
    return rows


def machine():
    """CPU model, core count, Python, the thread count rasterjit uses and the 1-minute load
    average (the machine may be shared: figures are only comparable within one run)."""
    from ._jit import default_threads
    cpu = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f
                       if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    return {"cpu": cpu, "cores": os.cpu_count(), "threads": default_threads(),
            "python": platform.python_version(), "load_average": load}


def _figure(x):
    """A rate for the table: whole numbers from 100 up, else 3 significant digits."""
    return f"{x:.0f}" if x >= 100 else f"{x:.3g}"


def table(rows):
    """The rows as a fixed-width text table."""
    head = ("case", "ms/frame", "Mtris/s", "Mfrags/s", "llvmpipe ms", "vs llvmpipe")
    lines = []
    for row in rows:
        peer = "llvmpipe_ms" in row
        lines.append((row["case"], f"{row['ms']:.2f}",
                      _figure(row["mtris_per_s"]) if row["mtris_per_s"] else "-",
                      _figure(row["mfrags_per_s"]),
                      f"{row['llvmpipe_ms']:.2f}" if peer else "-",
                      f"{row['speedup_vs_llvmpipe']:.2f}x" if peer else "-"))
    widths = [max(len(r[i]) for r in [head] + lines) for i in range(len(head))]
    fmt = "  ".join(f"{{:<{w}}}" if i == 0 else f"{{:>{w}}}" for i, w in enumerate(widths))
    return "\n".join(fmt.format(*r) for r in [head] + lines)


def report(rows, peer_note, json_path=None, **settings):
    """The text printed by ``rasterjit bench`` (and the JSON file, when asked)."""
    info = machine()
    load = "" if info["load_average"] is None else f", load {info['load_average']:.2f}"
    text = (f"rasterjit bench: {info['cpu']}, {info['cores']} cores{load}, {info['threads']} "
            f"threads; {settings.get('width')}x{settings.get('height')}, median of "
            f"{settings.get('rounds')} frames\n{table(rows)}\n"
            f"vs llvmpipe: llvmpipe ms / rasterjit ms (> 1: rasterjit faster); {peer_note}")
    if json_path:
        with open(json_path, "w") as f:
            json.dump({"machine": info, "llvmpipe": peer_note, "settings": settings,
                       "timed": TIMED, "cases": rows}, f, indent=1)
    return text
