"""Lights: ambient, directional, point and spot, packed for the shading kernels.

Owns the light types and their conversion to eye space once per draw (``pack_lights``):
"world" lights are transformed by the view matrix, "camera" lights are given in eye space
already and move with the camera (a headlight). Semantics follow OpenGL's glLight (OpenGL
2.1 §2.14.1): a DirectionalLight's ``direction`` is the way its light travels (position
w = 0, no attenuation); point and spot lights attenuate by 1/(kc + kl·d + kq·d²); a spot
lights only inside its cone (``cutoff`` in degrees from its axis, 0..90, or 180 for no
cone) with intensity cos(angle)^exponent. AmbientLights add up to the scene ambient.
"""
import numpy as np

from . import _validate as v
from .errors import InputError, InputTypeError
from .material import color4

SPACES = ("world", "camera")


def _vector3(value, name, nonzero=False):
    arr = v.float_point(value, name, dims=3)
    if nonzero and not np.any(arr):
        raise InputError(f"{name} must not be the zero vector")
    return arr


def _attenuation(value):
    arr = v.float_point(value, "attenuation", dims=3)
    if arr.min() < 0 or not arr.any():
        raise InputError(f"attenuation (kc, kl, kq) must be >= 0 and not all zero, got {value!r}")
    return arr


class AmbientLight:
    """Scene ambient light: adds ``color`` × the material's ambient colour everywhere."""

    def __init__(self, color=(0.2, 0.2, 0.2)):
        self.color = color4(color, "color")[:3]


class DirectionalLight:
    """A light at infinity; ``direction`` is the way the light travels (into the scene)."""

    def __init__(self, direction=(0.0, 0.0, -1.0), color=(1.0, 1.0, 1.0), space="world"):
        self.direction = _vector3(direction, "direction", nonzero=True)
        self.color = color4(color, "color")[:3]
        self.space = v.choice(space, "space", SPACES)


class PointLight:
    """A light at ``position`` shining in all directions, attenuated 1/(kc + kl·d + kq·d²)."""

    def __init__(self, position=(0.0, 0.0, 0.0), color=(1.0, 1.0, 1.0), attenuation=(1, 0, 0),
                 space="world"):
        self.position = _vector3(position, "position")
        self.color = color4(color, "color")[:3]
        self.attenuation = _attenuation(attenuation)
        self.space = v.choice(space, "space", SPACES)


class SpotLight(PointLight):
    """A point light restricted to a cone around ``direction`` (half-angle ``cutoff`` degrees,
    0..90, or 180 for no cone), brightest on its axis as cos(angle)^exponent."""

    def __init__(self, position=(0.0, 0.0, 0.0), direction=(0.0, 0.0, -1.0),
                 color=(1.0, 1.0, 1.0), cutoff=30.0, exponent=0.0, attenuation=(1, 0, 0),
                 space="world"):
        super().__init__(position, color, attenuation, space)
        self.direction = _vector3(direction, "direction", nonzero=True)
        if isinstance(cutoff, bool) or not np.isscalar(cutoff) or not (
                0.0 <= cutoff <= 90.0 or cutoff == 180.0):
            raise InputError(f"cutoff must be in 0..90 degrees or 180, got {cutoff!r}")
        if isinstance(exponent, bool) or not np.isscalar(exponent) or not 0.0 <= exponent <= 128.0:
            raise InputError(f"exponent must be in 0..128, got {exponent!r}")
        self.cutoff = float(cutoff)
        self.exponent = float(exponent)


LIGHT_TYPES = (AmbientLight, DirectionalLight, PointLight, SpotLight)


def pack_lights(lights, view):
    """Eye-space packed lights ((L, 16) float64, layout in ``kernels/shade.py``) and the
    scene ambient (3,), for the view matrix ``view``."""
    ambient = np.zeros(3)
    rows = []
    rot = view[:3, :3]
    for i, light in enumerate(lights):
        if not isinstance(light, LIGHT_TYPES):
            raise InputTypeError(f"lights[{i}] must be an AmbientLight, DirectionalLight, "
                                 f"PointLight or SpotLight, got {type(light).__name__}")
        if isinstance(light, AmbientLight):
            ambient += light.color
            continue
        world = light.space == "world"
        row = np.zeros(16)
        row[4:7] = light.color
        if isinstance(light, DirectionalLight):
            to_light = -(rot @ light.direction if world else light.direction)
            row[0] = 1.0
            row[1:4] = to_light / np.linalg.norm(to_light)
        else:
            pos = (view @ np.append(light.position, 1.0))[:3] if world else light.position
            row[1:4] = pos
            row[7:10] = light.attenuation
            row[0] = 2.0
            if isinstance(light, SpotLight) and light.cutoff != 180.0:
                axis = rot @ light.direction if world else light.direction
                row[0] = 3.0
                row[10:13] = axis / np.linalg.norm(axis)
                row[13] = np.cos(np.radians(light.cutoff))
                row[14] = light.exponent
        rows.append(row)
    packed = np.array(rows) if rows else np.zeros((0, 16))
    return np.ascontiguousarray(packed), ambient
