"""Ctrl-C (SIGINT) stops a long run promptly with KeyboardInterrupt."""

import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

LONG_RUNS = {
    # dopri5 needs ~0.65 s steps at N = 2000: about 1.5e6 steps, hours.
    "simulate": "platoon.simulate(n=2000, t_end=1e6, dt=1e5, vehicles=[1], integrator='dopri5')",
    "transient": "platoon.transient(n=3000, integrator='dopri5', error_rtol=1e-12)",
    # The sweep polls between points (a few tenths of a second each here).
    "sweep": "platoon.sweep(param='n', values='500:2500:201', metrics='total_abs_error')",
    "stability": "platoon.stability(n=20, no_path=True, flock_n=[20000, 40000, 80000])",
    # The growth polls between sizes (about 0.1 s each at N ~ 10^5).
    "frequency": "platoon.frequency(n_list='50000:100000:401')",
    # The H-infinity search of every vehicle (minutes) polls before each O(N) evaluation.
    "frequency_vehicles": "platoon.frequency(n=20000, vehicles='all', omega='0.01:1:100000')",
}


@pytest.mark.parametrize("command", sorted(LONG_RUNS))
def test_sigint_raises_keyboard_interrupt_promptly(command):
    code = textwrap.dedent(f"""
        import sys, time
        import platoon
        print("started", flush=True)
        try:
            {LONG_RUNS[command]}
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(0)
        print("finished", flush=True)
        sys.exit(1)
    """)
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                             env=os.environ)
    assert child.stdout.readline().strip() == "started"
    time.sleep(1.0)
    sent = time.perf_counter()
    child.send_signal(signal.SIGINT)
    try:
        out, _ = child.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        child.kill()
        raise
    elapsed = time.perf_counter() - sent
    assert out.strip() == "interrupted" and child.returncode == 0
    assert elapsed < 3.0, f"{command}: {elapsed:.2f} s from SIGINT to KeyboardInterrupt"
