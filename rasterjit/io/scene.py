"""Scene files (TOML): reading, checking every key, and rendering.

Owns the scene format. A scene is a ``[canvas]`` table, an optional 3-D part — a
``[camera]``, ``[[light]]`` tables and ``[[mesh]]`` tables rendered in order by a
``rasterjit.Pipeline`` — and ``[[layer]]`` tables of 2-D primitives drawn in order on top,
all on one linear float RGBA canvas; see README.md ("Scene format") for every key.
Checking happens once, before anything is drawn: an unknown key, a missing required key,
a missing file or a value of the wrong type is a :class:`SceneError` naming the file and
the key. Drawing goes through the public API only (``rasterjit.draw``, ``Pipeline``).
"""
import os
import sys

import numpy as np

from .. import draw, lights, transforms
from ..errors import InputError, SceneError
from ..kernels.raster import DEPTH_FUNCS
from ..material import Material
from ..texture import Texture
from .meshes import load_mesh
from .mtl import load_parts

LIGHTS = {"ambient": lights.AmbientLight, "directional": lights.DirectionalLight,
          "point": lights.PointLight, "spot": lights.SpotLight}


# --- value checkers: each takes (value, where) and returns the checked value -------------
def _fail(where, expected, value):
    raise SceneError(f"{where}: expected {expected}, got {value!r}"[:300])


def _number(value, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        _fail(where, "a number", value)
    if not np.isfinite(value):
        _fail(where, "a finite number", value)
    return float(value)


def _integer(value, where, minimum=None):
    if isinstance(value, bool) or not isinstance(value, int):
        _fail(where, "an integer", value)
    if minimum is not None and value < minimum:
        _fail(where, f"an integer >= {minimum}", value)
    return value


def _positive_int(value, where):
    return _integer(value, where, minimum=1)


def _color(value, where):
    """A colour: 1, 3 or 4 numbers in 0..1, or a hex string "#rgb", "#rrggbb", "#rrggbbaa"."""
    if isinstance(value, str):
        text = value.lstrip("#")
        if len(text) == 3:
            text = "".join(ch * 2 for ch in text)
        try:
            if not value.startswith("#") or len(text) not in (6, 8):
                raise ValueError
            return [int(text[i:i + 2], 16) / 255.0 for i in range(0, len(text), 2)]
        except ValueError:
            _fail(where, 'a hex colour like "#ff8800"', value)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value]
    if not isinstance(value, list) or len(value) not in (1, 3, 4):
        _fail(where, "a colour: 1, 3 or 4 numbers in 0..1, or a hex string", value)
    out = [_number(c, f"{where}[{i}]") for i, c in enumerate(value)]
    if min(out) < 0 or max(out) > 1:
        _fail(where, "colour components in 0..1", value)
    return out


def _rows(value, where, size, element, expected, what):
    """A list of lists of ``size`` items, each checked by ``element``."""
    if not isinstance(value, list):
        _fail(where, what, value)
    out = []
    for i, row in enumerate(value):
        if not isinstance(row, list) or len(row) != size:
            _fail(f"{where}[{i}]", expected, row)
        out.append([element(item, f"{where}[{i}][{j}]") for j, item in enumerate(row)])
    return out


def _points(value, where, count=None, size=2):
    if isinstance(value, list) and count is not None and len(value) != count:
        _fail(where, f"a list of {count} [x, y] points", value)
    return _rows(value, where, size, _number, f"a list of {size} numbers",
                 f"a list of {count if count else 'N'} [x, y] points")


def _ring(value, where):
    pts = _points(value, where)
    if len(pts) < 3:
        _fail(where, "at least 3 points", value)
    return pts


def _rings(value, where):
    if not isinstance(value, list):
        _fail(where, "a list of rings", value)
    return [_ring(r, f"{where}[{i}]") for i, r in enumerate(value)]


def _segments(value, where):
    return _rows(value, where, 4, _integer, "[x0, y0, x1, y1] integers",
                 "a list of [x0, y0, x1, y1] segments")


def _colors3(value, where):
    if not isinstance(value, list) or len(value) != 3:
        _fail(where, "3 vertex colours", value)
    return [_color(c, f"{where}[{i}]") for i, c in enumerate(value)]


def _choice(*options):
    def check(value, where):
        if value not in options:
            _fail(where, "one of " + ", ".join(repr(o) for o in options), value)
        return value
    return check


def _fixed(value, where, size, element, expected):
    """A list of exactly ``size`` items, each checked by ``element``."""
    if not isinstance(value, list) or len(value) != size:
        _fail(where, expected, value)
    return [element(c, f"{where}[{i}]") for i, c in enumerate(value)]


def _seed(value, where):
    return _fixed(value, where, 2, _integer, "[x, y] integers")


def _boolean(value, where):
    if not isinstance(value, bool):
        _fail(where, "true or false", value)
    return value


def _vector3(value, where):
    return _fixed(value, where, 3, _number, "[x, y, z] numbers")


def _intensity(value, where):
    """A light colour: a number or [r, g, b], each >= 0 (may exceed 1)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        value = [value] * 3
    if isinstance(value, str):
        return _color(value, where)[:3]
    if not isinstance(value, list) or len(value) != 3:
        _fail(where, "a number or [r, g, b] >= 0", value)
    out = [_number(c, f"{where}[{i}]") for i, c in enumerate(value)]
    if min(out) < 0:
        _fail(where, "values >= 0", value)
    return out


def _positive(value, where):
    out = _number(value, where)
    if out <= 0:
        _fail(where, "a number > 0", value)
    return out


def _unit_number(value, where):
    out = _number(value, where)
    if not 0.0 <= out <= 1.0:
        _fail(where, "a number in 0..1", value)
    return out


def _matrix(value, where):
    if not isinstance(value, list) or len(value) != 4:
        _fail(where, "a 4x4 matrix (4 rows of 4 numbers)", value)
    return _rows(value, where, 4, _number, "a row of 4 numbers", "a 4x4 matrix")


def _rotations(value, where):
    """[angle, x, y, z] or a list of them (degrees about an axis, applied in order)."""
    if isinstance(value, list) and value and not isinstance(value[0], list):
        value = [value]
    return _rows(value, where, 4, _number, "[angle_degrees, axis_x, axis_y, axis_z]",
                 "[angle, x, y, z] or a list of them")


def _scale(value, where):
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return [_number(value, where)] * 3
    return _vector3(value, where)


def _string(value, where):
    if not isinstance(value, str) or not value:
        _fail(where, "a non-empty string", value)
    return value


def _list_of_tables(value, where):
    if not isinstance(value, list) or any(not isinstance(t, dict) for t in value):
        _fail(where, "a list of inline tables, e.g. [{ type = \"ambient\" }]", value)
    return value


def _table(value, where):
    if not isinstance(value, dict):
        _fail(where, "a table", value)
    return value


REQUIRED = object()

def _canvas_side(value, where):
    from ..framebuffer import MAX_SIDE   # here: the framebuffer imports this package
    if _positive_int(value, where) > MAX_SIDE:
        _fail(where, f"an integer in 1..{MAX_SIDE}", value)
    return value


CANVAS_KEYS = {
    "width": (_canvas_side, REQUIRED),
    "height": (_canvas_side, REQUIRED),
    "background": (_color, [0.0, 0.0, 0.0]),
    "alpha": (_boolean, False),
    "clear_depth": (_unit_number, 1.0),
}

# type -> {key: (checker, default or REQUIRED)}
LAYER_KEYS = {
    "lines": {"segments": (_segments, REQUIRED), "color": (_color, REQUIRED)},
    "polyline": {"points": (_points, REQUIRED), "color": (_color, REQUIRED),
                 "closed": (_boolean, False)},
    "polygon": {"points": (_ring, None), "rings": (_rings, None), "color": (_color, REQUIRED),
                "rule": (_choice("evenodd", "nonzero"), "evenodd")},
    "flood": {"seed": (_seed, REQUIRED), "color": (_color, REQUIRED),
              "boundary": (_color, None), "connectivity": (_choice(4, 8), 4),
              "tolerance": (_number, 0.0)},
    "triangle": {"points": (lambda v, w: _points(v, w, 3), REQUIRED), "colors": (_colors3, None),
                 "color": (_color, None),
                 "method": (_choice("barycentric", "scanline"), "barycentric")},
    "triangulation": {"points": (_ring, REQUIRED), "holes": (_rings, []),
                      "color": (_color, REQUIRED), "edges": (_color, None)},
}


CAMERA_KEYS = {
    "eye": (_vector3, [0.0, 0.0, 5.0]), "target": (_vector3, [0.0, 0.0, 0.0]),
    "up": (_vector3, [0.0, 1.0, 0.0]), "view": (_matrix, None),
    "projection": (_choice("perspective", "ortho"), "perspective"),
    "fov": (_positive, 45.0), "near": (_positive, 0.1), "far": (_positive, 100.0),
    "ortho_height": (_positive, 2.0), "matrix": (_matrix, None),
}

LIGHT_KEYS = {
    "ambient": {"color": (_intensity, [0.2, 0.2, 0.2])},
    "directional": {"direction": (_vector3, [0.0, 0.0, -1.0]), "color": (_intensity, [1.0] * 3),
                    "space": (_choice("world", "camera"), "world")},
    "point": {"position": (_vector3, REQUIRED), "color": (_intensity, [1.0] * 3),
              "attenuation": (_vector3, [1.0, 0.0, 0.0]),
              "space": (_choice("world", "camera"), "world")},
    "spot": {"position": (_vector3, REQUIRED), "direction": (_vector3, [0.0, 0.0, -1.0]),
             "color": (_intensity, [1.0] * 3), "cutoff": (_number, 30.0),
             "exponent": (_number, 0.0), "attenuation": (_vector3, [1.0, 0.0, 0.0]),
             "space": (_choice("world", "camera"), "world")},
}

def _wrap(value, where):
    wraps = ("repeat", "clamp", "mirror")
    if isinstance(value, list):
        return _fixed(value, where, 2, _choice(*wraps), "[wrap_u, wrap_v]")
    return _choice(*wraps)(value, where)


def _pair_of_colors(value, where):
    return _fixed(value, where, 2, _color, "two colours")


TEXTURE_KEYS = {
    "file": (_string, None), "checker": (_positive_int, None), "size": (_positive_int, 256),
    "colors": (_pair_of_colors, [[1.0, 1.0, 1.0], [0.0, 0.0, 0.0]]),
    "filter": (_choice("nearest", "bilinear", "trilinear"), "bilinear"),
    "wrap": (_wrap, "repeat"), "srgb": (_boolean, False),
}


def _texture(value, where):
    """A texture: an image path (relative to the scene) or a table of TEXTURE_KEYS."""
    if isinstance(value, str):
        value = {"file": value}
    entry = _check_table(value, TEXTURE_KEYS, where)
    if (entry["file"] is None) == (entry["checker"] is None):
        raise SceneError(f"{where}: give exactly one of 'file' or 'checker'")
    return entry


MATERIAL_KEYS = {
    "diffuse": (_color, [0.8, 0.8, 0.8]), "ambient": (_color, None),
    "specular": (_color, [0.0, 0.0, 0.0]), "shininess": (_number, 32.0),
    "emission": (_color, [0.0, 0.0, 0.0]),
    "model": (_choice("blinn-phong", "phong", "oren-nayar", "cook-torrance"), "blinn-phong"),
    "roughness": (_number, 0.5), "texture": (_texture, None),
    "texture_mode": (_choice("modulate", "replace"), "modulate"),
}

SHAPES = ("sphere", "cube", "plane", "grid", "torus", "cylinder")

MESH_KEYS = {
    "shape": (_choice(*SHAPES), None), "file": (_string, None), "params": (_table, {}),
    "fit": (_positive, None), "flip": (_boolean, False),
    "translate": (_vector3, [0.0, 0.0, 0.0]), "rotate": (_rotations, []),
    "scale": (_scale, [1.0, 1.0, 1.0]),
    "material": (_table, None),
    "shading": (_choice("unlit", "flat", "gouraud", "phong"), "phong"),
    "cull": (_choice("none", "back", "front"), "none"), "wireframe": (_color, None),
    "two_sided": (_boolean, False),
    "uv_scale": (lambda v, w: _fixed(v, w, 2, _positive, "[su, sv] numbers > 0"), [1.0, 1.0]),
    "blend": (_choice("none", "over", "premultiplied", "add", "multiply"), "none"),
    "depth_write": (_boolean, True), "alpha_test": (_unit_number, None),
    "depth_func": (_choice(*DEPTH_FUNCS), "less"),
    "lights": (_list_of_tables, None), "copies": (_list_of_tables, None),
}

# one copy of a mesh (its "copies" list): placed by these, after the mesh's own placement
COPY_KEYS = {
    "translate": (_vector3, [0.0, 0.0, 0.0]), "rotate": (_rotations, []),
    "scale": (_scale, [1.0, 1.0, 1.0]),
}


def _check_table(table, keys, where):
    if not isinstance(table, dict):
        _fail(where, "a table", table)
    unknown = sorted(set(table) - set(keys))
    if unknown:
        raise SceneError(f"{where}: unknown key {unknown[0]!r} (known: {', '.join(sorted(keys))})")
    out = {}
    for key, (check, default) in keys.items():
        if key in table:
            out[key] = check(table[key], f"{where}.{key}")
        elif default is REQUIRED:
            raise SceneError(f"{where}: missing required key {key!r}")
        else:
            out[key] = default
    return out


def parse_scene(data, source="<scene>", base_dir="."):
    """Check a scene given as a dict (parsed TOML); returns it with defaults filled in.
    ``source`` names the file in messages; mesh files are found relative to ``base_dir``."""
    try:
        return _parse_scene(data, source, base_dir)
    except SceneError as exc:
        exc.path = source if exc.path is None else exc.path
        raise


def _parse_scene(data, source, base_dir):
    top = {"canvas", "camera", "light", "mesh", "layer"}
    unknown = sorted(set(data) - top)
    if unknown:
        raise SceneError(f"{source}: unknown key {unknown[0]!r} (known: {', '.join(sorted(top))})")
    if "canvas" not in data:
        raise SceneError(f"{source}: missing required table [canvas]")
    canvas = _check_table(data["canvas"], CANVAS_KEYS, f"{source}: canvas")
    from ..framebuffer import check_size
    try:
        check_size(canvas["width"], canvas["height"])
    except InputError as exc:
        raise SceneError(f"{source}: canvas: {exc}") from exc
    camera = _check_table(data.get("camera", {}), CAMERA_KEYS, f"{source}: camera")
    lights = [_check_kind(light, LIGHT_KEYS, f"{source}: light[{i}]")
              for i, light in enumerate(_array(data, "light", source))]
    meshes = [_check_mesh(mesh, f"{source}: mesh[{i}]", base_dir)
              for i, mesh in enumerate(_array(data, "mesh", source))]
    checked = []
    for i, layer in enumerate(_array(data, "layer", source)):
        where = f"{source}: layer[{i}]"
        entry = _check_kind(layer, LAYER_KEYS, where)
        kind = entry["type"]
        if kind == "polygon" and (entry["points"] is None) == (entry["rings"] is None):
            raise SceneError(f"{where} (polygon): give exactly one of 'points' or 'rings'")
        if kind == "triangle" and (entry["colors"] is None) == (entry["color"] is None):
            raise SceneError(f"{where} (triangle): give exactly one of 'color' or 'colors'")
        entry["where"] = where
        checked.append(entry)
    return {"canvas": canvas, "camera": camera, "lights": lights, "meshes": meshes,
            "layers": checked, "source": source}


def _array(data, key, source):
    items = data.get(key, [])
    if not isinstance(items, list):
        _fail(f"{source}: {key}", f"an array of [[{key}]] tables", items)
    return items


def _check_kind(table, kinds, where):
    """A table with a ``type`` key choosing which key set applies."""
    if not isinstance(table, dict) or "type" not in table:
        raise SceneError(f"{where}: missing required key 'type' "
                         f"(one of {', '.join(sorted(kinds))})")
    kind = _choice(*kinds)(table["type"], f"{where}.type")
    body = {k: val for k, val in table.items() if k != "type"}
    entry = _check_table(body, kinds[kind], f"{where} ({kind})")
    entry["type"] = kind
    return entry


def _check_mesh(table, where, base_dir):
    entry = _check_table(table, MESH_KEYS, where)
    if (entry["shape"] is None) == (entry["file"] is None):
        raise SceneError(f"{where}: give exactly one of 'shape' or 'file'")
    if entry["file"] is not None:
        path = os.path.join(base_dir, entry["file"])
        if not os.path.isfile(path):
            raise SceneError(f"{where}.file: mesh file not found: {path}")
        entry["path"] = path
    if entry["material"] is not None:
        entry["material"] = _check_table(entry["material"], MATERIAL_KEYS, f"{where}.material")
        texture = entry["material"]["texture"]
        if texture is not None and texture["file"] is not None:
            texture["path"] = os.path.join(base_dir, texture["file"])
            if not os.path.isfile(texture["path"]):
                raise SceneError(f"{where}.material.texture: image file not found: "
                                 f"{texture['path']}")
    if entry["lights"] is not None:
        entry["lights"] = [_check_kind(light, LIGHT_KEYS, f"{where}.lights[{i}]")
                           for i, light in enumerate(entry["lights"])]
    if entry["copies"] is not None:
        entry["copies"] = [_check_table(copy, COPY_KEYS, f"{where}.copies[{i}]")
                           for i, copy in enumerate(entry["copies"])]
    entry["where"] = where
    return entry


def load_scene(path):
    """Read and check a scene file; errors name the file and the key."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise SceneError(f"{path}: scene file not found", path=path)
    with open(path, "rb") as f:
        raw = f.read()
    if raw.startswith(b"\xef\xbb\xbf"):                # a UTF-8 byte-order mark
        raw = raw[3:]
    if sys.version_info >= (3, 11):     # imported here: not needed to draw
        import tomllib
    else:  # pragma: no cover - Python 3.10
        import tomli as tomllib
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{path}: not valid TOML: {exc}", path=path,
                         line=getattr(exc, "lineno", None)) from None
    except UnicodeDecodeError as exc:
        raise SceneError(f"{path}: not valid UTF-8 text: {exc}", path=path) from None
    return parse_scene(data, path, os.path.dirname(os.path.abspath(path)))


def _channels(color, channels):
    """A checked colour (1, 3 or 4 values) as ``channels`` values; grey spreads to RGB and
    alpha defaults to opaque."""
    rgb = color[:1] * 3 if len(color) == 1 else color[:3]
    alpha = color[3] if len(color) == 4 else 1.0
    return (rgb + [alpha])[:channels]


def render_scene(scene, width=None, height=None, shading=None):
    """Render a checked scene (or a path) to an (H, W, 3|4) float32 image in 0..1 (linear).

    ``width``/``height`` override the canvas size; 2-D layer coordinates are scaled with it
    (integer ones rounded) and the camera keeps its field of view, so the picture is the
    same at another resolution. ``shading`` overrides every mesh's shading mode.
    """
    if not isinstance(scene, dict):
        scene = load_scene(scene)
    try:
        return _render_scene(scene, width, height, shading)
    except SceneError as exc:
        exc.path = scene["source"] if exc.path is None else exc.path
        raise


def _render_scene(scene, width, height, shading):
    canvas = scene["canvas"]
    w = width or canvas["width"]
    h = height or canvas["height"]
    channels = 4 if canvas["alpha"] else 3
    from ..pipeline import Pipeline      # here: the pipeline's framebuffer imports this package
    pipe = Pipeline(w, h, background=_channels(canvas["background"], 4))
    if canvas["clear_depth"] != 1.0:
        pipe.clear_depth = canvas["clear_depth"]
        pipe.clear(color=False)
    if scene["meshes"]:
        _render_3d(pipe, scene, shading)
    image = pipe.color
    scale = np.array([w / canvas["width"], h / canvas["height"]])
    for layer in scene["layers"]:
        try:
            _draw_layer(image, layer, 4, scale)
        except (ValueError, TypeError) as exc:
            raise SceneError(f"{layer['where']} ({layer['type']}): {exc}") from exc
    return np.ascontiguousarray(image[:, :, :channels])


def _render_3d(pipe, scene, shading=None):
    """Camera, lights and every mesh of the scene, in order, into ``pipe``."""
    cam = scene["camera"]
    where = f"{scene['source']}: camera"
    try:
        pipe.view = (np.array(cam["view"]) if cam["view"] is not None
                     else transforms.look_at(cam["eye"], cam["target"], cam["up"]))
        aspect = pipe.width / pipe.height
        if cam["matrix"] is not None:
            pipe.projection = np.array(cam["matrix"])
        elif cam["projection"] == "ortho":
            half_h = cam["ortho_height"] / 2
            pipe.projection = transforms.ortho(-half_h * aspect, half_h * aspect, -half_h,
                                               half_h, cam["near"], cam["far"])
        else:
            pipe.projection = transforms.perspective(cam["fov"], aspect, cam["near"], cam["far"])
    except (ValueError, TypeError) as exc:
        raise SceneError(f"{where}: {exc}") from exc
    rig = _light_rig(scene["lights"], f"{scene['source']}: light")
    rigs = [rig if entry["lights"] is None
            else _light_rig(entry["lights"], f"{entry['where']}.lights")
            for entry in scene["meshes"]]
    for entry, mesh_rig in zip(scene["meshes"], rigs):
        pipe.lights = mesh_rig
        try:
            _draw_mesh(pipe, entry, shading)
        except (ValueError, TypeError, OSError) as exc:
            raise SceneError(f"{entry['where']}: {exc}") from exc


def _light_rig(lights, where):
    """Light objects for checked light tables; errors name ``where[i]``."""
    rig = []
    for i, light in enumerate(lights):
        args = {k: val for k, val in light.items() if k != "type"}
        try:
            rig.append(LIGHTS[light["type"]](**args))
        except (ValueError, TypeError) as exc:
            raise SceneError(f"{where}[{i}] ({light['type']}): {exc}") from exc
    return rig


def _parts_of(entry):
    """The entry's (mesh, material) parts: a shape, or a file's parts (an OBJ's materials
    from its mtllib when the scene gives no material of its own)."""
    if entry["file"] is not None:
        parts = (load_parts(entry["path"]) if entry["material"] is None
                 else [(load_mesh(entry["path"]), None)])
    else:
        from .. import shapes
        parts = [(getattr(shapes, entry["shape"])(**entry["params"]), None)]
    if entry["flip"]:
        parts = [(mesh.flipped(), mat) for mesh, mat in parts]
    if entry["uv_scale"] != [1.0, 1.0]:
        parts = [(mesh.with_uvs(mesh.uvs * np.float32(entry["uv_scale"]))
                  if mesh.uvs is not None else mesh, mat) for mesh, mat in parts]
    if entry["material"] is not None:
        parts = [(mesh, _material(entry["material"])) for mesh, _ in parts]
    return parts


def _material(table):
    args = {k: val for k, val in table.items() if val is not None or k == "ambient"}
    texture = args.pop("texture", None)
    if texture is not None:
        options = dict(filter=texture["filter"], wrap=texture["wrap"] if isinstance(
            texture["wrap"], str) else tuple(texture["wrap"]), srgb=texture["srgb"])
        if texture["file"] is not None:
            args["texture"] = Texture(texture["path"], **options)
        else:
            args["texture"] = Texture.checker(texture["checker"], texture["size"],
                                              texture["colors"], **options)
    return Material(**args)


def _draw_mesh(pipe, entry, shading=None):
    parts = _parts_of(entry)
    lo = np.min([mesh.bounds()[0] for mesh, _ in parts if mesh.n_vertices] or [np.zeros(3)], 0)
    hi = np.max([mesh.bounds()[1] for mesh, _ in parts if mesh.n_vertices] or [np.zeros(3)], 0)
    model = _placement(entry)
    if entry["fit"] is not None:
        size = float(np.max(hi - lo)) or 1.0
        model = model @ transforms.scale(entry["fit"] / size) @ transforms.translate(-(lo + hi) / 2)
    models = [model]
    if entry["copies"] is not None:            # one draw of all copies (a stack of matrices)
        models = [_placement(copy) @ model for copy in entry["copies"]]
        model = np.array(models).reshape(-1, 4, 4)
    pipe.cull = entry["cull"]
    pipe.depth_func = entry["depth_func"]
    # opaque parts first, then (an OBJ's) see-through ones blended over them
    order = sorted(parts, key=lambda part: _opacity(part[1]) < 1.0)
    for mesh, material in order:
        blend, depth_write = entry["blend"], entry["depth_write"]
        if blend == "none" and entry["material"] is None and _opacity(material) < 1.0:
            blend, depth_write = "over", False
        pipe.draw(mesh, material, model=model, shading=shading or entry["shading"],
                  two_sided=entry["two_sided"], blend=blend, depth_write=depth_write,
                  alpha_test=entry["alpha_test"])
    if entry["wireframe"] is not None:
        for mesh, _ in parts:
            for placed in models:
                pipe.draw_wireframe(mesh, _channels(entry["wireframe"], 4), model=placed)


def _placement(table):
    """A mesh's or a copy's model matrix: translate · rotate[0] · rotate[1] · … · scale."""
    model = transforms.translate(table["translate"])
    for angle, *axis in table["rotate"]:
        model = model @ transforms.rotate(angle, axis)
    return model @ transforms.scale(table["scale"])


def _opacity(material):
    return 1.0 if material is None else float(material.diffuse[3])


def _draw_layer(image, layer, channels, scale):
    kind = layer["type"]
    color = _channels(layer["color"], channels) if layer.get("color") else None

    def xy(points):                      # float (x, y) points, scaled to the canvas
        return np.asarray(points, np.float64).reshape(-1, 2) * scale

    def ixy(points):                     # integer pixel coordinates, scaled and rounded
        return np.rint(xy(points)).astype(np.int64)

    if kind == "lines":
        segs = ixy(layer["segments"]).reshape(-1, 4)
        draw.lines(image, segs, color)
    elif kind == "polyline":
        pts = ixy(layer["points"])
        ends = np.roll(pts, -1, axis=0) if layer["closed"] else pts[1:]
        draw.lines(image, np.hstack([pts[:len(ends)], ends]), color)
    elif kind == "polygon":
        rings = layer["rings"] if layer["rings"] is not None else [layer["points"]]
        draw.fill_polygon(image, [xy(r) for r in rings], color, rule=layer["rule"])
    elif kind == "flood":
        seed = tuple(int(c) for c in ixy(layer["seed"])[0])
        if layer["boundary"] is not None:
            boundary = _channels(layer["boundary"], channels)
            draw.boundary_fill(image, seed, color, boundary, connectivity=layer["connectivity"])
        else:
            draw.flood_fill(image, seed, color, connectivity=layer["connectivity"],
                            tolerance=layer["tolerance"])
    elif kind == "triangle":
        colors = ([_channels(c, channels) for c in layer["colors"]]
                  if layer["colors"] is not None else color)
        draw.fill_triangle(image, xy(layer["points"]), colors, method=layer["method"])
    elif kind == "triangulation":
        pts = xy(layer["points"])
        holes = [xy(hole) for hole in layer["holes"]]
        tris = draw.triangulate(pts, holes)
        corners = np.vstack([pts, *holes])[tris]
        draw.fill_triangles(image, corners, color)
        if layer["edges"] is not None:
            ends = np.rint(corners).astype(np.int64)
            segs = np.concatenate([np.hstack([ends[:, i], ends[:, (i + 1) % 3]])
                                   for i in range(3)])
            draw.lines(image, segs, _channels(layer["edges"], channels))
