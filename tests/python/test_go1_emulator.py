"""`quadctl emulate-go1 --lockstep` driven by Unitree's own SDK binding as an independent client
(docs/go1-emulator.md). The emulator and the SDK client (tests/python/go1_sdk_client.py) run in one
private network namespace whose only interface is loopback (python/quadctl/netns.py).

(1) the LowState the emulator sends is accepted by the SDK (Recv 0, no CRC error) and GetRecv's
    fields equal what the emulator recorded it sent (--record-states);
(2) the SDK's example_position on a hung robot moves the emulated joints where it says;
(3) faults: --corrupt gives the SDK CRC errors, --silence-after makes Recv fail, --power-cut shows
    mode 0x00 and limp legs;
(4) --level high (the sport-mode stand-in): the SDK's HighLevel client (tests/python/
    go1_sdk_high_client.py) accepts the HighState ("encrypted" CRC), and mode 2 at 0.2 m/s walks
    the emulated robot (ground truth from the summary).
"""
import json
import shutil
import subprocess
import sys

import pytest

from conftest import REPO, tool_env

PYTHON = sys.executable
EXE = REPO / "build" / "quadctl"
CLIENT = REPO / "tests" / "python" / "go1_sdk_client.py"
HIGH_CLIENT = REPO / "tests" / "python" / "go1_sdk_high_client.py"

pytestmark = pytest.mark.skipif(shutil.which("unshare") is None, reason="unshare not available")


@pytest.fixture(scope="module")
def sdk_ok():
    r = subprocess.run([PYTHON, "-c", "from unitree_legged_sdk import robot_interface"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip("Unitree's SDK binding cannot be imported (pip install --require-hashes --no-deps "
                    "-r tools/requirements-sdk.txt): " + r.stderr.strip().splitlines()[-1])
    assert EXE.is_file(), "build/quadctl missing: build the project first"


def read_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def session(netns, tmp_path, emulator_args, client_cfg, timeout=120):
    """The emulator and one SDK client in one namespace; returns (client lines, record, summary)."""
    record, summary, out = tmp_path / "record.jsonl", tmp_path / "summary.json", tmp_path / "client.jsonl"
    client_cfg = dict(client_cfg, out=str(out))
    with netns.Namespace() as ns:
        emu = ns.popen([str(EXE), "emulate-go1", "--lockstep", "--no-lcm", "--record", str(record),
                        "--record-states", "--summary", str(summary), *emulator_args],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=tool_env())
        try:
            started = emu.stderr.readline().decode()  # printed once the socket is bound
            assert "listening on 127.0.0.1:8007" in started, started + emu.stderr.read().decode()
            r = ns.run([PYTHON, str(CLIENT), json.dumps(client_cfg)], capture_output=True, text=True,
                       timeout=timeout, env=tool_env())
            assert r.returncode == 0, r.stdout + r.stderr
        finally:
            emu.send_signal(2)  # SIGINT: summary, record flushed
            stdout, stderr = emu.communicate(timeout=30)
        assert emu.returncode == 0, stdout.decode() + stderr.decode()
    return read_jsonl(out), read_jsonl(record), json.loads(summary.read_text())


def states_sent(record):
    return {e["state"]["tick"]: e for e in record if e["type"] == "state"}


def test_sdk_accepts_the_lowstate_and_reads_what_was_sent(sdk_ok, netns, tmp_path):
    lines, record, summary = session(netns, tmp_path, [], {"steps": 200, "mode": "zero"})
    assert [x["ret"] for x in lines] == [0] * 200  # every reply accepted: no CRC error, no loss
    sent = states_sent(record)
    assert len(sent) == 200 and summary["replies_sent"] == 200
    for k, x in enumerate(lines):
        got = x["state"]
        assert got["tick"] == k + 1  # one 1 ms step per command
        rec = sent[got["tick"]]
        assert not rec["corrupted"]
        assert got == rec["state"], f"tick {got['tick']}"
    last = lines[-1]["state"]
    assert last["SN"][0] & 0xFF == 4 and (last["SN"][0] >> 8) & 0xFF == 3  # Go1, EDU
    assert all(f > 220 for f in last["footForce"])  # lying: each foot loaded (~27 N)
    # and the commands the SDK sent are what the emulator recorded it received
    commands = [e for e in record if e["type"] == "command"]
    assert len(commands) == 200
    assert all(m == {"mode": 10, "q": 2146000000.0, "dq": 16000.0, "tau": 0.0, "Kp": 0.0, "Kd": 0.0}
               for m in commands[0]["motors"])
    assert summary["bad_packets"] == {"short": 0, "bad_head": 0, "bad_level": 0, "bad_crc": 0}


# example_position on a hung robot: the FR leg from its start angles to a target over 1 s.
RAMP_TARGET = [0.0, 0.67, -1.3, 0.0, 1.141, -2.731, 0.0, 1.141, -2.731, 0.0, 1.141, -2.731]


def test_sdk_position_ramp_moves_the_joints(sdk_ok, netns, tmp_path):
    init, ramp, hold = 10, 1000, 1500
    lines, record, summary = session(
        netns, tmp_path, ["--suspended"],
        {"steps": init + ramp + hold, "mode": "ramp", "joints": [0, 1, 2], "target": RAMP_TARGET,
         "kp": 5.0, "kd": 1.0, "init_steps": init, "ramp_steps": ramp})
    assert all(x["ret"] == 0 for x in lines)
    start = [m["q"] for m in lines[init - 1]["state"]["motors"]]
    end = lines[-1]["state"]["motors"]
    for j in (1, 2):  # thigh and calf: moved by most of the commanded distance
        assert abs(end[j]["q"] - start[j]) > 0.9 * abs(RAMP_TARGET[j] - start[j]), j
    for j in range(3):
        m = end[j]
        # The motor law, read back through the SDK: tauEst = tau_ff + Kp (q_des - q) - Kd dq, to the
        # wire's torque step (1/256 N m, truncated) plus the change of q and dq within the last
        # 0.5 ms physics step (tauEst is the last sub-step's torque, q and dq the state after it).
        ff = -0.65 if j == 0 else 0.0
        law = ff + 5.0 * (RAMP_TARGET[j] - m["q"]) - 1.0 * m["dq"]
        assert abs(m["tauEst"] - law) < 1.0 / 256 + 5e-3, (j, m, law)
        # Where it ends: with Kp 5 / Kd 1 the hung leg is overdamped (time constant ~ Kd / Kp =
        # 0.2 s), so 1.5 s after the ramp the approach has decayed to < 1e-2 rad; the rest is the
        # static load over Kp: gravity on the hung leg (~0.1 N m at this pose -> 0.02 rad) and, on
        # the hip, the example's 0.65 N m feed-forward against it. 0.05 rad covers both.
        assert abs(m["q"] - RAMP_TARGET[j]) < 0.05, (j, m["q"])
    # the other legs held their start angles within the same sag bound
    for j in range(3, 12):
        assert abs(end[j]["q"] - start[j]) < 0.25, j
    # the SDK's own commands, as recorded, ramp linearly: the midpoint is halfway
    commands = [e for e in record if e["type"] == "command"]
    mid = commands[init + ramp // 2 - 1]["motors"][1]["q"]
    assert mid == pytest.approx(start[1] + 0.5 * (RAMP_TARGET[1] - start[1]), abs=2e-3)


def test_corrupt_replies_are_crc_errors_for_the_sdk(sdk_ok, netns, tmp_path):
    lines, record, summary = session(netns, tmp_path, ["--corrupt", "0.3", "--seed", "5"],
                                     {"steps": 300, "mode": "zero", "recv_timeout": 0.2})
    rets = [x["ret"] for x in lines]
    crc_errors = rets.count(-3)
    corrupted = [e for e in record if e["type"] == "state" and e["corrupted"]]
    assert summary["corrupted"] == len(corrupted) > 50  # ~90 expected
    # a flipped head byte reads as "no packet" (-1, the binding cannot tell); every other flip is -3
    assert crc_errors + rets.count(-1) == len(corrupted)
    assert crc_errors >= len(corrupted) - 3
    assert rets.count(0) == 300 - len(corrupted)


def test_silence_makes_recv_fail(sdk_ok, netns, tmp_path):
    lines, record, summary = session(netns, tmp_path, ["--silence-after", "0.05"],
                                     {"steps": 60, "mode": "zero", "recv_timeout": 0.1})
    rets = [x["ret"] for x in lines]
    assert rets[:49] == [0] * 49  # replies at ticks 1..49
    assert all(r != 0 for r in rets[49:])
    assert summary["commands_applied"] == 60  # commands still applied and recorded
    assert len([e for e in record if e["type"] == "command"]) == 60
    assert [e["fault"] for e in record if e["type"] == "fault"] == ["silence"]


def test_power_cut_shows_damping_mode_and_limp_legs(sdk_ok, netns, tmp_path):
    home = [0.0, 0.9, -1.8] * 4
    lines, record, summary = session(netns, tmp_path, ["--standing", "--power-cut", "0.3"],
                                     {"steps": 1000, "mode": "hold", "target": home, "kp": 40.0, "kd": 1.0})
    assert all(x["ret"] == 0 for x in lines)
    before, after = lines[290]["state"], lines[-1]["state"]
    assert all(m["mode"] == 10 for m in before["motors"])
    assert all(m["mode"] == 0 for m in after["motors"])
    assert all(m["tauEst"] == 0.0 for m in after["motors"])
    # limp: the knees fold under the weight, the trunk sinks (ground truth in the summary)
    assert all(a["q"] < b["q"] - 0.2 for a, b in zip(after["motors"][2::3], before["motors"][2::3]))
    assert summary["trunk_position"][2] < 0.2
    assert [e["fault"] for e in record if e["type"] == "fault"] == ["power_cut"]


# ---- the high level: the sport-mode stand-in ------------------------------------------------------

def high_session(netns, tmp_path, emulator_args, phases, timeout=300):
    """`emulate-go1 --level high --lockstep --steps-per-command 2` and the SDK's high-level client
    at "500 Hz" (2 ms of physics per HighCmd); returns (client lines, summary)."""
    summary, out = tmp_path / "summary.json", tmp_path / "client.jsonl"
    with netns.Namespace() as ns:
        emu = ns.popen([str(EXE), "emulate-go1", "--level", "high", "--lockstep", "--steps-per-command", "2",
                        "--no-lcm", "--summary", str(summary), *emulator_args],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=tool_env())
        try:
            started = emu.stderr.readline().decode()  # printed once the socket is bound
            assert "listening on 127.0.0.1:8082" in started, started + emu.stderr.read().decode()
            assert "stand-in" in started
            r = ns.run([PYTHON, str(HIGH_CLIENT), json.dumps({"phases": phases, "out": str(out),
                                                              "recv_timeout": 0.2})],
                       capture_output=True, text=True, timeout=timeout, env=tool_env())
            assert r.returncode == 0, r.stdout + r.stderr
        finally:
            emu.send_signal(2)  # SIGINT: summary
            stdout, stderr = emu.communicate(timeout=30)
        assert emu.returncode == 0, stdout.decode() + stderr.decode()
    return read_jsonl(out), json.loads(summary.read_text())


def test_sdk_high_level_client_walks_the_stand_in(sdk_ok, netns, tmp_path):
    stand, walk = 1500, 3000  # 3 s standing up, 6 s of mode 2 at 0.2 m/s (2 ms per command)
    lines, summary = high_session(netns, tmp_path, [], [
        {"steps": stand, "mode": 0},
        {"steps": walk, "mode": 2, "gaitType": 1, "velocity": [0.2, 0.0]}])
    rets = [x["ret"] for x in lines]
    assert rets == [0] * (stand + walk)  # the SDK accepts every HighState: the encrypted CRC
    assert summary["level"] == "high" and summary["commands"] == stand + walk
    assert summary["bad_packets"] == {"short": 0, "bad_head": 0, "bad_level": 0, "bad_crc": 0}
    assert summary["sensors"] == "go1"
    first, standing, walking = lines[0]["state"], lines[stand - 1]["state"], lines[-1]["state"]
    assert first["mode"] == 5  # lying when the first HighCmd came
    assert standing["mode"] == 0 and standing["bodyHeight"] > 0.25
    assert all(m == 0x0A for m in standing["motor_modes"])
    assert walking["mode"] == 2 and walking["gaitType"] == 1
    assert walking["velocity"][0] == pytest.approx(0.2, abs=0.1)
    # it walked: ground truth x over ~5.5 s of steady trot (a 0.5 s fade-in) at 0.2 m/s
    x, y, z = summary["trunk_position"]
    assert 0.85 < x < 1.35, summary["trunk_position"]
    assert abs(y) < 0.25 and z > 0.25
    # odometry (HighState.position, the stand-in's estimator on the Go1 sensor model) follows the
    # truth within the drift bound of tests/cpp/test_go1_sport_mode_stand_in.cpp
    odo = walking["position"]
    assert abs(odo[0] - x) < 0.1 and abs(odo[1] - y) < 0.1, (odo, summary["trunk_position"])
    # content refreshed at 50 Hz: 2 ms per HighCmd, so a change at most every 10th reply
    changes = sum(1 for a, b in zip(lines, lines[1:]) if a["state"] != b["state"])
    assert changes == pytest.approx((stand + walk) * 0.002 * 50, abs=2)
    assert summary["state_refreshes"] >= changes


def test_sdk_high_level_sees_corrupt_states_as_crc_errors(sdk_ok, netns, tmp_path):
    lines, summary = high_session(netns, tmp_path, ["--corrupt", "0.3", "--seed", "5"],
                                  [{"steps": 300, "mode": 0}])
    rets = [x["ret"] for x in lines]
    assert summary["corrupted"] > 50
    # a flipped head byte reads as "no packet" (-1); every other flip is a CRC error (-3)
    assert rets.count(-3) + rets.count(-1) == summary["corrupted"]
    assert rets.count(-3) >= summary["corrupted"] - 3
    assert rets.count(0) == 300 - summary["corrupted"]


@pytest.mark.parametrize("option", [["--power-cut", "1"], ["--overheat", "0@1"], ["--no-foot-sensors"],
                                    ["--imu-bias", "0,0,0.01"], ["--joint-offset", "1:0.1"],
                                    ["--command-timeout", "0.5"], ["--reorder", "0.1"],
                                    ["--record", "/tmp/x.jsonl"], ["--standing"]])
def test_low_level_options_are_refused_with_level_high(option):
    assert EXE.is_file(), "build/quadctl missing: build the project first"
    r = subprocess.run([str(EXE), "emulate-go1", "--level", "high", "--realtime", *option],
                       capture_output=True, text=True, env=tool_env(), timeout=30)
    assert r.returncode == 2
    assert option[0] in r.stderr and "--level high" in r.stderr


def test_high_level_options_need_level_high():
    r = subprocess.run([str(EXE), "emulate-go1", "--lockstep", "--state-rate", "5"],
                       capture_output=True, text=True, env=tool_env(), timeout=30)
    assert r.returncode == 2 and "--state-rate needs --level high" in r.stderr
