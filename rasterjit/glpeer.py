"""Mesa's llvmpipe (OpenGL on the CPU) as a peer: the baseline ``rasterjit bench`` and
``benchmarks/`` time in the same run, and the independent reference ``tests/test_opengl.py``
compares the pipeline against.

Owns a headless OpenGL 3.3 core context (moderngl over EGL, Mesa's llvmpipe), off-screen
framebuffers read back top row first (rasterjit's image layout), and three GLSL programs:
unlit triangles from clip-space vertices with per-vertex RGBA; per-pixel Lambert lighting
with one directional light (the benchmark shader); and per-pixel OpenGL 2.1 fixed-function
lighting (§2.14.1, local viewer, lights and positions in eye space, no per-light ambient:
``c = e + a_m·a_scene + Σ att·spot·(max(n·l, 0)·d_m·d_l + [n·l > 0]·max(n·h, 0)^s·s_m·s_l)``,
``h = normalize(l + v)``). Lights are given as OpenGL's glLight takes them: an eye-space
position (w = 0: a direction towards the light), colour, attenuation and spot parameters.

``lights_from`` converts rasterjit's lights to that form (written here, independently of
``rasterjit.lights``); ``lit_frame`` and ``unlit_frame`` set up the llvmpipe twins of a
Pipeline draw.

Optional and test/benchmark-only: moderngl is not a dependency, nothing in the renderer
imports this module, and every entry point raises ``GLUnavailable`` (with the reason) when
moderngl, EGL or llvmpipe is missing; it never falls back to anything else.
"""
import os

import numpy as np

from .errors import InputError, InputTypeError

MAX_LIGHTS = 8
_CONTEXT = {}


class GLUnavailable(RuntimeError):
    """No headless llvmpipe OpenGL context here (the message says why)."""


def context():
    """The process's llvmpipe context (created on first use, current on the thread that
    created it: use this module from one thread), or GLUnavailable."""
    if "ctx" in _CONTEXT:
        return _CONTEXT["ctx"]
    if "error" in _CONTEXT:
        raise GLUnavailable(_CONTEXT["error"])
    try:
        import moderngl
    except ImportError as exc:
        _CONTEXT["error"] = f"moderngl is not installed ({exc}); pip install moderngl"
        raise GLUnavailable(_CONTEXT["error"]) from None
    # Mesa's switches for a software, window-less context (harmless where already set)
    for name, value in (("EGL_PLATFORM", "surfaceless"), ("LIBGL_ALWAYS_SOFTWARE", "1"),
                        ("GALLIUM_DRIVER", "llvmpipe")):
        os.environ.setdefault(name, value)
    try:
        ctx = moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as exc:        # moderngl raises plain Exception when EGL fails
        _CONTEXT["error"] = (f"no headless EGL OpenGL context ({exc}); needs Mesa's libegl1, "
                             f"libegl-mesa0, libgl1-mesa-dri, libgbm1")
        raise GLUnavailable(_CONTEXT["error"]) from None
    renderer = ctx.info.get("GL_RENDERER", "?")
    if "llvmpipe" not in renderer:
        ctx.release()
        _CONTEXT["error"] = f"the EGL context renders with {renderer!r}, not Mesa's llvmpipe"
        raise GLUnavailable(_CONTEXT["error"])
    ctx.gc_mode = "auto"            # release buffers and framebuffers with their Python objects
    _CONTEXT["ctx"] = ctx
    return ctx


def available():
    """None when llvmpipe can be used, else the reason it cannot."""
    try:
        context()
    except GLUnavailable as exc:
        return str(exc)
    return None


def renderer():
    """GL_RENDERER and the driver's version, e.g. 'llvmpipe (LLVM 15.0.6, 256 bits),
    Mesa 22.3.6'."""
    info = context().info
    version = info["GL_VERSION"]
    at = version.find("Mesa")
    return f"{info['GL_RENDERER']}, {version[at:] if at >= 0 else version}"


class Target:
    """An off-screen framebuffer of ``width`` x ``height``: RGBA colour (``"f1"``: RGBA8
    unsigned normalized, read back as uint8; ``"f4"``: RGBA32F, unclamped, float32) and a
    24-bit depth buffer; depth test GL_LESS unless ``begin`` is told otherwise, no culling,
    no blending."""

    FORMATS = {"f1": np.uint8, "f4": np.float32}      # moderngl's dtype names

    def __init__(self, width, height, dtype="f1"):
        if dtype not in self.FORMATS:
            raise InputError(f"dtype must be one of {tuple(self.FORMATS)}, got {dtype!r}")
        ctx = context()
        self.ctx, self.width, self.height, self.dtype = ctx, int(width), int(height), dtype
        size = (self.width, self.height)
        self.color = ctx.renderbuffer(size, 4, dtype=dtype)
        self.depth = ctx.depth_texture(size)
        self.fbo = ctx.framebuffer([self.color], self.depth)
        self._pixels = bytearray(self.width * self.height * 4
                                 * np.dtype(self.FORMATS[dtype]).itemsize)

    def begin(self, background=(0.0, 0.0, 0.0, 1.0), depth_func="<", clear_depth=1.0):
        """Bind, clear colour to ``background`` and depth to ``clear_depth``, set the raster
        state (``depth_func`` in moderngl's notation: "<", "<=", ">", ">=", ...)."""
        import moderngl
        self.fbo.use()
        self.ctx.viewport = (0, 0, self.width, self.height)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)
        self.ctx.depth_func = depth_func
        self.fbo.clear(*background, depth=clear_depth)

    def finish_and_read(self):
        """glFinish, then read the colour buffer back into host memory (the end of a
        timed frame)."""
        self.ctx.finish()
        self.fbo.read_into(self._pixels, components=4, dtype=self.dtype)

    def color_array(self):
        """The last colour read back: (H, W, 4), row 0 at the top (a copy)."""
        img = np.frombuffer(self._pixels, self.FORMATS[self.dtype])
        img = img.reshape(self.height, self.width, 4)
        return img[::-1].copy()

    def depth_array(self):
        """The window depth buffer: (H, W) float32, row 0 at the top."""
        data = self.fbo.read(components=1, dtype="f4", attachment=-1)
        return np.frombuffer(data, np.float32).reshape(self.height, self.width)[::-1].copy()


_UNLIT_VS = """
#version 330
in vec4 in_clip;
in vec4 in_color;
out vec4 v_color;
void main() { gl_Position = in_clip; v_color = in_color; }
"""
_UNLIT_FS = """
#version 330
in vec4 v_color;
out vec4 f_color;
void main() { f_color = v_color; }
"""
_LIT_VS = """
#version 330
uniform mat4 mvp;
uniform mat4 mv;
uniform mat3 normal_matrix;
in vec3 in_position;
in vec3 in_normal;
out vec3 v_eye;
out vec3 v_normal;
void main() {
    gl_Position = mvp * vec4(in_position, 1.0);
    v_eye = (mv * vec4(in_position, 1.0)).xyz;
    v_normal = normal_matrix * in_normal;
}
"""
# Lambert per pixel, one directional light: the benchmark shader (base = e + a_m·a_scene).
_LAMBERT_FS = """
#version 330
uniform vec3 to_light;          // unit, eye space
uniform vec3 light_diffuse;     // d_m·d_l
uniform vec4 base;              // rgb: e + a_m·a_scene; a: the diffuse alpha
in vec3 v_eye;
in vec3 v_normal;
out vec4 f_color;
void main() {
    float ndotl = max(dot(normalize(v_normal), to_light), 0.0);
    f_color = vec4(base.rgb + ndotl * light_diffuse, base.a);
}
"""
_FIXED_FUNCTION_FS = """
#version 330
#define MAX_LIGHTS %d
uniform int n_lights;
uniform vec4 position[MAX_LIGHTS];      // eye space; w = 0: direction towards the light
uniform vec3 diffuse[MAX_LIGHTS];       // d_l
uniform vec3 specular[MAX_LIGHTS];      // s_l
uniform vec3 attenuation[MAX_LIGHTS];   // kc, kl, kq
uniform vec3 spot_direction[MAX_LIGHTS];
uniform float spot_cutoff[MAX_LIGHTS];  // degrees; 180: no cone
uniform float spot_exponent[MAX_LIGHTS];
uniform vec3 scene_ambient;             // a_scene
uniform vec3 m_ambient;
uniform vec4 m_diffuse;
uniform vec3 m_specular;
uniform vec3 m_emission;
uniform float m_shininess;
in vec3 v_eye;
in vec3 v_normal;
out vec4 f_color;
void main() {
    vec3 n = normalize(v_normal);
    vec3 v = normalize(-v_eye);                      // local viewer
    vec3 c = m_emission + m_ambient * scene_ambient;
    for (int i = 0; i < n_lights; i++) {
        vec3 l;
        float att = 1.0;
        if (position[i].w == 0.0) {
            l = normalize(position[i].xyz);
        } else {
            vec3 d = position[i].xyz / position[i].w - v_eye;
            float dist = length(d);
            l = d / dist;
            att = 1.0 / (attenuation[i].x + attenuation[i].y * dist
                         + attenuation[i].z * dist * dist);
        }
        float spot = 1.0;
        if (spot_cutoff[i] != 180.0) {
            float cos_angle = dot(-l, normalize(spot_direction[i]));
            spot = cos_angle >= cos(radians(spot_cutoff[i]))
                   ? pow(max(cos_angle, 0.0), spot_exponent[i]) : 0.0;
        }
        float ndotl = dot(n, l);
        vec3 h = normalize(l + v);
        float ndoth = max(dot(n, h), 0.0);
        float spec = ndotl > 0.0 ? (m_shininess == 0.0 ? 1.0 : pow(ndoth, m_shininess)) : 0.0;
        c += att * spot * (max(ndotl, 0.0) * m_diffuse.rgb * diffuse[i]
                           + spec * m_specular * specular[i]);
    }
    f_color = vec4(c, m_diffuse.a);
}
""" % MAX_LIGHTS


def _program(name):
    programs = _CONTEXT.setdefault("programs", {})
    if name not in programs:
        vs, fs = {"unlit": (_UNLIT_VS, _UNLIT_FS), "lambert": (_LIT_VS, _LAMBERT_FS),
                  "fixed_function": (_LIT_VS, _FIXED_FUNCTION_FS)}[name]
        programs[name] = context().program(vertex_shader=vs, fragment_shader=fs)
    return programs[name]


def _f32(values, shape_tail):
    arr = np.ascontiguousarray(values, dtype=np.float32)
    if arr.ndim != 2 or arr.shape[1] != shape_tail:
        raise InputError(f"expected an (N, {shape_tail}) array, got shape {arr.shape}")
    return arr


class Triangles:
    """Triangles given in clip space ((V, 4) vertices, (M, 3) faces) with per-vertex RGBA
    colours (V, 4), uploaded once; ``draw`` renders them unlit into a Target."""

    def __init__(self, clip, faces, colors):
        ctx = context()
        self._buffers = [ctx.buffer(_f32(clip, 4).tobytes()),
                         ctx.buffer(_f32(colors, 4).tobytes()),
                         ctx.buffer(np.ascontiguousarray(faces, np.uint32).tobytes())]
        self.vao = ctx.vertex_array(_program("unlit"),
                                    [(self._buffers[0], "4f", "in_clip"),
                                     (self._buffers[1], "4f", "in_color")],
                                    index_buffer=self._buffers[2], index_element_size=4)

    def draw(self):
        self.vao.render()


def render_triangles(clip, faces, colors, width, height, dtype="f4",
                     background=(0.0, 0.0, 0.0, 0.0)):
    """One frame of unlit clip-space triangles: (colour (H, W, 4), depth (H, W)), row 0 at
    the top."""
    target = Target(width, height, dtype)
    target.begin(background)
    Triangles(clip, faces, colors).draw()
    target.finish_and_read()
    return target.color_array(), target.depth_array()


class GLLight:
    """A light as glLight takes it (eye space): ``position`` (x, y, z, w), w = 0 for a
    direction towards the light; ``diffuse`` and ``specular`` colours (specular defaults to
    the diffuse colour); ``attenuation`` (kc, kl, kq); ``spot_cutoff`` degrees (180: none)."""

    def __init__(self, position, diffuse=(1.0, 1.0, 1.0), specular=None, attenuation=(1, 0, 0),
                 spot_direction=(0.0, 0.0, -1.0), spot_cutoff=180.0, spot_exponent=0.0):
        self.position = tuple(float(x) for x in position)
        self.diffuse = tuple(float(x) for x in diffuse)
        self.specular = self.diffuse if specular is None else tuple(float(x) for x in specular)
        self.attenuation = tuple(float(x) for x in attenuation)
        self.spot_direction = tuple(float(x) for x in spot_direction)
        self.spot_cutoff = float(spot_cutoff)
        self.spot_exponent = float(spot_exponent)


class LitMesh:
    """A mesh (positions (V, 3), normals (V, 3), faces (M, 3)) uploaded once, drawn lit per
    pixel: ``shader="lambert"`` (one directional light, no specular) or
    ``"fixed_function"`` (the whole formula, up to MAX_LIGHTS lights)."""

    def __init__(self, positions, normals, faces, shader="fixed_function"):
        ctx = context()
        self.program = _program(shader)
        self.shader = shader
        self._buffers = [ctx.buffer(_f32(positions, 3).tobytes()),
                         ctx.buffer(_f32(normals, 3).tobytes()),
                         ctx.buffer(np.ascontiguousarray(faces, np.uint32).tobytes())]
        self.vao = ctx.vertex_array(self.program,
                                    [(self._buffers[0], "3f", "in_position"),
                                     (self._buffers[1], "3f", "in_normal")],
                                    index_buffer=self._buffers[2], index_element_size=4)

    def set_camera(self, projection, view, model=None):
        """Matrices as numpy 4x4 column-vector transforms (rasterjit's convention)."""
        mv = np.asarray(view, np.float64) @ (np.eye(4) if model is None else model)
        mvp = np.asarray(projection, np.float64) @ mv
        nmat = np.linalg.inv(mv[:3, :3]).T
        # GLSL matrices are column-major: hand over the transpose's bytes
        self.program["mvp"].write(mvp.T.astype(np.float32).tobytes())
        if "mv" in self.program:
            self.program["mv"].write(mv.T.astype(np.float32).tobytes())
        self.program["normal_matrix"].write(nmat.T.astype(np.float32).tobytes())

    def set_lighting(self, lights, material_diffuse=(0.8, 0.8, 0.8, 1.0), material_ambient=None,
                     material_specular=(0, 0, 0), material_emission=(0, 0, 0), shininess=32.0,
                     scene_ambient=(0, 0, 0)):
        """Lights (GLLight, eye space) and glMaterial-style parameters (ambient defaults to
        the diffuse colour)."""
        diffuse = np.array(tuple(material_diffuse) + (1.0,) * (4 - len(material_diffuse)))
        ambient = diffuse[:3] if material_ambient is None else np.asarray(material_ambient)
        base = (np.asarray(material_emission, float) + ambient[:3] * np.asarray(scene_ambient))
        p = self.program
        if self.shader == "lambert":
            if len(lights) != 1 or lights[0].position[3] != 0.0 or any(material_specular):
                raise InputError("the lambert shader takes one directional light, no specular")
            to_light = np.array(lights[0].position[:3])
            p["to_light"].value = tuple(to_light / np.linalg.norm(to_light))
            p["light_diffuse"].value = tuple(diffuse[:3] * np.array(lights[0].diffuse))
            p["base"].value = tuple(base) + (diffuse[3],)
            return
        if len(lights) > MAX_LIGHTS:
            raise InputError(f"at most {MAX_LIGHTS} lights, got {len(lights)}")
        p["n_lights"].value = len(lights)
        fields = (("position", 4), ("diffuse", 3), ("specular", 3), ("attenuation", 3),
                  ("spot_direction", 3), ("spot_cutoff", 1), ("spot_exponent", 1))
        for name, width in fields:
            values = np.zeros((MAX_LIGHTS, width), np.float32)
            for i, light in enumerate(lights):
                values[i] = getattr(light, name)
            p[name].write(values.tobytes())
        p["scene_ambient"].value = tuple(float(x) for x in scene_ambient)
        p["m_ambient"].value = tuple(float(x) for x in ambient[:3])
        p["m_diffuse"].value = tuple(float(x) for x in diffuse)
        p["m_specular"].value = tuple(float(x) for x in material_specular)
        p["m_emission"].value = tuple(float(x) for x in material_emission)
        p["m_shininess"].value = float(shininess)

    def draw(self):
        self.vao.render()


def unlit_frame(pipe, mesh, blend=None):
    """The llvmpipe twin of ``pipe.draw(mesh, shading="unlit", blend=blend)`` (``blend``
    None or "over"; "over" without depth writes, as ``depth_write=False``) for a mesh with
    vertex colours (no texture): a Frame of the pipeline's size and background drawing the
    mesh's clip-space vertices (``pipe.projection @ pipe.view``) with those colours.
    rasterjit's "over" onto an opaque background is OpenGL's
    glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE, ONE_MINUS_SRC_ALPHA)."""
    if mesh.colors is None:
        raise InputError("the GL peer's unlit frame needs a mesh with vertex colours")
    if blend not in (None, "over"):
        raise InputError(f"blend must be None or 'over', got {blend!r}")
    mvp = np.asarray(pipe.projection, np.float64) @ np.asarray(pipe.view, np.float64)
    clip = np.c_[mesh.vertices.astype(np.float64), np.ones(mesh.n_vertices)] @ mvp.T
    colors = mesh.colors
    if colors.shape[1] == 3:
        colors = np.c_[colors, np.ones(len(colors), np.float32)]
    triangles = Triangles(clip, mesh.faces, colors)
    return Frame(Target(pipe.width, pipe.height), triangles,
                 tuple(float(c) for c in pipe.framebuffer.background), blend == "over")


class Frame:
    """A complete timed frame of one lit mesh: ``run()`` = clear colour and depth, draw,
    glFinish, read the colour buffer back into host memory. The mesh, matrices and
    uniforms are uploaded once, outside ``run`` (as rasterjit keeps its mesh in memory).
    ``over``: the draw blends (``unlit_frame``) and leaves the depth buffer alone."""

    def __init__(self, target, lit_mesh, background=(0.0, 0.0, 0.0, 1.0), over=False):
        self.target, self.mesh, self.background = target, lit_mesh, background
        self.over = over

    def run(self):
        self.target.begin(self.background)
        self.draw()
        self.target.finish_and_read()

    def draw(self):
        """The draw alone, in the frame's blend state, into the target as it is (after its
        ``begin``)."""
        import moderngl
        ctx, fbo = self.target.ctx, self.target.fbo
        if not self.over:
            ctx.disable(moderngl.BLEND)
        else:
            ctx.enable(moderngl.BLEND)
            ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA, moderngl.ONE,
                              moderngl.ONE_MINUS_SRC_ALPHA)
            fbo.depth_mask = False
        self.mesh.draw()
        fbo.depth_mask = True                     # the next clear writes depth again


def lights_from(view, lights):
    """rasterjit lights as (GLLight list in eye space, scene ambient rgb): a DirectionalLight's
    GL position is the direction towards the light, w = 0; point and spot lights are moved
    by ``view`` (world lights) or taken as they are (camera lights)."""
    from .lights import AmbientLight, DirectionalLight, PointLight, SpotLight
    view = np.asarray(view, np.float64)
    out, ambient = [], np.zeros(3)
    for light in lights:
        world = getattr(light, "space", "world") == "world"
        rot = view[:3, :3] if world else np.eye(3)
        if isinstance(light, AmbientLight):
            ambient += light.color
        elif isinstance(light, DirectionalLight):
            out.append(GLLight(tuple(-(rot @ light.direction)) + (0.0,), light.color))
        elif isinstance(light, PointLight):
            pos = (view @ np.append(light.position, 1.0))[:3] if world else light.position
            spot = {}
            if isinstance(light, SpotLight):
                spot = dict(spot_direction=tuple(rot @ light.direction),
                            spot_cutoff=light.cutoff, spot_exponent=light.exponent)
            out.append(GLLight(tuple(pos) + (1.0,), light.color,
                               attenuation=light.attenuation, **spot))
        else:
            raise InputTypeError(f"not a rasterjit light: {type(light).__name__}")
    return out, ambient


def lit_frame(pipe, mesh, material=None, dtype="f1"):
    """The llvmpipe twin of ``pipe.draw(mesh, material, shading="phong")``: a Frame of the
    pipeline's size, background, camera and lights. It uses the Lambert shader when the
    scene is what that shader computes (one directional light, no specular), else the
    fixed-function one. Only the Blinn-Phong model, one-sided, without vertex colours."""
    from .material import Material
    material = Material() if material is None else material
    if material.model != "blinn-phong" or mesh.colors is not None:
        raise InputError("the GL peer draws the Blinn-Phong model without vertex colours")
    normals = mesh.normals if mesh.normals is not None else mesh.with_normals().normals
    lights, ambient = lights_from(pipe.view, pipe.lights)
    lambert = (len(lights) == 1 and lights[0].position[3] == 0.0
               and not material.specular[:3].any())
    lit = LitMesh(mesh.vertices, normals, mesh.faces, "lambert" if lambert else "fixed_function")
    lit.set_camera(pipe.projection, pipe.view)
    lit.set_lighting(lights, material_diffuse=material.diffuse, material_ambient=material.ambient,
                     material_specular=material.specular[:3],
                     material_emission=material.emission[:3], shininess=material.shininess,
                     scene_ambient=ambient)
    target = Target(pipe.width, pipe.height, dtype)
    return Frame(target, lit, tuple(float(c) for c in pipe.framebuffer.background))
