"""Texturing and blending in the pipeline at 1920x1080 (issue 5's speed cases).

* A full-screen quad, bilinear-textured (1024² RGBA) and alpha-blended "over" the previous
  frame, against the same quad untextured and opaque (``texture_cost``) and untextured and
  blended "over" (``texture_cost_same_blend``: the cost of the texture alone, both
  forward): 2.07M fragments, 4 texel reads each.
* The 1M-triangle sphere, Phong-lit, with a trilinear texture (8 texel reads a fragment)
  and with a bilinear one, against the same sphere untextured, all in one run; the
  "vs slowest" column and ``texture_cost`` (textured ms / untextured ms) compare them.

Run: ``python -m pytest benchmarks/bench_texturing.py --benchmark-only -q``.
"""
import numpy as np
import pytest

import rasterjit as rj

W, H = 1920, 1080
_CACHE = {}


def texture(filter):
    if filter not in _CACHE:
        rng = np.random.default_rng(1)
        image = rng.random((1024, 1024, 4)).astype(np.float32)
        image[..., 3] = 0.5 + 0.5 * image[..., 3]
        _CACHE[filter] = rj.Texture(image, filter=filter)
    return _CACHE[filter]


def screen_quad():
    v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float64)
    uvs = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    return rj.Mesh(v, [[0, 1, 2], [0, 2, 3]], uvs=uvs)


def record(benchmark, pipe, reads_per_fragment):
    ms = benchmark.stats.stats.median * 1e3
    fragments = pipe.stats["fragments"]
    benchmark.extra_info["ms"] = round(ms, 2)
    benchmark.extra_info["fragments"] = fragments
    benchmark.extra_info["fragments_per_s"] = fragments / ms * 1e3
    if reads_per_fragment:
        benchmark.extra_info["texels_per_s"] = reads_per_fragment * fragments / ms * 1e3
    benchmark.extra_info["stage_ms"] = {k: round(v, 2) for k, v in pipe.stats["ms"].items()}
    return ms


_QUAD = {}


@pytest.mark.parametrize("case", ["untextured-opaque", "untextured-over", "bilinear-over"])
def test_fullscreen_quad(benchmark, case):
    benchmark.group = "fullscreen quad 1920x1080"
    pipe = rj.Pipeline(W, H)
    quad = screen_quad()
    if case == "bilinear-over":
        args = dict(material=rj.Material(diffuse=1.0, texture=texture("bilinear")),
                    shading="unlit", blend="over", depth_write=False)
    elif case == "untextured-over":
        args = dict(material=rj.Material(diffuse=(1.0, 1.0, 1.0, 0.75)), shading="unlit",
                    blend="over", depth_write=False)
    else:
        args = dict(material=rj.Material(diffuse=1.0), shading="unlit", depth_write=False)
    pipe.draw(quad, **args)                                # warm the JIT and the buffers
    benchmark.pedantic(pipe.draw, args=(quad,), kwargs=args, rounds=15, iterations=1)
    ms = record(benchmark, pipe, 4 if case == "bilinear-over" else 0)
    _QUAD[case] = ms
    if case == "bilinear-over":
        for key, base in (("texture_cost", "untextured-opaque"),
                          ("texture_cost_same_blend", "untextured-over")):
            if base in _QUAD:
                benchmark.extra_info[key] = round(ms / _QUAD[base], 2)


_BASE = {}


@pytest.mark.parametrize("filter", [None, "bilinear", "trilinear"])
def test_sphere_1m_textured(benchmark, filter):
    benchmark.group = "sphere 1M phong textured"
    pipe = rj.Pipeline(W, H)
    pipe.view = rj.look_at((0, 0, 3), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(40, W / H, 0.5, 10)
    pipe.lights = [rj.AmbientLight((0.1, 0.1, 0.1)), rj.DirectionalLight((-1, -1, -1), (1, 1, 1))]
    if "sphere" not in _CACHE:
        _CACHE["sphere"] = rj.shapes.sphere_with_triangles(1_000_000, radius=1.2)
    mesh = _CACHE["sphere"]
    material = rj.Material(diffuse=1.0, texture=None if filter is None else texture(filter))
    pipe.draw(mesh, material)
    benchmark.pedantic(pipe.draw, args=(mesh, material), setup=pipe.clear, rounds=6,
                       iterations=1)
    ms = record(benchmark, pipe, {None: 0, "bilinear": 4, "trilinear": 8}[filter])
    if filter is None:
        _BASE["ms"] = ms
    elif "ms" in _BASE:
        benchmark.extra_info["texture_cost"] = round(ms / _BASE["ms"], 2)
