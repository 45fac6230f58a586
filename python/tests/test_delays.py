"""Delays and the minimum headway in platoon.frequency (issue 24, items 1 and 4)."""

import numpy as np
import pytest

import platoon


def test_frequency_takes_the_delays_and_keeps_the_phase_continuous():
    r = platoon.frequency(preset="ploeg-cacc", n=6, comm_delay=0.2, sensing_delay=0.05,
                          actuation_delay=0.02, vehicles="all")
    assert r["model"]["comm_delay"] == 0.2
    assert r["model"]["sensing_delay"] == 0.05
    # The phase falls without bound with the delays and has no 360-degree jumps (a step of
    # the automatic grid turns T_6 by at most 6 x 22.5 degrees of delay plus its rational part).
    steps = np.abs(np.diff(r["phase"], axis=0))
    assert steps.max() < 180.0
    assert r["phase"][-1, -1] < -360.0 * 10
    if r["stable"] is None:  # the library's verdict on delayed members: undecided today
        assert r["hinf_norm"] is None and "undecided" in r["reason"]


def test_zero_delays_are_the_delay_free_run():
    a = platoon.frequency(preset="ploeg-cacc", n=8)
    b = platoon.frequency(preset="ploeg-cacc", n=8, comm_delay=0.0, sensing_delay=0.0,
                          actuation_delay=0.0)
    assert a["hinf_norm"] == b["hinf_norm"]
    assert np.array_equal(a["mag"], b["mag"]) and np.array_equal(a["phase"], b["phase"])


def test_min_headway():
    r = platoon.frequency(preset="acc", n=5, min_headway=True)
    assert 3.1 < r["min_headway"] < 3.3
    assert r["headway_cap"] == 10.0 and r["headway_tolerance"] == 1e-6
    capped = platoon.frequency(preset="acc", n=5, min_headway=True, headway_cap=1.0)
    assert capped["min_headway"] is None and "cap" in capped["reason"]


@pytest.mark.parametrize("kwargs, field", [
    (dict(preset="ploeg-cacc", comm_delay=-0.1), "comm_delay"),
    (dict(preset="ploeg-cacc", sensing_delay=float("nan")), "sensing_delay"),
    (dict(preset="acc", comm_delay=0.1), "comm_delay"),
    (dict(order=2, actuation_delay=0.1), "actuation_delay"),
    (dict(preset="acc", min_headway=True, headway_cap=0), "headway_cap"),
])
def test_bad_delays_raise_value_error_naming_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        platoon.frequency(n=4, **kwargs)
