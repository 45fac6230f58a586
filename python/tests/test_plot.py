"""platoon.plot: each helper draws the result it is given and returns its Figure (Agg)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import platoon  # noqa: E402
import platoon.plot  # noqa: E402


def test_response_draws_the_space_time_map_of_every_vehicle():
    r = platoon.simulate(n=10, t_end=20, vehicles="all", quantities="e")
    fig = platoon.plot.response(r)
    mesh = fig.axes[0].collections[0]
    assert np.asarray(mesh.get_array()).size == r["e"].size
    lo, hi = mesh.get_clim()
    assert hi == pytest.approx(np.abs(r["e"]).max()) and lo == -hi


def test_traces_draw_the_chosen_vehicles_and_refuse_others():
    r = platoon.simulate(n=10, t_end=20, vehicles=[1, 5, 10], quantities="e")
    fig = platoon.plot.traces(r, vehicles=[5, 10])
    lines = fig.axes[0].get_lines()
    assert [line.get_label() for line in lines] == ["vehicle 5", "vehicle 10"]
    np.testing.assert_array_equal(lines[1].get_ydata(), r["e"][:, 2])
    with pytest.raises(ValueError, match="vehicles = 7 is invalid"):
        platoon.plot.traces(r, vehicles=[7])


def test_bode_draws_magnitude_and_the_continuous_phase():
    f = platoon.frequency(n=20, vehicles=[1, 20], omega="0.01:2:50")
    fig = platoon.plot.bode(f)
    mag, phase = fig.axes
    assert len(mag.get_lines()) == 2
    np.testing.assert_array_equal(phase.get_lines()[1].get_ydata(), f["phase"][:, 1])
    assert np.all(np.abs(np.diff(f["phase"][:, 1])) < 180)  # continuous, not wrapped


def test_hinf_growth_and_sweep_plot_their_columns():
    g = platoon.frequency(rho_x=0.4, rho_v=0.4, n_list=[25, 50, 100])
    fig = platoon.plot.hinf_growth(g)
    assert "exponential" in fig.axes[0].get_title()
    assert len(fig.axes[0].get_lines()[0].get_xdata()) == 3
    s = platoon.sweep(param="friction", values="1.8:2.2:3", n=20, metrics="total_abs_error",
                      progress=False)
    fig = platoon.plot.sweep(s, "friction", "total_abs_error")
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_ydata(), s["total_abs_error"])


def test_a_result_without_the_keys_is_a_value_error():
    with pytest.raises(ValueError, match="result is invalid: bode needs the keys"):
        platoon.plot.bode({"omega": [1.0]})
