"""The exceptions rasterjit raises for bad input: one small hierarchy callers can catch.

Owns the exception classes and nothing else. Every error rasterjit raises on purpose is a
:class:`RasterjitError`, and also a ``ValueError`` or ``TypeError``, so code written against
the built-in types keeps working::

    RasterjitError                      base of everything below (catch-all)
    ├── InputError(ValueError)          a value of the right type but wrong form or range
    │   ├── FileFormatError             a file is truncated, malformed or inconsistent
    │   │   ├── MeshFileError           mesh files (OBJ, PLY, STL, OFF); .line when known
    │   │   └── SceneError              scene files (TOML)
    │   └── ResourceLimitError          arrays that would not fit the memory budget
    └── InputTypeError(TypeError)       a value of the wrong type

Messages name the argument (or file, line and key), what was expected and what was given.
:class:`FileFormatError` also carries ``path`` and ``line`` (1-based, None when unknown);
:class:`ResourceLimitError` carries ``needed`` and ``budget`` in bytes. Operating-system
errors (``FileNotFoundError``, ``PermissionError``) are not wrapped.
"""


class RasterjitError(Exception):
    """Base of every error rasterjit raises for bad input (a mixin: each concrete class is
    also a ``ValueError`` or a ``TypeError``)."""


class InputError(RasterjitError, ValueError):
    """An argument or file value has the right type but the wrong form, size or range."""


class InputTypeError(RasterjitError, TypeError):
    """An argument has the wrong type."""


class FileFormatError(InputError):
    """A file is truncated, malformed or inconsistent. ``path`` is the file, ``line`` the
    1-based line of a text format (None when unknown or binary)."""

    def __init__(self, message, path=None, line=None):
        super().__init__(message)
        self.path = path
        self.line = None if line is None else int(line)


class MeshFileError(FileFormatError):
    """A mesh file (OBJ, PLY, STL, OFF) cannot be read; the message names the file and,
    where possible, the line, element or record."""


class SceneError(FileFormatError):
    """A scene file cannot be read, does not follow the format, or names something that
    cannot be built (a mesh file, a shape, a light); the message names the file and the key,
    and chains the underlying error as ``__cause__`` where there is one."""


class ResourceLimitError(InputError):
    """Refused before allocating: the arrays an object needs (``needed`` bytes) exceed the
    memory budget (``budget`` bytes; see ``rasterjit._validate.memory_budget``)."""

    def __init__(self, message, needed=None, budget=None):
        super().__init__(message)
        self.needed = needed
        self.budget = budget


# The name the mesh readers used first; the same class.
MeshFormatError = MeshFileError
