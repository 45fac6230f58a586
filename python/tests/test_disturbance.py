"""platoon.simulate(disturbance=...): one text or a list, the same run as the CLI's."""

import pytest

import platoon


def test_list_of_disturbances_matches_repeated_cli_options(cli, tmp_path):
    items = ["pulse:5:1:2:3", "sine:2:0.5:0:1"]
    r = platoon.simulate(n=10, leader_velocity=0, t_end=20, disturbance=items)
    assert [d["text"] for d in r["parameters"]["disturbances"]] == items
    assert r["solver"]["integrator"] == "dopri5"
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
