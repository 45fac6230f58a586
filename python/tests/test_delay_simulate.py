"""Delays in the time domain from Python: simulate takes the three delays and the sinusoidal
leader, the rational method refuses them with a ValueError naming the field."""

import pytest

import platoon


def test_simulate_takes_the_delays():
    r = platoon.simulate(preset="ploeg-cacc", n=6, t_end=10, dt=1, sensing_delay=0.1,
                         comm_delay=0.2, actuation_delay=0.05, leader_sine="0.5:1")
    assert r["status"] == "completed"
    assert r["solver"]["history_bytes"] > 0


def test_rational_refuses_delays():
    with pytest.raises(ValueError, match='^integrator = "rational" is invalid: does not take'):
        platoon.simulate(n=5, t_end=1, sensing_delay=0.1, integrator="rational")


def test_bad_delays_are_value_errors():
    with pytest.raises(ValueError, match="^sensing_delay = "):
        platoon.simulate(n=5, t_end=1, sensing_delay=-1)
