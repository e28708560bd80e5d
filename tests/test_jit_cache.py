"""The kernel cache is dropped when any kernel source changes (``_jit.drop_stale_cache``),
wherever Numba keeps it: beside the kernels or under ``NUMBA_CACHE_DIR``; test workers
saving one kernel at once keep it sound (``conftest.lock_numba_cache_saves``); ``prefetch``
is a hint only."""
import json
import os
import subprocess
import sys
import textwrap

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(code, cache_dir):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), PYTHONPATH=ROOT)
    out = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env, cwd=ROOT,
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_stale_stamp_drops_the_kernels_numba_cached_under_numba_cache_dir(tmp_path):
    # compile and cache one small kernel (a line's: a second, where a pipeline draw
    # compiles for 20), then list where Numba put its files
    listing = run("""
        import glob, os
        import numpy as np
        import rasterjit as rj
        from rasterjit import _jit
        rj.draw.line(0, 0, 5, 3)
        for d in _jit._cache_dirs():
            for f in glob.glob(os.path.join(d, "*.nbi")):
                print(f)
    """, tmp_path)
    cached = [line for line in listing.splitlines() if line.startswith(str(tmp_path))]
    assert cached, "no cached kernel found in the folders drop_stale_cache cleans"
    folder = os.path.dirname(cached[0])
    # a stamp from other kernel sources: the next import must delete the cached kernels
    with open(os.path.join(folder, "rasterjit-kernels.stamp"), "w") as f:
        f.write("kernel sources of another version")
    run("import rasterjit", tmp_path)
    assert not any(os.path.exists(f) for f in cached)
    with open(os.path.join(folder, "rasterjit-kernels.stamp")) as f:
        assert f.read() != "kernel sources of another version"


def test_prefetch_emits_a_prefetch_and_changes_nothing():
    # _jit.prefetch is a hint: the kernel reads the same values with or without it, and the
    # machine code holds a prefetch instruction (x86 prefetcht0; on other CPUs its own name)
    import numpy as np
    from numba import njit

    from rasterjit._jit import prefetch

    @njit
    def gather(a, b, rows):
        total = 0.0
        for i in rows:
            prefetch(a, i)
            prefetch(b, np.uint64(i))          # as the kernels pass their vertex ids
        for i in rows:
            total += a[i, 2] + b[i]
        return total

    rng = np.random.default_rng(3)
    a = rng.random((1000, 3))
    b = rng.random(1000).astype(np.float32)
    rows = rng.integers(0, 1000, 500)
    assert gather(a, b, rows) == sum(a[i, 2] + np.float64(b[i]) for i in rows)
    asm = "\n".join(gather.inspect_asm().values()).lower()
    assert "prefetch" in asm or "prfm" in asm


SAVER = """
    import sys, time
    sys.path[:0] = [{src!r}, {tests!r}]
    from numba.core import caching
    if {locked}:
        import conftest
        assert conftest.lock_numba_cache_saves()
    write_index = caching.IndexDataCacheFile._save_index

    def slow_write_index(self, overloads):  # both processes read the index before either writes
        time.sleep(1.5)
        write_index(self, overloads)

    caching.IndexDataCacheFile._save_index = slow_write_index
    import k
    print(k.double({arg}))
"""


def test_test_workers_saving_one_kernel_at_once_keep_its_cache_sound(tmp_path):
    # conftest.py's lock under pytest-xdist: two processes that save different signatures
    # of one kernel at the same moment must leave an index that pairs each signature with
    # its own machine code (unlocked, both take the first free data file)
    src = tmp_path / "src"
    src.mkdir()
    (src / "k.py").write_text("from numba import njit\n\n\n@njit(cache=True)\n"
                              "def double(x):\n    return x * 2\n")
    tests = os.path.dirname(os.path.abspath(__file__))
    env = {k: v for k, v in os.environ.items() if k != "PYTEST_XDIST_WORKER"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "cache")
    procs = [subprocess.Popen([sys.executable, "-c", textwrap.dedent(SAVER.format(
        src=str(src), tests=tests, locked=True, arg=arg))], env=env, cwd=tmp_path,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for arg in ("3", "1.5")]
    outs = [p.communicate(timeout=300) for p in procs]
    assert [p.returncode for p in procs] == [0, 0], [err for _, err in outs]
    assert [out.split() for out, _ in outs] == [["6"], ["3.0"]]
    check = subprocess.run([sys.executable, "-c", textwrap.dedent(f"""
        import json, sys
        sys.path.insert(0, {str(src)!r})
        import k
        print(json.dumps([k.double(5), k.double(2.25),
                          sorted(str(sig) for sig in k.double.stats.cache_hits),
                          sum(k.double.stats.cache_misses.values())]))
    """)], env=env, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert check.returncode == 0, check.stderr
    # both signatures load from the cache (none compiled again), and each is its own code
    assert json.loads(check.stdout) == [10, 4.5, ["(float64,)", "(int64,)"], 0]
