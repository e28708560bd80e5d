"""Several pipelines rendering at once from Python threads give the images they give alone."""
import multiprocessing as mp
import threading
import time

import numba
import numpy as np
import pytest

import rasterjit as rj


def render(seed):
    pipe = rj.Pipeline(160, 120)
    pipe.view = rj.look_at((0, 0, 4), (0, 0, 0), (0, 1, 0))
    pipe.projection = rj.perspective(45, 4 / 3, 0.5, 10)
    pipe.lights = [rj.AmbientLight(0.1), rj.DirectionalLight((-1, -1, -1))]
    for _ in range(3):
        pipe.clear()
        pipe.draw(rj.shapes.sphere_with_triangles(4000 + 500 * seed), shading="phong")
        img = np.zeros((120, 160, 3), np.uint8)
        rj.draw.lines(img, [(0, seed, 159, 119 - seed)], (255, 0, 0))
    return pipe.to_array(), img


def test_threads_render_what_serial_runs_render():
    serial = [render(s) for s in range(4)]
    results = [None] * 4

    def work(s):
        results[s] = render(s)

    threads = [threading.Thread(target=work, args=(s,)) for s in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for (a, la), (b, lb) in zip(serial, results):
        assert np.array_equal(a, b) and np.array_equal(la, lb) and a.any()


def _render_in_child(seed, queue):
    queue.put(render(seed))


def test_a_forked_child_renders_with_its_own_workers():
    # the worker pool's threads do not survive fork: a child that inherits a used pool
    # must start its own instead of waiting on threads that are not there
    if numba.config.NUMBA_NUM_THREADS < 2 or "fork" not in mp.get_all_start_methods():
        pytest.skip("needs 2 threads and the fork start method")
    expected = render(2)                            # the parent's pool is in use now
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_render_in_child, args=(2, queue))
    child.start()
    got = queue.get(timeout=120)
    child.join(timeout=60)
    assert child.exitcode == 0
    assert np.array_equal(got[0], expected[0]) and np.array_equal(got[1], expected[1])


def test_run_workers_waits_for_every_worker_and_raises_their_errors():
    # run_workers returns or raises only when no worker is running any more, whichever
    # raised: a helper's error after the others finished; Ctrl-C on the calling thread
    # after the helpers finished or were withdrawn before they started (nothing writes
    # afterwards); and its threads serve the next call
    from rasterjit._jit import run_workers
    out = np.zeros(3)

    def slow(t, n, fail):
        time.sleep(0.2 if t else 0.0)
        if t == fail:
            raise (KeyboardInterrupt if t == 0 else ValueError)(f"worker {t}")
        out[t] = t + 1
        return t

    out[:] = 0
    with pytest.raises(ValueError, match="worker 2"):
        run_workers(slow, 3, 2)
    assert list(out) == [1, 2, 0]
    out[:] = 0
    with pytest.raises(KeyboardInterrupt, match="worker 0"):
        run_workers(slow, 3, 0)
    after = out.copy()
    time.sleep(0.5)
    assert np.array_equal(out, after) and after[0] == 0
    assert run_workers(slow, 3, -1) == [0, 1, 2] and list(out) == [1, 2, 3]
    with pytest.raises(ValueError, match="n_workers"):
        run_workers(slow, 0, -1)


def test_clear_checks_its_thread_count():
    fb = rj.Pipeline(8, 8).framebuffer
    for bad, error in ((0, ValueError), (numba.config.NUMBA_NUM_THREADS + 1, ValueError),
                       (1.5, TypeError)):
        with pytest.raises(error, match="threads"):
            fb.clear(threads=bad)
    fb.clear(threads=1)
    assert np.all(fb.depth == 1.0)
