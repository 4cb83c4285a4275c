import os
import pathlib
import sys

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "python"))

# The environment the tests start the tools and the executable with: only what a user's shell
# has, never this machine's extras (PYTHONUNBUFFERED once hid a teleop exit status that was wrong
# on every stock machine). Variables the tests themselves need are added by name.
_KEPT = ("PATH", "HOME", "TMPDIR")


def tool_env(**extra):
    env = {k: os.environ[k] for k in _KEPT if k in os.environ}
    env.update(LANG="C.UTF-8", PYTHONPATH=str(REPO / "python"))
    env.update({k: str(v) for k, v in extra.items()})
    return env


# Under pytest-xdist (tools/test.sh) the tests marked `long` (over 15 s of wall time each, measured
# with --durations; .ci/run prints the 15 slowest) are collected first, so that they start first
# rather than one of them starting when the rest is done. They pace themselves in real time and
# leave the cores mostly idle; the rest keep their files' order, which mixes such tests with ones
# that compute (ordering whole live-process files first left the computing ones to the end, on
# more workers than cores: 345 s against 236 s).
def load_tool(name):
    """tools/NAME.py as a module, for the tests that measure as a tool measures."""
    import importlib.util
    spec = importlib.util.spec_from_file_location(name, REPO / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def pytest_configure(config):
    config.addinivalue_line("markers", "long: over 15 s of wall time; collected first (conftest.py)")


def pytest_collection_modifyitems(config, items):
    items.sort(key=lambda item: item.get_closest_marker("long") is None)  # stable


@pytest.fixture
def rng():
    return np.random.default_rng(20240613)


@pytest.fixture(scope="session")
def repo():
    return REPO


@pytest.fixture(scope="module")
def netns():
    """quadctl.netns, once a private network namespace is known to work here (every test that runs
    the Go1 backends, the emulator or LCM multicast runs in one: DESIGN.md's network rules)."""
    from quadctl import netns
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    return netns
