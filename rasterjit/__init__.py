"""rasterjit: a software rasterizer for Python with Numba-compiled kernels.

The public names live here and nowhere else; see README.md for the API.
"""
from . import draw, errors, shapes
from .errors import (FileFormatError, InputError, InputTypeError, MeshFileError, RasterjitError,
                     ResourceLimitError, SceneError)
from .framebuffer import Framebuffer
from .io import load_mesh, load_parts, read_mtl, save_mesh
from .lights import AmbientLight, DirectionalLight, PointLight, SpotLight
from .material import Material
from .mesh import Mesh
from .pipeline import Pipeline
from .texture import Texture
from .transforms import (compose, frustum, look_at, normal_matrix, ortho, perspective, rotate,
                         rotate_x, rotate_y, rotate_z, scale, transform_points, translate,
                         viewport)

__version__ = "0.1.0"

__all__ = [
    "draw", "errors", "shapes", "Framebuffer", "Mesh", "Pipeline", "Material", "Texture",
    "load_mesh", "load_parts", "read_mtl", "save_mesh",
    "AmbientLight", "DirectionalLight", "PointLight", "SpotLight",
    "compose", "frustum", "look_at", "normal_matrix", "ortho", "perspective", "rotate",
    "rotate_x", "rotate_y", "rotate_z", "scale", "transform_points", "translate", "viewport",
    "RasterjitError", "InputError", "InputTypeError", "FileFormatError", "MeshFileError",
    "SceneError", "ResourceLimitError",
    "__version__",
]
