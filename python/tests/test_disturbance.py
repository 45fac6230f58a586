"""platoon.simulate(disturbance=...): one text or a list, the same run as the CLI's; sweep and the
rational method with disturbances."""

import pytest

import platoon


def test_list_of_disturbances_matches_repeated_cli_options(cli, tmp_path):
    items = ["pulse:5:1:2:3", "sine:2:0.5:0:1"]
    r = platoon.simulate(n=10, leader_velocity=0, t_end=20, disturbance=items)
    assert [d["text"] for d in r["parameters"]["disturbances"]] == items
    assert r["solver"]["integrator"] == "rational"
    out = tmp_path / "o.csv"
    done = cli("simulate", "--n", "10", "--leader-velocity", "0", "--t-end", "20",
               "--disturbance", items[0], "--disturbance", items[1], "--out", str(out))
    assert done.returncode == 0, done.stderr
    rows = [[float(c) for c in line.split(",")] for line in out.read_text().splitlines()[1:]]
    for k, row in enumerate(rows):
        for i, value in enumerate(row[1:]):
            assert r["e"][k][i] == value


def test_bad_disturbance_raises_value_error_with_the_cli_message():
    with pytest.raises(ValueError, match=r'disturbance = "step:0:1:0" is invalid: the vehicle J'):
        platoon.simulate(n=10, t_end=5, disturbance="step:0:1:0")


def test_sweep_measures_every_point_with_the_disturbance():
    r = platoon.sweep(param="n", values=[20, 30], disturbance="pulse:15:0.5:20:2",
                      metrics="total_abs_error,predicted_total_abs_error")
    for k, n in enumerate((20, 30)):
        t = platoon.transient(n=n, disturbance="pulse:15:0.5:20:2")
        assert r["total_abs_error"][k] == pytest.approx(t["measured"]["total_abs_error"],
                                                        rel=1e-9)
    assert all(x != x for x in r["predicted_total_abs_error"])  # NaN: not applicable
    assert "undisturbed" in r["not_applicable"]["predicted_total_abs_error"]
    with pytest.raises(ValueError, match=r"1\.\.N = 1\.\.10"):
        platoon.sweep(param="n", values=[10, 20], disturbance="step:15:1:0")


def test_order_two_steps_and_pulses_keep_the_rational_method():
    r = platoon.simulate(n=50, order=2, t_end=50,
                         disturbance=["step:20:0.5:5", "pulse:30:-1:10:2"])
    assert r["solver"]["integrator"] == "rational"
    d = platoon.simulate(n=50, order=2, t_end=50, integrator="dopri5", rtol=1e-10, atol=1e-10,
                         disturbance=["step:20:0.5:5", "pulse:30:-1:10:2"])
    q = platoon.simulate(n=50, order=2, t_end=50, integrator="rational", rtol=1e-10,
                         atol=1e-10, disturbance=["step:20:0.5:5", "pulse:30:-1:10:2"])
    assert abs(d["e"] - q["e"]).max() < 1e-7 * max(1.0, abs(d["e"]).max())
