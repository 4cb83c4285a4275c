"""The command line keeps its options: each subcommand's --help lists exactly the long options of
tests/data/cli_options.json (what the hand-written parser accepted before the CLI11 subcommands),
every one of them is accepted, and an option of another subcommand is refused naming its home."""
import json
import re
import subprocess

import pytest

from conftest import REPO, tool_env

QUADCTL = str(REPO / "build" / "quadctl")
OPTIONS = json.loads((REPO / "tests" / "data" / "cli_options.json").read_text())
COMMANDS = [c for c in OPTIONS if not c.startswith("_")]


def help_options(command):
    r = subprocess.run([QUADCTL, command, "--help"], env=tool_env(), capture_output=True, text=True, timeout=30)
    assert r.returncode == 0, r.stderr
    # an option's line: indented, optionally "-h," before it (CLI11's help and emulate-go1's own)
    return set(re.findall(r"^\s+(?:-\w, ?)?(--[a-z][a-z0-9-]*)", r.stdout, re.M)) - {"--help"}


@pytest.mark.parametrize("command", COMMANDS)
def test_help_lists_the_options_of_the_command(command):
    got, want = help_options(command), set(OPTIONS[command])
    assert got == want, f"{command}: not in --help {sorted(want - got)}; new {sorted(got - want)}"


def test_top_level_help_names_every_command():
    r = subprocess.run([QUADCTL, "--help"], env=tool_env(), capture_output=True, text=True, timeout=30)
    assert r.returncode == 0
    for command in COMMANDS:
        assert re.search(rf"^\s+{command}\s", r.stdout, re.M), r.stdout


@pytest.mark.parametrize("command", ["sim", "go1-low", "go1-high"])
def test_an_option_of_another_command_is_refused_naming_its_home(command):
    others = {o for c in ("sim", "go1-low", "go1-high") if c != command for o in OPTIONS[c]} - set(OPTIONS[command])
    assert others
    for option in sorted(others):
        homes = [c for c in ("sim", "go1-low", "go1-high") if option in OPTIONS[c]]
        r = subprocess.run([QUADCTL, command, option], env=tool_env(), capture_output=True, text=True, timeout=30)
        assert r.returncode == 2, (option, r.stdout, r.stderr)
        assert f"{option} is an option of {', '.join(homes)}, not of {command}" in r.stderr, r.stderr


def test_unknown_command_and_option_exit_2():
    for argv, text in [(["bogus"], "unknown command 'bogus'"), (["sim", "--bogus"], "--bogus"),
                       (["sim", "--duration"], "--duration"), (["sim", "--velocity", "1", "2"], "--velocity"),
                       (["sim", "--set", "a=1", "b=2"], "b=2"),
                       (["sim", "--velocity", "1", "2", "3", "4"], "not expected: 4"),
                       (["sim", "--duration", "0x10"], "decimal notation")]:
        r = subprocess.run([QUADCTL, *argv], env=tool_env(), capture_output=True, text=True, timeout=30)
        assert r.returncode == 2 and text in r.stderr, (argv, r.stderr)
