"""How kernels are compiled: the one place that holds Numba's flags.

Every kernel in ``rasterjit.kernels`` is decorated with :func:`kernel` (serial),
:func:`inline_kernel` (small per-pixel helpers) or :func:`fragment_kernel` (serial, without
reference counting). Nothing else in the package calls ``numba.njit`` directly, so the
flags below are the whole story. :func:`prefetch` is the one hint kernels may give the
CPU beyond plain code (C's ``__builtin_prefetch``).

* ``cache=True``: compiled machine code is kept on disk next to the module, so a
  second process pays only the load, not the compile.
* ``nogil=True``: kernels release the GIL, so Python threads may render at once.
* ``fastmath=False``: exact IEEE semantics; coverage and tie rules depend on them.
* ``error_model="numpy"``: division by zero gives inf/nan instead of raising, so
  no exception machinery sits in hot loops (the Python layer validates inputs).

Numba checks a cached kernel against its own source file only, not against the kernels it
calls in sibling modules, so editing ``clip.py`` would leave ``parallel.py``'s cached code
stale. :func:`drop_stale_cache` closes that gap: it stamps the cache folder with a hash of
every kernel source and of this file, and deletes rasterjit's cached kernels when the hash
changes.

Threads: no kernel uses ``prange``. :func:`run_workers` runs one serial worker kernel
(``kernels/parallel.py``) on each of T threads at once, the caller's and a pool's; the
kernels release the GIL. ``default_threads`` is T when a caller does not choose.
"""
import glob
import hashlib
import os
import threading

import numba
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

from .errors import InputError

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
    """Delete cached kernels compiled from other kernel sources than the current ones, or
    from another version of this file (its flags, and :func:`prefetch`'s code, are compiled
    into the kernels too)."""
    digest = hashlib.sha1()
    sources = sorted(glob.glob(os.path.join(KERNEL_DIR, "*.py"))) + [os.path.abspath(__file__)]
    for path in sources:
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
                try:
                    os.remove(cached)
                except FileNotFoundError:   # removed first by another process (a test worker)
                    pass
            os.makedirs(folder, exist_ok=True)
            with open(stamp_path, "w") as f:
                f.write(stamp)
        except OSError:          # a read-only install: Numba then caches elsewhere or not
            pass


drop_stale_cache()


def default_threads():
    """How many threads a draw uses when not told: Numba's setting for the calling thread
    (``NUMBA_NUM_THREADS`` unless changed with ``numba.set_num_threads``). Asking Numba
    starts its threading layer (4 ms, and its threads); before anything has started it,
    nothing can have changed the setting, so the configured count is the answer."""
    from numba.np.ufunc import parallel as numba_parallel
    if not getattr(numba_parallel, "_is_initialized", True):
        return numba.config.NUMBA_NUM_THREADS
    return numba.get_num_threads()


class _Worker:
    """A thread that runs one job at a time: ``job`` set, then ``start`` released; the
    thread takes the job (``job`` back to None, under ``mutex``), runs it and releases
    ``done``. Plain locks: the cheapest hand-over CPython has (a ThreadPoolExecutor round
    trip took 80 us here, this 28 us)."""

    def __init__(self):
        self.start = threading.Lock()
        self.start.acquire()
        self.done = threading.Lock()
        self.done.acquire()
        self.mutex = threading.Lock()
        self.job = None
        self.result = self.error = None
        threading.Thread(target=self._loop, name="rasterjit-worker", daemon=True).start()

    def _take(self):
        with self.mutex:
            job, self.job = self.job, None
        return job

    def _loop(self):
        while True:
            self.start.acquire()
            job = self._take()
            if job is None:                        # withdrawn by an interrupted caller
                continue
            worker, args = job
            try:
                self.result, self.error = worker(*args), None
            except BaseException as error:        # re-raised by the caller's thread
                self.result, self.error = None, error
            job = worker = args = error = None    # keep no arrays of a finished draw alive
            self.done.release()

    def finish(self, withdraw):
        """After ``job`` was set and ``start`` released (or, with ``withdraw``, perhaps not):
        wait until the job has run, also through Ctrl-C (re-raised afterwards); with
        ``withdraw`` first take the job back if the thread has not taken it (the caller is
        raising anyway). Either way the worker is idle when this returns."""
        if withdraw and self._take() is not None:
            return                                 # not started: it will not run
        interrupted = None
        while True:
            try:
                self.done.acquire()
                break
            except BaseException as error:
                interrupted = interrupted or error
        if interrupted is not None:
            raise interrupted


class _Workers:
    """The idle worker threads of this process. A call takes the workers it needs (making
    more when none are idle, so calls from several Python threads never wait for each
    other) and gives them back; a child process after ``fork`` starts afresh (the parent's
    threads do not exist there, and the lock may have been held when it forked)."""

    def __init__(self):
        self._reset()
        if hasattr(os, "register_at_fork"):
            os.register_at_fork(after_in_child=self._reset)

    def _reset(self):
        self._lock = threading.Lock()
        self._reset_unlocked()

    def take(self, n):
        fresh = []
        with self._lock:
            if self._pid != os.getpid():
                self._reset_unlocked()
            while len(fresh) < n and self._idle:
                fresh.append(self._idle.pop())
        try:
            while len(fresh) < n:
                fresh.append(_Worker())
        except BaseException:                      # e.g. "can't start new thread"
            self.give_back(fresh)
            raise
        return fresh

    def _reset_unlocked(self):
        self._idle = []
        self._pid = os.getpid()

    def give_back(self, workers):
        with self._lock:
            if self._pid == os.getpid():
                self._idle.extend(workers)


_WORKERS = _Workers()


def run_workers(worker, n_workers, *args):
    """Run the serial kernel ``worker(t, n_workers, *args)`` for t = 0 .. n_workers - 1 at
    once, t = 0 on the calling thread and the others on worker threads; returns their
    results in order of t. Kernels release the GIL, so the calls run in parallel; each
    worker writes only its own regions of the outputs (``kernels/parallel.py``), so the
    result does not depend on how the calls overlap. All calls have finished when this
    returns or raises, also after Ctrl-C: when calls raise, worker 0's exception is raised,
    else the lowest-numbered other one's."""
    if n_workers < 1:
        raise InputError(f"n_workers must be at least 1, got {n_workers}")
    if n_workers == 1:
        return [worker(0, 1, *args)]
    helpers = []
    given = []                     # helpers whose job was set
    dispatched = False             # every helper released and worker 0 returned
    try:
        helpers = _WORKERS.take(n_workers - 1)
        for t, helper in enumerate(helpers, 1):
            helper.job = (worker, (t, n_workers) + args)
            given.append(helper)
            helper.start.release()
        results = [worker(0, n_workers, *args)]
        dispatched = True
    finally:
        interrupted = None
        for helper in given:
            try:
                helper.finish(withdraw=not dispatched)
            except BaseException as error:         # it waited all the same
                interrupted = interrupted or error
        outcome = [(helper.result, helper.error) for helper in given]
        for helper in helpers:
            helper.result = helper.error = None
        _WORKERS.give_back(helpers)
        if interrupted is not None:
            raise interrupted
    for result, error in outcome:
        if error is not None:
            raise error
        results.append(result)
    return results


@intrinsic
def prefetch(typingctx, arr, row):
    """``prefetch(arr, i)`` in a kernel: a hint that row ``i`` of ``arr`` (its first
    element) will be read soon, so the CPU starts loading its cache line now (LLVM's
    ``llvm.prefetch``: a read, kept in all cache levels), like C's ``__builtin_prefetch``.
    For loads the CPU cannot start early by itself: addresses that come from other loads,
    which a loop's work would otherwise wait on one after another. It changes no result
    and never faults; ``i`` should be a row of ``arr`` (the address is not checked)."""
    if not isinstance(arr, types.Array) or not isinstance(row, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        aryty, rowty = signature.args
        ary = context.make_array(aryty)(context, builder, args[0])
        zero = context.get_constant(types.intp, 0)
        inds = [context.cast(builder, args[1], rowty, types.intp)] + [zero] * (aryty.ndim - 1)
        ptr = cgutils.get_item_pointer2(context, builder, data=ary.data,
                                        shape=cgutils.unpack_tuple(builder, ary.shape),
                                        strides=cgutils.unpack_tuple(builder, ary.strides),
                                        layout=aryty.layout, inds=inds, wraparound=False)
        byte_ptr = ir.IntType(8).as_pointer()
        i32 = ir.IntType(32)
        fnty = ir.FunctionType(ir.VoidType(), [byte_ptr, i32, i32, i32])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0")
        builder.call(fn, [builder.bitcast(ptr, byte_ptr), i32(0), i32(3), i32(1)])
        return context.get_dummy_value()

    return types.void(arr, row), codegen
