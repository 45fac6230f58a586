"""Delayed platoons from Python: the count, the rightmost roots and the critical delay."""

import pytest

import platoon

SMALL = dict(n=5, headway=0.3, rho_x=0.3, rho_v=0.3, gx=2, gv=3)


def test_stability_takes_the_delays():
    r = platoon.stability(sensing_delay=0.1, actuation_delay=0.02, **SMALL)
    assert r["unstable_roots_method"] == "argument principle"
    assert r["delay_stable"] == (r["unstable_roots"] == 0)
    assert len(r["rightmost_roots"]) == 6
    assert r["rightmost_roots_method"].startswith("Chebyshev collocation (")


def test_critical_delay():
    r = platoon.stability(actuation_delay=0.02, critical_delay="sensing", **SMALL)
    assert r["critical_delay"] > 0
    assert r["crossing_frequency"] > 0
    counts = r["critical_delay_counts"]
    assert counts["above"] - counts["below"] == 2
    # Just above the critical delay the platoon is unstable, just below it is stable.
    below = platoon.stability(actuation_delay=0.02, sensing_delay=r["critical_delay"] * 0.99,
                              **SMALL)
    above = platoon.stability(actuation_delay=0.02, sensing_delay=r["critical_delay"] * 1.01,
                              **SMALL)
    assert below["delay_stable"] is True
    assert above["delay_stable"] is False


def test_bad_critical_delay_raises_value_error():
    with pytest.raises(ValueError,
                       match="critical_delay = radar is invalid: must be one of sensing, comm"):
        platoon.stability(critical_delay="radar", **SMALL)
    with pytest.raises(ValueError, match="comm_delay"):
        platoon.stability(critical_delay="comm", **SMALL)
