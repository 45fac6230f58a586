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


def test_quick_reproduction_matches_the_cli(cli, tmp_path):
    r = platoon.reproduce(out=tmp_path / "py", quick=True)
    assert r["out"] == str(tmp_path / "py")
    assert r["summary"]["failed"] == 0 and r["summary"]["passed"] > 0
    written = json.loads((tmp_path / "py" / "report.json").read_text())
    assert keys(written) == keys({k: v for k, v in r.items() if k != "out"})
    for name in ("report.md", "report.html", "responseOpt.png", "sigVel.svg"):
        assert (tmp_path / "py" / name).exists(), name

    done = cli("reproduce", "--quick", "--out", tmp_path / "cli")
    assert done.returncode == 0, done.stderr
    theirs = json.loads((tmp_path / "cli" / "report.json").read_text())
    assert keys(theirs) == keys(written)
    assert [c["computed"] for c in theirs["checks"]] == [c["computed"] for c in written["checks"]]

    again = platoon.reproduce(out=tmp_path / "py", quick=True)
    assert all(f["reused"] for f in again["figures"].values())


def test_bad_input_raises_value_error(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="threads"):
        platoon.reproduce(out=tmp_path / "r", threads=-1)
    with pytest.raises(ValueError, match="out"):
        platoon.reproduce(out=tmp_path / "file")
