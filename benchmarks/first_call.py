"""First-call latency of every public 2-D function, in fresh processes, cold and warm cache.

Run: ``python benchmarks/first_call.py [--out benchmarks/results/first_call.json]``.

For each function a new interpreter imports rasterjit and calls it once on a small input;
"cold" uses an empty ``NUMBA_CACHE_DIR`` (everything the call needs is compiled), "warm" runs
the same process again against the cache the cold run left. Import time is reported apart.
Both may write and read Python's bytecode cache (``PYTHONDONTWRITEBYTECODE`` is dropped for
them), as an installed package has its bytecode compiled at install time: without it every
edited module of a source checkout is compiled again on each import (0.1 s here).

The first kernel a process loads makes Numba load its CPU target, and with it
``numba.np.arraymath``, which imports ``scipy.linalg`` when SciPy is installed (to find a
BLAS): that import is part of every first call here; ``scipy_linalg_import_s`` says what it
costs on its own (absent without SciPy: then the first call is that much faster).
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile

CALLS = {
    "import rasterjit": "pass",
    "draw.line": "rj.draw.line(0, 0, 40, 17)",
    "draw.lines": "rj.draw.lines(np.zeros((64, 64, 3), np.uint8), [(0, 0, 63, 20)], (255, 0, 0))",
    "draw.fill_polygon": "rj.draw.fill_polygon(np.zeros((64, 64, 3), np.uint8), "
                         "[(2, 2), (60, 9), (30, 50)], (0, 255, 0))",
    "draw.polygon_mask": "rj.draw.polygon_mask([(2, 2), (60, 9), (30, 50)], 64, 64)",
    "draw.flood_fill": "rj.draw.flood_fill(np.zeros((64, 64, 3), np.uint8), (3, 3), (9, 9, 9))",
    "draw.boundary_fill": "rj.draw.boundary_fill(np.zeros((64, 64, 3), np.uint8), (3, 3), "
                          "(9, 9, 9), (255, 255, 255))",
    "draw.triangulate": "rj.draw.triangulate(np.array([(0, 0), (4, 0), (4, 4), (2, 1), (0, 4)], float))",
    "draw.fill_triangle": "rj.draw.fill_triangle(np.zeros((64, 64, 3), np.uint8), "
                          "[(2, 2), (60, 9), (30, 50)], [(255, 0, 0), (0, 255, 0), (0, 0, 255)])",
    "draw.barycentric": "rj.draw.barycentric((1, 1), (0, 0), (4, 0), (0, 4))",
    "Pipeline.draw (unlit)": "p = rj.Pipeline(64, 48); p.draw(rj.shapes.sphere(), shading='unlit')",
    "Pipeline.draw (phong)": "p = rj.Pipeline(64, 48); p.lights = [rj.DirectionalLight()]; "
                             "p.draw(rj.shapes.sphere(), shading='phong')",
    "Pipeline.draw (unlit, blended)": "p = rj.Pipeline(64, 48); p.draw(rj.shapes.sphere(), "
                                      "rj.Material(diffuse=(1, 1, 1, 0.5)), shading='unlit', "
                                      "blend='over')",
    "Pipeline.draw (phong, blended)": "p = rj.Pipeline(64, 48); "
                                      "p.lights = [rj.DirectionalLight()]; "
                                      "p.draw(rj.shapes.sphere(), "
                                      "rj.Material(diffuse=(1, 1, 1, 0.5)), "
                                      "shading='phong', blend='over')",
    "frame: 100k sphere": "p = rj.Pipeline(1920, 1080); p.view = rj.look_at((0, 0, 3), (0, 0, 0), "
                          "(0, 1, 0)); p.projection = rj.perspective(40, 1920 / 1080, 0.5, 10); "
                          "p.lights = [rj.DirectionalLight()]; "
                          "p.draw(rj.shapes.sphere_with_triangles(100_000, radius=1.2))",
}

PROGRAM = """
import time
t0 = time.perf_counter()
import numpy as np
import rasterjit as rj
t1 = time.perf_counter()
{call}
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


SCIPY_PROGRAM = """
import time
import numpy
t0 = time.perf_counter()
import scipy.linalg
print(time.perf_counter() - t0)
"""


def run(call, cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    out = subprocess.run([sys.executable, "-c", PROGRAM.format(call=call)], env=env,
                         capture_output=True, text=True, check=True)
    import_s, call_s = (float(x) for x in out.stdout.split())
    return import_s, call_s


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", help="write the results as JSON here")
    args = parser.parse_args()
    rows = []
    for name, call in CALLS.items():
        with tempfile.TemporaryDirectory() as cache:
            cold_import, cold = run(call, cache)
            warm_import, warm = run(call, cache)
        rows.append({"function": name, "cold_s": cold, "warm_s": warm,
                     "import_cold_s": cold_import, "import_warm_s": warm_import})
        print(f"{name:30s} cold {cold * 1e3:8.1f} ms   warm {warm * 1e3:7.1f} ms   "
              f"(import {warm_import * 1e3:.0f} ms; with it {(warm_import + warm) * 1e3:.0f} ms)",
              flush=True)
    scipy = subprocess.run([sys.executable, "-c", SCIPY_PROGRAM], capture_output=True,
                           text=True)
    scipy_s = float(scipy.stdout) if scipy.returncode == 0 else None
    print("import scipy.linalg: " + ("not installed" if scipy_s is None
                                     else f"{scipy_s * 1e3:.0f} ms"))
    if args.out:
        meta = {"machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(),
                "python": platform.python_version(), "scipy_linalg_import_s": scipy_s}
        with open(args.out, "w") as f:
            json.dump({"machine": meta, "results": rows}, f, indent=1)


if __name__ == "__main__":
    main()
