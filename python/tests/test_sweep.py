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
