"""The malformed-file corpus (tests/data/make_malformed.py, files in tests/data/malformed/).

Every reader (OBJ, PLY ascii / binary little- and big-endian, STL ascii / binary, OFF, scene
TOML) refuses every broken file with an error of the ``rasterjit.errors`` hierarchy whose
message names the file and matches the problem, within a generous time bound (a hang or a
walk over a claimed 10**12 records would blow it) and with traced memory bounded by a small
constant plus a small multiple of the file size (nothing is allocated in proportion to a
lying count). The quirks in tests/data/quirks/ (byte-order marks, CR line ends, Latin-1
comments) load as the clean square they encode.
"""
import importlib.util
import os
import re
import sys
import time
import tracemalloc

import numpy as np
import pytest

import rasterjit as rj
from rasterjit.io import load_scene, parse_scene, render_scene

HERE = os.path.dirname(os.path.abspath(__file__))
_spec = importlib.util.spec_from_file_location(
    "make_malformed", os.path.join(HERE, "data", "make_malformed.py"))
corpus = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(corpus)

MALFORMED = corpus.malformed_cases()
QUIRKS = corpus.quirk_cases()
SECONDS = 2.0               # per file; the slowest takes milliseconds once kernels are loaded
FIXED_BYTES = 4 << 20       # traced-memory allowance (a scene renders a small sphere)

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def read(path):
    if path.endswith(".toml"):
        return render_scene(load_scene(path))
    return rj.load_mesh(path)


@pytest.fixture(scope="module")
def mesh_kernels():
    """Load (or, with a cold cache, compile) the readers' kernels once, so that the timings
    below measure reading."""
    for name in ("ply_crlf.ply", "obj_crlf.obj", "off_bom.off", "stl_crlf.stl"):
        read(os.path.join(corpus.QUIRKS, name))
    for name in ("ply_le_index_variable_past_end.ply", "ply_ascii_truncated.ply"):
        with pytest.raises(rj.MeshFileError):
            read(os.path.join(corpus.MALFORMED, name))


@pytest.fixture(scope="module")
def scene_kernels(mesh_kernels):
    """The same for scenes: the pipeline's kernels and the 2-D kernels their layers use."""
    read(os.path.join(corpus.QUIRKS, "scene_crlf.toml"))
    image = np.zeros((4, 4, 4), np.float32)
    rj.draw.lines(image, [[0, 0, 3, 3]], 1.0)
    rj.draw.fill_polygon(image, [[0, 0], [3, 0], [0, 3]], 1.0)


def test_corpus_matches_its_generator():
    for folder, cases in ((corpus.MALFORMED, MALFORMED), (corpus.QUIRKS, QUIRKS)):
        assert sorted(os.listdir(folder)) == sorted(name for name, _, _ in cases)
        for name, data, _ in cases:
            with open(os.path.join(folder, name), "rb") as f:
                assert f.read() == data, f"{name} is stale: run tests/data/make_malformed.py"
    assert len({name for name, _, _ in MALFORMED + QUIRKS}) == len(MALFORMED) + len(QUIRKS)


def test_corpus_covers_every_reader():
    prefixes = {}
    for name, _, _ in MALFORMED:
        kind = name.split("_")[0] + ("_" + name.split("_")[1] if name.startswith("ply_") else "")
        prefixes[kind] = prefixes.get(kind, 0) + 1
    for kind in ("obj", "ply_ascii", "ply_le", "ply_be", "stl", "off", "scene"):
        assert prefixes.get(kind, 0) >= 20, (kind, prefixes)
    assert any(n.startswith("stl_binary") for n, _, _ in MALFORMED)
    assert any(n.startswith("stl_ascii") for n, _, _ in MALFORMED)


def check_refused(name, data, pattern):
    path = os.path.join(corpus.MALFORMED, name)
    error = rj.SceneError if name.endswith(".toml") else rj.MeshFileError
    tracemalloc.start()
    start = time.perf_counter()
    try:
        with pytest.raises(error) as info:
            read(path)
    finally:
        seconds = time.perf_counter() - start
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    exc = info.value
    message = str(exc)
    assert isinstance(exc, (rj.RasterjitError, ValueError))
    assert name in message, message
    assert re.search(pattern, message, re.S), f"{message!r} does not match {pattern!r}"
    assert os.path.basename(exc.path) == name
    assert exc.line is None or (isinstance(exc.line, int) and exc.line >= 1)
    line = re.search(r", (?:header )?line (\d+)", message)
    if line and not name.endswith(".toml"):
        assert exc.line == int(line.group(1))
    assert seconds < SECONDS
    assert peak < FIXED_BYTES + 64 * len(data), f"{peak} bytes traced for {len(data)} bytes"


MESHES = [case for case in MALFORMED if not case[0].endswith(".toml")]
SCENES = [case for case in MALFORMED if case[0].endswith(".toml")]


@pytest.mark.parametrize("name,data,pattern", MESHES, ids=[c[0] for c in MESHES])
def test_malformed_mesh_file_is_refused_clearly(name, data, pattern, mesh_kernels):
    check_refused(name, data, pattern)


@pytest.mark.parametrize("name,data,pattern", SCENES, ids=[c[0] for c in SCENES])
def test_malformed_scene_file_is_refused_clearly(name, data, pattern, scene_kernels):
    check_refused(name, data, pattern)


SQUARE = np.array(corpus.SQUARE, np.float32)


MESH_QUIRKS = [case for case in QUIRKS if not case[0].endswith(".toml")]
SCENE_QUIRKS = [case for case in QUIRKS if case[0].endswith(".toml")]


@pytest.mark.parametrize("name,data,shape", MESH_QUIRKS, ids=[c[0] for c in MESH_QUIRKS])
def test_mesh_quirk_loads(name, data, shape):
    mesh = read(os.path.join(corpus.QUIRKS, name))
    assert (mesh.n_vertices, mesh.n_faces) == shape
    np.testing.assert_array_equal(mesh.vertices, SQUARE)
    np.testing.assert_array_equal(mesh.faces, corpus.TRIS)


@pytest.mark.parametrize("name", [c[0] for c in SCENE_QUIRKS])
def test_scene_quirk_renders_as_the_plain_scene(name):
    plain = parse_scene(tomllib.loads(corpus.SCENE), "plain")
    np.testing.assert_array_equal(read(os.path.join(corpus.QUIRKS, name)), render_scene(plain))


def test_huge_header_without_end(tmp_path):
    """A PLY header longer than the reader looks (1 MiB of comments) is refused at once."""
    path = tmp_path / "long.ply"
    path.write_bytes(b"ply\nformat ascii 1.0\n" + b"comment " + b"x" * (1 << 20) + b"\n")
    with pytest.raises(rj.MeshFileError, match="long.ply: no 'end_header' within"):
        rj.load_mesh(str(path))
