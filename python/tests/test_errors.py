"""Bad input raises ValueError with the command line's message (field, value, rule); an unknown
keyword raises TypeError naming it."""

import numpy as np
import pytest

import platoon


@pytest.mark.parametrize("command, options, message", [
    ("simulate", dict(n=0), "n = 0 is invalid: must be >= 1"),
    ("simulate", dict(gx=float("nan")), "gx = nan is invalid: must be a finite number"),
    ("simulate", dict(rho_x=1.2), "rho_x = 1.2 is invalid: must be in [0, 1]"),
    ("simulate", dict(t_end=0), "t_end = 0 is invalid: must be > 0"),
    ("simulate", dict(dt=-1), "dt = -1 is invalid: must be > 0"),
    ("simulate", dict(vehicles=[7, 300]), "vehicles = 300 is invalid"),
    ("simulate", dict(scenario="initial", vehicle=251), "vehicle = 251 is invalid"),
    ("simulate", dict(integrator="rk4"), 'integrator = "rk4" is invalid: must be "auto"'),
    ("simulate", dict(n="abc"), 'n = "abc" is invalid: must be an integer'),
    ("simulate", dict(n=3, gx=np.array([6.0, 6.2])),
     "gx = [2 values] is invalid: must hold one value per follower, n = 3"),
    ("simulate", dict(n=3, rho_v=[0.4, 1.5, 0.4]), "rho_v[vehicle 2] = 1.5 is invalid"),
    ("simulate", dict(quantities="e,q"), 'quantities = "q" is invalid'),
    ("simulate", dict(scenario_file="/nonexistent/s.toml"), "cannot be read"),
    ("stability", dict(rho_x=1.5), "rho_x = 1.5 is invalid"),
    ("stability", dict(flock_n=[50, 20]), "flock_n = [50, 20] is invalid"),
    ("stability", dict(path_cap=0), "path_cap = 0 is invalid"),
    ("stability", dict(flock=1), 'flock = "1" is invalid: must be true or false'),
    ("waves", dict(n=0), "n = 0 is invalid"),
    ("waves", dict(gx=float("inf")), "gx = inf is invalid"),
    ("waves", dict(out="/nonexistent/dir/w.csv"), "out"),
    ("frequency", dict(input="follower"), 'input = "follower" is invalid'),
    ("frequency", dict(input="disturbance:0"), 'input = "disturbance:0" is invalid'),
    ("frequency", dict(output="velocity"), 'output = "velocity" is invalid'),
    ("frequency", dict(omega="1:0.5:10"), 'omega = "1:0.5:10" is invalid: LO must be < HI'),
    ("frequency", dict(omega="0:1:10"), 'omega = "0:1:10" is invalid'),
    ("frequency", dict(omega="0.1:1:1"), "COUNT must be a whole number"),
    ("frequency", dict(vehicles=[1, 300]), 'vehicles = "1,300" is invalid'),
    ("frequency", dict(plot="bode.pdf"), 'plot = "bode.pdf" is invalid: must end in .png or .svg'),
    ("frequency", dict(stability="eigen"), 'stability = "eigen" is invalid'),
    ("frequency", dict(n_list="10,0"), "n_list = 0 is invalid"),
    ("frequency", dict(gx=float("nan")), "gx = nan is invalid"),
    ("transient", dict(n_list="10,0"), "n_list = 0 is invalid"),
    ("transient", dict(amplitudes=0), "amplitudes = 0 is invalid"),
    ("transient", dict(n_list=[]), "n_list = [] is invalid: must list at least one value"),
    ("stability", dict(n=np.array(5.5)), 'n = "5.5" is invalid: must be an integer'),
    ("simulate", dict(gx="0x10"), 'gx = "0x10" is invalid: must be a decimal number'),
    ("transient", dict(topology="circular"), 'topology = "circular" is invalid'),
    ("optimize", dict(objective="foo"), 'objective = "foo" is invalid'),
    ("optimize", dict(friction=-1), "friction = -1 is invalid"),
    ("sweep", dict(param="mass", values="1,2"), 'param = "mass" is invalid'),
    ("sweep", dict(param="friction", values="1:2:x"), "values (friction)"),
    ("sweep", dict(param="friction", values="1,2", metrics="e_max"), "metrics"),
    ("sweep", dict(param="friction"), "param = 1 times is invalid"),
    # Issue 28: a list where one integer or number is meant was read as its single item.
    ("simulate", dict(n=[5]), "n = [5] is invalid: must be one integer, not a list"),
    ("stability", dict(n=np.array([5])), "n = array([5]) is invalid: must be one integer"),
    ("simulate", dict(seed=(1,)), "seed = (1,) is invalid: must be one integer, not a list"),
    ("simulate", dict(t_end=[10.0]), "t_end = [10.0] is invalid: must be one number, not a list"),
    # Issue 28: integer arrays went through a double: uint64 2^63 came out negative, 2^53 + 1 as
    # 2^53.
    ("sweep", dict(param="seed", values=np.array([2**63], dtype=np.uint64), spread="gx=0.1",
                   metrics="stable"),
     'values (seed) = "9223372036854775808" is invalid: seed must be an integer in [0, 2^53]'),
    ("sweep", dict(param="seed", values=np.array([1, 2**53 + 1], dtype=np.int64),
                   spread="gx=0.1", metrics="stable"),
     'values (seed) = "9007199254740993" is invalid'),
])
def test_bad_input_raises_value_error_with_the_cli_message(command, options, message):
    with pytest.raises(ValueError) as error:
        getattr(platoon, command)(**options)
    assert message in str(error.value)


def test_messages_are_the_cli_messages(cli):
    for args, options in [(["--n", "0"], dict(n=0)), (["--rho-v", "2"], dict(rho_v=2.0)),
                          (["--vehicles", "1,99"], dict(n=10, vehicles=[1, 99]))]:
        if "vehicles" in options:
            args = ["--n", "10"] + args
        done = cli("simulate", *args)
        assert done.returncode == 2
        with pytest.raises(ValueError) as error:
            platoon.simulate(**options)
        assert done.stderr.strip() == f"platoon: error: {error.value}"


@pytest.mark.parametrize("command", ["simulate", "stability", "waves", "frequency", "transient",
                                     "optimize", "sweep", "reproduce"])
def test_unknown_keyword_raises_type_error_naming_it(command):
    with pytest.raises(TypeError, match="fricton"):
        getattr(platoon, command)(fricton=2)
    with pytest.raises(TypeError, match="json"):
        getattr(platoon, command)(json=True)


def test_positional_arguments_are_refused():
    with pytest.raises(TypeError):
        platoon.simulate(20)


def test_none_means_the_default():
    a = platoon.stability(n=20, rho_v=None)
    b = platoon.stability(n=20)
    assert a == b


def test_a_64_bit_seed_is_taken_as_given():
    # Issue 28: SplitMix64 takes every 64-bit seed; 2^63 and above are not negative numbers.
    for seed in (np.uint64(2**63), 2**64 - 1):
        run = platoon.simulate(n=3, t_end=1, spread="gx=0.1", seed=seed)
        assert run["parameters"]["seed"] == int(seed)


def test_friction_at_order_2_is_refused_with_the_rule():
    rule = "order 2 is the double integrator, which has no friction term"
    with pytest.raises(ValueError, match=f"friction = 3 is invalid: {rule}"):
        platoon.simulate(order=2, friction=3, n=5, t_end=10)
    with pytest.raises(ValueError, match=f"friction = 1,2,3 is invalid: {rule}"):
        platoon.simulate(order=2, friction=[1, 2, 3], n=3, t_end=10)
    with pytest.raises(ValueError, match="spread = friction=0.1 is invalid"):
        platoon.simulate(order=2, spread="friction=0.1", n=3, t_end=10)
    with pytest.raises(ValueError, match=f"friction = 3 is invalid: {rule}"):
        platoon.sweep(order=2, friction=3, param="n", values=[5, 6], metrics="total_abs_error")
    with pytest.raises(ValueError, match='param = "friction" is invalid'):
        platoon.sweep(order=2, param="friction", values=[1, 2], metrics="total_abs_error")
    with pytest.raises(ValueError, match=f"friction = 3 is invalid: {rule}"):
        platoon.stability(order=2, friction=3, n=5)
    # Not given, or 0: nothing is ignored.
    assert platoon.simulate(order=2, n=5, t_end=10)["status"] == "completed"
    assert platoon.simulate(order=2, friction=0, n=5, t_end=10)["status"] == "completed"


def test_friction_at_order_2_from_files_is_refused(tmp_path, cli):
    vehicles = tmp_path / "v.csv"
    vehicles.write_text("vehicle,friction,gx\n1,,1.1\n2,2.5,1.2\n")
    with pytest.raises(ValueError, match='vehicle_params = ".*v.csv" is invalid: vehicle 2 has '
                       "friction 2.5, and order 2 is the double integrator"):
        platoon.simulate(order=2, n=2, t_end=10, vehicle_params=vehicles)
    scenario = tmp_path / "s.toml"
    scenario.write_text("order = 2\nfriction = 3\nn = 4\nt_end = 10\n")
    done = cli("simulate", scenario)
    assert done.returncode == 2
    assert "friction = 3 is invalid: order 2 is the double integrator" in done.stderr
    done = cli("simulate", "--order", "2", "--friction", "3", "--n", "4", "--t-end", "10")
    assert done.returncode == 2
    assert "friction = 3 is invalid: order 2 is the double integrator" in done.stderr
