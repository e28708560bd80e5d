"""How kernels are compiled: the one place that holds Numba's flags.

Every kernel in ``rasterjit.kernels`` is decorated with :func:`kernel` (serial),
:func:`inline_kernel` (small per-pixel helpers), :func:`fragment_kernel` (serial, without
reference counting) or :func:`parallel_kernel` (``prange`` drivers). Nothing else in the package calls
``numba.njit`` directly, so the flags below are the whole story:

* ``cache=True``: compiled machine code is kept on disk next to the module, so a
  second process pays only the load, not the compile.
* ``nogil=True``: kernels release the GIL, so Python threads may render at once.
* ``fastmath=False``: exact IEEE semantics; coverage and tie rules depend on them.
* ``error_model="numpy"``: division by zero gives inf/nan instead of raising, so
  no exception machinery sits in hot loops (the Python layer validates inputs).

Numba checks a cached kernel against its own source file only, not against the kernels it
calls in sibling modules, so editing ``clip.py`` would leave ``parallel.py``'s cached code
stale. :func:`drop_stale_cache` closes that gap: it stamps the cache folder with a hash of
every kernel source and deletes rasterjit's cached kernels when the hash changes.
"""
import contextlib
import glob
import hashlib
import os
import threading

import numba
from numba import njit

JIT_FLAGS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy")


def kernel(fn):
    """Compile ``fn`` as a serial kernel with the project's flags."""
    return njit(**JIT_FLAGS)(fn)


def inline_kernel(fn):
    """Compile ``fn`` as a small helper inlined into its callers at Numba's IR level.

    For per-pixel helpers that take arrays: an out-of-line call passes every array as a
    reference-counted struct (20–40 ns a call, more than the work of a pixel). A helper of
    scalars only is better a plain :func:`kernel`: LLVM inlines it where it is small, and
    it is compiled once rather than typed again at every call site (inlining the raster's
    scalar helpers at Numba's level doubled its compile time for no speed).
    """
    return njit(inline="always", **JIT_FLAGS)(fn)


def fragment_kernel(fn):
    """Compile ``fn`` as a serial kernel without Numba's reference counting (NRT), for the
    per-fragment loops that inline helpers taking many arrays: with NRT each such array
    costs two atomic reference-count updates per fragment (17 arrays in the general
    fragment path: most of a blended fragment's time). Such a kernel must not allocate
    (Numba refuses to compile one that does); its scratch comes from its caller."""
    return njit(_nrt=False, **JIT_FLAGS)(fn)


def parallel_kernel(fn):
    """Compile ``fn`` as a parallel (``prange``) kernel with the project's flags."""
    return njit(parallel=True, **JIT_FLAGS)(fn)


KERNEL_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "kernels")


def _cache_dirs():
    """Where Numba may keep cached kernels of ``rasterjit/kernels``: the ``__pycache__``
    beside them, and under ``NUMBA_CACHE_DIR`` the folder Numba names after the kernel
    directory, ``kernels_<sha1 of its absolute path>`` (``numba.core.caching``,
    ``_CacheLocator.get_suitable_cache_subpath``; older Numba versions mirrored the path)."""
    dirs = [os.path.join(KERNEL_DIR, "__pycache__")]
    root = os.environ.get("NUMBA_CACHE_DIR")
    if root:
        hashed = hashlib.sha1(KERNEL_DIR.encode()).hexdigest()
        dirs.append(os.path.join(root, f"{os.path.basename(KERNEL_DIR)}_{hashed}"))
        dirs.append(os.path.join(root, os.path.splitdrive(KERNEL_DIR)[1].lstrip(os.sep)))
    return dirs


def drop_stale_cache():
    """Delete cached kernels compiled from other kernel sources than the current ones."""
    digest = hashlib.sha1()
    for path in sorted(glob.glob(os.path.join(KERNEL_DIR, "*.py"))):
        with open(path, "rb") as f:
            digest.update(f.read())
    stamp = digest.hexdigest()
    for folder in _cache_dirs():
        stamp_path = os.path.join(folder, "rasterjit-kernels.stamp")
        try:
            with open(stamp_path) as f:
                if f.read() == stamp:
                    continue
        except OSError:
            pass
        try:
            for cached in glob.glob(os.path.join(folder, "*.nb[ic]")):
                os.remove(cached)
            os.makedirs(folder, exist_ok=True)
            with open(stamp_path, "w") as f:
                f.write(stamp)
        except OSError:          # a read-only install: Numba then caches elsewhere or not
            pass


drop_stale_cache()


_WORKQUEUE_LOCK = threading.Lock()


@contextlib.contextmanager
def thread_count(n):
    """Run the parallel kernels called inside on ``n`` threads (None: Numba's current
    setting, ``NUMBA_NUM_THREADS`` unless changed). Numba's setting is per Python thread, so
    this does not affect other threads; it is restored on leaving."""
    if n is None:
        yield
        return
    before = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield
    finally:
        numba.set_num_threads(before)


def parallel_section():
    """A context for calling parallel kernels from any Python thread.

    Numba's OpenMP and TBB threading layers accept concurrent parallel calls; its fallback
    "workqueue" layer does not (it aborts), so there the calls are serialized with a lock.
    Before the first parallel call the layer is unknown and the lock is taken to be safe.
    """
    try:
        layer = numba.threading_layer()
    except ValueError:
        layer = "workqueue"
    return _WORKQUEUE_LOCK if layer == "workqueue" else contextlib.nullcontext()
