"""Docstrings and signatures come from the same option tables as the CLI's --help."""

import inspect
import re

import pytest

from conftest import SOURCE_DIR

import platoon

COMMANDS = ["simulate", "stability", "waves", "frequency", "transient", "optimize", "sweep",
            "reproduce"]


def items(doc):
    """The docstring's option items, name -> text, continuation lines joined."""
    found, name = {}, None
    for line in doc.splitlines():
        match = re.match(r"  (\w+)[: ]", line)
        if match:
            name = match.group(1)
            found[name] = line.strip()
        elif name and line.startswith("      "):
            found[name] += " " + line.strip()
        else:
            name = None
    return found


@pytest.mark.parametrize("command", COMMANDS)
def test_help_lists_every_cli_option_with_its_default(cli, command):
    doc = items(getattr(platoon, command).__doc__)
    help_text = cli(command, "--help").stdout
    options = re.findall(r"^  (--[a-z][a-z-]*|scenario_file)(?: ([A-Z]+)(?:=(\S+))?)?",
                         help_text, re.M)
    assert options
    for name, _type, default in options:
        if name in ("--help", "--json", "--mpi"):  # how the CLI runs; the module has no MPI
            continue
        key = name.lstrip("-").replace("-", "_")
        line = doc.get(key)
        assert line is not None, f"{command}: {key} missing from the docstring"
        if default:
            assert f"(default: {default})" in line, line


def test_units_are_in_the_help():
    doc = " ".join(items(platoon.simulate.__doc__).values())
    for text in ["friction: viscous friction a [1/s]", "t_end: end of the simulated interval [s]",
                 "leader_velocity: leader-step: leader velocity after t = 0 [m/s]",
                 "(default: 250)", "(default: 1e-08)"]:
        assert text in doc, text


@pytest.mark.parametrize("command", COMMANDS)
def test_signature_is_keyword_only_with_defaults(command):
    signature = inspect.signature(getattr(platoon, command))
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in signature.parameters.values())
    if command == "simulate":
        p = signature.parameters
        assert p["n"].default == 250 and p["rho_v"].default == 0.4
        assert p["vehicles"].default == "all" and p["out"].default is None


def test_help_function_shows_the_options(capsys):
    help(platoon.transient)
    shown = capsys.readouterr().out
    assert "error_rtol" in shown and "(default: 1e-06)" in shown


@pytest.mark.parametrize("command", COMMANDS)
def test_docstrings_speak_of_python_not_of_the_command_line(command):
    """What only the CLI does (stdout, text mode, exit codes) is not in the module's docs."""
    doc = getattr(platoon, command).__doc__
    head = doc.split("Keyword arguments are")[0]
    for cli_only in ["goes to stdout", "text mode exits", "Without --out"]:
        assert cli_only not in head, (command, cli_only)


def test_every_relative_link_of_the_readme_and_the_guides_names_a_file():
    pages = [SOURCE_DIR / "README.md", *sorted((SOURCE_DIR / "docs").glob("*.md"))]
    broken = []
    for page in pages:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text(encoding="utf-8")):
            if re.match(r"^[a-z]+:", target) or target.startswith("#"):
                continue
            path = (page.parent / target.split("#", 1)[0]).resolve()
            if not path.exists():
                broken.append(f"{page.name}: {target}")
    assert not broken, broken


def test_the_sampled_leader_is_in_the_signature_and_the_docstring_of_simulate():
    parameters = inspect.signature(platoon.simulate).parameters
    assert parameters["leader"].default is None
    assert "leader: a pair (t, x)" in platoon.simulate.__doc__
    assert "leader" not in inspect.signature(platoon.stability).parameters
