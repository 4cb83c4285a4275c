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


@pytest.fixture
def rng():
    return np.random.default_rng(20240613)


@pytest.fixture(scope="session")
def repo():
    return REPO
