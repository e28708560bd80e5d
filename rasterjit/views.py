"""Ready-made views of a mesh: an automatic camera, a default light rig, a turntable, stats.

Owns what ``rasterjit view``, ``turntable`` and ``info`` do with a mesh, as library calls:
fitting a camera to a mesh's bounds, the default lighting, orbiting frames, and a mesh's
counts and closedness. Uses only the public pipeline API; no pixel work of its own.
"""
import numpy as np

from . import transforms
from .errors import InputTypeError
from .lights import AmbientLight, DirectionalLight
from .material import Material
from .mesh import Mesh
from .pipeline import Pipeline

VIEW_DIRECTION = np.array([0.55, 0.4, 1.0])      # from the model towards the camera
FOV = 35.0


def default_lights():
    """A key light from the upper left, a weaker fill light from the right and a headlight."""
    return [AmbientLight(0.12),
            DirectionalLight((0.5, -0.7, -0.6), 0.75),
            DirectionalLight((-0.8, -0.2, 0.3), 0.25),
            DirectionalLight((0.0, 0.0, -1.0), 0.2, space="camera")]


def fit_camera(pipe, mesh, azimuth=0.0, elevation=0.0):
    """Point ``pipe``'s camera at ``mesh`` so its bounding sphere fills the view, from the
    default direction turned by ``azimuth`` (about the up axis) and ``elevation`` degrees.

    Scale-free: distance, near and far follow the bounding sphere's radius whatever its size
    (a mesh 1e-30 across fills the frame like one 1 across). Only a mesh without extent (all
    vertices at one point) gets a stand-in radius: 1e-6 of the point's distance from the
    origin (so the eye is a different point in float64 even at 1e30), or 1e-12 at the
    origin."""
    lo, hi = mesh.bounds()              # float64: the float32 extent cannot under/overflow
    center = (lo + hi) / 2
    radius = float(np.linalg.norm(hi - lo)) / 2
    if not 0.0 < radius < np.inf:
        radius = max(float(np.abs(center).max()) * 1e-6, 1e-12)
    direction = VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION)
    turn = transforms.rotate_y(azimuth)[:3, :3] @ transforms.rotate_x(-elevation)[:3, :3]
    direction = turn @ direction
    aspect = pipe.width / pipe.height
    half = np.radians(FOV / 2)
    half = min(half, np.arctan(np.tan(half) * aspect))       # the narrower of the two
    distance = radius / np.sin(half) * 0.9      # the bounding sphere over-states most models
    pipe.view = transforms.look_at(center + direction * distance, center, (0.0, 1.0, 0.0))
    pipe.projection = transforms.perspective(FOV, aspect, max(distance - radius * 1.5,
                                                              distance * 1e-3),
                                             distance + radius * 1.5)


def signed_volume(mesh):
    """The signed volume enclosed by the faces (divergence theorem); negative when the faces
    wind clockwise seen from outside."""
    tri = mesh.vertices.astype(np.float64)[mesh.faces]
    return float(np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0)


def render_view(mesh, width=800, height=600, wireframe=None, azimuth=0.0, elevation=0.0,
                material=None, background=(0.12, 0.13, 0.16)):
    """A Pipeline holding ``mesh`` framed, lit by :func:`default_lights` and Phong shaded,
    with an optional wireframe overlay colour. ``mesh`` may also be a list of ``(mesh,
    material)`` parts (as :func:`rasterjit.load_parts` gives for an OBJ with materials):
    a part's own material is used unless ``material`` is given, and see-through parts are
    blended over the opaque ones."""
    parts = _parts(mesh)
    pipe = Pipeline(width, height, background=background)
    whole = Mesh.merge([m for m, _ in parts])
    if whole.n_faces == 0:
        return pipe
    if signed_volume(whole) < 0:         # faces wind clockwise seen from outside
        parts = [(m.flipped(), mat) for m, mat in parts]
    fit_camera(pipe, whole, azimuth, elevation)
    pipe.lights = default_lights()
    fallback = Material(diffuse=(0.78, 0.76, 0.72), specular=0.25, shininess=40.0)
    chosen = [(m, material or mat or fallback) for m, mat in parts]
    for m, mat in sorted(chosen, key=lambda part: part[1].diffuse[3] < 1.0):
        see_through = mat.diffuse[3] < 1.0
        pipe.draw(m, mat, shading="phong", blend="over" if see_through else None,
                  depth_write=not see_through)
    if wireframe is not None:
        for m, _ in parts:
            pipe.draw_wireframe(m, wireframe)
    return pipe


def _parts(mesh):
    """``mesh`` (a Mesh, or a list of (Mesh, Material or None) pairs) as such a list."""
    if isinstance(mesh, Mesh):
        return [(mesh, None)]
    if isinstance(mesh, (list, tuple)) and mesh and all(
            isinstance(p, tuple) and len(p) == 2 and isinstance(p[0], Mesh)
            and (p[1] is None or isinstance(p[1], Material)) for p in mesh):
        return list(mesh)
    raise InputTypeError(f"mesh must be a rasterjit.Mesh or a list of (Mesh, Material or None) "
                    f"pairs, got {type(mesh).__name__}")


def turntable(mesh, frames=36, **view_args):
    """Yield ``frames`` (H, W, 3) uint8 images of the mesh (or parts, as :func:`render_view`
    takes) turning once about the up axis."""
    for i in range(frames):
        yield render_view(mesh, azimuth=360.0 * i / frames, **view_args).to_array()


def mesh_info(mesh):
    """Counts, bounds, attributes and closedness of a mesh, as a dict."""
    info = {"vertices": mesh.n_vertices, "triangles": mesh.n_faces,
            "normals": mesh.normals is not None, "uvs": mesh.uvs is not None,
            "colors": None if mesh.colors is None else mesh.colors.shape[1]}
    if mesh.n_vertices:
        lo, hi = mesh.bounds()
        info["bounds"] = (lo.tolist(), hi.tolist())
    if mesh.n_faces:
        # merge vertices at equal positions so uv/normal seams do not count as open edges
        _, canon = np.unique(mesh.vertices, axis=0, return_inverse=True)
        f = canon.reshape(-1)[mesh.faces.astype(np.int64)]
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        _, uses = np.unique(edges, axis=0, return_counts=True)
        info["boundary_edges"] = int((uses == 1).sum())
        info["non_manifold_edges"] = int((uses > 2).sum())
        info["closed"] = bool((uses == 2).all())
        info["signed_volume"] = signed_volume(mesh)
    return info
