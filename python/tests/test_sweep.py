"""platoon.sweep: the same CSV as the CLI, in memory without `out`, resumable with it."""

import numpy as np

import platoon

OPTIONS = dict(param=["rho_v", "n"], values=["0.36:0.44:3", [10, 20]],
               metrics="total_abs_error,half_period,stable,status,predicted_total_abs_error")


def test_out_is_byte_identical_to_the_cli(cli, tmp_path):
    mine, theirs = tmp_path / "mine.csv", tmp_path / "theirs.csv"
    r = platoon.sweep(out=mine, threads=2, **OPTIONS)
    assert r["out"] == str(mine) and r["computed"] == 6 and r["interrupted"] is False
    done = cli("sweep", "--param", "rho_v", "--values", "0.36:0.44:3", "--param", "n",
               "--values", "10,20", "--metrics", OPTIONS["metrics"], "--threads", 1,
               "--out", theirs)
    assert done.returncode == 0, done.stderr
    assert mine.read_bytes() == theirs.read_bytes()


def test_memory_and_file_give_the_same_columns(tmp_path):
    memory = platoon.sweep(**OPTIONS)
    assert memory["out"] is None
    on_file = platoon.sweep(out=tmp_path / "s.csv", **OPTIONS)
    for name in ["rho_v", "n", "total_abs_error", "half_period", "stable", "status"]:
        assert np.array_equal(memory[name], on_file[name]), name
    assert memory["n"].dtype == np.int64 and memory["stable"].dtype == bool
    assert list(memory["status"]) == ["completed"] * 6


def test_resume_reuses_the_finished_rows(tmp_path):
    out = tmp_path / "s.csv"
    first = platoon.sweep(out=out, **OPTIONS)
    again = platoon.sweep(out=out, resume=True, **OPTIONS)
    assert (again["computed"], again["reused"]) == (0, 6)
    assert np.array_equal(first["total_abs_error"], again["total_abs_error"])


def test_inapplicable_metrics_are_empty_with_the_reason():
    r = platoon.sweep(param="n", values=[10, 20], order=2, metrics="total_abs_error,stable")
    assert "stable" in r["not_applicable"]
    assert np.all(np.isfinite(r["total_abs_error"]))
    assert list(r["stable"]) == [None, None]  # empty cells


# The delayed bidirectional platoon of test_delay_stability.py: every frequency and delay metric
# is defined there.
DELAYED = dict(headway=0.3, rho_x=0.3, rho_v=0.3, gx=2, gv=3, actuation_delay=0.02)


def test_frequency_metrics_equal_platoon_frequency_at_each_point():
    r = platoon.sweep(param="n", values=[3, 5], metrics="hinf_norm,peak_frequency,string_stable,"
                      "stable_this_n,gamma_max", progress=False, **DELAYED)
    for k, n in enumerate(r["n"]):
        f = platoon.frequency(n=int(n), **DELAYED)
        # The same analysis on the same grid: equal to the last bit.
        assert r["hinf_norm"][k] == f["hinf_norm"]
        assert r["peak_frequency"][k] == f["peak_frequency"]
        assert r["string_stable"][k] == f["string_stable"]
        assert r["stable_this_n"][k] == f["stable"]
        assert r["gamma_max"][k] == f["string_stability"]["worst_value"]


def test_delay_metrics_equal_the_single_point_searches():
    r = platoon.sweep(param="actuation_delay", values=[0.0, 0.02], n=5,
                      metrics="critical_sensing_delay,min_headway", progress=False,
                      **{k: v for k, v in DELAYED.items() if k != "actuation_delay"})
    for k, phi in enumerate(r["actuation_delay"]):
        model = dict(DELAYED, n=5, actuation_delay=float(phi))
        s = platoon.stability(critical_delay="sensing", **model)
        assert r["critical_sensing_delay"][k] == s["critical_delay"]
        f = platoon.frequency(min_headway=True, **model)
        expected = np.nan if f["min_headway"] is None else f["min_headway"]
        np.testing.assert_equal(r["min_headway"][k], expected)


def test_stable_is_for_every_n_and_stable_this_n_for_the_point():
    # rho_v = 0.1 breaks condition III (unstable for N large enough) while N = 3 is stable.
    r = platoon.sweep(param="rho_v", values=[0.1, 0.4], n=3, progress=False,
                      metrics="stable,stable_every_n,stable_this_n")
    assert r["metric_scopes"] == {"stable": "every N", "stable_every_n": "every N",
                                  "stable_this_n": "this N"}
    assert list(r["stable"]) == list(r["stable_every_n"])
    for k, rho_v in enumerate(r["rho_v"]):
        assert r["stable_this_n"][k] == platoon.stability(n=3, rho_v=float(rho_v))["path_stable"]


def test_new_metrics_do_not_depend_on_the_thread_count_and_resume(tmp_path):
    options = dict(param=["n", "headway"], values=[[3, 4], [0.3, 0.5]],
                   metrics="hinf_norm,peak_frequency,min_headway,critical_sensing_delay,"
                   "critical_comm_delay", progress=False,
                   **{k: v for k, v in DELAYED.items() if k != "headway"})
    one, four = tmp_path / "one.csv", tmp_path / "four.csv"
    a = platoon.sweep(out=one, threads=1, **options)
    platoon.sweep(out=four, threads=4, **options)
    assert one.read_bytes() == four.read_bytes()
    assert "feedforward" in a["not_applicable"]["critical_comm_delay"]
    again = platoon.sweep(out=one, resume=True, **options)
    assert (again["computed"], again["reused"]) == (0, 4)
    np.testing.assert_array_equal(a["min_headway"], again["min_headway"])


def test_paper_member_norms_agree_with_platoon_frequency():
    # platoon frequency searches the paper's member on its own grid; the sweep uses the model
    # family's search for every member: the same norm to 1e-9, the same (flat) peak to 1e-4.
    r = platoon.sweep(param="n", values=[10, 50], metrics="hinf_norm,peak_frequency",
                      progress=False)
    for k, n in enumerate(r["n"]):
        f = platoon.frequency(n=int(n))
        assert abs(r["hinf_norm"][k] / f["hinf_norm"] - 1) < 1e-9
        assert abs(r["peak_frequency"][k] / f["peak_frequency"] - 1) < 1e-4
