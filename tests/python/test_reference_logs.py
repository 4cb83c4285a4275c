"""The logs of deterministic runs against their recorded hashes (tests/data/reference_logs.json):
a refactor proves it changed nothing, a change of behaviour has to say so by updating the file."""
import hashlib
import json
import subprocess

import pytest

from conftest import REPO, tool_env

REFERENCE = json.loads((REPO / "tests" / "data" / "reference_logs.json").read_text())


def _cpu_flags():
    try:
        text = open("/proc/cpuinfo").read()
    except OSError:
        return set()
    for line in text.splitlines():
        if line.startswith("flags"):
            return set(line.split(":", 1)[1].split())
    return set()


@pytest.mark.parametrize("name", sorted(REFERENCE["runs"]))
def test_log_is_bit_identical_to_the_reference(name, tmp_path):
    missing = set(REFERENCE["cpu_flags"]) - _cpu_flags()
    if missing:  # glibc's libm would take other code paths (ifunc) and may round differently
        pytest.skip(f"the reference hashes were recorded with CPU flags {REFERENCE['cpu_flags']}; "
                    f"this CPU lacks {sorted(missing)}")
    run = REFERENCE["runs"][name]
    log = tmp_path / "run.lcm"
    r = subprocess.run([str(REPO / "build" / "quadctl"), "sim", "--no-lcm", "--quiet", "--log", str(log),
                        *run["args"]], env=tool_env(), capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    got = hashlib.sha256(log.read_bytes()).hexdigest()
    assert got == run["sha256"], (
        f"the log of '{name}' ({' '.join(run['args'])}) changed: {got}. If the change of behaviour is "
        "on purpose, update tests/data/reference_logs.json and say why in the commit.")
