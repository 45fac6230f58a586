"""Result objects (platoon.results): attribute and mapping access, repr, one vehicle indexing,
to_pandas() and to_xarray() shapes, coordinates and units."""

import json
import pickle

import numpy as np
import pytest

import platoon

pd = pytest.importorskip("pandas")
xr = pytest.importorskip("xarray")


def test_a_result_is_the_dict_with_attributes():
    r = platoon.simulate(n=8, t_end=10, vehicles=[0, 3, 8], quantities="e,v")
    assert isinstance(r, dict) and isinstance(r, platoon.Result)
    assert r.status == r["status"] == "completed"
    assert r.t is r["t"] and r.e is r["e"]
    assert r.parameters.n == r["parameters"]["n"] == 8  # nested dicts too
    assert set(dict(r)) == set(r.keys()) and "e" in r and "x" not in r
    assert json.loads(json.dumps({k: v for k, v in r.items() if not hasattr(v, "shape")}))
    with pytest.raises(AttributeError, match="no key 'x'"):
        r.x
    assert "e" in dir(r)
    text = repr(r)
    assert "command='simulate'" in text and "status='completed'" in text
    assert "e[11, 3]" in text and "t[11]" in text
    assert pickle.loads(pickle.dumps(r))["status"] == "completed"


def test_frequency_attributes_and_repr():
    r = platoon.frequency(n=10, vehicles="all")
    assert r.hinf_norm == r["hinf_norm"] and r.stable is True
    assert "hinf_norm=" in repr(r) and "mag[" in repr(r)


def test_vehicle_selects_by_index_not_by_column():
    """simulate's columns are the chosen vehicles (0..N), frequency's the followers: vehicle(k)
    finds vehicle k through the vehicles array in both."""
    s = platoon.simulate(n=6, t_end=5, vehicles="all")
    assert list(s.vehicles) == list(range(7))
    np.testing.assert_array_equal(s.vehicle(3)["e"], s.e[:, 3])
    f = platoon.frequency(n=6, vehicles="all")
    assert list(f.vehicles) == list(range(1, 7))
    np.testing.assert_array_equal(f.vehicle(3)["mag"], f.mag[:, 2])
    with pytest.raises(ValueError, match="vehicle = 0 is invalid"):
        f.vehicle(0)
    with pytest.raises(ValueError, match="no per-vehicle arrays"):
        platoon.stability(n=10).column(1)


def test_simulate_to_pandas_is_tidy():
    r = platoon.simulate(n=5, t_end=4, vehicles=[2, 5], quantities="e,x,v")
    df = r.to_pandas()
    assert list(df.columns) == ["time", "vehicle", "e", "x", "v"]
    assert len(df) == 5 * 2
    row = df[(df.time == 3.0) & (df.vehicle == 5)].iloc[0]
    k = r.column(5)
    assert row.e == r.e[3, k] and row.x == r.x[3, k] and row.v == r.v[3, k]


def test_every_quantity_is_a_column():
    r = platoon.simulate(n=4, t_end=3, quantities="e,g,a")
    df = r.to_pandas()
    assert list(df.columns) == ["time", "vehicle", "e", "g", "a"]
    ds = r.to_xarray()
    assert ds.g.attrs["units"] == "m" and ds.a.attrs["units"] == "m/s^2"
    assert set(r.vehicle(2)) == {"e", "g", "a"}


def test_simulate_to_xarray_has_coordinates_and_units():
    r = platoon.simulate(n=5, t_end=4, vehicles=[2, 5], quantities="e,v")
    ds = r.to_xarray()
    assert ds.e.dims == ("time", "vehicle") and ds.e.shape == (5, 2)
    assert list(ds.vehicle.values) == [2, 5]
    np.testing.assert_array_equal(ds.time.values, r.t)
    assert ds.e.attrs["units"] == "m" and ds.v.attrs["units"] == "m/s"
    assert ds.time.attrs["units"] == "s"
    assert ds.attrs["status"] == "completed" and ds.attrs["parameters.n"] == 5
    assert float(ds.e.sel(vehicle=5, time=3.0)) == r.e[3, 1]


def test_frequency_to_pandas_and_xarray():
    r = platoon.frequency(n=8, vehicles=[2, 8], omega="0.01:10:50")
    df = r.to_pandas()
    assert list(df.columns) == ["omega", "vehicle", "mag", "phase"] and len(df) == 100
    ds = r.to_xarray()
    assert ds.mag.dims == ("omega", "vehicle") and list(ds.vehicle.values) == [2, 8]
    assert ds.omega.attrs["units"] == "rad/s" and ds.phase.attrs["units"] == "deg"
    np.testing.assert_array_equal(ds.mag.sel(vehicle=8).values, r.mag[:, 1])


def test_n_list_results_are_one_row_per_n():
    g = platoon.frequency(n_list=[10, 20, 40], rho_x=0.5, rho_v=0.5)
    df = g.to_pandas()
    assert list(df.n) == [10, 20, 40] and "hinf_norm" in df
    assert g.to_xarray().hinf_norm.dims == ("n",)
    # The same values as arrays, as a sweep gives them.
    assert g.n.dtype.kind == "i" and list(g.n) == [10, 20, 40]
    np.testing.assert_array_equal(g.hinf_norm, [p["hinf_norm"] for p in g.points])
    t = platoon.transient(n_list=[10, 20])
    assert isinstance(t, list) and isinstance(t, platoon.ResultList) and t[0].n == 10
    tdf = t.to_pandas()
    assert list(tdf.n) == [10, 20] and "predicted.half_period" in tdf
    assert list(t.to_xarray().n.values) == [10, 20]
    assert list(t.n) == [10, 20]
    np.testing.assert_array_equal(t.predicted.half_period,
                                  [r["predicted"]["half_period"] for r in t])


def test_sweep_to_pandas_is_one_row_per_point():
    r = platoon.sweep(param=["rho_v", "n"], values=["0.38,0.4", [10, 20]],
                      metrics="total_abs_error,stable")
    df = r.to_pandas()
    assert len(df) == r.total == 4
    assert list(df.columns) == ["rho_v", "n", "total_abs_error", "stable"]
    ds = r.to_xarray()
    assert ds.total_abs_error.dims == ("point",) and ds.attrs["total"] == 4


def test_waves_and_scalar_results():
    w = platoon.waves(n=10)
    assert w.to_pandas().shape == (11 * 3, 5)
    assert w.to_xarray().damping.dims == ("mode", "root")
    s = platoon.stability(n=20)
    df = s.to_pandas()
    assert len(df) == 1 and df["stable"][0] == s.stable and "parameters.n" in df


def test_to_pandas_of_1200_vehicles_by_5000_samples():
    """The size of docs/performance.md's timing (N = 1200, 5000 samples): here the shape only."""
    r = platoon.simulate(n=1200, t_end=4999)
    assert r.e.shape == (5000, 1201)
    df = r.to_pandas()
    assert df.shape == (5000 * 1201, 3)
    assert df.vehicle.iloc[1201] == 0 and df.time.iloc[1201] == 1.0
    assert df.e.iloc[1201 + 7] == r.e[1, 7]
