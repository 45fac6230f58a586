"""progress=: a callable (done, total, message) on the calling thread, a tqdm bar by default for
sweep, False for nothing; an exception from the callable propagates."""

import sys
import threading

import pytest

import platoon

SWEEP = dict(param="n", values=[5, 6, 7, 8], metrics="stable_this_n,hinf_norm", threads=2)


def test_sweep_calls_back_on_this_thread_up_to_the_total():
    calls = []

    def progress(done, total, message):
        calls.append((done, total, message, threading.get_ident()))

    platoon.sweep(progress=progress, **SWEEP)
    assert calls, "never called"
    assert calls[-1][:2] == (4, 4)
    assert all(c[1] == 4 for c in calls)
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)
    assert all(c[3] == threading.get_ident() for c in calls)
    assert "of 4 points" in calls[-1][2]


def test_simulate_reports_simulated_time():
    calls = []
    platoon.simulate(n=10, t_end=50, progress=lambda d, t, m: calls.append((d, t)))
    assert calls and calls[-1] == (50, 50)


def test_an_exception_from_the_callback_propagates():
    class Stop(Exception):
        pass

    def progress(done, total, message):
        raise Stop(f"{done}/{total}")

    with pytest.raises(Stop):
        platoon.sweep(progress=progress, **SWEEP)
    with pytest.raises(Stop):
        platoon.simulate(n=10, t_end=50, progress=progress)


def test_a_tqdm_bar_by_default_and_none_with_false(capfd):
    pytest.importorskip("tqdm")
    platoon.sweep(**SWEEP)
    assert "4/4" in capfd.readouterr().err
    platoon.sweep(progress=False, **SWEEP)
    assert capfd.readouterr().err == ""


def test_no_bar_when_tqdm_is_missing(capfd, monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    platoon.sweep(**SWEEP)
    assert capfd.readouterr().err == ""


def test_bad_progress_is_a_type_error():
    with pytest.raises(TypeError, match="progress = 3 is invalid"):
        platoon.sweep(progress=3, **SWEEP)
