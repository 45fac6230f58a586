"""platoon.frequency: the Bode arrays against the CLI's CSV (bit for bit), their shapes and
ownership, the norms against the arrays, and the growth with N."""

import numpy as np
import pytest

import platoon


def read_csv(path):
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    rows = [[float(cell) for cell in line.split(",")] for line in lines[1:]]
    return header, np.array(rows)


@pytest.mark.parametrize("options", [
    dict(n=40, vehicles=[1, 20, 40]),
    dict(n=30, output="gap", vehicles="all", omega="0.01:10:300"),
    dict(n=20, input="disturbance:5", output="error", vehicles=[3, 20], rho_x=0.4, rho_v=0.4),
    dict(n=25, leader_coupling=0.4, output="error", vehicles=[1, 25]),
    dict(topology="circular", n=24, input="disturbance:0", output="gap", vehicles=[0, 12]),
    dict(n=15, order=2, gv=3, vehicles=[15]),
])
def test_arrays_equal_the_cli_csv_bit_for_bit(cli, tmp_path, options):
    """The CLI prints shortest round-trip numbers, so float() of each cell is the double."""
    out = tmp_path / "bode.csv"
    args = []
    for key, value in options.items():
        if isinstance(value, list):
            value = ",".join(map(str, value))
        args += ["--" + key.replace("_", "-"), str(value)]
    done = cli("frequency", *args, "--out", out)
    assert done.returncode == 0, done.stderr
    header, table = read_csv(out)
    r = platoon.frequency(**options)
    vehicles = list(r["vehicles"])
    assert header == ["omega"] + [f"{q}_{v}" for v in vehicles for q in ("mag", "phase")]
    rows = len(r["omega"])
    # A given grid is the Bode table's; the norm's search (points) cuts it to 250 per decade.
    given = options.get("omega")
    assert r["omega"].shape == (rows,)
    assert rows == (int(given.split(":")[2]) if given else r["points"])
    assert r["points"] >= rows
    assert r["mag"].shape == (rows, len(vehicles)) == r["phase"].shape
    assert np.array_equal(r["omega"], table[:, 0])
    assert np.array_equal(r["mag"], table[:, 1::2])
    assert np.array_equal(r["phase"], table[:, 2::2])


def test_arrays_own_their_memory_without_copies():
    r = platoon.frequency(n=20, vehicles="all")
    for name in ("omega", "mag", "phase"):
        a = r[name]
        assert a.flags["C_CONTIGUOUS"] and a.flags["WRITEABLE"]
        # The array's buffer belongs to the C++ vector it was made from (a capsule base).
        assert a.base is not None and not isinstance(a.base, np.ndarray), name
    assert r["vehicles"].tolist() == list(range(1, 21))


def test_norm_bounds_the_sampled_magnitude():
    r = platoon.frequency(n=50, vehicles=[10, 50])
    for k, entry in enumerate(r["per_vehicle"]):
        assert r["mag"][:, k].max() <= entry["hinf_norm"] * (1 + 1e-12)
        assert r["mag"][:, k].max() >= 0.9 * entry["hinf_norm"]
    assert r["hinf_norm"] == r["per_vehicle"][-1]["hinf_norm"]


def test_growth_classes_of_the_three_architectures():
    sym = platoon.frequency(rho_x=0.5, rho_v=0.5, n_list=[50, 100, 200, 400])
    assert sym["growth"]["class"] == "polynomial"
    assert abs(sym["growth"]["exponent"] - 1) < 0.1
    asym = platoon.frequency(rho_x=0.4, rho_v=0.4, n_list="25,50,100,200")
    assert asym["growth"]["class"] == "exponential"
    diff = platoon.frequency(n_list=[25, 100, 400, 1600])
    assert diff["growth"]["class"] == "bounded"
    assert "omega" not in diff


def test_unstable_platoon_has_no_norm_but_its_bode_data():
    r = platoon.frequency(n=30, friction=0.6)
    assert r["stable"] is False and r["hinf_norm"] is None
    assert "right half plane" in r["reason"]
    assert np.all(np.isfinite(r["mag"]))


def test_bad_input_writes_no_file(tmp_path):
    out = tmp_path / "bode.csv"
    with pytest.raises(ValueError, match="vehicles"):
        platoon.frequency(n=10, vehicles=[11], out=out)
    assert not out.exists()


def test_plot_is_drawn(tmp_path):
    plot = tmp_path / "bode.svg"
    r = platoon.frequency(n=10, vehicles=[1, 10], plot=plot)
    assert r["plot"] == str(plot)
    assert "</svg>" in plot.read_text()


def test_python_runs_while_frequency_computes():
    """The GIL is released during the computation (independent of load)."""
    import threading
    import time
    done = threading.Event()
    worker = threading.Thread(
        target=lambda: (platoon.frequency(n_list="20000:100000:5"), done.set()))
    ticks = 0
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert ticks > 20


@pytest.mark.parametrize("name", ["f';touch $PLATOON_PWNED;'.png",
                                  "b\nsystem(\"touch $PLATOON_PWNED\")\n.svg"])
def test_plot_names_inject_no_command(tmp_path, monkeypatch, name):
    monkeypatch.setenv("PLATOON_PWNED", str(tmp_path / "pwned"))
    plot = tmp_path / name
    platoon.frequency(n=10, plot=plot)
    assert plot.stat().st_size > 1000
    assert not (tmp_path / "pwned").exists()


def test_ranges_tuples_and_arrays_are_lists():
    """Every sequence option takes a list, a tuple, a range or a numpy array alike."""
    ref = platoon.frequency(n_list=[25, 50, 75, 100])
    for given in (range(25, 101, 25), (25, 50, 75, 100), np.arange(25, 101, 25)):
        r = platoon.frequency(n_list=given)
        assert r["growth"] == ref["growth"], type(given)
    base = platoon.simulate(n=5, t_end=3, vehicles=[1, 2, 3])
    for given in (range(1, 4), (1, 2, 3), np.array([1, 2, 3])):
        r = platoon.simulate(n=5, t_end=3, vehicles=given)
        assert (r["e"] == base["e"]).all() and list(r["vehicles"]) == [1, 2, 3]
    with pytest.raises(ValueError, match=r"vehicles = \[\] is invalid"):
        platoon.simulate(n=5, vehicles=range(0))
    with pytest.raises(ValueError, match="must be one integer, not a list"):
        platoon.simulate(n=range(3))
