"""Every key of every command's --json is in the dict the function returns, at every level,
with the same values where they are deterministic."""

import json
import math

import numpy as np
import pytest

import platoon

# Arrays the functions add beside the --json keys.
EXTRA = {
    "simulate": {"t", "vehicles", "e", "x", "v"},
    "waves": {"m", "phi", "velocity", "damping"},
    "frequency": {"vehicles", "omega", "mag", "phase",
                  # with n_list: the points' values as arrays (platoon.results)
                  "n", "hinf_norm", "log_hinf_norm", "peak_frequency"},
}
# Values that differ between two runs (timings) or by design (Python samples into memory).
VOLATILE = {"wall_seconds", "seconds_per_point", "samples", "out"}


def assert_same_keys(cli, py, path="", values=True):
    if isinstance(cli, dict):
        assert isinstance(py, dict), path
        missing = set(cli) - set(py)
        assert not missing, f"{path}: keys missing from the dict: {missing}"
        for key in cli:
            if key not in VOLATILE:
                assert_same_keys(cli[key], py[key], f"{path}.{key}", values)
    elif isinstance(cli, list) and cli and isinstance(cli[0], (dict, list)):
        assert isinstance(py, list) and len(py) == len(cli), path
        for k, (a, b) in enumerate(zip(cli, py)):
            assert_same_keys(a, b, f"{path}[{k}]", values)
    elif values:
        if isinstance(cli, float) and isinstance(py, float):
            assert cli == py or (math.isnan(cli) and math.isnan(py)), path
        else:
            assert cli == py, path


def cli_args(options):
    args = []
    for key, value in options.items():
        if key in ("param", "values") and isinstance(value, list) and \
                all(isinstance(v, (str, list)) for v in value):
            for v in value:  # one --param/--values per axis
                args += ["--" + key, v if isinstance(v, str) else ",".join(map(str, v))]
        elif value is True:
            args.append("--" + key.replace("_", "-"))
        else:
            if isinstance(value, (list, tuple)):
                value = ",".join(map(str, value))
            args += ["--" + key.replace("_", "-"), str(value)]
    return args


CASES = [
    ("simulate", dict(n=10, t_end=20)),
    ("simulate", dict(n=10, t_end=20, quantities="e,x,v", vehicles=[0, 10])),
    ("simulate", dict(topology="circular", n=30, friction=3, gx=2, gv=3, rho_x=0.33,
                      rho_v=0.33, t_end=1e6, dt=100, vehicles=[30])),
    ("stability", dict(n=60)),  # the default N = 250's dense path spectrum is slow under ASan
    ("stability", dict(n=30, rho_v=0.33, flock=True, flock_n=[10, 20, 40])),
    ("stability", dict(n=30, path_cap=10)),
    ("stability", dict(n=20, no_path=True, gv=0)),
    ("waves", dict(n=40)),
    ("waves", dict(n=12, order=2)),
    ("frequency", dict(n=40, vehicles=[10, 40])),
    ("frequency", dict(n=20, output="gap")),
    ("frequency", dict(n=30, friction=0.6)),
    ("frequency", dict(n=25, leader_coupling=0.3, output="error", vehicles="all")),
    ("frequency", dict(topology="circular", n=30, input="disturbance:0", output="gap")),
    ("frequency", dict(rho_x=0.5, rho_v=0.5, n_list=[50, 100, 200])),
    ("frequency", dict(preset="acc", n=5, min_headway=True)),
    ("frequency", dict(preset="ploeg-cacc", n=6, comm_delay=0.1, sensing_delay=0.05)),
    ("transient", dict(n=30)),
    ("transient", dict(n_list=[10, 20])),
    ("transient", dict(n=20, order=2, integrator="dopri5")),
    ("optimize", dict()),
    ("optimize", dict(epsilon=0)),
    ("optimize", dict(gain_max=0.01)),
    ("optimize", dict(objective="simulated", n=20, max_evaluations=4)),
    ("sweep", dict(param="friction", values="1.6:2.8:4", n=30)),
    ("sweep", dict(param=["rho_v", "n"], values=["0.38,0.4", [20, 30]],
                   metrics="total_abs_error,stable,status,c_plus,margin")),
    ("sweep", dict(param="n", values=[10, 20], order=2, metrics="total_abs_error,stable")),
]


@pytest.mark.parametrize("command, options", CASES)
def test_every_json_key_is_in_the_dict(cli, cli_json, tmp_path, command, options):
    args = cli_args(options)
    if command == "sweep":
        args += ["--out", tmp_path / "sweep.csv"]
    done = cli(command, *args, "--json")
    assert done.returncode in (0, 3), done.stderr
    expected = json.loads(done.stdout) if done.stdout.strip() else None
    result = getattr(platoon, command)(**options)
    if expected is None:  # the simulated objective prints no JSON when infeasible
        return
    assert_same_keys(expected, result)
    if isinstance(result, dict):
        extra = set(result) - set(expected)
        if command == "sweep":
            header = (tmp_path / "sweep.csv").read_text().splitlines()[0].split(",")
            assert extra == set(header)
            for name in header:
                assert isinstance(result[name], np.ndarray) and len(result[name]) == result["total"]
        else:
            assert extra <= EXTRA.get(command, set()), extra


def test_sweep_columns_equal_the_cli_csv(cli, tmp_path):
    out = tmp_path / "s.csv"
    metrics = "total_abs_error,half_period,stable,status,c_plus"
    assert cli("sweep", "--param", "rho_v", "--values", "0.36:0.44:3", "--param", "n", "--values",
               "10,20", "--metrics", metrics, "--out", out).returncode == 0
    r = platoon.sweep(param=["rho_v", "n"], values=["0.36:0.44:3", "10,20"], metrics=metrics)
    lines = out.read_text().splitlines()
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    for c, name in enumerate(header):
        for k, row in enumerate(rows):
            cell, value = row[c], r[name][k]
            if name in ("stable",):
                assert value == (cell == "true")
            elif name == "status":
                assert value == cell
            elif cell == "":
                assert np.isnan(value)
            else:
                assert value == float(cell), (name, k)
    assert r["n"].dtype.kind == "i"
