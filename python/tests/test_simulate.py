"""platoon.simulate against the CLI's CSV (bit for bit) and against exp(M t) y0 computed here."""

import numpy as np
import pytest
import scipy.linalg

import platoon


def read_csv(path):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    rows = [[float(cell) for cell in line.split(",")] for line in lines[1:]]
    return header, rows


@pytest.mark.parametrize("options", [
    dict(n=20, t_end=40, rho_v=0.42, vehicles=[1, 20], quantities="e,x"),
    dict(n=15, t_end=80, dt=0.5, quantities=["e", "x", "v"], vehicles="all"),
    dict(n=12, scenario="profile", profile=[(0, 1), (10, 0.5), (20, 0)], t_end=60,
         integrator="dopri5", quantities="v,e", vehicles=[12, 3, 0]),
    dict(n=30, topology="circular", scenario="initial", vehicle=7, delta=2, t_end=30,
         spacing=1.5, quantities="x"),
    dict(n=3, gx=np.array([6.0, 6.2, 6.4]), rho_v=[0.4, 0.45, 0.5], t_end=50),
])
def test_arrays_equal_the_cli_csv_bit_for_bit(cli, tmp_path, options):
    """The CLI prints shortest round-trip numbers, so float() of each cell is the double."""
    r = platoon.simulate(**options)
    args = []
    for key, value in options.items():
        if isinstance(value, (list, tuple, np.ndarray)):
            if key == "profile":
                value = ",".join(f"{t!r}:{v!r}" for t, v in value)
            else:
                value = ",".join(repr(float(v)) if isinstance(v, (float, np.floating)) else str(v)
                                 for v in value)
        args += ["--" + key.replace("_", "-"), str(value)]
    out = tmp_path / "run.csv"
    done = cli("simulate", *args, "--out", out)
    assert done.returncode == 0, done.stderr
    header, rows = read_csv(out)

    assert r["status"] == "completed"
    assert r["samples"] == len(rows) == r["t"].shape[0]
    columns = {}
    for k, name in enumerate(header):
        columns[name] = np.array([row[k] for row in rows])
    assert np.array_equal(r["t"], columns["t"])
    for q in r["parameters"]["quantities"]:
        table = r[q]
        assert table.shape == (len(rows), len(r["vehicles"]))
        for c, vehicle in enumerate(r["vehicles"]):
            assert np.array_equal(table[:, c], columns[f"{q}_{vehicle}"]), (q, vehicle)


def test_vehicles_all_means_every_vehicle_in_order():
    r = platoon.simulate(n=5, t_end=3)
    assert list(r["vehicles"]) == [0, 1, 2, 3, 4, 5]
    assert r["e"].shape == (4, 6)
    assert np.all(r["e"][:, 0] == 0.0)  # the leader's own spacing error
    picked = platoon.simulate(n=5, t_end=3, vehicles=[5, 2])
    assert np.array_equal(picked["e"], r["e"][:, [5, 2]])


def system_matrix(n, a, gx, gv, rho_x, rho_v):
    """eq. overallSystemPath: M = [[0, I, 0], [0, 0, I], [-Gx Lx, -Gv Lv, -A]] over the state
    (z, z', z'') of vehicles 0..N, with the path Laplacians of eqs. lx, lv (the leader's row is
    zero; vehicle N has no follower: the regular boundary condition). Per-vehicle values: row i
    uses vehicle i's (index i - 1 of the arrays)."""
    m = n + 1

    def value(v, i):
        return v[i - 1] if np.ndim(v) else v

    def laplacian(gain, rho):
        lap = np.zeros((m, m))
        for i in range(1, m):
            g, r = value(gain, i), value(rho, i)
            if i == n:
                lap[i, i - 1], lap[i, i] = -g, g
            else:
                lap[i, i - 1], lap[i, i], lap[i, i + 1] = -g * (1 - r), g, -g * r
        return lap

    big = np.zeros((3 * m, 3 * m))
    big[:m, m:2 * m] = np.eye(m)
    big[m:2 * m, 2 * m:] = np.eye(m)
    big[2 * m:, :m] = -laplacian(gx, rho_x)
    big[2 * m:, m:2 * m] = -laplacian(gv, rho_v)
    # The leader's friction row acts on z_0'' = 0 only; any value does.
    big[2 * m:, 2 * m:] = -np.diag([value(a, max(i, 1)) for i in range(m)])
    return big


@pytest.mark.parametrize("integrator", ["rational", "dopri5"])
@pytest.mark.parametrize("n, model", [
    (20, dict()),
    (12, dict(rho_x=0.4, rho_v=0.3, gx=3.0, gv=4.0, friction=2.5)),
    (8, dict(gx=np.linspace(5.5, 7.0, 8), gv=np.linspace(9.0, 11.0, 8),
             rho_v=np.linspace(0.35, 0.45, 8), friction=np.linspace(1.8, 2.4, 8))),
])
def test_leader_step_matches_the_matrix_exponential(n, model, integrator):
    """eq. initCond: at rest, then x_0(t) = t. Agreement to 1e-7 at rtol = atol = 1e-10."""
    params = dict(friction=2.0, gx=6.2, gv=10.0, rho_x=0.5, rho_v=0.4)
    params.update(model)
    r = platoon.simulate(n=n, t_end=40, dt=2, rtol=1e-10, atol=1e-10, integrator=integrator,
                         quantities="e,v", **params)
    assert r["status"] == "completed"
    big = system_matrix(n, params["friction"], params["gx"], params["gv"], params["rho_x"],
                        params["rho_v"])
    y0 = np.zeros(3 * (n + 1))
    y0[n + 1] = 1.0  # the leader's velocity
    for k, t in enumerate(r["t"]):
        y = scipy.linalg.expm(big * t) @ y0
        z, v = y[:n + 1], y[n + 1:2 * (n + 1)]
        assert np.max(np.abs(r["e"][k] - (z[0] - z))) < 1e-7, t
        assert np.max(np.abs(r["v"][k] - v)) < 1e-7, t


def test_diverged_run_is_a_result():
    r = platoon.simulate(topology="circular", n=30, friction=3, gx=2, gv=3, rho_x=0.33,
                         rho_v=0.33, t_end=1e6, dt=100, vehicles=[30])
    assert r["status"] == "diverged"
    assert r["t_final"] < 1e6
    assert r["t"].shape[0] == r["e"].shape[0] == r["samples"]
    assert r["t"][-1] <= r["t_final"]


def test_scenario_file_is_overridden_by_keywords(tmp_path, source_dir):
    toml = tmp_path / "s.toml"
    toml.write_text("n = 15\nrho_v = 0.3\nt_end = 80\ndt = 0.5\nvehicles = [0, 7, 15]\n"
                    "gx = [6.0, 6.1, 6.2, 6.3, 6.4, 6.5, 6.6, 6.7, 6.8, 6.9, 7.0, 7.1, 7.2, 7.3, "
                    "7.4]\n")
    r = platoon.simulate(scenario_file=toml, rho_v=0.35)
    p = r["parameters"]
    assert (p["n"], p["rho_v"], p["t_end"], p["vehicles"]) == (15, 0.35, 80.0, [0, 7, 15])
    assert len(p["per_vehicle"]["gx"]) == 15
    assert r["e"].shape == (161, 3)
    example = platoon.simulate(scenario_file=source_dir / "examples" / "braking.toml", t_end=300)
    assert example["status"] == "completed"


def test_out_writes_the_same_csv_as_the_cli(cli, tmp_path):
    mine, theirs = tmp_path / "mine.csv", tmp_path / "theirs.csv"
    platoon.simulate(n=10, t_end=20, quantities="e,v", out=mine)
    assert cli("simulate", "--n", 10, "--t-end", 20, "--quantities", "e,v", "--out",
               theirs).returncode == 0
    assert mine.read_bytes() == theirs.read_bytes()


def test_arrays_own_their_memory():
    r = platoon.simulate(n=50, t_end=100)
    e = r.pop("e")
    del r
    assert e.base is not None and e.flags["C_CONTIGUOUS"] and not e.flags["OWNDATA"]
    assert np.isfinite(e).all() and e.shape == (101, 51)
