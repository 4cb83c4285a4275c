"""build/replay_controller (tools/replay_controller.cpp): a log's robot states through the controller
step alone reproduce the logged run bit for bit; a different run's options, or motor commands that
differ in one bit, are reported as different (exit 1), within --max-diff as equal enough; and, when
the arm64 cross build exists (tools/cross-arm64.sh), the arm64 controller under qemu gives the x86
commands to within rounding (docs/development.md, "Bit equality between x86_64 and aarch64")."""
import shutil
import struct
import subprocess

import pytest

from conftest import REPO, tool_env

QUADCTL = str(REPO / "build" / "quadctl")
REPLAY = str(REPO / "build" / "replay_controller")
ARM64_REPLAY = REPO / "build-arm64" / "replay_controller"
RUN = ["--duration", "4", "--gait", "trot"]
RECORD = 8 * (2 + 5 * 12)  # one tick of --commands-out: tick, damping, then q, dq, kp, kd, tau of 12 motors


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    path = tmp_path_factory.mktemp("replay") / "run.lcm"
    r = subprocess.run([QUADCTL, "sim", "--no-lcm", "--quiet", *RUN, "--log", str(path)], env=tool_env(),
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return path


def replay(*args, exe=(REPLAY,)):
    return subprocess.run([*exe, *map(str, args)], env=tool_env(), capture_output=True, text=True, timeout=300)


def test_the_replay_is_the_logged_run_bit_for_bit(log, tmp_path):
    out = tmp_path / "x86.commands"
    r = replay(log, *RUN, "--commands-out", out)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "4000 ticks" in r.stdout and "4000 of 4000 ticks equal byte for byte" in r.stdout, r.stdout
    assert "equal: bit for bit" in r.stdout
    assert out.stat().st_size == 4000 * RECORD
    again = replay(log, *RUN, "--reference", out)
    assert again.returncode == 0 and "4000 of 4000 ticks equal bit for bit" in again.stdout, again.stdout


def test_one_bit_off_is_different_and_max_diff_bounds_it(log, tmp_path):
    ref = tmp_path / "x86.commands"
    assert replay(log, *RUN, "--commands-out", ref).returncode == 0
    data = bytearray(ref.read_bytes())
    at = 3000 * RECORD + 8 * (2 + 5 * 12 - 1)  # tick 3000 (trotting), the last motor's tau
    (tau,) = struct.unpack_from("d", data, at)
    struct.pack_into("d", data, at, tau + 1e-6)
    ref.write_bytes(bytes(data))
    r = replay(log, *RUN, "--reference", ref)
    assert r.returncode == 1, r.stdout
    assert "3999 of 4000 ticks equal bit for bit" in r.stdout and "DIFFERENT" in r.stdout, r.stdout
    assert "tau      1 ticks differ" in r.stdout, r.stdout
    ok = replay(log, *RUN, "--reference", ref, "--max-diff", "1e-5")
    assert ok.returncode == 0 and "within --max-diff" in ok.stdout, ok.stdout
    assert replay(log, *RUN, "--reference", ref, "--max-diff", "1e-7").returncode == 1


def test_other_options_than_the_run_are_different(log):
    r = replay(log, "--gait", "walk")  # the log is a trot
    assert r.returncode == 1 and "DIFFERENT" in r.stdout, r.stdout


def test_a_log_without_controller_states_is_refused(tmp_path):
    empty = tmp_path / "empty.lcm"
    empty.write_bytes(b"")
    r = replay(empty)
    assert r.returncode == 2, r.stdout + r.stderr


@pytest.mark.skipif(not ARM64_REPLAY.exists() or shutil.which("qemu-aarch64-static") is None,
                    reason="no arm64 cross build (tools/cross-arm64.sh builds build-arm64/) or no qemu-aarch64-static")
def test_the_arm64_controller_gives_the_x86_commands_to_within_rounding(log, tmp_path):
    ref = tmp_path / "x86.commands"
    assert replay(log, *RUN, "--commands-out", ref).returncode == 0
    r = replay(log, *RUN, "--reference", ref, "--max-diff", "1e-9", exe=("qemu-aarch64-static", str(ARM64_REPLAY)))
    assert r.returncode == 0, r.stdout + r.stderr
    print("\n" + r.stdout)
