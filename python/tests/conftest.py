"""Shared fixtures: the built `platoon` executable (PLATOON_CLI, set by CTest) and the source
tree (PLATOON_SOURCE_DIR)."""

import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(
    os.environ.get("PLATOON_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI: cli(*args) -> CompletedProcess (text, not checked)."""
    path = os.environ.get("PLATOON_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("PLATOON_CLI does not name the built platoon executable")

    def run(*args):
        return subprocess.run([path, *map(str, args)], capture_output=True, text=True,
                              timeout=600)

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """Runs the CLI with --json and returns the parsed output."""

    def run(*args, exit_code=0):
        done = cli(*args, "--json")
        assert done.returncode == exit_code, done.stderr
        return json.loads(done.stdout)

    return run


@pytest.fixture(scope="session")
def source_dir():
    return SOURCE_DIR
