"""platoon.reproduce: the figures and report of `platoon reproduce`, report.json as the dict."""

import json

import pytest

import platoon


def keys(tree):
    if isinstance(tree, dict):
        return {k: keys(v) for k, v in tree.items()}
    if isinstance(tree, list) and tree and isinstance(tree[0], dict):
        return [keys(tree[0])]
    return None


# Output directories with an apostrophe, each an attempt to inject a shell command into the
# gnuplot call: the figures are drawn and the command never runs.
INJECTION = "';touch $PLATOON_PWNED;'"


def test_quick_reproduction_matches_the_cli(cli, tmp_path, monkeypatch):
    monkeypatch.setenv("PLATOON_PWNED", str(tmp_path / "pwned"))
    py = tmp_path / ("py" + INJECTION)
    r = platoon.reproduce(out=py, quick=True)
    assert r["out"] == str(py)
    assert r["summary"]["failed"] == 0 and r["summary"]["passed"] > 0
    written = json.loads((py / "report.json").read_text())
    assert keys(written) == keys({k: v for k, v in r.items() if k != "out"})
    for name in ("report.md", "report.html", "responseOpt.png", "sigVel.svg"):
        assert (py / name).exists(), name

    done = cli("reproduce", "--quick", "--out", tmp_path / ("cli" + INJECTION))
    assert done.returncode == 0, done.stderr
    theirs = json.loads((tmp_path / ("cli" + INJECTION) / "report.json").read_text())
    assert keys(theirs) == keys(written)
    assert [c["computed"] for c in theirs["checks"]] == [c["computed"] for c in written["checks"]]

    again = platoon.reproduce(out=py, quick=True)
    assert all(f["reused"] for f in again["figures"].values())
    assert not (tmp_path / "pwned").exists()

    # A figure whose data changed since it was written is computed again, not reused.
    (py / "spreadMC_identical.csv").write_text("")
    third = platoon.reproduce(out=py, quick=True)
    assert [n for n, f in third["figures"].items() if not f["reused"]] == ["spreadMC"]
    assert third["summary"]["failed"] == 0
    assert [c["computed"] for c in third["checks"]] == [c["computed"] for c in written["checks"]]


def test_bad_input_raises_value_error(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="threads"):
        platoon.reproduce(out=tmp_path / "r", threads=-1)
    with pytest.raises(ValueError, match="out"):
        platoon.reproduce(out=tmp_path / "file")
