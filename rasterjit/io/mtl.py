"""Wavefront MTL material libraries, and OBJ models as (mesh, material) parts.

Owns reading ``.mtl`` files into :class:`~rasterjit.Material` objects and splitting an OBJ
mesh by its ``usemtl`` materials (:func:`load_parts`). The OBJ reader (``obj.py``) records
the ``mtllib`` names and each triangle's material; this module makes them render.

Statements read (Wavefront's MTL spec; others are ignored, as most viewers do): ``newmtl``,
``Ka``, ``Kd``, ``Ks``, ``Ke``, ``Ns`` (the specular exponent, kept as the Blinn-Phong
shininess), ``d`` (opacity) or ``Tr`` (transparency, 1 − d), ``illum`` (0 and 1 turn the
specular term off), and ``map_Kd`` with its ``-clamp on|off`` option (other options are
skipped with their arguments). The ``map_Kd`` image is a colour texture: it is decoded
from sRGB, filtered trilinearly, and multiplies ``Kd`` ("modulate"). Paths are relative to
the ``.mtl`` file. A ``Ka`` of exactly ``Kd`` (or none) lets the ambient colour follow the
texture and vertex colours. Colour values outside 0..1 are clamped.
"""
import os

import numpy as np

from ..material import Material
from ..texture import Texture
from ..errors import MeshFileError
from .meshes import load_mesh

# map_Kd options and how many arguments each takes (MTL spec, "Options for texture maps")
MAP_OPTIONS = {"-blendu": 1, "-blendv": 1, "-bm": 1, "-boost": 1, "-cc": 1, "-clamp": 1,
               "-imfchan": 1, "-mm": 2, "-o": 3, "-s": 3, "-t": 3, "-texres": 1}


def read_mtl(path):
    """The materials of the MTL file at ``path`` as a dict {name: Material}, in file order.
    Raises FileNotFoundError, or MeshFileError naming the file and line."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"material library not found: {path}")
    with open(path, "rb") as f:
        text = f.read().decode("utf-8", errors="replace")
    base = os.path.dirname(os.path.abspath(path))
    entries, current = {}, None
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        key, _, rest = line.partition(" ")
        rest = rest.strip()
        where = f"{path}:{number}"
        if key == "newmtl":
            if not rest:
                raise MeshFileError(f"{where}: newmtl without a name")
            current = entries.setdefault(rest, {})
            continue
        if key not in ("Ka", "Kd", "Ks", "Ke", "Ns", "d", "Tr", "illum", "map_Kd"):
            continue
        if current is None:
            raise MeshFileError(f"{where}: {key!r} before any newmtl")
        if key == "map_Kd":
            current["map_Kd"] = _map_args(rest, base, where)
        elif key in ("Ka", "Kd", "Ks", "Ke"):
            current[key] = _floats(rest, where, key, (1, 3))
        else:
            current[key] = _floats(rest, where, key, (1,))[0]
    return {name: _material(entry, path, name) for name, entry in entries.items()}


def _floats(text, where, key, counts):
    words = text.split()
    if words and words[0] in ("spectral", "xyz"):
        raise MeshFileError(f"{where}: {key} {words[0]} colours are not supported (give r g b)")
    try:
        values = [float(w) for w in words]
    except ValueError:
        raise MeshFileError(f"{where}: {key} needs numbers, got {text!r}"[:200]) from None
    if len(values) not in counts or not np.all(np.isfinite(values)):
        raise MeshFileError(f"{where}: {key} needs {' or '.join(map(str, counts))} finite "
                              f"numbers, got {text!r}"[:200])
    return values * 3 if len(values) == 1 and 3 in counts else values


def _map_args(text, base, where):
    """(image path, wrap) of a ``map_Kd`` statement."""
    words = text.split()
    wrap = "repeat"
    i = 0
    while i < len(words) and words[i] in MAP_OPTIONS:
        if words[i] == "-clamp" and i + 1 < len(words):
            wrap = "clamp" if words[i + 1] == "on" else "repeat"
        i += 1 + MAP_OPTIONS[words[i]]
    name = " ".join(words[i:])
    if not name:
        raise MeshFileError(f"{where}: map_Kd without a file name")
    return os.path.join(base, name.replace("\\", os.sep)), wrap


def _material(entry, path, name):
    def color(key, default):
        return np.clip(entry.get(key, default), 0.0, 1.0)
    kd = color("Kd", [0.8, 0.8, 0.8])
    opacity = entry.get("d", 1.0 - entry["Tr"] if "Tr" in entry else 1.0)
    ka = entry.get("Ka")
    ambient = None if ka is None or np.allclose(np.clip(ka, 0, 1), kd) else color("Ka", kd)
    specular = color("Ks", [0.0, 0.0, 0.0])
    if entry.get("illum", 2) in (0, 1):
        specular = np.zeros(3)
    texture = None
    if "map_Kd" in entry:
        image, wrap = entry["map_Kd"]
        try:
            texture = Texture(image, filter="trilinear", wrap=wrap, srgb=True)
        except (OSError, ValueError, TypeError) as exc:
            raise MeshFileError(f"{path}: material {name!r}: map_Kd: {exc}") from None
    return Material(diffuse=np.r_[kd, np.clip(opacity, 0.0, 1.0)], ambient=ambient,
                    specular=specular, shininess=max(0.0, entry.get("Ns", 32.0)),
                    emission=color("Ke", [0.0, 0.0, 0.0]), texture=texture)


def load_parts(path, format=None):
    """A mesh file as a list of ``(mesh, material)`` pairs, ready for ``Pipeline.draw``.

    For an OBJ with ``mtllib`` / ``usemtl``, one part per material used (faces in file
    order, vertices compacted), with its Material from the library; faces before any
    ``usemtl``, or naming a material the libraries lack, get ``material`` None (the
    default). Any other file is one part ``(mesh, None)``. Libraries are found relative to
    the OBJ file; a missing library is an error naming it.
    """
    mesh, info = load_mesh(path, format=format, return_materials=True)
    if not info["mtllib"]:
        return [(mesh, None)]
    base = os.path.dirname(os.path.abspath(os.fspath(path)))
    library = {}
    for name in info["mtllib"]:
        library.update(read_mtl(os.path.join(base, name)))
    which = info["face_material"]
    parts = []
    for index in np.unique(which):
        faces = np.flatnonzero(which == index)
        name = info["materials"][index] if index >= 0 else None
        parts.append((mesh.submesh(faces), library.get(name)))
    return parts
