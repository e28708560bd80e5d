"""The error hierarchy (rasterjit.errors) and the resource limits (the memory budget).

Every deliberate error of the public API is a ``RasterjitError`` that is also a ValueError or
TypeError (checked over the source and on a sample of bad calls). Framebuffers, textures
(arrays and files), meshes, procedural shapes, polygon masks and a draw's work buffers that
would exceed the memory budget are refused with a ResourceLimitError before anything is
allocated: the checks run in well under a second and trace far less memory than the
refused request.
"""
import ast
import os
import struct
import tracemalloc
import zlib

import numpy as np
import pytest

import rasterjit as rj
from rasterjit import _validate
from rasterjit.errors import (FileFormatError, InputError, InputTypeError, MeshFileError,
                              MeshFormatError, RasterjitError, ResourceLimitError, SceneError)

PACKAGE = os.path.dirname(os.path.abspath(rj.__file__))
TRACED_LIMIT = 1 << 20        # bytes a refused request may trace (the requests are >= 1 GiB)


# --- the hierarchy ---------------------------------------------------------------------------
def test_hierarchy():
    assert issubclass(InputError, RasterjitError) and issubclass(InputError, ValueError)
    assert issubclass(InputTypeError, RasterjitError) and issubclass(InputTypeError, TypeError)
    for cls in (FileFormatError, MeshFileError, SceneError, ResourceLimitError):
        assert issubclass(cls, InputError)
    assert issubclass(MeshFileError, FileFormatError) and issubclass(SceneError, FileFormatError)
    assert MeshFormatError is MeshFileError
    assert rj.io.SceneError is SceneError and rj.io.MeshFormatError is MeshFileError
    exc = MeshFileError("m.obj, line 3: bad", path="m.obj", line=3)
    assert (exc.path, exc.line, str(exc)) == ("m.obj", 3, "m.obj, line 3: bad")


# Raises of built-in ValueError/TypeError that never leave the module (caught right away).
INTERNAL_RAISES = {("io/obj.py", "parse")}


def _builtin_raises(tree):
    """(function name, line) of each ``raise ValueError(...)`` / ``TypeError(...)`` and of
    each ``return ValueError(...)``."""
    found = []

    def visit(node, func):
        for child in ast.iter_child_nodes(node):
            name = child.name if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)) \
                else func
            value = child.exc if isinstance(child, ast.Raise) else \
                child.value if isinstance(child, ast.Return) else None
            if isinstance(value, ast.Call) and isinstance(value.func, ast.Name) and \
                    value.func.id in ("ValueError", "TypeError"):
                found.append((func, child.lineno))
            visit(child, name)

    visit(tree, None)
    return found


def test_no_builtin_errors_outside_the_hierarchy():
    strays = []
    for folder, _, files in os.walk(PACKAGE):
        for file in files:
            if not file.endswith(".py"):
                continue
            path = os.path.join(folder, file)
            rel = os.path.relpath(path, PACKAGE).replace(os.sep, "/")
            with open(path, encoding="utf-8") as f:
                tree = ast.parse(f.read())
            strays += [(rel, func, line) for func, line in _builtin_raises(tree)
                       if (rel, func) not in INTERNAL_RAISES]
    assert not strays, f"raise InputError / InputTypeError instead: {strays}"


BAD_CALLS = [
    (lambda: rj.draw.line(0, 0, "1", 1), InputTypeError, "x1"),
    (lambda: rj.draw.line(0, 0, 2 ** 40, 1), InputError, "x1"),
    (lambda: rj.draw.lines(np.zeros((4, 4), np.int16), [[0, 0, 1, 1]], 1), InputTypeError,
     "dtype"),
    (lambda: rj.draw.fill_polygon(np.zeros((4, 4)), [[0, 0], [1, 0], [0, 1]], 1),
     InputTypeError, "image"),
    (lambda: rj.draw.polygon_mask([[0, 0], [np.nan, 0], [0, 1]], 4, 4), InputError, "finite"),
    (lambda: rj.draw.flood_fill(np.zeros((4, 4), np.uint8), (9, 0), 1), InputError, "seed"),
    (lambda: rj.draw.triangulate([[0, 0], [1, 0]]), InputError, "points"),
    (lambda: rj.Mesh([[0, 0, np.inf]], []), InputError, "vertices"),
    (lambda: rj.Mesh([[0, 0, 0]] * 3, [[0, 1, 3]]), InputError, "faces"),
    (lambda: rj.Mesh([[0, 0, 0]] * 3, np.array([[True, True, True]])), InputTypeError, "bool"),
    (lambda: rj.Pipeline(0, 10), InputError, "width"),
    (lambda: rj.Pipeline(10, 10).draw("mesh"), InputTypeError, "mesh"),
    (lambda: rj.Texture(np.zeros((2, 2), np.int64)), InputTypeError, "dtype"),
    (lambda: rj.look_at((0, 0, 1), (0, 0, 1), (0, 1, 0)), InputError, "target"),
    (lambda: rj.perspective(45, 1, -1, 10), InputError, "near"),
    (lambda: rj.Material(shininess="shiny"), InputTypeError, "shininess"),
    (lambda: rj.DirectionalLight((0, 0, 0)), InputError, "direction"),
    (lambda: rj.shapes.sphere(segments=2), InputError, "segments"),
    (lambda: rj.load_mesh("mesh.fbx"), InputError, "format"),
]


@pytest.mark.parametrize("call,cls,word", BAD_CALLS, ids=range(len(BAD_CALLS)))
def test_bad_calls_raise_the_hierarchy(call, cls, word):
    with pytest.raises(cls, match=word):
        call()


# --- the budget ------------------------------------------------------------------------------
def test_budget_default_and_override(monkeypatch):
    monkeypatch.delenv(_validate.BUDGET_ENV, raising=False)
    physical = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    assert _validate.memory_budget() == int(physical * _validate.BUDGET_FRACTION)
    for text, value in (("12345", 12345), ("4G", 4 << 30), ("512m", 512 << 20), (" 3K ", 3072)):
        monkeypatch.setenv(_validate.BUDGET_ENV, text)
        assert _validate.memory_budget() == value
    for text in ("lots", "4GB", "-5", "1.5G"):
        monkeypatch.setenv(_validate.BUDGET_ENV, text)
        with pytest.raises(InputError, match=_validate.BUDGET_ENV):
            _validate.memory_budget()


def refused(call, match, traced=TRACED_LIMIT):
    """Run ``call``, expecting a ResourceLimitError matching ``match``, with less than
    ``traced`` bytes of traced memory; returns the error."""
    tracemalloc.start()
    try:
        with pytest.raises(ResourceLimitError, match=match) as info:
            call()
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert peak < traced, f"{peak} bytes traced before refusing"
    exc = info.value
    if exc.needed is not None:          # None: Pillow's own limit (the size stays unknown)
        assert exc.needed > exc.budget > 0
        assert "memory budget" in str(exc)
    return exc


def test_framebuffer_limits(monkeypatch):
    monkeypatch.delenv(_validate.BUDGET_ENV, raising=False)
    with pytest.raises(InputError, match="width must be <= 65536, got 100000"):
        rj.Pipeline(100000, 100000)
    exc = refused(lambda: rj.Pipeline(65536, 65536), "65536x65536 framebuffer")
    assert exc.needed == 65536 * 65536 * 24
    monkeypatch.setenv(_validate.BUDGET_ENV, "1M")
    refused(lambda: rj.Framebuffer(256, 256), r"256x256 framebuffer .* 1\.0 MiB")
    assert rj.Pipeline(128, 128).color.shape == (128, 128, 4)       # 384 KiB fits


def test_texture_array_limits(monkeypatch):
    monkeypatch.delenv(_validate.BUDGET_ENV, raising=False)
    huge = np.broadcast_to(np.zeros((1, 1), np.uint8), (100000, 100000))
    refused(lambda: rj.Texture(huge), "100000x100000 texture")
    monkeypatch.setenv(_validate.BUDGET_ENV, str(48 * 100 * 100))
    image = np.zeros((100, 100, 3), np.uint8)
    assert rj.Texture(image, filter="bilinear").width == 100
    refused(lambda: rj.Texture(image, filter="trilinear"), "100x100 texture")


def png_bytes(width, height):
    """A PNG whose header claims width x height (8-bit grey) with one tiny data chunk."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + \
            struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    header = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header)
            + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b""))


def test_texture_file_limits(tmp_path, monkeypatch):
    monkeypatch.delenv(_validate.BUDGET_ENV, raising=False)
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(png_bytes(60000, 60000))            # 3.6e9 pixels in 80 bytes
    refused(lambda: rj.Texture(str(bomb)), "bomb.png")
    big = tmp_path / "big.png"
    big.write_bytes(png_bytes(4000, 4000))
    monkeypatch.setenv(_validate.BUDGET_ENV, "64M")
    refused(lambda: rj.Texture(str(big)), "4000x4000 texture")


def test_mesh_limits(monkeypatch):
    monkeypatch.delenv(_validate.BUDGET_ENV, raising=False)
    rows = 10 ** 10                                      # views: no memory behind them
    refused(lambda: rj.Mesh(np.broadcast_to(np.zeros(3), (rows, 3)), np.zeros((0, 3), int)),
            f"vertices of {rows} rows")
    refused(lambda: rj.Mesh(np.zeros((3, 3)), np.broadcast_to(np.arange(3), (rows, 3))),
            f"faces of {rows} rows")


@pytest.mark.parametrize("call,name", [
    (lambda: rj.shapes.sphere(segments=10 ** 6, rings=10 ** 6), "sphere"),
    (lambda: rj.shapes.sphere_with_triangles(10 ** 12), "sphere"),
    (lambda: rj.shapes.torus(segments=10 ** 6, rings=10 ** 6), "torus"),
    (lambda: rj.shapes.plane(nx=10 ** 6, nz=10 ** 6), "plane"),
    (lambda: rj.shapes.grid(1, 1, 10 ** 6, 10 ** 6), "grid"),
    (lambda: rj.shapes.cylinder(segments=10 ** 11), "cylinder"),
])
def test_shape_limits(call, name, monkeypatch):
    monkeypatch.delenv(_validate.BUDGET_ENV, raising=False)
    refused(call, f"shapes.{name} with")


def test_polygon_mask_limit(monkeypatch):
    monkeypatch.delenv(_validate.BUDGET_ENV, raising=False)
    refused(lambda: rj.draw.polygon_mask([[0, 0], [5, 0], [0, 5]], 10 ** 6, 10 ** 6),
            "1000000x1000000 polygon mask")


def camera(pipe):
    pipe.projection = rj.perspective(45, 1, 0.1, 10)
    pipe.view = rj.look_at((0, 0, 3), (0, 0, 0), (0, 1, 0))
    return pipe


def test_draw_buffers_limit(monkeypatch):
    """The work buffers of a draw never exceed the budget: the draw is refused before the
    buffer that would, and before anything is written to the framebuffer."""
    monkeypatch.delenv(_validate.BUDGET_ENV, raising=False)
    mesh = rj.shapes.sphere_with_triangles(100_000)
    camera(rj.Pipeline(8, 8)).draw(rj.shapes.cube(), shading="unlit")     # kernels loaded
    pipe = camera(rj.Pipeline(64, 64, background=(0.25, 0.5, 0.75)))
    monkeypatch.setenv(_validate.BUDGET_ENV, "4M")
    refused(lambda: pipe.draw(mesh, shading="unlit"), "drawing .* 99856 triangles",
            traced=(4 << 20) + TRACED_LIMIT)
    assert (pipe.color == np.float32([0.25, 0.5, 0.75, 1.0])).all()     # nothing drawn
    monkeypatch.delenv(_validate.BUDGET_ENV)
    pipe.draw(mesh, shading="unlit")
    assert (pipe.depth < 1).sum() > 1000
