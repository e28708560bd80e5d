"""Make tests/reference.py importable as ``reference`` from every test module, and keep the
kernel cache sound when pytest-xdist runs the tests in several processes.

Numba saves a cache entry in unlocked steps: read the kernel's index, take the first free
data file name, write the index, write the data (``numba.core.caching.IndexDataCacheFile.
save``; numba/numba#10128 is the same kind of race). Two processes saving different
signatures of one kernel at the same moment can both take ``.1.nbc``, and the index then
pairs one signature with the other's machine code, for every later process. The test
workers share one cache (each test file runs on one worker, and a worker loads what another
compiled), so under xdist each save holds an exclusive lock on a file in its cache folder;
where that cannot be done (no ``fcntl``, or a Numba without that method), each worker keeps
a cache of its own instead.
"""
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))

SAVE_LOCK = "rasterjit-cache-save.lock"


def lock_numba_cache_saves():
    """Wrap Numba's cache save in an exclusive ``flock``; False when it cannot be done."""
    try:
        import fcntl
        from numba.core import caching
        save = caching.IndexDataCacheFile.save
    except (ImportError, AttributeError):
        return False

    def locked_save(self, key, data):
        try:
            lock = open(os.path.join(self._cache_path, SAVE_LOCK), "a")
        except OSError:           # Numba's own save reports an unwritable folder
            return save(self, key, data)
        with lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            return save(self, key, data)

    caching.IndexDataCacheFile.save = locked_save
    return True


_WORKER = os.environ.get("PYTEST_XDIST_WORKER")
if _WORKER and not lock_numba_cache_saves():
    _ROOT = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(tempfile.gettempdir(),
                                                              "rasterjit-test-kernels")
    os.environ["NUMBA_CACHE_DIR"] = os.path.join(_ROOT, _WORKER)
    if "numba.core.config" in sys.modules:        # imported by the attempt above
        sys.modules["numba.core.config"].reload_config()
