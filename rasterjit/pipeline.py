"""The 3-D pipeline driver: state, validation once per draw, then the stages in order.

Owns ``Pipeline``: the camera (view, projection), lights, raster state (culling, depth test)
and the framebuffer, and the order of the stages of a draw. It never loops over vertices,
triangles or pixels; every stage runs one worker kernel of ``kernels/parallel.py`` on each
of the draw's threads (``_jit.run_workers``):

    vertex -> setup (clip, divide, viewport, snap, cull) -> bin -> raster (depth, ids) -> shade

Rasterization fills a per-draw buffer of visible face ids; shading then colours each
visible pixel once (visibility first, then shading). Meshes of more than ``_ONE_BATCH_MAX``
faces run setup, bin and raster over batches of ``_BATCH_FACES`` faces, so the per-triangle
work arrays are sized to a batch; shading still runs once, after the last batch.
"""
import functools
import math
import time
import weakref

import numpy as np

from . import _validate as v
from . import transforms
from ._jit import default_threads, run_workers
from .errors import InputError, InputTypeError
from .framebuffer import Framebuffer, check_threads
from .kernels import parallel
from .kernels.bin import BAND_ROWS, bin_offsets, mark_bands, span_pixels
from .kernels.blend import BLEND_MODES, BLEND_NONE
from .kernels.forward import SPEC_EYE, SPEC_NONE, SPEC_RAYS
from .kernels.fragment import MODULATE, TEXTURE_MODES
from .kernels.raster import DEPTH_FUNCS, SEGMENT, VIS_PAD, WORD_MODES, band_columns
from .kernels.setup import CULL_BACK, CULL_FRONT, CULL_NONE, guard_band
from .kernels.shade import (BLINN, BLINN_PHONG, CONSTANT, FLAT, GOURAUD, LAMBERT, LAMBERT_TEXTURED,
                            PHONG, PHONG_MODEL, PHONG_RUNS, SHADING_MODES, UNLIT,
                            UNLIT_COLORS)
from .lights import pack_lights
from .material import Material
from .mesh import Mesh

_NO_TEXELS = np.zeros(4, np.float32)          # what an untextured draw passes for a texture
_NO_TABLE = np.array([[0, 1, 1, 4]], np.int64)  # (read-only, as a Texture's arrays are, so
_NO_TEXELS.setflags(write=False)               # both share one compiled signature)
_NO_TABLE.setflags(write=False)
CULL_MODES = {"none": CULL_NONE, "back": CULL_BACK, "front": CULL_FRONT}
# A mesh of up to _ONE_BATCH_MAX faces is set up, binned and rasterized in one go; a larger
# one in ceil(M / _BATCH_FACES) equal batches of faces: the records (69 bytes a slot) and
# band lists are sized to a batch, not to the mesh; depth and visible ids carry over from
# batch to batch and shading runs once, so images are those of one batch. Measured
# (2026-12-13, quiet machine, fastest of 8): the 4M sphere 139 ms in one batch, 158 ms in
# batches of 1M; the 14M dragon 436 ms in batches of 4M, 403 ms in batches of 1M (and 58 ->
# 46 bytes a triangle beyond the mesh).
# depth functions rasterized on visibility words when depth writes are on, with their word
# modes (kernels/raster.py; every other state runs the generic kernel)
_WORD_FUNCS = WORD_MODES
_ONE_BATCH_MAX = 1 << 22
_BATCH_FACES = 1 << 20
# The vertex, setup and bin stages give each thread at least this many vertices / faces /
# record slots: handing work to another thread costs 30-100 us on this machine, about what
# a thread takes for 8k vertices, 2k faces' setup or 8k slots' binning.
_MIN_VERTICES, _MIN_FACES, _MIN_SLOTS = 8192, 2048, 8192
# The raster and shading stages work on the bands the draw has records in: a thread gets
# at least this much of it, counted as the bands' pixels plus _ITEM_PIXELS per band record
# (a small record costs about what 8 pixels of a band do).
_MIN_BAND_WORK, _ITEM_PIXELS = 1 << 16, 8
MODE_CODES = {"unlit": UNLIT, "flat": FLAT, "gouraud": GOURAUD, "phong": PHONG}
# What _DrawState.shading_state derives and the pipeline keeps, for this many combinations
# of lights, view, projection, material and modes (then it starts over).
_SHADING_FIELDS = ("material", "lights", "ambient", "light_model", "lambert_rest", "variant",
                   "dir_lights", "rgba", "whole_shininess", "view_ray")
_SHADING_KEPT = 256


class Pipeline:
    """A software OpenGL-style pipeline rendering into its own framebuffer.

    ``view`` and ``projection`` are 4x4 matrices (defaults: identity and ``ortho(-1, 1, -1,
    1, -1, 1)`` — OpenGL's initial state); ``lights`` a list of light objects; ``cull`` is
    "none" (default, as OpenGL), "back" or "front"; ``front_face`` "ccw" (default) or "cw";
    ``depth_func`` one of OpenGL's names ("less" by default). ``threads``: how many threads
    draws use, 1 to ``NUMBA_NUM_THREADS`` (None, the default: Numba's current setting, which
    is ``NUMBA_NUM_THREADS`` unless changed with ``numba.set_num_threads``); images are
    bit-identical whatever the count.
    """

    def __init__(self, width, height, background=(0.0, 0.0, 0.0), threads=None):
        self._framebuffer = Framebuffer(width, height, background)
        self.threads = threads
        self.view = np.eye(4)
        self.projection = transforms.ortho(-1, 1, -1, 1, -1, 1)
        self.lights = []
        self.cull = "none"
        self.front_face = "ccw"
        self.depth_func = "less"
        self._draw_buffers = {}  # per-draw work arrays, kept and grown across draws
        self._buffer_views = {}  # the last view of each buffer handed out: (shape, dtype, view)
        self._lights_kept = (None, None)   # (what the lights were packed from, the packing)
        self._shading_kept = {}  # _DrawState.shading_state's results, by what they depend on
        self.stats = {}         # the last draw: screen triangles, fragments, ms per stage

    # --- state, checked when set ------------------------------------------------------
    framebuffer = property(lambda self: self._framebuffer,
                           doc="the Framebuffer drawn into (read-only: the kernels write it)")
    width = property(lambda self: self.framebuffer.width)
    height = property(lambda self: self.framebuffer.height)
    color = property(lambda self: self.framebuffer.color,
                     doc="(H, W, 4) float32 linear RGBA colour buffer")
    depth = property(lambda self: self.framebuffer.depth,
                     doc="(H, W) float32 window depth, ``clear_depth`` where nothing was drawn")

    @property
    def clear_depth(self):
        """The depth ``clear`` resets the depth buffer to (glClearDepth; kept as float32):
        1.0 by default; 0.0 with ``depth_func`` "greater" or "gequal", where the larger
        window depth wins (the nearer surface with a reversed-Z projection)."""
        return self.framebuffer.clear_depth

    @clear_depth.setter
    def clear_depth(self, value):
        self.framebuffer.clear_depth = value

    @property
    def view(self):
        return self._view

    @view.setter
    def view(self, m):
        self._view = _invertible(m, "view")

    @property
    def projection(self):
        return self._projection

    @projection.setter
    def projection(self, m):
        self._projection = _invertible(m, "projection")

    @property
    def lights(self):
        """The lights, a list. Set it to a sequence (list, tuple, ...) of AmbientLight,
        DirectionalLight, PointLight and SpotLight; a single light is refused
        (InputTypeError: wrap it in a list), as is None (use [] for no lights)."""
        return self._lights

    @lights.setter
    def lights(self, lights):
        from .lights import LIGHT_TYPES
        if lights is None or isinstance(lights, (LIGHT_TYPES, str, bytes)):
            raise InputTypeError(f"lights must be a sequence of lights (wrap a single light "
                                 f"in a list: [light]; [] for none), got "
                                 f"{type(lights).__name__}")
        try:
            lights = list(lights)
        except TypeError:
            raise InputTypeError(f"lights must be a sequence of lights, got "
                                 f"{type(lights).__name__}") from None
        pack_lights(lights, np.eye(4))            # type-checks every light now
        self._lights = lights

    @property
    def threads(self):
        return self._threads

    @threads.setter
    def threads(self, n):
        self._threads = check_threads(n)

    @property
    def cull(self):
        return self._cull

    @cull.setter
    def cull(self, mode):
        self._cull = v.choice(mode, "cull", tuple(CULL_MODES))

    @property
    def front_face(self):
        return self._front_face

    @front_face.setter
    def front_face(self, winding):
        self._front_face = v.choice(winding, "front_face", ("ccw", "cw"))

    @property
    def depth_func(self):
        return self._depth_func

    @depth_func.setter
    def depth_func(self, name):
        self._depth_func = v.choice(name, "depth_func", DEPTH_FUNCS)

    def _packed_lights(self):
        """``pack_lights(self.lights, self.view)``: kept from draw to draw while the list of
        lights, every light's and material's fields (``Checked.generation``) and the view's
        values stay the same (a scene of many objects packs its lights once). The kernels
        only read the arrays."""
        key = (v.Checked.generation, self._view.tobytes(), *self._lights)
        kept_key, packed = self._lights_kept
        if key != kept_key:
            packed = pack_lights(self._lights, self._view)
            self._lights_kept = (key, packed)
        return packed

    # --- output -------------------------------------------------------------------------
    def clear(self, color=True, depth=True):
        """Reset the colour buffer to the background and the depth buffer to
        ``clear_depth`` (1.0 unless set)."""
        self.framebuffer.clear(color, depth, self.threads)

    def to_array(self, alpha=False, srgb=False):
        """(H, W, 3) uint8 (or (H, W, 4) with ``alpha=True``, straight alpha):
        round(clamp(c, 0, 1)·255), after sRGB encoding with ``srgb=True``."""
        return self.framebuffer.to_array(alpha=alpha, srgb=srgb)

    def save(self, path, alpha=False, srgb=False):
        """Save the colour buffer as an image (format from the extension)."""
        return self.framebuffer.save(path, alpha=alpha, srgb=srgb)

    def _repr_png_(self):
        return self.framebuffer._repr_png_()

    # --- drawing -----------------------------------------------------------------------
    def draw(self, mesh, material=None, model=None, shading="phong", depth_write=True,
             two_sided=False, blend=None, alpha_test=None):
        """Draw ``mesh`` with ``material`` (default ``Material()``), placed by ``model`` (4x4,
        default identity), shaded "unlit", "flat", "gouraud" or "phong". ``model`` may also
        be an (N, 4, 4) stack: N copies (instances) of the mesh, copy i placed by
        ``model[i]``, drawn in that order in one draw: the same image as N draws, at the cost
        of one draw of a mesh N times as large plus a few µs a copy. ``two_sided``
        (GL_LIGHT_MODEL_TWO_SIDE): surfaces seen from behind (n·v < 0: per pixel in Phong,
        per vertex in Gouraud, by the face normal in flat shading) are lit with the normal
        flipped.

        ``blend``: None (or "none": the fragment replaces the pixel), "over", "premultiplied",
        "add" or "multiply" (equations in ``kernels/blend.py``); the fragment's alpha (material
        or vertex alpha, times the texture's) is its opacity. ``alpha_test``: None, or a
        reference in 0..1 below which fragments are discarded (no colour, no depth).
        ``depth_write=False`` keeps the depth buffer as it is (transparent draws).
        Fragments are blended in submission order, triangle after triangle.
        Returns the number of fragments written (that passed the depth and alpha tests)."""
        if not isinstance(mesh, Mesh):
            raise InputTypeError(f"mesh must be a rasterjit.Mesh, got {type(mesh).__name__}")
        material = _DEFAULT_MATERIAL if material is None else material
        if not isinstance(material, Material):
            raise InputTypeError(f"material must be a rasterjit.Material, "
                                 f"got {type(material).__name__}")
        model = np.eye(4) if model is None else _model_matrices(model)
        mode = MODE_CODES[v.choice(shading, "shading", SHADING_MODES)]
        if not isinstance(two_sided, (bool, np.bool_)):
            raise InputTypeError(f"two_sided must be True or False, got {two_sided!r}")
        if not isinstance(depth_write, (bool, np.bool_)):
            raise InputTypeError(f"depth_write must be True or False, got {depth_write!r}")
        blend = BLEND_MODES.index(v.choice("none" if blend is None else blend, "blend",
                                           BLEND_MODES))
        alpha_ref = None if alpha_test is None else v.number(alpha_test, "alpha_test", 0.0, 1.0)
        if material.texture is not None and mesh._uvs is None:
            raise InputError("material has a texture but the mesh has no uvs (texture "
                             "coordinates): give Mesh(..., uvs=...) or drop the texture")
        if mesh.n_faces == 0 or mesh.n_vertices == 0 or len(model) == 0:
            return 0
        if mode in (GOURAUD, PHONG) and mesh._normals is None:
            mesh = mesh.with_normals()
        mesh = mesh._kernel_arrays()     # its own arrays, not the read-only views callers get
        if model.ndim == 3:
            mesh = _copies(mesh, model.shape[0], material.texture is not None)
        frame = _DrawState(self, mesh, material, model, mode, bool(two_sided))
        frame.fragment_state(material, blend, alpha_ref, bool(depth_write))
        frame.shading_state(material)
        clock = _StageClock()
        passed = 0
        n_records = 0
        frame.vertex_stage()
        clock.lap("vertex")
        n_batches = 1 if mesh.n_faces <= _ONE_BATCH_MAX else -(-mesh.n_faces // _BATCH_FACES)
        for batch in range(n_batches):                          # in submission order
            f0 = batch * mesh.n_faces // n_batches
            frame.setup_stage(f0, (batch + 1) * mesh.n_faces // n_batches)
            n_records += frame.n_records
            clock.lap("setup")
            frame.bin_stage()
            clock.lap("bin")
            if frame.forward:
                passed += frame.forward_stage()
                clock.lap("raster+shade")
            else:
                passed += frame.raster_stage(bool(depth_write), batch == 0,
                                             batch == n_batches - 1)
                clock.lap("raster")
        if not frame.forward:
            frame.shade_stage()
            clock.lap("shade")
        self.stats = {"triangles": n_records, "fragments": int(passed), "ms": clock.ms}
        return int(passed)

    def draw_lines(self, segments, color=(1.0, 1.0, 1.0), model=None, depth_bias=1e-4,
                   depth_write=False):
        """Draw 3-D line segments ((N, 2, 3) endpoints, or (N, 6)) as integer midpoint lines,
        clipped at the near and far planes and depth tested: a pixel is written where the
        line's window depth minus ``depth_bias`` is <= the depth buffer (so lines on a
        surface show), or, when ``depth_func`` is "greater" or "gequal" (the larger depth
        wins), where its depth plus ``depth_bias`` is >= the depth buffer. Returns pixels
        written."""
        from .kernels import line as line_kernels
        from .material import color4
        pts = v.numeric_array(segments, "segments")
        if pts.ndim == 2 and pts.shape[1] == 6:
            pts = pts.reshape(-1, 2, 3)
        if pts.ndim != 3 or pts.shape[1:] != (2, 3):
            raise InputError(f"segments must have shape (N, 2, 3) or (N, 6), got {pts.shape}")
        pts = v.float_points(pts.reshape(-1, 3), "segments", dims=3)
        model = np.eye(4) if model is None else _invertible(model, "model")
        bias = v.number(depth_bias, "depth_bias", -np.inf, np.inf)
        if not np.isfinite(bias):
            raise InputError(f"depth_bias must be finite, got {depth_bias!r}")
        if not isinstance(depth_write, (bool, np.bool_)):
            raise InputTypeError(f"depth_write must be True or False, got {depth_write!r}")
        rgba = color4(color, "color").astype(np.float32)
        reverse = self.depth_func in ("greater", "gequal")
        clip = np.ascontiguousarray(transforms.transform_points(
            self.projection @ self.view @ model, pts))
        return int(line_kernels.draw_segments_3d(
            clip, self.color.reshape(-1), rgba, self.depth.reshape(-1), self.width,
            self.height, guard_band(self.width, self.height), bias if reverse else -bias,
            bool(depth_write), reverse))

    def draw_wireframe(self, mesh, color=(0.0, 0.0, 0.0), model=None, depth_bias=1e-4):
        """Draw every edge of ``mesh`` once with :meth:`draw_lines` (a wireframe overlay)."""
        if not isinstance(mesh, Mesh):
            raise InputTypeError(f"mesh must be a rasterjit.Mesh, got {type(mesh).__name__}")
        if mesh.n_faces == 0:
            return 0
        edges = _mesh_edges(mesh)
        return self.draw_lines(mesh.vertices[edges], color, model, depth_bias)


def _mesh_edges(mesh):
    """Each undirected edge of the mesh's faces once, as (E, 2) vertex indices."""
    f = mesh.faces.astype(np.int64)
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    edges.sort(axis=1)
    return np.unique(edges, axis=0)


class _StageClock:
    """Wall time per stage of the last draw, in milliseconds (``Pipeline.stats["ms"]``),
    summed over the batches of faces."""

    def __init__(self):
        self.ms = {}
        self._last = time.perf_counter()

    def lap(self, stage):
        now = time.perf_counter()
        self.ms[stage] = self.ms.get(stage, 0.0) + (now - self._last) * 1e3
        self._last = now


_DEFAULT_MATERIAL = Material()          # draw's default: never handed out, only packed


def _copies(mesh, copies, textured):
    """``mesh`` (kernel arrays) as ``copies`` copies in one draw (``instanced``), after
    checking their size: face ids must fit int32 (records, ids, visibility words), and the
    copies' faces, uvs (for a textured draw) and colours the memory budget."""
    if copies * mesh.n_faces >= 2 ** 31:
        raise InputError(f"{copies} copies of a mesh of {mesh.n_faces} triangles are "
                         f"{copies * mesh.n_faces} triangles in one draw, more than 2**31 - 1: "
                         f"draw them in several draws")
    index_bytes = 4 if copies * mesh.n_vertices < 2 ** 31 else 8
    colors = 0 if mesh.colors is None else mesh.colors.shape[1] * 4
    per_copy = (mesh.n_faces * 3 * index_bytes
                + mesh.n_vertices * (8 * (textured and mesh.uvs is not None) + colors))
    v.check_memory(copies * per_copy, f"drawing {copies} copies of a mesh of "
                                      f"{mesh.n_faces} triangles (their faces)")
    return mesh.instanced(copies, with_uvs=textured)


def _model_matrices(model):
    """``model`` as one checked invertible 4x4 matrix, or as an (N, 4, 4) float64 copy of a
    stack of them, all checked at once (the first bad one named ``model[i]``)."""
    arr = v.numeric_array(model, "model")
    if arr.ndim < 3:
        return _invertible(arr, "model")
    if arr.ndim > 3 or arr.shape[1:] != (4, 4):
        raise InputError(f"model must be a 4x4 matrix or an (N, 4, 4) stack of them, got "
                         f"shape {arr.shape}")
    stack = np.array(arr, dtype=np.float64)
    finite = np.isfinite(stack)
    if not finite.all():
        i, r, c = np.argwhere(~finite)[0]
        raise InputError(f"model[{i}] must be finite; model[{i}][{r}, {c}] is "
                         f"{stack[i, r, c]}")
    return transforms.check_invertible_stack(stack, "model")


def _invertible(m, name):
    """A checked 4x4 matrix that must be invertible (a transform that flattens space
    leaves no normals, depth or coverage to speak of)."""
    return transforms.check_invertible(transforms.as_matrix(m, name), name)


def _perspective_rays(projection):
    """(gx, hx, gy, hy) of a perspective projection whose clip w is −a·z (a > 0) and whose x
    and y have no other terms than x, z and y, z (``perspective`` and ``frustum`` make
    them): the eye-space points seen through NDC (xn, yn) are t·(−(gx·xn + hx),
    −(gy·yn + hy), −1), t > 0, so the view vector there is (gx·xn + hx, gy·yn + hy, 1)
    normalized, whatever the surface (``shade.ray_view``). From
    xn = (P00·x + P02·z) / (P32·z): gx = P32 / P00, hx = −P02 / P00, and likewise in y.
    None for any other projection (orthographic ones among them: their view vector
    depends on depth, so the Blinn-Phong kernel interpolates eye-space positions)."""
    p = projection
    if (p[3, 0] == 0.0 and p[3, 1] == 0.0 and p[3, 3] == 0.0 and p[3, 2] < 0.0
            and p[0, 1] == 0.0 and p[0, 3] == 0.0 and p[1, 0] == 0.0 and p[1, 3] == 0.0
            and p[0, 0] != 0.0 and p[1, 1] != 0.0):
        return np.array([p[3, 2] / p[0, 0], -p[0, 2] / p[0, 0],
                         p[3, 2] / p[1, 1], -p[1, 2] / p[1, 1]])
    return None


class _DrawState:
    """Everything one draw derives once from the pipeline state, and its stage calls.

    The per-draw arrays (clip coordinates, records, ids, ...) are views of buffers the
    pipeline keeps between draws (``_buffer``): fresh memory costs a page fault per 4 KiB on
    first touch, about a third of the whole frame at 4M triangles. The buffers grow to the
    largest draw so far and live as long as the pipeline.
    """

    def __init__(self, pipe, mesh, material, model, mode, two_sided=False):
        self.pipe = pipe
        self.two_sided = two_sided
        self.buffers = pipe._draw_buffers
        self.views = pipe._buffer_views
        self.mesh = mesh
        self.mode = mode
        self.width, self.height = pipe.width, pipe.height
        mv = pipe.view @ model                     # (4, 4), or (N, 4, 4) for N copies
        self.mvp = np.ascontiguousarray(pipe.projection @ mv)
        self.mv = np.ascontiguousarray(mv)
        if not np.isfinite(self.mvp).all():        # and so mv too (it is invertible)
            raise InputError("projection @ view @ model is not finite")
        lit = mode in (GOURAUD, PHONG)
        if mv.ndim == 2:
            self.nmat = transforms.normal_matrix(mv) if lit else np.eye(3)
        else:
            self.nmat = (transforms.inverse_transposes(mv[:, :3, :3], "view @ model") if lit
                         else np.zeros((mv.shape[0], 3, 3)))
        self.guard = guard_band(self.width, self.height)
        self.threads = pipe.threads or default_threads()
        self.chunks = 4 * self.threads

    def run(self, worker, *args, items=None):
        """``worker`` (a kernel of ``kernels/parallel.py``) on this draw's threads, or on
        fewer when ``items`` = (count, at least this many a thread) is given; returns the
        sum of the workers' counts."""
        threads = self.threads
        if items is not None:
            threads = max(1, min(threads, items[0] // items[1]))
        return sum(run_workers(worker, threads, *args))

    def _buffer(self, name, shape, dtype=np.float64):
        """An uninitialized C-contiguous array of ``shape`` and ``dtype``: a view of the
        pipeline's buffer ``name``, grown when too small. The same request as the last one
        for ``name`` gets the same view (most draws of a scene ask for what the one before
        did)."""
        last = self.views.get(name)
        if last is not None and last[0] == shape and last[1] is dtype:
            return last[2]
        kind = dtype
        dtype = np.dtype(dtype)
        size = int(math.prod(shape) if isinstance(shape, tuple) else shape) * dtype.itemsize
        store = self.buffers.get(name)
        if store is None or store.size < size:
            kept = sum(b.size for key, b in self.buffers.items() if key != name)
            v.check_memory(kept + size + size // 4,
                           f"drawing {self.mesh.n_vertices} vertices and {self.mesh.n_faces} "
                           f"triangles into {self.width}x{self.height} (work buffers)")
            store = np.empty(size + size // 4, np.uint8)
            self.buffers[name] = store
        view = store[:size].view(dtype).reshape(shape)
        self.views[name] = (shape, kind, view)
        return view

    def shading_state(self, material):
        """The packed material and eye-space lights, the light model the kernels read
        (scene ambient rgb, then two-sided 0/1) and the shading kernel (``shade_variant``).
        They depend only on the lights, view and projection, the material, the fields of
        these (``Checked.generation``) and the draw's modes, so the pipeline keeps them
        for the last ``_SHADING_KEPT`` combinations: a scene's later draws and frames look
        them up (after ``fragment_state``)."""
        pipe = self.pipe
        # the material by id, checked through a weak reference: a kept entry must not keep a
        # material (and its texture, perhaps large) alive after the caller dropped it
        key = (v.Checked.generation, pipe.view.tobytes(), pipe.projection.tobytes(),
               tuple(pipe.lights), id(material), self.mode, self.two_sided,
               self.mesh.colors is not None, self.forward)
        kept = pipe._shading_kept.get(key)
        if kept is not None and kept["of"]() is not material:
            kept = None                             # another material, at a reused id
        if kept is None:
            self.material = material.packed()
            self.lights, self.ambient = pipe._packed_lights()
            self.light_model = np.array([*self.ambient[:3], 1.0 if self.two_sided else 0.0])
            self.lambert_rest = None
            self.variant, self.dir_lights, self.rgba = self.shade_variant()
            kept = {name: getattr(self, name) for name in _SHADING_FIELDS}
            kept["of"] = weakref.ref(material)
            if len(pipe._shading_kept) >= _SHADING_KEPT:
                pipe._shading_kept.clear()
            pipe._shading_kept[key] = kept
        for name in _SHADING_FIELDS:
            setattr(self, name, kept[name])

    def vertex_stage(self):
        n = self.mesh.n_vertices
        self.clip = self._buffer("clip", (n, 4))
        self.screen = self._buffer("screen", (n, 3), np.int32)    # x, y, outcode
        self.win_z = self._buffer("win_z", n)
        use_normals = self.mode in (GOURAUD, PHONG)
        # eye-space positions: for the view vector and point lights (not unlit, Lambert,
        # or Blinn-Phong under a perspective, which takes the view vector from pixel rays)
        use_eye = (self.variant in (FLAT, GOURAUD, PHONG, PHONG_RUNS)
                   or (self.variant == BLINN and self.view_ray is None))
        normals = self.mesh.normals if use_normals else np.zeros((0, 3), np.float32)
        self.eye = self._buffer("eye", (n if use_eye else 0, 3))
        # float32, as a mesh's normals are: 12 bytes a vertex less (the 14M-triangle
        # dragon: 44 -> 39 bytes a triangle beyond the mesh); the shading renormalizes
        self.eye_normals = self._buffer("eye_normals", (n if use_normals else 0, 3),
                                        np.float32)
        if self.mvp.ndim == 2:
            self.run(parallel.vertex_stage, self.mesh.vertices, self.mvp, self.mv, self.guard,
                     self.width, self.height, normals, self.nmat, self.clip, self.screen,
                     self.win_z, self.eye, self.eye_normals, self.chunks,
                     items=(n, _MIN_VERTICES))
        else:                           # copy i's vertices, by its matrices, into its rows
            self.run(parallel.copies_vertex_stage, self.mesh.vertices, self.mvp, self.mv,
                     self.guard, self.width, self.height, normals, self.nmat, self.clip,
                     self.screen, self.win_z, self.eye, self.eye_normals,
                     items=(n, max(_MIN_VERTICES, self.mesh.vertices.shape[0])))
        self.colors = (self.mesh.colors if self.mesh.colors is not None
                       else np.zeros((0, 4), np.float32))
        self.vertex_rgba = np.zeros((0, 4))
        self.vertex_rest = np.zeros((0, 4))
        if self.mode == GOURAUD:
            mat = self.material        # Lambert: directional lights, no specular
            lambert = bool((self.lights[:, 0] == 1.0).all() and not mat[7:10].any()
                           and mat[15] in (BLINN_PHONG, PHONG_MODEL))
            self.vertex_rgba = self._buffer("vertex_rgba", (n, 4))
            self.run(parallel.lighting_stage, self.eye, self.eye_normals, self.colors,
                     self.mesh.colors is not None, self.material, self.lights,
                     self.light_model, self.vertex_rgba, self.chunks, lambert,
                     items=(n, _MIN_VERTICES))
            if self.tex[0] != 0:         # lit without the diffuse colour (kernels/fragment.py)
                black = self.material.copy()
                black[3:6] = 0.0
                self.vertex_rest = self._buffer("vertex_rest", (n, 4))
                self.run(parallel.lighting_stage, self.eye, self.eye_normals, self.colors,
                         False, black, self.lights, self.light_model, self.vertex_rest,
                         self.chunks, lambert, items=(n, _MIN_VERTICES))

    def setup_stage(self, f0, f1):
        """Set up faces ``f0..f1-1`` (a batch: the records hold one batch at a time)."""
        faces = self.mesh.faces[f0:f1]
        m = faces.shape[0]
        n_bands = (self.height + BAND_ROWS - 1) // BAND_ROWS
        self.counts = self._buffer("counts", (self.chunks, n_bands), np.int64)
        self._records(m + 64 + m // 64)
        args = (faces, f0, self.clip, self.screen, self.guard, self.width, self.height,
                CULL_MODES[self.pipe.cull], self.pipe.front_face == "ccw")
        result = np.zeros((self.chunks, 3), np.int64)
        self.run(parallel.setup_stage, faces, f0, self.clip, self.screen, self.win_z, *args[4:],
                 *self.records, self.rec_mask, self.counts, result,
                 items=(m, _MIN_FACES))
        self.slots = result[:, 0].copy()             # each chunk's slots
        self.n_slots, self.n_records, n_pieces = result.sum(axis=0).tolist()  # kept: records
        pieces = result[:, 2]
        if n_pieces:
            if m + n_pieces > self.rec_face.shape[0]:
                self._records(m + n_pieces, keep=m)
            starts = m + np.concatenate([[0], np.cumsum(pieces)[:-1]]).astype(np.int64)
            self.n_records += int(self.run(parallel.clipped_stage, *args, self.slots, starts,
                                           *self.records, self.rec_mask, self.counts,
                                           items=(m, _MIN_FACES)))   # scans every slot
        self.n_faces = m

    def _records(self, capacity, keep=0):
        """Record arrays (layout in ``kernels/setup.py``) for ``capacity`` slots, keeping
        the first ``keep`` slots of the current ones."""
        old = (*self.records, self.rec_mask) if keep else ()
        suffix = "_grown" if keep else ""      # growing must not overwrite what it copies
        new = (self._buffer("rec_face" + suffix, capacity, np.int32),
               self._buffer("rec_fx" + suffix, (capacity, 3), np.int32),
               self._buffer("rec_fy" + suffix, (capacity, 3), np.int32),
               self._buffer("rec_z" + suffix, (capacity, 3)),
               self._buffer("rec_box" + suffix, (capacity, 4), np.int32),
               self._buffer("rec_mask" + suffix, capacity, np.uint8))
        for was, fresh in zip(old, new):
            fresh[:keep] = was[:keep]
        self.records, self.rec_mask = new[:5], new[5]
        self.rec_face, self.rec_fx, self.rec_fy, self.rec_z, self.rec_box = self.records

    def bin_stage(self):
        offsets = np.empty(self.counts.shape, np.int64)
        self.band_start = np.empty(self.counts.shape[1] + 1, np.int64)
        total = bin_offsets(self.counts, offsets, self.band_start)
        self.items = self._buffer("items", total, np.int32)
        self.run(parallel.bin_stage, self.rec_face, self.rec_box, self.n_faces, self.slots,
                 offsets, self.items, items=(self.n_slots, _MIN_SLOTS))

    def band_work(self, pixels):
        """``run``'s ``items`` for a stage over ``pixels`` pixels of bands: plus
        ``_ITEM_PIXELS`` per record in this batch's band lists."""
        return pixels + _ITEM_PIXELS * self.items.shape[0], _MIN_BAND_WORK

    def raster_stage(self, depth_write, first, last):
        """Rasterize the batch's records (``first``, ``last``: the draw's first and last
        batch). "less", "lequal", "greater" and "gequal" with depth writes (``_WORD_FUNCS``)
        work on visibility words (``kernels/raster.py``): per worker and band when the draw
        is one batch, else on words for the whole frame, packed before the first batch and
        unpacked after the last.

        Only the bands with records are rasterized; ``touched`` flags the bands any batch
        had records in, and ``spans`` (bands, 2) receives, after the last batch, the columns
        (c0, c1) of each band whose ids are this draw's (-1 where it drew nothing; c0 > c1:
        none). The other ids are not written, and the shading looks at the spans only."""
        self.ids = self._buffer("ids", self.width * self.height, np.int32)
        n_bands = self.band_start.shape[0] - 1
        if first:
            self.touched = np.zeros(n_bands, np.uint8)
            self.spans = np.empty((n_bands, 2), np.int64)
        before = self.touched.copy()
        # whole rows when last, unless the words say better
        bands = mark_bands(self.band_start, self.touched, last, self.width, self.spans)
        columns = self.width
        n_items = self.items.shape[0]
        if n_items * _ITEM_PIXELS < _MIN_BAND_WORK:     # few records: how wide they reach
            c0, c1 = band_columns(self.items, 0, n_items, self.rec_box)      # is cheap
            columns = max(c1 - c0 + 1, 0)
        items = self.band_work(bands * BAND_ROWS * columns)
        depth = self.pipe.depth.reshape(-1)
        func = DEPTH_FUNCS.index(self.pipe.depth_func)
        if func in _WORD_FUNCS and depth_write:
            mode = _WORD_FUNCS[func]
            n_segments = (self.width + SEGMENT - 1) // SEGMENT
            rows = self.threads
            if not (first and last):
                rows = (self.height + BAND_ROWS - 1) // BAND_ROWS
            vis = self._buffer("vis", (rows, BAND_ROWS * self.width + VIS_PAD), np.uint64)
            bounds = self._buffer("bounds", (rows, BAND_ROWS * n_segments), np.uint64)
            if first and last:
                return self.run(parallel.raster_stage_band_words, self.items, self.band_start,
                                *self.records, self.rec_mask, depth.view(np.int32), self.ids,
                                self.width, self.height, vis, bounds, self.spans, mode,
                                items=items)
            if first:
                self.run(parallel.pack_stage, depth.view(np.int32), self.width, self.height,
                         vis, bounds, mode)
            passed = self.run(parallel.raster_stage_words, self.items, self.band_start,
                              *self.records, self.rec_mask, self.width, self.height, vis, bounds,
                              mode, items=items)
            if last:
                self.run(parallel.unpack_stage, vis, depth.view(np.int32), self.ids,
                         self.width, self.height, self.touched, mode)
            return passed
        return self.run(parallel.raster_stage, self.items, self.band_start, *self.records,
                        depth, self.ids, self.width, self.height, func, bool(depth_write),
                        before, items=items)

    def fragment_state(self, material, blend, alpha_ref, depth_write):
        """What the general fragment path needs: the texture's packed arrays and codes, the
        blend and alpha-test state, and whether the draw runs forward (blending or alpha
        test: fragment by fragment) or deferred (visibility first; everything else)."""
        self.general = (material.texture is not None or blend != BLEND_NONE
                        or alpha_ref is not None)
        self.forward = blend != BLEND_NONE or alpha_ref is not None
        self.tex = np.zeros(5, np.int64)
        self.texels, self.table = _NO_TEXELS, _NO_TABLE
        self.uvs = np.zeros((0, 2), np.float32)
        if material.texture is not None:
            self.texels, self.table, *codes = material.texture.packed()
            self.tex[:] = (1, TEXTURE_MODES.index(material.texture_mode), *codes)
            self.uvs = self.mesh.uvs
        self.state = np.array([DEPTH_FUNCS.index(self.pipe.depth_func), int(depth_write),
                               blend, int(alpha_ref is not None)], np.int64)
        self.alpha_ref = 0.0 if alpha_ref is None else float(alpha_ref)

    def forward_stage(self):
        """Blend or alpha test the draw fragment by fragment (``forward.forward_band``). Its
        way of colouring is chosen here, by which of the texels, the per-vertex L and R and
        the directional light table are passed as None, so a way compiles little of the
        others' code: the directional way (LAMBERT, BLINN, untextured), span colours
        (untextured unlit, flat, Gouraud), else the general fragment path."""
        normals = self.eye_normals if self.mode == PHONG else np.zeros((0, 3), np.float32)
        ray, eye = self.specular_view()
        specular = SPEC_NONE if self.variant != BLINN else SPEC_RAYS if eye is None else SPEC_EYE
        textured = self.tex[0] != 0
        directional = self.variant in (LAMBERT, BLINN) and not textured
        general = textured or (self.mode == PHONG and not directional)
        return self.run(
            parallel.forward_stage, self.items, self.band_start, *self.records,
            self.pipe.depth.reshape(-1), self.pipe.color.reshape(-1), self.width, self.height,
            self.state, self.alpha_ref, self.mode, self.mesh.faces, self.clip, self.eye, normals,
            self.colors, self.mesh.colors is not None,
            None if directional else self.vertex_rgba, self.vertex_rest if general else None,
            self.uvs, self.material, self.lights, self.light_model,
            self.texels if textured else None, self.table, self.tex,
            self.dir_lights if directional else None, self.rgba, specular,
            np.zeros(4) if ray is None else ray, self.material[10], self.whole_shininess)

    def specular_view(self):
        """Where the directional kernels take the view vector for a Blinn-Phong specular:
        (the pixel rays, None) for a perspective projection, (None, the eye-space vertices)
        for any other; (None, None) when the variant is not BLINN (no specular)."""
        if self.variant != BLINN:
            return None, None
        return (self.view_ray, None) if self.view_ray is not None else (None, self.eye)

    def shade_stage(self):
        """Colour the visible pixels with this draw's kernel variant (one worker kernel each)."""
        normals = self.eye_normals if self.mode == PHONG else np.zeros((0, 3), np.float32)
        faces, clip, color = self.mesh.faces, self.clip, self.pipe.color.reshape(-1)
        width, height = self.width, self.height
        ids, spans = self.ids, self.spans
        variant = self.variant
        run = functools.partial(self.run, items=self.band_work(span_pixels(spans, BAND_ROWS)))
        if variant == CONSTANT:
            run(parallel.shade_stage_constant, ids, spans, width, height, self.rgba, color)
        elif variant == UNLIT_COLORS:
            run(parallel.shade_stage_unlit_colors, ids, spans, width, height, faces, clip,
                self.colors, color)
        elif variant in (LAMBERT, BLINN):
            ray, eye = self.specular_view()
            run(parallel.shade_stage_directional, ids, spans, width, height, faces, clip,
                normals, ray, eye, self.dir_lights, self.rgba, self.material[10],
                self.whole_shininess, color)
        elif variant == PHONG_RUNS:
            run(parallel.shade_stage_phong_runs, ids, spans, width, height, faces, clip,
                self.eye, normals, self.material, self.lights, self.light_model, color)
        elif variant == LAMBERT_TEXTURED:
            run(parallel.shade_stage_lambert_textured, ids, spans, width, height, faces, clip,
                normals, self.dir_lights, self.rgba, color, self.uvs, self.lambert_rest,
                self.texels, self.table, self.tex)
        elif self.general:
            run(parallel.shade_general_stage, ids, spans, width, height, variant, faces, clip,
                self.eye, normals, self.colors, self.mesh.colors is not None, self.vertex_rgba,
                self.vertex_rest, self.uvs, self.material, self.lights, self.light_model,
                self.texels, self.table, self.tex, color)
        elif variant == FLAT:
            run(parallel.shade_stage_flat, ids, spans, width, height, faces, self.eye,
                self.colors, self.mesh.colors is not None, self.material, self.lights,
                self.light_model, color)
        else:
            worker = {GOURAUD: parallel.shade_stage_gouraud,
                      PHONG: parallel.shade_stage_phong}[variant]
            run(worker, ids, spans, width, height, faces, clip, self.eye, normals, self.colors,
                self.mesh.colors is not None, self.vertex_rgba, self.material, self.lights,
                self.light_model, color)

    def constant_term(self):
        """The Lambert kernels' constant rgba: emission + ambient colour · scene ambient, and
        the material's alpha."""
        mat = self.material
        rgba = np.zeros(4)
        ambient_rgb = mat[3:6] if mat[14] != 0.0 else mat[0:3]
        rgba[:3] = mat[11:14] + ambient_rgb * self.ambient
        rgba[3] = mat[6]
        return rgba

    def shade_variant(self):
        """The shading kernel for this draw (DESIGN.md: chosen once per draw, not tested per
        pixel), with the directional light table it uses ((L, 6): direction, Kd·I; BLINN
        (L, 9): and Ks·I) and the constant rgba (4,); sets ``whole_shininess`` (BLINN's
        shininess as an int when whole and below 256, else −1)."""
        mat = self.material
        dir_lights = np.zeros((0, 6))
        self.whole_shininess = -1
        self.view_ray = _perspective_rays(self.pipe.projection)   # None: not a perspective
        rgba = np.zeros(4)
        has_colors = self.mesh.colors is not None
        textured = self.tex[0] != 0
        lights = self.lights
        # one-sided Phong, material colours, only directional lights: the directional
        # kernels, with Kd·I (and for BLINN Ks·I) per light
        directional = (self.mode == PHONG and not has_colors and not self.two_sided
                       and (lights[:, 0] == 1.0).all())
        black_specular = not mat[7:10].any()
        lambert = directional and black_specular and mat[15] in (BLINN_PHONG, PHONG_MODEL)
        if lambert:                     # direction and Kd·I per light
            lambert_lights = np.concatenate((lights[:, 1:4], mat[3:6] * lights[:, 4:7]), axis=1)
        blinn = directional and not lambert and not textured and mat[15] == BLINN_PHONG
        if blinn:
            # Lambert plus a Blinn-Phong specular: also Ks·I per light; the shininess as a
            # whole number for the power by squaring (< 256), else -1
            blinn_lights = np.concatenate((lights[:, 1:4], mat[3:6] * lights[:, 4:7],
                                           mat[7:10] * lights[:, 4:7]), axis=1)
            s = mat[10]
            self.whole_shininess = int(s) if s == int(s) and s < 256 else -1
        if self.forward and blinn:      # forward's directional spans (no eye positions
            # for LAMBERT, nor for BLINN with pixel rays: forward_band reads ``eye`` only
            # outside its directional path)
            return BLINN, blinn_lights, self.constant_term()
        if self.forward and lambert and not textured:
            return LAMBERT, lambert_lights, self.constant_term()
        if self.forward or (textured and self.tex[1] != MODULATE):
            return self.mode, dir_lights, rgba
        if self.mode == UNLIT and not textured:
            rgba[:] = mat[3:7]
            return (UNLIT_COLORS if has_colors else CONSTANT), dir_lights, rgba
        if lambert:
            rgba = self.constant_term()
            dir_lights = lambert_lights
            if textured:                # the part of rgba the texture does not modulate
                self.lambert_rest = np.zeros(4)
                self.lambert_rest[:3] = mat[11:14] + (0.0 if mat[14] != 0.0
                                                         else mat[0:3] * self.ambient[:3])
                return LAMBERT_TEXTURED, dir_lights, rgba
            return LAMBERT, dir_lights, rgba
        if blinn:
            return BLINN, blinn_lights, self.constant_term()
        if self.mode == PHONG and not has_colors and not textured:
            return PHONG_RUNS, dir_lights, rgba
        return self.mode, dir_lights, rgba
