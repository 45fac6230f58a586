"""Inputs from samples (docs/inputs.md): a leader from velocity or position samples, against
the piecewise-linear profile and an independent reference written here."""

import numpy as np
import pytest

import platoon

# The paper's optimized platoon (the defaults): a, gx, gv, rho_x, rho_v.
A, GX, GV, RHO_X, RHO_V = 2.0, 6.2, 10.0, 0.5, 0.4


def natural_spline(t, x):
    """The natural cubic spline's moments from a dense solve (M_0 = M_K = 0), and S, S', S''
    at any time, linear beyond the ends: the rule of docs/inputs.md, written independently."""
    t, x = np.asarray(t, float), np.asarray(x, float)
    k = len(t)
    a = np.zeros((k, k))
    b = np.zeros(k)
    a[0, 0] = a[-1, -1] = 1.0
    h = np.diff(t)
    for i in range(1, k - 1):
        a[i, i - 1], a[i, i], a[i, i + 1] = h[i - 1], 2 * (h[i - 1] + h[i]), h[i]
        b[i] = 6 * ((x[i + 1] - x[i]) / h[i] - (x[i] - x[i - 1]) / h[i - 1])
    m = np.linalg.solve(a, b)

    def at(s):
        i = min(max(np.searchsorted(t, s, side="right") - 1, 0), k - 2)
        hi, u = h[i], s - t[i]
        slope = (x[i + 1] - x[i]) / hi - hi * (2 * m[i] + m[i + 1]) / 6
        if s < t[0]:
            return x[0] + slope * (s - t[0]), slope, 0.0
        if s >= t[-1]:
            end = slope + m[i] * hi + (m[i + 1] - m[i]) * hi / 2
            return x[-1] + end * (s - t[-1]), end, 0.0
        j = (m[i + 1] - m[i]) / hi
        return (x[i] + slope * u + m[i] * u**2 / 2 + j * u**3 / 6,
                slope + m[i] * u + j * u**2 / 2, m[i] + j * u)

    return at


def rk4_reference(n, leader, breaks, t_out, h=1e-3):
    """Classic RK4 with step h, restarted at the breakpoints, of the order-3 path
    z_i''' = -a z_i'' - gx (Lx z)_i - gv (Lv z')_i, i = 1..N (row N: z_N - z_{N-1}), the leader
    z_0 = S(t) - S(0) from `leader`; the platoon starts in uniform motion at S'(0)."""
    x00, v00, _ = leader(0.0)

    def rhs(t, y):
        z, v, w = y[:n], y[n:2 * n], y[2 * n:]
        x0, v0, _ = leader(t)
        zl = np.concatenate(([x0 - x00], z[:-1]))
        vl = np.concatenate(([v0], v[:-1]))
        zr = np.concatenate((z[1:], [0.0]))
        vr = np.concatenate((v[1:], [0.0]))
        lx = z - (1 - RHO_X) * zl - RHO_X * zr
        lv = v - (1 - RHO_V) * vl - RHO_V * vr
        lx[-1] = z[-1] - zl[-1]
        lv[-1] = v[-1] - vl[-1]
        return np.concatenate((v, w, -A * w - GX * lx - GV * lv))

    y = np.concatenate((np.zeros(n), np.full(n, v00), np.zeros(n)))
    t = 0.0
    out = []
    stops = sorted(set([b for b in breaks if 0 < b < t_out[-1]] + list(t_out)))
    for stop in stops:
        steps = max(1, int(round((stop - t) / h)))
        dt = (stop - t) / steps
        for _ in range(steps):
            k1 = rhs(t, y)
            k2 = rhs(t + dt / 2, y + dt / 2 * k1)
            k3 = rhs(t + dt / 2, y + dt / 2 * k2)
            k4 = rhs(t + dt, y + dt * k3)
            y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += dt
        t = stop
        if stop in t_out:
            out.append(np.concatenate(([leader(t)[0] - x00], y[:n])))
    return np.array(out)


T_SAMPLES = np.array([0.0, 2.0, 5.0, 7.5, 12.0])
X_SAMPLES = np.array([5.0, 6.5, 9.0, 9.5, 15.0])  # S(0) = 5: the leader starts at x_0 = 0


def test_spline_leader_matches_an_independent_rk4_reference():
    n = 4
    r = platoon.simulate(n=n, leader=(T_SAMPLES, X_SAMPLES), t_end=15, dt=3, quantities="x",
                         integrator="dopri5", rtol=1e-11, atol=1e-11)
    assert r["status"] == "completed"
    ref = rk4_reference(n, natural_spline(T_SAMPLES, X_SAMPLES), T_SAMPLES, list(r["t"]))
    # dopri5 at 1e-11 against RK4 at h = 1e-3 (error ~ h^4): 1e-8 m.
    assert np.max(np.abs(r["x"] - ref)) < 1e-8


def test_spline_leader_matches_scipy_cubic_spline():
    scipy_interpolate = pytest.importorskip("scipy.interpolate")
    s = scipy_interpolate.CubicSpline(T_SAMPLES, X_SAMPLES, bc_type="natural")
    r = platoon.simulate(n=2, leader=(T_SAMPLES, X_SAMPLES), t_end=12, dt=0.25,
                         quantities="x,v", vehicles=[0])
    assert np.allclose(r["x"][:, 0], s(r["t"]) - s(0.0), rtol=0, atol=1e-12)
    assert np.allclose(r["v"][:, 0], s(r["t"], 1), rtol=0, atol=1e-12)


def test_leader_velocity_samples_are_the_profile_bit_for_bit():
    t = np.array([0.0, 10.0, 15.0, 40.0])
    v = np.array([1.0, 1.0, 0.25, 0.5])
    a = platoon.simulate(n=30, leader_velocity=(t, v), t_end=60, quantities="e,v")
    b = platoon.simulate(n=30, scenario="profile", profile=list(zip(t, v)), t_end=60,
                         quantities="e,v")
    assert a["parameters"]["scenario"] == "profile"
    assert np.array_equal(a["e"], b["e"]) and np.array_equal(a["v"], b["v"])
    c = platoon.simulate(n=30, leader_velocity=(list(t), tuple(v)), t_end=60, quantities="e,v")
    assert np.array_equal(a["e"], c["e"])


def test_cli_leader_file_is_the_profile_and_the_spline(cli, tmp_path):
    velocity = tmp_path / "v.csv"
    velocity.write_text("t,v\n0,1\n10,1\n15,0.25\n")
    by_file = cli("simulate", "--n", 20, "--t-end", 30, "--leader-file", velocity)
    by_profile = cli("simulate", "--n", 20, "--t-end", 30, "--scenario", "profile",
                     "--profile", "0:1,10:1,15:0.25")
    assert by_file.returncode == 0, by_file.stderr
    assert by_file.stdout == by_profile.stdout
    position = tmp_path / "x.csv"
    position.write_text("t,x\n" + "".join(f"{t!r},{x!r}\n" for t, x in zip(T_SAMPLES, X_SAMPLES)))
    out = tmp_path / "run.csv"
    done = cli("simulate", "--n", 5, "--t-end", 14, "--leader-file", position, "--out", out,
               "--quantities", "x")
    assert done.returncode == 0, done.stderr
    r = platoon.simulate(n=5, t_end=14, leader=(T_SAMPLES, X_SAMPLES), quantities="x")
    rows = np.array([[float(c) for c in line.split(",")]
                     for line in out.read_text().splitlines()[1:]])
    assert np.array_equal(rows[:, 1:], r["x"])


def test_cli_leader_file_errors_exit_2_and_the_file_is_kept(cli, tmp_path):
    bad = tmp_path / "bad.csv"
    for text, rule in [("t,v\n0,1\n2,1\n1,3\n", 'line 4, column "t": times must increase'),
                       ("t,x\n0,1\n2,nan\n", 'line 3, column "x": nan must be finite'),
                       ("t,x\n0,1\n", "must hold at least 2 samples"),
                       ("time,v\n0,1\n1,1\n", "the header must be t,v or t,x")]:
        bad.write_text(text)
        done = cli("simulate", "--n", 5, "--leader-file", bad)
        assert done.returncode == 2
        assert f'leader_file = "{bad}" is invalid: ' in done.stderr and rule in done.stderr
    done = cli("simulate", "--n", 5, "--leader-file", tmp_path / "missing.csv")
    assert done.returncode == 2 and "leader_file = " in done.stderr
    good = tmp_path / "good.csv"
    good.write_text("t,v\n0,1\n5,2\n")
    done = cli("simulate", "--n", 5, "--t-end", 5, "--leader-file", good, "--out", good)
    assert done.returncode == 2 and "leader_file" in done.stderr
    assert good.read_text() == "t,v\n0,1\n5,2\n"


@pytest.mark.parametrize("kwargs, message", [
    (dict(leader=([0.0, 2.0, 1.0], [0.0, 1.0, 2.0])), "leader_positions[2].t = 1 is invalid"),
    (dict(leader=([0.0, np.nan], [0.0, 1.0])), "leader_positions[1].t = nan is invalid"),
    (dict(leader=([0.0], [0.0])), "leader_positions = 1 samples is invalid"),
    (dict(leader=([0.0, 1.0], [0.0])), "leader = (t, y) is invalid: t and y must have the same"),
    (dict(leader=3.0), "leader = ... is invalid"),
    (dict(leader_velocity=([0.0, 2.0, 2.0], [1.0, 1.0, 2.0])), "profile[2].t = 2 is invalid"),
    (dict(leader_velocity=([0.0, 1.0], [1.0, np.inf])), "profile[1].v = inf is invalid"),
])
def test_bad_samples_are_value_errors_naming_the_field(kwargs, message):
    with pytest.raises(ValueError) as e:
        platoon.simulate(n=5, t_end=5, **kwargs)
    assert message in str(e.value)


def test_spline_leader_with_feedforward_is_smooth():
    """CACC reads the leader's acceleration, which the spline keeps continuous: no jump of the
    feedforward state at t = 0 or at a sample, so the motion is as smooth as the leader's."""
    r = platoon.simulate(n=10, preset="ploeg-cacc", leader=(T_SAMPLES, X_SAMPLES), t_end=20,
                         quantities="e,a", dt=0.05, integrator="dopri5")
    assert r["status"] == "completed"
    # The acceleration of every vehicle is continuous: consecutive samples 0.05 s apart differ
    # by at most jerk * dt; the leader's jerk is below 1 m/s^3 here.
    assert np.max(np.abs(np.diff(r["a"], axis=0))) < 0.2


# ---------------------------------------------------------------------------------------------
# Frequency vectors.

def test_omega_array_equals_the_lo_hi_count_grid_on_the_same_points():
    grid = platoon.frequency(n=40, omega="0.001:10:500", vehicles=[1, 40])
    points = np.logspace(-3, 1, 500)
    given = platoon.frequency(n=40, omega=points, vehicles=[1, 40])
    # The grid's points are exp(lo + (hi - lo) k / 499); logspace's 10^(...) differ in the last
    # bits, so the rows agree to rounding.
    assert np.allclose(given["omega"], grid["omega"], rtol=1e-13, atol=0)
    assert np.allclose(given["mag"], grid["mag"], rtol=1e-10, atol=0)
    assert np.allclose(given["phase"], grid["phase"], rtol=0, atol=1e-8)
    # Exactly the same doubles give exactly the same rows.
    same = platoon.frequency(n=40, omega=grid["omega"], vehicles=[1, 40])
    assert np.array_equal(same["omega"], grid["omega"])
    assert np.array_equal(same["mag"], grid["mag"]) and np.array_equal(same["phase"], grid["phase"])


def test_omega_lists_tuples_ranges_and_unsorted_arrays():
    a = platoon.frequency(n=10, omega=[0.5, 0.1, 0.2, 0.2])
    assert list(a["omega"]) == [0.1, 0.2, 0.5]  # sorted, repeats dropped
    b = platoon.frequency(n=10, omega=(0.1, 0.2, 0.5))
    c = platoon.frequency(n=10, omega=np.array([0.2, 0.5, 0.1]))
    assert np.array_equal(a["mag"], b["mag"]) and np.array_equal(a["mag"], c["mag"])
    r = platoon.frequency(n=10, omega=range(1, 4))
    assert list(r["omega"]) == [1.0, 2.0, 3.0]
    # The norm keeps the automatic search grid: the same as without omega.
    assert a["hinf_norm"] == platoon.frequency(n=10)["hinf_norm"]


def test_omega_list_on_the_model_family_route():
    grid = platoon.frequency(n=8, preset="ploeg-cacc", omega="0.01:10:50")
    given = platoon.frequency(n=8, preset="ploeg-cacc", omega=grid["omega"][::-1])
    assert np.array_equal(given["omega"], grid["omega"])
    assert np.array_equal(given["mag"], grid["mag"])


def test_cli_omega_list_and_file_equal_the_grid(cli, tmp_path):
    grid = tmp_path / "grid.csv"
    done = cli("frequency", "--n", 15, "--omega", "0.1:1:5", "--out", grid)
    assert done.returncode == 0, done.stderr
    rows = grid.read_text().splitlines()
    omegas = [line.split(",")[0] for line in rows[1:]]
    listed = tmp_path / "list.csv"
    done = cli("frequency", "--n", 15, "--omega", ",".join(reversed(omegas)), "--out", listed)
    assert done.returncode == 0, done.stderr
    assert listed.read_text() == grid.read_text()
    source = tmp_path / "w.csv"
    source.write_text("omega\n" + "\n".join(omegas) + "\n")
    from_file = tmp_path / "file.csv"
    done = cli("frequency", "--n", 15, "--omega-file", source, "--out", from_file)
    assert done.returncode == 0, done.stderr
    assert from_file.read_text() == grid.read_text()
    # The file is an input: never overwritten.
    done = cli("frequency", "--n", 15, "--omega-file", source, "--out", source)
    assert done.returncode == 2
    assert source.read_text() == "omega\n" + "\n".join(omegas) + "\n"


@pytest.mark.parametrize("args, message", [
    (["--omega", "0.1,-1"], "omega[1] = -1 is invalid: every frequency must be a finite number > 0"),
    (["--omega", "0.1,nan"], "omega[1] = nan is invalid"),
    (["--omega", "0.1,abc"], 'omega = "abc" is invalid: must be a number'),
    (["--omega", "0.1,0.2", "--n-list", "10,20"], "which n_list does not write"),
])
def test_cli_bad_omega_lists_exit_2(cli, args, message):
    done = cli("frequency", "--n", 10, *args)
    assert done.returncode == 2
    assert message in done.stderr


def test_bad_omega_files_exit_2_naming_the_line(cli, tmp_path):
    source = tmp_path / "w.csv"
    for text, rule in [("w\n1\n", 'line 1: the header must be omega'),
                       ("omega\n1\nx\n", 'line 3, column "omega": "x" must be a number'),
                       ("omega\n1\n0\n", "omega_file[1] = 0 is invalid"),
                       ("omega\n", "must hold a header omega and at least one value")]:
        source.write_text(text)
        done = cli("frequency", "--n", 10, "--omega-file", source)
        assert done.returncode == 2, text
        assert rule in done.stderr, (text, done.stderr)
    done = cli("frequency", "--n", 10, "--omega-file", tmp_path / "missing.csv")
    assert done.returncode == 2 and "omega_file = " in done.stderr


def test_python_bad_omega_is_a_value_error():
    with pytest.raises(ValueError, match=r"omega\[0\] = 0 is invalid"):
        platoon.frequency(n=10, omega=np.array([0.0, 1.0]))
    with pytest.raises(ValueError, match=r"omega\[1\] = inf is invalid"):
        platoon.frequency(n=10, omega=[1.0, np.inf])


# ---------------------------------------------------------------------------------------------
# Sampled disturbances.

@pytest.mark.parametrize("order", [2, 3])
def test_sampled_disturbance_is_the_step_and_the_pulse(order):
    base = dict(n=15, order=order, t_end=40, integrator="dopri5", quantities="e")
    step = platoon.simulate(disturbance="step:4:0.8:3", **base)
    held = platoon.simulate(disturbance=platoon.sampled_disturbance(4, [3, 100], [0.8, 0.8]),
                            **base)
    assert np.allclose(held["e"], step["e"], rtol=0, atol=1e-12)
    pulse = platoon.simulate(disturbance="pulse:4:0.8:3:4.5", **base)
    short = platoon.simulate(
        disturbance=platoon.sampled_disturbance(4, np.array([3.0, 7.5]), (0.8, 0.8)), **base)
    assert np.allclose(short["e"], pulse["e"], rtol=0, atol=1e-12)


def test_sampled_disturbance_matches_an_independent_rk4_reference():
    """A ramp force on vehicle 2 of the order-3 path at rest: x_2'' gains d(t), which the
    controller-state form z''' = -a z'' - gx Lx z - gv Lv z' + d' carries as a jump of z'' at
    the first sample and d' between samples (docs/inputs.md); here the reference integrates
    the plant form x'' = -a x' + c + d, c' = eps with RK4, independently."""
    n, t_s, d_s = 4, [1.0, 3.0, 6.0], [0.5, -1.0, 0.25]
    r = platoon.simulate(n=n, leader_velocity=0.0, t_end=10, dt=1, quantities="x",
                         disturbance=platoon.sampled_disturbance(2, t_s, d_s),
                         rtol=1e-11, atol=1e-11)

    def force(t, segment):
        # On or off by the step's interval, which never holds a kink: the left limit at its end.
        if segment < t_s[0] or segment >= t_s[-1]:
            return 0.0
        return float(np.interp(t, t_s, d_s))

    def rhs(t, y, segment):
        x, v, c = y[:n + 1], y[n + 1:2 * n + 2], y[2 * n + 2:]
        lx = np.zeros(n + 1)
        lv = np.zeros(n + 1)
        for i in range(1, n):
            lx[i] = x[i] - (1 - RHO_X) * x[i - 1] - RHO_X * x[i + 1]
            lv[i] = v[i] - (1 - RHO_V) * v[i - 1] - RHO_V * v[i + 1]
        lx[n] = x[n] - x[n - 1]
        lv[n] = v[n] - v[n - 1]
        acc = -A * v + c
        acc[2] += force(t, segment)
        acc[0] = 0.0
        eps = -GX * lx - GV * lv
        eps[0] = 0.0
        return np.concatenate((v, acc, eps))

    y = np.zeros(3 * (n + 1))
    t, h, out = 0.0, 1e-3, [y[:n + 1].copy()]
    for stop in range(1, 11):
        # The force's kinks (1, 3, 6) are on the output grid: RK4 never steps over one.
        segment = stop - 1.0
        for _ in range(1000):
            k1 = rhs(t, y, segment)
            k2 = rhs(t + h / 2, y + h / 2 * k1, segment)
            k3 = rhs(t + h / 2, y + h / 2 * k2, segment)
            k4 = rhs(t + h, y + h * k3, segment)
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
        t = float(stop)
        out.append(y[:n + 1].copy())
    assert np.max(np.abs(r["x"] - np.array(out))) < 1e-8


def test_cli_disturbance_file_equals_the_inline_samples(cli, tmp_path):
    source = tmp_path / "d.csv"
    source.write_text("t,d\n1,0.5\n3,-1\n6,0.25\n")
    by_file = cli("simulate", "--n", 10, "--t-end", 20, "--disturbance-file", f"2:{source}")
    inline = cli("simulate", "--n", 10, "--t-end", 20, "--disturbance", "samples:2:1/0.5,3/-1,6/0.25")
    assert by_file.returncode == 0, by_file.stderr
    assert by_file.stdout == inline.stdout
    done = cli("simulate", "--n", 10, "--t-end", 5, "--disturbance-file", f"2:{source}",
               "--out", source)
    assert done.returncode == 2
    assert source.read_text() == "t,d\n1,0.5\n3,-1\n6,0.25\n"
    for text, rule in [("t,v\n0,1\n1,1\n", "the header must be t,d"),
                       ("t,d\n0,1\n0,2\n", 'line 3, column "t": times must increase strictly')]:
        source.write_text(text)
        done = cli("simulate", "--n", 10, "--disturbance-file", f"2:{source}")
        assert done.returncode == 2 and rule in done.stderr, done.stderr
    done = cli("simulate", "--n", 10, "--disturbance-file", str(source))
    assert done.returncode == 2 and "disturbance_file = " in done.stderr


@pytest.mark.parametrize("text, message", [
    ("samples:3:0/1", "must hold at least 2 samples"),
    ("samples:3:0/1,2/1,1/0", "sample 2: times must increase strictly"),
    ("samples:3:0/nan,1/1", "sample 0: the force nan must be a finite number"),
])
def test_bad_sampled_disturbance_is_a_value_error(text, message):
    with pytest.raises(ValueError, match="disturbance = ") as e:
        platoon.simulate(n=5, t_end=5, disturbance=text)
    assert message in str(e.value)
    with pytest.raises(ValueError, match="same length"):
        platoon.sampled_disturbance(2, [0, 1], [1])


# ---------------------------------------------------------------------------------------------
# Every sequence option takes a list, a tuple, a range (of integers) or a numpy array alike.

def _forms(values, integers=False):
    forms = [list(values), tuple(values), np.array(values)]
    if integers:
        forms.append(range(values[0], values[-1] + 1, values[1] - values[0]))
    return forms


def _untimed(value):
    """The result without its timings (wall_seconds and the like) and with arrays as lists."""
    if isinstance(value, dict):
        return {k: _untimed(v) for k, v in value.items() if "seconds" not in k}
    if isinstance(value, (list, tuple)):
        return [_untimed(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def _same(a, b):
    assert _untimed(a) == _untimed(b)


@pytest.mark.parametrize("command, option, values, integers, extra", [
    ("simulate", "vehicles", [1, 3, 5], True, dict(n=5, t_end=3)),
    ("simulate", "quantities", ["e", "v"], False, dict(n=5, t_end=3)),
    ("simulate", "gx", [6.0, 6.2, 6.4], False, dict(n=3, t_end=5)),
    ("simulate", "rho_v", [0.4, 0.45, 0.5], False, dict(n=3, t_end=5)),
    ("simulate", "look_ahead_weights", [1.0, 0.5], False,
     dict(n=6, t_end=5, look_ahead=2, preset="acc")),
    ("simulate", "disturbance", ["step:2:0.5:1", "pulse:4:-0.5:2:1"], False, dict(n=5, t_end=6)),
    ("simulate", "set_vehicle", ["2:gx=6.0", "3:gv=9.5"], False, dict(n=4, t_end=5)),
    ("frequency", "n_list", [10, 20, 30], True, dict()),
    ("frequency", "omega", [0.1, 0.2, 0.5], False, dict(n=10)),
    ("frequency", "vehicles", [2, 4, 6], True, dict(n=6, omega="0.1:1:4")),
    ("transient", "n_list", [10, 20], True, dict()),
    ("sweep", "values", [1.6, 2.0, 2.4], False, dict(param="friction", n=10, metrics="stable")),
    ("sweep", "metrics", ["stable", "margin"], False, dict(param="friction", values="1.6:2.4:3",
                                                          n=10)),
])
def test_every_sequence_option_takes_each_form(command, option, values, integers, extra):
    run = getattr(platoon, command)
    reference = run(**{option: values}, **extra)
    for given in _forms(values, integers)[1:]:
        _same(run(**{option: given}, **extra), reference)


def test_profile_takes_pairs_in_any_form():
    points = [(0.0, 1.0), (10.0, 0.5), (20.0, 0.0)]
    base = dict(n=8, scenario="profile", t_end=30)
    reference = platoon.simulate(profile=points, **base)
    for given in (tuple(points), [list(p) for p in points], np.array(points)):
        _same(platoon.simulate(profile=given, **base), reference)


def test_rational_is_refused_before_any_output(cli, tmp_path):
    for args in (["--scenario", "positions", "--leader-positions", "0:0,1:1"],
                 ["--disturbance", "samples:3:0/1,1/1"]):
        done = cli("simulate", "--n", 5, "--integrator", "rational", *args)
        assert done.returncode == 2 and done.stdout == ""
        assert 'integrator = "rational" is invalid' in done.stderr
