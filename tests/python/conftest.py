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


# Under pytest-xdist (tools/test.sh) the tests that take longest start first and the short ones
# fill the gaps, rather than a 50 s test starting when the rest is done: the tests marked `long`
# (over 15 s of wall time each, measured with --durations; .ci/run prints the 15 slowest), then the
# files whose tests run live processes for the longest, then the rest, each file in its own order.
_LONG_FIRST = ("test_go1_low.py", "test_go1_high.py", "test_scenarios.py", "test_tools_lcm.py",
               "test_lcm_commanding.py")


def pytest_configure(config):
    config.addinivalue_line("markers", "long: over 15 s of wall time; collected first (conftest.py)")


def pytest_collection_modifyitems(config, items):
    def rank(item):
        name = item.path.name
        return (item.get_closest_marker("long") is None,
                _LONG_FIRST.index(name) if name in _LONG_FIRST else len(_LONG_FIRST))
    items.sort(key=rank)  # stable


@pytest.fixture
def rng():
    return np.random.default_rng(20240613)


@pytest.fixture(scope="session")
def repo():
    return REPO
