"""docs/reference.md is what scripts/make_reference.py writes from the option tables, and every
option of every `platoon <command> --help` is in it with the default --help shows."""

import importlib.util
import os

import pytest

from conftest import SOURCE_DIR

import platoon._core as core


@pytest.fixture(scope="module")
def generator():
    spec = importlib.util.spec_from_file_location(
        "make_reference", SOURCE_DIR / "scripts" / "make_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def cli_path():
    path = os.environ.get("PLATOON_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("PLATOON_CLI does not name the built platoon executable")
    return path


def tables():
    return {name: list(options) for name, options in core._options.items()}


def test_committed_reference_is_the_generated_one(generator, cli_path):
    committed = (SOURCE_DIR / "docs" / "reference.md").read_text(encoding="utf-8")
    generated = generator.reference(cli_path, tables())
    assert committed == generated, (
        "docs/reference.md is out of date: run PYTHONPATH=build/python /usr/bin/python3 "
        "scripts/make_reference.py --build build")


def test_every_help_option_is_in_the_reference_with_its_default(generator, cli_path):
    committed = (SOURCE_DIR / "docs" / "reference.md").read_text(encoding="utf-8")
    commands = generator.subcommands(cli_path)
    assert {"simulate", "frequency", "sweep", "reproduce"} <= {c for c, _ in commands}
    for command, _summary in commands:
        section = committed.split(f"## `platoon {command}`", 1)[1].split("\n## ", 1)[0]
        table = {name.replace("_", "-"): default
                 for name, _g, _h, _k, default in core._options.get(command, [])}
        for name, (default, _help) in generator.help_options(
                generator.cli_help(cli_path, command)).items():
            assert f"`--{name}`" in section or f"`{name.replace('-', '_')}`" in section, \
                (command, name)
            if name in table and default is not None:
                assert default == table[name], (command, name, default, table[name])


def test_help_options_reads_cli11_help(generator):
    text = ("Options:\n  -h,--help                   Print this help message and exit\n"
            "  --n INT=250                 number of followers\n"
            "  --look-ahead-weights TEXT=none\n"
            "                              weights w_1..w_r\n"
            "  --json                      print JSON\n")
    assert generator.help_options(text) == {
        "n": ("250", "number of followers"),
        "look-ahead-weights": ("none", "weights w_1..w_r"),
        "json": (None, "print JSON"),
    }
