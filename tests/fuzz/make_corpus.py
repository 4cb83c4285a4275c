"""Writes the fuzz targets' seed corpus, tests/fuzz/corpus/<target>/ (committed; re-run after a
change of an LCM type, the wire format or the config keys).

The LCM commands are encoded by the generated Python types, the Go1 packets by our encoders
(quadctl._core, the same C++ code the targets decode with), the path files and configs are YAML
text (the repository's config and variants of it). Run from the repository, after a build:

    PYTHONPATH=python .venv/bin/python tests/fuzz/make_corpus.py
"""

from __future__ import annotations

import hashlib
import math
import re
import struct
from pathlib import Path

from quadctl import _core
from quadctl.msgs.quadctl_lcm import (
    mode_command_t,
    parameter_command_t,
    path_command_t,
    push_command_t,
    velocity_command_t,
)

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
CORPUS = HERE / "corpus"
NAN, INF = math.nan, math.inf


def write(target: str, name: str, data: bytes) -> None:
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data)


# ---- fuzz_lcm_commands: [channel byte: 0 vel, 1 mode, 2 path, 3 params, 4 push] + the message --
def velocity(vx: float, vy: float, wz: float) -> bytes:
    m = velocity_command_t()
    m.utime, m.vx, m.vy, m.wz = 1_000_000, vx, vy, wz
    return bytes([0]) + m.encode()


def mode(value: int) -> bytes:
    m = mode_command_t()
    m.utime, m.mode = 2_000_000, value
    return bytes([1]) + m.encode()


def path(kind: int, p0=0.0, p1=0.0, p2=0.0, origin=(0.0, 0.0), rotation=0.0, points=()) -> bytes:
    m = path_command_t()
    m.utime, m.type, m.p0, m.p1, m.p2 = 3_000_000, kind, p0, p1, p2
    m.origin, m.rotation = list(origin), rotation
    m.num_waypoints = len(points)
    m.waypoints_x = [p[0] for p in points]
    m.waypoints_y = [p[1] for p in points]
    return bytes([2]) + m.encode()


def params(**fields: float) -> bytes:
    m = parameter_command_t()
    m.utime = 4_000_000
    for f in ("step_height", "occupancy", "stiffness", "damping", "k_x", "k_y", "k_theta"):
        setattr(m, f, fields.get(f, NAN))
    return bytes([3]) + m.encode()


def push(fx: float, fy: float, fz: float, duration: float) -> bytes:
    m = push_command_t()
    m.utime, m.force, m.duration = 5_000_000, [fx, fy, fz], duration
    return bytes([4]) + m.encode()


def lcm_commands() -> None:
    t = "lcm_commands"
    write(t, "push_side", push(0.0, 60.0, 0.0, 0.1))
    write(t, "push_limits", push(2000.0, -2000.0, 0.0, 10.0))
    write(t, "push_over", push(2000.0000001, 0.0, 0.0, 0.1))
    write(t, "push_nan", push(NAN, 0.0, 0.0, 0.1))
    write(t, "push_zero_duration", push(0.0, 60.0, 0.0, 0.0))
    write(t, "vel_walk", velocity(0.3, 0.0, 0.0))
    write(t, "vel_limits", velocity(1.0, -0.5, 2.0))  # CommandLimits' defaults: accepted
    write(t, "vel_over", velocity(1.0000001, 0.0, 0.0))
    write(t, "vel_nan", velocity(NAN, 0.0, 0.0))
    write(t, "vel_inf", velocity(0.0, 0.0, -INF))
    for v in range(0, 8):
        write(t, f"mode_{v}", mode(v))
    write(t, "mode_neg", mode(-128))
    L, C, LINE, W = path_command_t.LEMNISCATE, path_command_t.CIRCLE, path_command_t.LINE, path_command_t.WAYPOINTS
    write(t, "path_lemniscate", path(L, 2.0, 0.2617993878, 1.5707963268))
    write(t, "path_circle", path(C, 1.0, -0.3, 0.0, origin=(0.5, -0.5), rotation=0.3))
    write(t, "path_line", path(LINE, 0.2))
    write(t, "path_none", path(path_command_t.NONE))
    write(t, "path_waypoints_2", path(W, 0.2, points=[(0.0, 0.0), (1.0, 0.0)]))
    square = [(math.cos(a) * 2, math.sin(a) * 2) for a in (2 * math.pi * k / 64 for k in range(64))]
    write(t, "path_waypoints_64", path(W, 0.3, points=square))
    write(t, "path_waypoints_coincide", path(W, 0.2, points=[(1.0, 1.0), (1.0, 1.0)]))
    write(t, "path_too_fast", path(C, 0.5, 2.0))
    write(t, "path_nan", path(LINE, NAN))
    whole = path(W, 0.2, points=[(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)])
    write(t, "path_truncated", whole[:-8])
    write(t, "path_trailing", whole + b"\0" * 8)
    # num_waypoints forged to 2^31 - 1
    forged = bytearray(path(path_command_t.NONE))  # no waypoints: the count is the last 4 bytes
    forged[-4:] = struct.pack(">i", 0x7FFFFFFF)
    write(t, "path_forged_count", bytes(forged))
    write(t, "params_one", params(step_height=0.08))
    write(t, "params_all", params(step_height=0.06, occupancy=0.8, stiffness=1000.0, damping=44.0,
                                  k_x=0.55, k_y=0.55, k_theta=3.5))
    write(t, "params_none", params())
    write(t, "params_out", params(occupancy=1.0))
    write(t, "params_inf", params(stiffness=INF))
    write(t, "wrong_type", bytes([0]) + mode_command_t().encode())  # a mode on the velocity channel


# ---- fuzz_path_file: the YAML of a --path file ---------------------------------------------------
PATHS = {
    "lemniscate.yaml": "type: lemniscate\nfrom_start: true\nlength: 2.0\nangular_speed: 0.2617993878\n"
    "start_phase: 1.5707963268\n",
    "circle.yaml": "type: circle\nfrom_start: false\nradius: 1.0\nspeed: -0.3\nstart_angle: 0.0\n",
    "line.yaml": "type: line\nfrom_start: true\nspeed: 0.2\n",
    "waypoints.yaml": "type: waypoints\nfrom_start: false\nspeed: 0.25\npoints: [[0, 0], [1.0, 0], [1.0, 1.0], "
    "[0, 1.0]]\n",
    "waypoints_coincide.yaml": "type: waypoints\nfrom_start: true\nspeed: 0.2\npoints: [[1, 1], [1, 1]]\n",
    "flow.yaml": "{type: line, from_start: yes, speed: 5.0}\n",
    "unknown_key.yaml": "type: line\nfrom_start: true\nspeed: 0.2\nextra: 1\n",
    "anchors.yaml": "type: circle\nfrom_start: &t true\nradius: &r 2.0\nspeed: *r\nstart_angle: .nan\n",
}


def path_file() -> None:
    for name, text in PATHS.items():
        write("path_file", name, text.encode())


# ---- fuzz_config: the repository's config and variants -------------------------------------------
def config() -> None:
    base = (REPO / "models/go1/quadctl.yaml").read_text()
    write("config", "quadctl.yaml", base.encode())
    lines = base.split("\npath:")[0] + "\npath:\n"
    for name, text in PATHS.items():
        if name in ("lemniscate.yaml", "unknown_key.yaml", "flow.yaml", "anchors.yaml"):
            continue
        body = "".join("  " + line + "\n" for line in text.strip().splitlines())
        write("config", "path_" + name, (lines + body).encode())
    # a full 3x3 stiffness matrix and the command velocity source
    full = base.replace("velocity_source: path", "velocity_source: command")
    full = re.sub(r"(\n  stiffness:) *\[[^\]]*\]", r"\1 [[1000, 0, 0], [0, 1000, 0], [0, 0, 1000]]", full, count=1)
    write("config", "full_matrix_command.yaml", full.encode())


# ---- fuzz_go1_wire / fuzz_go1_emulator: [harness flags] + a datagram (our encoders) -------------
def servo_command(kp: float, kd: float, tau: float = 0.0) -> "_core.Go1LowCmd":
    c = _core.Go1LowCmd()
    lying = (0.0, 1.141, -2.731)
    for i, m in enumerate(c.motorCmd[:12]):
        m.mode, m.q, m.dq, m.Kp, m.Kd, m.tau = 0x0A, lying[i % 3], 0.0, kp, kd, tau
    return c


def low_state() -> "_core.Go1LowState":
    s = _core.Go1LowState()
    s.SN = [0x0304, 0]
    s.tick = 123456
    s.imu.quaternion = [0.9998477, 0.0, 0.0174524, 0.0]
    s.imu.accelerometer = [0.1, -0.05, 9.81]
    for i, m in enumerate(s.motorState[:12]):
        m.q, m.dq, m.tauEst, m.temperature = 0.1 * i, -0.01 * i, 0.5 - 0.1 * i, 30 + i
    s.bms.SOC, s.bms.current, s.bms.cell_vol = 87, -1200, [4096] * 10
    s.footForce = [180, 190, 170, 185]
    return s


def high_state() -> "_core.Go1HighState":
    s = _core.Go1HighState()
    s.SN = [0x0304, 0]
    s.imu.quaternion = [0.9998477, 0.0, 0.0174524, 0.0]
    s.imu.accelerometer = [0.1, -0.05, 9.81]
    for i, m in enumerate(s.motorState[:12]):
        m.q, m.dq, m.tauEst, m.ddq, m.temperature = 0.1 * i, -0.01 * i, 0.5 - 0.1 * i, 3.25 * i, 30 + i
    s.bms.SOC, s.bms.current, s.bms.cell_vol = 87, -1200, [4101] * 10
    s.footForce = [180, 190, 170, 185]
    s.mode, s.gaitType, s.bodyHeight, s.velocity, s.yawSpeed = 2, 1, 0.28, [0.4, -0.1, 0.5], 0.5
    s.position = [1.5, -0.25, 0.28]
    s.footPosition2Body = [[0.19, -0.13, -0.28], [0.19, 0.13, -0.28], [-0.19, -0.13, -0.28], [-0.19, 0.13, -0.28]]
    return s


def go1() -> None:
    default = _core.encode_low_cmd(_core.Go1LowCmd(), False)[0]
    stand = _core.encode_low_cmd(servo_command(60.0, 5.0, 1.5), False)[0]
    stand_enc = _core.encode_low_cmd(servo_command(60.0, 5.0, 1.5), True)[0]
    damping = _core.Go1LowCmd()
    for m in damping.motorCmd:
        m.mode = 0x00
    damp = _core.encode_low_cmd(damping, False)[0]
    edge = _core.encode_low_cmd(servo_command(1023.96875, 2047.9375, -128.0), False)[0]
    state = _core.encode_low_state(low_state())
    for name, flags, data in [
        ("cmd_default", 0, default),
        ("cmd_stand", 0, stand),
        ("cmd_stand_encrypted", 0, stand_enc),
        ("cmd_damping", 0, damp),
        ("cmd_edge_gains", 0, edge),
        ("cmd_stand_fixcrc", 1, stand),
        ("cmd_padded", 0, stand + b"\0" * 16),
        ("cmd_short", 0, stand[:-1]),
    ]:
        write("go1_wire", name, bytes([flags]) + data)
        write("go1_emulator", name, bytes([flags]) + data)
    write("go1_emulator", "cmd_stand_fixcrc_encrypted", bytes([3]) + stand)
    write("go1_wire", "state", bytes([0]) + state)
    write("go1_wire", "state_fixcrc", bytes([2]) + state)
    write("go1_wire", "state_padded", bytes([0]) + state + b"\xff" * 9)
    write("go1_wire", "state_bad_level", bytes([0]) + state[:2] + b"\xee" + state[3:])
    # the sport mode: flags bit 3 HighCmd CRC made right (bit 5 encrypted), bit 4 HighState CRC
    walk = _core.Go1HighCmd()
    walk.mode, walk.gaitType, walk.velocity, walk.yawSpeed, walk.bodyHeight = 2, 1, [0.4, -0.1], 0.5, -0.05
    high_cmd = _core.encode_high_cmd(walk)
    hs = high_state()
    high = _core.encode_high_state(hs)
    plain = bytearray(high)
    plain[1083:] = _core.go1_packet_crc(high).to_bytes(4, "little")
    for name, flags, data in [
        ("high_cmd_default", 0, _core.encode_high_cmd(_core.Go1HighCmd())),
        ("high_cmd_walk", 0, high_cmd),
        ("high_cmd_walk_fixcrc", 8, high_cmd),
        ("high_cmd_walk_fixcrc_encrypted", 8 | 32, high_cmd),
        ("high_cmd_padded", 0, high_cmd + b"\0" * 7),
        ("high_cmd_short", 0, high_cmd[:-1]),
        ("high_state", 0, high),
        ("high_state_fixcrc", 16, high),
        ("high_state_plain_crc", 0, bytes(plain)),
        ("high_state_padded", 0, high + b"\xff" * 13),
        ("high_state_short", 0, high[:-3]),
        ("high_state_low_level", 0, high[:2] + b"\xff" + high[3:]),
    ]:
        write("go1_wire", name, bytes([flags]) + data)


def main() -> None:
    # The seeds written here are replaced; regress_* are inputs a fuzzer found (kept as they are).
    for old in CORPUS.rglob("*") if CORPUS.exists() else ():
        if old.is_file() and not old.name.startswith("regress_"):
            old.unlink()
    lcm_commands()
    path_file()
    config()
    go1()
    files = sorted(p for p in CORPUS.rglob("*") if p.is_file())
    total = sum(p.stat().st_size for p in files)
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in files)).hexdigest()[:12]
    print(f"{len(files)} files, {total} bytes in {CORPUS.relative_to(REPO)} (sha256 {digest})")


if __name__ == "__main__":
    main()
