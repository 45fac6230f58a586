"""platoon.state_space: the exported (A, B, C, D) against platoon.frequency (a dense
C (j omega I - A)^-1 B + D at a few frequencies), against platoon.simulate (the matrix
exponential of the leader's velocity step), the files of `platoon export`, and bad input."""

import numpy as np
import pytest

import platoon

scipy = pytest.importorskip("scipy")
import scipy.io  # noqa: E402
import scipy.linalg  # noqa: E402
import scipy.sparse  # noqa: E402

# The family members of docs/model_family.md, small N.
MEMBERS = {
    "paper_order3": dict(n=8),
    "order2": dict(n=8, order=2, gx=1.0, gv=2.0),
    "actuator_lag": dict(n=8, plant="lag", tau=0.2, gx=0.2, gv=0.7, rho_x=0, rho_v=0),
    "headway": dict(n=8, headway=0.7),
    "look_ahead": dict(n=8, look_ahead=2, rho_x=0.3, rho_v=0.3),
    "ploeg_cacc": dict(n=8, preset="ploeg-cacc"),
    "leader_coupling": dict(n=8, leader_coupling=0.3),
    "per_vehicle": dict(n=4, gx=[6.0, 6.2, 6.4, 6.1], friction=[2.0, 1.8, 2.2, 2.1],
                        rho_v=[0.4, 0.3, 0.5, 0.4]),
    "cacc_per_vehicle_tau": dict(n=4, preset="ploeg-cacc", tau=[0.1, 0.2, 0.3, 0.15]),
}
OMEGA = "0.05:3:7"  # 7 log-spaced frequencies [rad/s]


def response(ss, omega):
    A, B, C, D = ss.to_dense()
    eye = np.eye(A.shape[0])
    return np.array([C @ np.linalg.solve(1j * w * eye - A, B) + D for w in omega])


def bode(**options):
    f = platoon.frequency(**options, input="leader", vehicles="all", omega=OMEGA)
    return f, f.mag * np.exp(1j * np.deg2rad(f.phase))


def assert_close(got, expected):
    """To 1e-8 relative to max(1, |G|)."""
    assert np.max(np.abs(got - expected) / np.maximum(1.0, np.abs(expected))) < 1e-8


@pytest.mark.parametrize("name", list(MEMBERS))
@pytest.mark.parametrize("output", ["position", "error"])
def test_frequency_response_is_the_frequency_command(name, output):
    """T_i = Z_i / Z_0 of platoon.frequency (the Bode table's mag and phase [deg]) against the
    dense solve of the exported matrices; the error e_i = z_0 - z_i has 1 - T_i (the family's
    frequency analysis has the output position only)."""
    model = MEMBERS[name]
    f, t = bode(**model, output="position")
    ss = platoon.state_space(**model, inputs="leader", outputs=output)
    assert list(f.vehicles) == ss.output_vehicles
    assert_close(response(ss, f.omega)[:, :, 0], t if output == "position" else 1 - t)


@pytest.mark.parametrize("output", ["error", "gap"])
def test_paper_member_error_is_the_frequency_command(output):
    """The paper's member has the output error in platoon.frequency itself; gap is e_i - e_{i-1}
    of the exported error rows."""
    f, g = bode(n=8, rho_x=0.3, output=output)
    a, b, c, d = platoon.state_space(n=8, rho_x=0.3, outputs="error").to_dense()
    e = np.array([c @ np.linalg.solve(1j * w * np.eye(len(a)) - a, b) + d
                  for w in f.omega])[:, :, 0]
    if output == "gap":
        e = e - np.hstack([np.zeros((len(e), 1)), e[:, :-1]])
    assert_close(e, g)


def test_disturbance_input_is_the_frequency_command():
    for order, gains in ((3, {}), (2, dict(gx=1.0, gv=2.0))):
        f = platoon.frequency(n=10, order=order, **gains, input="disturbance:4", output="error",
                              vehicles="all", omega=OMEGA)
        ss = platoon.state_space(n=10, order=order, **gains, inputs="disturbance:4",
                                 outputs="error")
        assert_close(response(ss, f.omega)[:, :, 0], f.mag * np.exp(1j * np.deg2rad(f.phase)))


def test_ring_disturbance_is_the_frequency_command():
    """The ring (vehicles 0..N, no leader): a force on vehicle 3, outputs position and
    error, against the frequency command's modal transfer functions."""
    ring = dict(topology="circular", n=12, friction=3, gx=2, gv=3, rho_x=0.33, rho_v=0.33)
    for output in ("position", "error"):
        f = platoon.frequency(**ring, input="disturbance:3", output=output, vehicles="all",
                              omega=OMEGA)
        ss = platoon.state_space(**ring, inputs="disturbance:3", outputs=output)
        assert list(f.vehicles) == ss.output_vehicles == list(range(13))
        assert_close(response(ss, f.omega)[:, :, 0], f.mag * np.exp(1j * np.deg2rad(f.phase)))


@pytest.mark.parametrize("name", ["paper_order3", "order2", "actuator_lag", "headway",
                                  "look_ahead", "per_vehicle"])
def test_step_response_is_simulate(name):
    """The leader's velocity step (simulate's leader-step scenario) as the input
    leader_velocity = 1 from the zero state: y(t) = C x(t), x(t) by the matrix exponential of
    [[A, B], [0, 0]] t; e_i to 1e-6 m against simulate at rtol = atol = 1e-10."""
    model = MEMBERS[name]
    ss = platoon.state_space(**model, inputs="leader_velocity", outputs="error")
    A, B, C, D = ss.to_dense()
    r = platoon.simulate(**model, t_end=20, dt=2, rtol=1e-10, atol=1e-10, vehicles="all",
                         integrator="dopri5")
    size = A.shape[0]
    augmented = np.zeros((size + 1, size + 1))
    augmented[:size, :size], augmented[:size, size] = A, B[:, 0]
    for k, t in enumerate(r.t):
        x = scipy.linalg.expm(augmented * t)[:size, size]
        e = C @ x + D[:, 0]
        np.testing.assert_allclose(e, r.e[k, 1:], atol=1e-6, err_msg=f"t = {t}")


@pytest.mark.parametrize("name", ["paper_order3", "actuator_lag", "ploeg_cacc",
                                  "cacc_per_vehicle_tau"])
def test_acceleration_input_is_simulate_with_a_profile(name):
    """The leader's velocity profile 0:0, 5:1, 12:1 (simulate's piecewise-linear leader) is the
    input leader_acceleration = 0.2 m/s^2 on [0, 5), then 0; Ploeg's feedforward reads it
    directly. x(t) by the matrix exponential, segment by segment; e_i to 1e-6 m."""
    model = MEMBERS[name]
    ss = platoon.state_space(**model, inputs="leader_acceleration", outputs="error")
    A, B, C, D = ss.to_dense()
    r = platoon.simulate(**model, scenario="profile", profile="0:0,5:1,12:1", t_end=12, dt=1,
                         rtol=1e-10, atol=1e-10, vehicles="all", integrator="dopri5")
    size = A.shape[0]
    augmented = np.zeros((size + 1, size + 1))
    augmented[:size, :size], augmented[:size, size] = A, 0.2 * B[:, 0]
    at_five = scipy.linalg.expm(augmented * 5.0)[:size, size]
    for k, t in enumerate(r.t):
        if t <= 5.0:
            x = scipy.linalg.expm(augmented * t)[:size, size]
        else:
            x = scipy.linalg.expm(A * (t - 5.0)) @ at_five
        np.testing.assert_allclose(C @ x, r.e[k, 1:], atol=1e-6, err_msg=f"t = {t}")


def test_matrices_are_sparse_and_named():
    ss = platoon.state_space(n=1000, preset="ploeg-cacc", look_ahead=3)
    A, B, C, D = ss
    assert all(scipy.sparse.issparse(m) for m in ss)
    assert A.shape == (4000, 4000) and A.nnz < 30 * 1000
    assert B.shape == (4000, 1) and C.shape == (1000, 4000) and D.shape == (1000, 1)
    assert ss.states[:2] == ["z_1", "z_2"] and ss.states[3000] == "U_1"
    assert ss.inputs == ["leader"] and ss.outputs[0] == "e_1" and ss.output_vehicles[-1] == 1000
    two = platoon.state_space(n=5, inputs=["leader_acceleration", "disturbance:2"],
                              outputs=["position", "velocity"], vehicles=[1, 5])
    assert two.B.shape == (3 * 5 + 2, 2) and two.outputs == ["z_1", "z_5", "v_1", "v_5"]
    assert two.states[-2:] == ["z_0", "v_0"]
    assert "states" in repr(two)


@pytest.mark.parametrize("options, match", [
    (dict(preset="ploeg-cacc", comm_delay=0.1), "delays = 0.1 is invalid: a delayed platoon"),
    (dict(topology="circular"), "the ring has no driven leader"),
    (dict(topology="circular", inputs="disturbance:0", headway=0.5), "paper's member"),
    (dict(inputs="leader,leader_velocity"), "one leader input"),
    (dict(inputs="disturbance:9"), "1..N = 1..5"),
    (dict(inputs="wind"), "inputs = \"wind\" is invalid"),
    (dict(outputs="gap"), "outputs = \"gap\" is invalid"),
    (dict(vehicles=[0]), "vehicles = 0 is invalid"),
    (dict(preset="acc", inputs="disturbance:2"), "paper's vehicle"),
    (dict(format="csv", out="x"), "format = \"csv\" is invalid"),
    (dict(format="mtx"), "format = 'mtx' is invalid: it applies only with out"),
])
def test_bad_input_is_a_value_error(options, match):
    with pytest.raises(ValueError, match=match):
        platoon.state_space(n=5, **options)


def test_files_of_the_cli_are_the_matrices(cli, tmp_path):
    ss = platoon.state_space(n=6, rho_x=0.3, inputs="leader,disturbance:3")
    done = cli("export", "--n", 6, "--rho-x", 0.3, "--inputs", "leader,disturbance:3",
               "--format", "npz", "--out", tmp_path / "sys.npz")
    assert done.returncode == 0, done.stderr
    d = np.load(tmp_path / "sys.npz")
    for name, m in zip("ABCD", ss):
        got = scipy.sparse.coo_matrix((d[f"{name}_data"], (d[f"{name}_row"], d[f"{name}_col"])),
                                      shape=tuple(d[f"{name}_shape"]))
        assert (got != m).nnz == 0, name
    assert list(d["states"]) == ss.states and list(d["outputs"]) == ss.outputs
    assert list(d["output_vehicles"]) == ss.output_vehicles
    done = cli("export", "--n", 6, "--rho-x", 0.3, "--inputs", "leader,disturbance:3",
               "--format", "mtx", "--out", tmp_path / "sys")
    assert done.returncode == 0, done.stderr
    for name, m in zip("ABCD", ss):
        assert (scipy.io.mmread(tmp_path / f"sys_{name}.mtx") != m).nnz == 0, name
    # Python writes the same files with out.
    platoon.state_space(n=6, rho_x=0.3, inputs="leader,disturbance:3",
                        out=tmp_path / "py.npz")
    assert (tmp_path / "py.npz").read_bytes() == (tmp_path / "sys.npz").read_bytes()


def test_cli_bad_input_exits_2(cli, tmp_path):
    done = cli("export", "--n", 5, "--sensing-delay", 0.1, "--out", tmp_path / "x.npz")
    assert done.returncode == 2 and "no finite state space" in done.stderr
    assert not (tmp_path / "x.npz").exists()
    done = cli("export", "--n", 5)
    assert done.returncode == 2 and "out" in done.stderr
    done = cli("export", "--n", 5, "--format", "mat", "--out", tmp_path / "x")
    assert done.returncode == 2 and "format" in done.stderr
