"""Per-vehicle parameters from Python: the spread draw, the parameters as used, and the Monte
Carlo sweep's statistics against numpy's quantiles (linear interpolation, numpy's default)."""

import numpy as np
import pytest

import platoon


def test_spread_is_drawn_the_same_every_time_and_disables_the_predictions():
    a = platoon.transient(n=20, spread="gx=0.1,gv=0.1", seed=3)
    b = platoon.transient(n=20, spread="gx=0.1,gv=0.1", seed=3)
    assert a["parameters"]["per_vehicle"] == b["parameters"]["per_vehicle"]
    assert a["predicted"] is None and "identical vehicles" in a["prediction_reason"]
    gx = np.array(a["parameters"]["per_vehicle"]["gx"])
    assert gx.shape == (20,) and np.all((gx >= 6.2 * 0.9) & (gx <= 6.2 * 1.1))
    assert a["parameters"]["spread"] == {"gx": 0.1, "gv": 0.1} and a["parameters"]["seed"] == 3


def test_monte_carlo_statistics_are_numpys_quantiles():
    s = platoon.sweep(param="seed", values="1:9:9", spread="gv=0.2", n=12,
                      metrics="total_abs_error,half_period")
    for metric in ("total_abs_error", "half_period"):
        x = np.asarray(s[metric], dtype=float)
        st = s["statistics"][metric]
        assert st["count"] == 9
        assert st["min"] == x.min() and st["max"] == x.max()
        assert st["median"] == pytest.approx(np.quantile(x, 0.5), rel=1e-15)
        assert st["p95"] == pytest.approx(np.quantile(x, 0.95), rel=1e-15)


def test_bad_spread_is_a_value_error_naming_the_field():
    with pytest.raises(ValueError, match=r"spread = gx=1 is invalid"):
        platoon.simulate(n=5, spread="gx=1")
