"""Threads whose first calls run at the same time: each command runs in a fresh interpreter
(so nothing is initialized yet) on two threads started together. A deadlock fails the test by
the subprocess's timeout instead of hanging it."""

import os
import subprocess
import sys
import textwrap

import pytest

CALLS = {
    "transient": "platoon.transient(n=50)",
    "simulate": "platoon.simulate(n=10, t_end=5, vehicles=[1, 10])",
    "stability": "platoon.stability(n=10)",
    "frequency": "platoon.frequency(n=10, omega='0.01:10:50')",
    "sweep": "platoon.sweep(param='gx', values='6,7', metrics='stable', n=10)",
}


@pytest.mark.parametrize("command", sorted(CALLS))
def test_two_threads_starting_cold_do_not_deadlock(command):
    code = textwrap.dedent(f"""
        import threading
        import platoon
        errors = []
        def call():
            try:
                {CALLS[command]}
            except BaseException as e:
                errors.append(repr(e))
        threads = [threading.Thread(target=call) for _ in range(4)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        print(errors or "ok")
    """)
    try:
        done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                              env=os.environ, timeout=60)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{command}: four threads starting cold did not finish in 60 s (deadlock)")
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"
