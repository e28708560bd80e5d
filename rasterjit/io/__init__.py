"""Files in and out: mesh files, scene files (TOML) and images."""
from ..errors import MeshFileError, MeshFormatError, SceneError
from .images import save_image, to_uint8
from .meshes import load_mesh, save_mesh
from .scene import load_scene, parse_scene, render_scene

__all__ = ["MeshFileError", "MeshFormatError", "load_mesh", "save_mesh", "SceneError",
           "load_scene", "parse_scene", "render_scene", "save_image", "to_uint8"]
