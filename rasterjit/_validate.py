"""Argument checking for the public API: one place, clear messages.

Every public function converts its inputs here before any kernel sees them, so the
kernels may assume C-contiguous arrays of the dtypes they were compiled for. Each error
names the argument, what was expected and what was given (``InputError`` /
``InputTypeError`` from ``rasterjit.errors``). Nothing here loops over pixels.

Also owns the memory budget (:func:`check_memory`): objects whose arrays would exceed it
are refused with a ``ResourceLimitError`` before anything is allocated.
"""
import itertools
import numbers
import os

import numpy as np

from .errors import InputError, InputTypeError, ResourceLimitError

IMAGE_DTYPES = (np.uint8, np.float32)
MAX_CHANNELS = 4
# Integer coordinates accepted by the 2-D integer kernels: every product they form
# stays below 2**63 (see kernels/line.py).
COORD_LIMIT = 2 ** 30
FLOAT32_MAX = float(np.finfo(np.float32).max)


def _describe(value):
    if isinstance(value, np.ndarray):
        return f"array of shape {value.shape} and dtype {value.dtype}"
    return f"{type(value).__name__} {value!r}"[:120]


def image_target(image, name="image"):
    """Return ``(work, original)`` for an image that a kernel will change in place.

    ``work`` is a C-contiguous (H, W, C) view of ``image`` (or a contiguous copy when
    ``image`` is not contiguous); pass both to :func:`image_commit` after the kernel ran.
    Accepts (H, W) or (H, W, C) arrays, C in 1..4, dtype uint8 or float32, writable.
    """
    if not isinstance(image, np.ndarray):
        raise InputTypeError(f"{name} must be a numpy array, got {_describe(image)}")
    if image.dtype not in IMAGE_DTYPES:
        raise InputTypeError(f"{name} must have dtype uint8 or float32, got {image.dtype} "
                             f"(convert with {name}.astype(np.float32))")
    if image.ndim not in (2, 3):
        raise InputError(f"{name} must have shape (H, W) or (H, W, C), got {image.shape}")
    if image.ndim == 3 and not 1 <= image.shape[2] <= MAX_CHANNELS:
        raise InputError(f"{name} must have 1 to {MAX_CHANNELS} channels, got {image.shape[2]}")
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise InputError(f"{name} must not be empty, got shape {image.shape}")
    if not image.flags.writeable:
        raise InputError(f"{name} is read-only; pass a writable array (e.g. {name}.copy())")
    work = image if image.flags.c_contiguous else np.ascontiguousarray(image)
    work = work.reshape(image.shape[0], image.shape[1], -1)
    return work, image


def image_commit(work, original):
    """Copy ``work`` back into ``original`` when :func:`image_target` had to copy."""
    if not np.shares_memory(work, original):
        original[...] = work.reshape(original.shape)


def image_source(image, name="image"):
    """A read-only image input: C-contiguous (H, W, C) of uint8 or float32."""
    if not isinstance(image, np.ndarray):
        raise InputTypeError(f"{name} must be a numpy array, got {_describe(image)}")
    if image.dtype not in IMAGE_DTYPES:
        raise InputTypeError(f"{name} must have dtype uint8 or float32, got {image.dtype}")
    if image.ndim not in (2, 3) or (image.ndim == 3 and not 1 <= image.shape[2] <= MAX_CHANNELS):
        raise InputError(f"{name} must have shape (H, W) or (H, W, C) with C in 1..4, "
                         f"got {image.shape}")
    if image.shape[0] == 0 or image.shape[1] == 0:
        raise InputError(f"{name} must not be empty, got shape {image.shape}")
    return np.ascontiguousarray(image).reshape(image.shape[0], image.shape[1], -1)


def _plain_color(color, channels, dtype):
    """Fast path of :func:`color_values` for a valid Python int/float or a list/tuple of
    ``channels`` of them: the same (1, channels) result without numpy reductions (which
    cost more than a small fill). ``None`` sends anything else, including every invalid
    colour, down the general path that words the error.
    """
    kind = type(color)
    if kind is int or kind is float:
        color = (color,) * channels
    elif not ((kind is tuple or kind is list) and len(color) == channels):
        return None
    to_byte = dtype == np.uint8
    values = []
    for c in color:
        if type(c) is not int and type(c) is not float:
            return None
        c = float(c)
        if to_byte:
            if not 0.0 <= c <= 255.0:  # NaN fails too
                return None
            c = round(c)  # half to even, as np.rint
        elif not -FLOAT32_MAX <= c <= FLOAT32_MAX:  # inf, NaN or beyond float32
            return None
        values.append(c)
    return np.array([values], dtype)


def color_values(color, channels, dtype, name="color", rows=None):
    """Colour(s) as a C-contiguous (K, channels) array of the image's dtype.

    ``color`` is a scalar (every channel), a sequence of ``channels`` values, or, when
    ``rows`` is given, a (rows, channels) array of one colour per item (K = rows).
    Values are in the image's units: 0..255 for uint8 (rounded), any finite float for
    float32.
    """
    plain = _plain_color(color, channels, dtype)
    if plain is not None:
        return plain
    try:
        arr = np.asarray(color, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputTypeError(f"{name} must be a number or a sequence of numbers, "
                             f"got {_describe(color)}") from None
    if arr.ndim == 0:
        arr = np.full((1, channels), float(arr))
    elif arr.ndim == 1:
        if arr.shape[0] != channels:
            raise InputError(f"{name} must have {channels} value(s) to match the image's "
                             f"channels, got {arr.shape[0]}")
        arr = arr.reshape(1, channels)
    elif arr.ndim == 2 and rows is not None:
        if arr.shape != (rows, channels):
            raise InputError(f"{name} as one colour per item must have shape "
                             f"({rows}, {channels}), got {arr.shape}")
    else:
        raise InputError(f"{name} must be a scalar or {channels} values, got shape {arr.shape}")
    check_color_range(arr, dtype, name, color)
    if dtype == np.uint8:
        return np.ascontiguousarray(np.rint(arr).astype(np.uint8))
    return np.ascontiguousarray(arr.astype(dtype))


def check_color_range(arr, dtype, name, given=None):
    """Refuse colour values (a float64 array) that an image of ``dtype`` cannot hold: NaN
    or inf, outside 0..255 for uint8, beyond ±FLOAT32_MAX (inf once cast) for float32."""
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite, got {arr if given is None else given!r}"[:200])
    if not arr.size:
        return
    low, high = arr.min(), arr.max()
    if dtype == np.uint8 and (low < 0 or high > 255):
        raise InputError(f"{name} must lie in 0..255 for a uint8 image, got "
                         f"values in [{low:g}, {high:g}]")
    if dtype == np.float32 and (low < -FLOAT32_MAX or high > FLOAT32_MAX):
        raise InputError(f"{name} must fit float32 (|value| <= {FLOAT32_MAX:.7g}) for a "
                         f"float32 image, got values in [{low:g}, {high:g}]")


def float_points(points, name="points", min_points=1, dims=2):
    """A finite (N, dims) float64 C-contiguous array with at least ``min_points`` rows."""
    arr = numeric_array(points, name)
    if arr.ndim != 2 or arr.shape[1] != dims:
        raise InputError(f"{name} must have shape (N, {dims}), got {arr.shape}")
    if arr.shape[0] < min_points:
        raise InputError(f"{name} must have at least {min_points} point(s), got {arr.shape[0]}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        raise InputError(f"{name} must be finite; {name}[{bad[0]}, {bad[1]}] is {arr[tuple(bad)]}")
    return arr


def int_array(values, name, shape_text, limit=COORD_LIMIT):
    """A C-contiguous int64 copy of an integer-valued array, |values| <= ``limit``.

    Float arrays are accepted when every value is a finite integer. ``shape_text`` is
    only used in messages; callers check the shape.
    """
    arr = numeric_array(values, name)
    if arr.dtype.kind == "f":
        if not np.all(np.isfinite(arr)):
            raise InputError(f"{name} must be finite integers {shape_text}, found NaN or inf")
        if not np.all(arr == np.round(arr)):
            raise InputError(f"{name} must hold integers {shape_text}, found fractional values")
    if arr.size and (arr.max() > limit or arr.min() < -limit):
        raise InputError(f"{name} coordinates must lie within ±2**30, got values in "
                         f"[{arr.min()}, {arr.max()}]")
    return np.ascontiguousarray(arr, dtype=np.int64)


def numeric_array(values, name):
    """``values`` as a numpy array of a numeric dtype (TypeError otherwise)."""
    try:
        arr = np.asarray(values)
    except (TypeError, ValueError) as exc:
        raise InputTypeError(f"{name} must be array-like of numbers: {exc}") from None
    if arr.dtype.kind not in "iuf":
        raise InputTypeError(f"{name} must be numeric, got dtype {arr.dtype}"
                             + (" (ragged input?)" if arr.dtype == object else ""))
    return arr


def float_point(value, name, dims=2):
    """A single finite point as a (dims,) float64 array."""
    arr = numeric_array(value, name)
    if arr.shape != (dims,):
        raise InputError(f"{name} must be {dims} numbers, got shape {arr.shape}")
    return float_points(arr.reshape(1, dims), name, dims=dims)[0]


def integer(value, name, minimum=None, maximum=None):
    """An int (numpy integers accepted, bools refused) within the given bounds."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise InputTypeError(f"{name} must be an integer, got {_describe(value)}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise InputError(f"{name} must be >= {minimum}, got {value}")
    if maximum is not None and value > maximum:
        raise InputError(f"{name} must be <= {maximum}, got {value}")
    return value


def choice(value, name, options):
    """One of ``options`` (strings); the message lists them."""
    if not isinstance(value, str) or value not in options:
        raise InputError(f"{name} must be one of {', '.join(repr(o) for o in options)}, "
                         f"got {value!r}")
    return value


def positive_number(value, name):
    """A finite real number > 0 as a Python float (bools and non-numbers refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputTypeError(f"{name} must be a number, got {_describe(value)}")
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return value


# --- resource limits ------------------------------------------------------------------------
# The memory budget: what one object's arrays (a framebuffer, a texture, a mesh, a draw's
# work buffers, a mask) may take. The environment variable overrides the default, which is
# a fraction of physical memory (FALLBACK_BUDGET where the OS does not say).
BUDGET_ENV = "RASTERJIT_MEMORY_LIMIT"
BUDGET_FRACTION = 0.5
FALLBACK_BUDGET = 8 << 30
_UNITS = {"": 1, "K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}


def memory_budget():
    """The memory budget in bytes: ``$RASTERJIT_MEMORY_LIMIT`` (bytes, or with a K/M/G/T
    suffix, powers of 1024) when set, else half of physical memory."""
    text = os.environ.get(BUDGET_ENV, "").strip()
    if text:
        unit = text[-1].upper() if text[-1].isalpha() else ""
        number = text[:-1] if unit else text
        if unit not in _UNITS or not number.isdigit():
            raise InputError(f"{BUDGET_ENV} must be a byte count like 4000000000 or 4G, "
                             f"got {text!r}")
        return int(number) * _UNITS[unit]
    try:
        physical = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        return FALLBACK_BUDGET
    return int(physical * BUDGET_FRACTION) if physical > 0 else FALLBACK_BUDGET


def _bytes_text(n):
    for unit, size in (("TiB", 1 << 40), ("GiB", 1 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)):
        if n >= size:
            return f"{n / size:.1f} {unit}"
    return f"{n} bytes"


def check_memory(needed, what):
    """Raise ResourceLimitError when ``needed`` bytes (a Python int, never overflowing)
    exceed :func:`memory_budget`; ``what`` says what would be allocated, e.g.
    "a 65536x65536 framebuffer (24 bytes per pixel)"."""
    budget = memory_budget()
    if needed > budget:
        source = (f"${BUDGET_ENV}" if os.environ.get(BUDGET_ENV, "").strip()
                  else f"half the physical memory; set ${BUDGET_ENV} to change it")
        raise ResourceLimitError(f"{what} would need {_bytes_text(needed)}, more than the "
                                 f"memory budget of {_bytes_text(budget)} ({source})",
                                 needed=needed, budget=budget)


def number(value, name, minimum, maximum):
    """A real number within ``minimum..maximum`` as a Python float (bools, NaN refused)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputTypeError(f"{name} must be a number, got {_describe(value)}")
    value = float(value)
    if not minimum <= value <= maximum:
        raise InputError(f"{name} must lie in {minimum:g}..{maximum:g}, got {value!r}")
    return value


class Checked:
    """Base of the small value classes (``Material``, the lights) whose attributes are
    checked on every assignment, the constructor's included, so a field changed after
    construction gets the same clear error as one passed in (the packed arrays the kernels
    read are built from these values with no further checks). ``_CHECKS`` maps each field
    to ``check(value, name)``, which returns the value to store or raises InputError /
    InputTypeError; assigning any other name is an AttributeError.

    A checked array is stored as a read-only copy of its own, so neither changing it in
    place nor changing the array it was made from can slip past the check (numpy raises
    "assignment destination is read-only"; assign a new value instead). Every assignment
    to any instance takes a new ``Checked.generation``, so what is derived from these
    values can be kept while the generation stays the same."""

    _CHECKS = {}
    generation = 0

    def __setattr__(self, name, value):
        check = self._CHECKS.get(name)
        if check is None:
            raise AttributeError(f"{type(self).__name__} has no attribute {name!r} "
                                 f"(fields: {', '.join(self._CHECKS)})")
        value = check(value, name)
        if isinstance(value, np.ndarray):
            value = value.copy()
            value.setflags(write=False)
        object.__setattr__(self, name, value)
        Checked.generation = next(_GENERATIONS)

    def __setstate__(self, state):
        """``copy``, ``deepcopy`` and ``pickle`` restore the fields through the checks, so
        a copy's arrays are read-only copies too."""
        for name, value in state.items():
            setattr(self, name, value)


_GENERATIONS = itertools.count(1)     # next() is atomic: no generation is handed out twice
