"""The library runs without the GIL: two transients on two threads take about the time of one.
A timing test: it runs alone (CTest RUN_SERIAL), takes the best of a few tries, and is skipped
with PLATOON_SKIP_TIMING=1, on fewer than two cores, or when other work (other processes, or
the hypervisor's steal time, from /proc/stat) took more than a fifth of the machine during
every try; test_python_runs_while_the_library_computes checks the release without timing.

To confirm the speed-up where this test skipped (a loaded CI machine), run it, or
bench/python_gil.py (which prints every round with the other work's share), on a quiet machine:

    PYTHONPATH=build/python /usr/bin/python3 -m pytest -rs python/tests/test_gil.py
    PYTHONPATH=build/python /usr/bin/python3 bench/python_gil.py --build build
"""

import os
import threading
import time

import pytest

import platoon

CORES = len(os.sched_getaffinity(0))
pytestmark = pytest.mark.skipif(
    os.environ.get("PLATOON_SKIP_TIMING") == "1" or CORES < 2,
    reason="timing test skipped (PLATOON_SKIP_TIMING=1 or fewer than two cores)")

OPTIONS = dict(n=1200, error_rtol=1e-7)


def work():
    r = platoon.transient(**OPTIONS)
    assert r["measured"]["converged"]


def machine_busy():
    """Busy jiffies of all CPUs (steal included) from /proc/stat, or None."""
    try:
        with open("/proc/stat") as stat:
            fields = [int(x) for x in stat.readline().split()[1:]]
    except OSError:
        return None
    user, nice, system, idle, iowait, irq, softirq, steal = (fields + [0] * 8)[:8]
    return user + nice + system + irq + softirq + steal


def timed(run):
    """Wall time of run() and the share of the machine that other work took meanwhile."""
    tick = os.sysconf("SC_CLK_TCK")
    busy, cpu, start = machine_busy(), time.process_time(), time.perf_counter()
    run()
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu
    if busy is None:
        return wall, 0.0
    others = (machine_busy() - busy) / tick - cpu
    return wall, max(0.0, others) / (wall * CORES)


def two_threads():
    threads = [threading.Thread(target=work) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def test_two_threads_are_faster_than_one_after_the_other():
    work()  # warm up
    best, quiet = 0.0, False
    for _ in range(6):
        serial, load_serial = timed(lambda: (work(), work()))
        parallel, load_parallel = timed(two_threads)
        if max(load_serial, load_parallel) < 0.2:
            quiet = True
            best = max(best, serial / parallel)
        if best >= 1.6:
            break
    if not quiet:
        pytest.skip("other work took more than a fifth of the machine during every try")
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
