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


def _direction(value, name):
    return _vector3(value, name, nonzero=True)


def _attenuation(value, name="attenuation"):
    arr = v.float_point(value, name, dims=3)
    if arr.min() < 0 or not arr.any():
        raise InputError(f"{name} (kc, kl, kq) must be >= 0 and not all zero, got {value!r}")
    return arr


def _rgb(value, name):
    return color4(value, name)[:3]


def _space(value, name):
    return v.choice(value, name, SPACES)


def _cutoff(value, name):
    value = v.number(value, name, -np.inf, np.inf)
    if not (0.0 <= value <= 90.0 or value == 180.0):
        raise InputError(f"{name} must be in 0..90 degrees or 180, got {value!r}")
    return value


def _exponent(value, name):
    return v.number(value, name, 0.0, 128.0)


def _unit(vec):
    """``vec`` / |vec| without under- or overflow (divided by its largest magnitude first,
    so (1e-200, 0, -1e-200) and (1e200, 0, -1e200) give the same unit vector); None for a
    zero or non-finite vector."""
    peak = float(np.max(np.abs(vec)))
    if not 0.0 < peak < np.inf:
        return None
    scaled = vec / peak
    return scaled / np.linalg.norm(scaled)


# Every light's fields may be changed after construction and are checked as the
# constructor checks them (``v.Checked``).
class AmbientLight(v.Checked):
    """Scene ambient light: adds ``color`` × the material's ambient colour everywhere."""

    _CHECKS = {"color": _rgb}

    def __init__(self, color=(0.2, 0.2, 0.2)):
        self.color = color


class DirectionalLight(v.Checked):
    """A light at infinity; ``direction`` is the way the light travels (into the scene)."""

    _CHECKS = {"direction": _direction, "color": _rgb, "space": _space}

    def __init__(self, direction=(0.0, 0.0, -1.0), color=(1.0, 1.0, 1.0), space="world"):
        self.direction = direction
        self.color = color
        self.space = space


class PointLight(v.Checked):
    """A light at ``position`` shining in all directions, attenuated 1/(kc + kl·d + kq·d²)."""

    _CHECKS = {"position": _vector3, "color": _rgb, "attenuation": _attenuation,
               "space": _space}

    def __init__(self, position=(0.0, 0.0, 0.0), color=(1.0, 1.0, 1.0), attenuation=(1, 0, 0),
                 space="world"):
        self.position = position
        self.color = color
        self.attenuation = attenuation
        self.space = space


class SpotLight(PointLight):
    """A point light restricted to a cone around ``direction`` (half-angle ``cutoff`` degrees,
    0..90, or 180 for no cone), brightest on its axis as cos(angle)^exponent."""

    _CHECKS = dict(PointLight._CHECKS, direction=_direction, cutoff=_cutoff,
                   exponent=_exponent)

    def __init__(self, position=(0.0, 0.0, 0.0), direction=(0.0, 0.0, -1.0),
                 color=(1.0, 1.0, 1.0), cutoff=30.0, exponent=0.0, attenuation=(1, 0, 0),
                 space="world"):
        super().__init__(position, color, attenuation, space)
        self.direction = direction
        self.cutoff = cutoff
        self.exponent = exponent


LIGHT_TYPES = (AmbientLight, DirectionalLight, PointLight, SpotLight)


def pack_lights(lights, view):
    """Eye-space packed lights ((L, 16) float64, layout in ``kernels/shade.py``) and the
    scene ambient (3,), for the view matrix ``view``."""
    ambient = np.zeros(3)
    rows = []
    rot = view[:3, :3]
    peak = float(np.max(np.abs(rot)))
    turn = rot / peak if peak > 0 else rot      # for directions: any positive scale will do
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
        with np.errstate(over="ignore", invalid="ignore"):
            if isinstance(light, DirectionalLight):
                d = _unit(light.direction)
                to_light = _unit(-(turn @ d if world else d))
                row[0] = 1.0
                row[1:4] = np.nan if to_light is None else to_light
            else:
                pos = (view @ np.append(light.position, 1.0))[:3] if world else light.position
                row[1:4] = pos
                row[7:10] = light.attenuation
                row[0] = 2.0
                if isinstance(light, SpotLight) and light.cutoff != 180.0:
                    d = _unit(light.direction)
                    axis = _unit(turn @ d if world else d)
                    row[0] = 3.0
                    row[10:13] = np.nan if axis is None else axis
                    row[13] = np.cos(np.radians(light.cutoff))
                    row[14] = light.exponent
        if not np.all(np.isfinite(row)):
            raise InputError(f"lights[{i}] ({type(light).__name__}) is not finite in eye "
                             f"coordinates under this view (a position or direction too large "
                             f"or too small for the view's scale)")
        rows.append(row)
    packed = np.array(rows) if rows else np.zeros((0, 16))
    return np.ascontiguousarray(packed), ambient
