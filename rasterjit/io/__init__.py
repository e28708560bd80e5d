"""Files in and out: mesh files, OBJ material libraries, scene files (TOML) and images."""
from ..errors import MeshFileError, MeshFormatError, SceneError
from .images import save_image, to_uint8
from .meshes import load_mesh, save_mesh
from .mtl import load_parts, read_mtl
from .scene import load_scene, parse_scene, render_scene

__all__ = ["MeshFileError", "MeshFormatError", "load_mesh", "load_parts", "read_mtl",
           "save_mesh", "SceneError", "load_scene", "parse_scene", "render_scene", "save_image",
           "to_uint8"]
