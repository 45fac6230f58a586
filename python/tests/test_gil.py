"""The library runs without the GIL: two transients on two threads take about the time of one.
A timing test: it runs alone (CTest RUN_SERIAL), takes the best of a few tries, and is skipped
with PLATOON_SKIP_TIMING=1 or on fewer than two cores."""

import os
import threading
import time

import pytest

import platoon

pytestmark = pytest.mark.skipif(
    os.environ.get("PLATOON_SKIP_TIMING") == "1" or len(os.sched_getaffinity(0)) < 2,
    reason="timing test skipped (PLATOON_SKIP_TIMING=1 or fewer than two cores)")

OPTIONS = dict(n=1200, error_rtol=1e-7)


def work():
    r = platoon.transient(**OPTIONS)
    assert r["measured"]["converged"]


def two_threads():
    threads = [threading.Thread(target=work) for _ in range(2)]
    start = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return time.perf_counter() - start


def one_after_the_other():
    start = time.perf_counter()
    work()
    work()
    return time.perf_counter() - start


def test_two_threads_are_faster_than_one_after_the_other():
    work()  # warm up
    best = 0.0
    for _ in range(5):
        serial, parallel = one_after_the_other(), two_threads()
        best = max(best, serial / parallel)
        if best >= 1.6:
            break
    if best < 1.4 and os.getloadavg()[0] > 1.5:
        pytest.skip(f"speed-up {best:.2f}x with other work on the machine (load "
                    f"{os.getloadavg()[0]:.1f}); test_python_runs_while_the_library_computes "
                    "checks the GIL release without timing")
    assert best >= 1.4, f"speed-up of two threads {best:.2f}x (serial / parallel)"


def test_python_runs_while_the_library_computes():
    """Independent of load: the main thread keeps running Python during the call."""
    done = threading.Event()
    worker = threading.Thread(target=lambda: (work(), done.set()))
    ticks = 0
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert ticks > 20
