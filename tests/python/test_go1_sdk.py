"""Our Go1 wire codec and Safety against Unitree's own compiled SDK binding (docs/go1-protocol.md §15).

The SDK (PyPI unitree-legged-sdk, pinned by hash in tools/requirements-sdk.txt, test-only) is the
reference nobody here wrote:
  a. LowCmd: our encode_low_cmd bytes equal the SDK's SetSend + Send datagram, byte for byte, on
     thousands of random commands and the edge cases; out of range, the SDK wraps and we clamp, so
     our bytes equal the SDK's for the clamped command;
  b. LowState: the SDK accepts our encode_low_state datagrams and GetRecv reads back every field we
     put in; a corrupted or short one is rejected by the SDK and by our decode_low_state;
  c. Safety: our Go1Safety gives the SDK Safety class's codes and commands over long random
     sequences (the power counter carried along);
  d. HighCmd (sport mode): our encode_high_cmd bytes equal the SDK's datagram on random commands
     over every field (any float bit pattern, NaN and infinities included) and the edge values;
  e. HighState: the SDK accepts our encode_high_state datagrams ("encrypted" CRC) and GetRecv
     reads back every field; for mutated datagrams (plain CRC, flipped bytes inside and outside
     the CRC, bad head, short, padded, another level byte) the SDK's Recv code and
     decode_high_state's status agree case by case, with one deliberate exception (another level
     byte with a plain CRC: the SDK takes it, we do not; docs/go1-protocol.md §9.4).
All UDP runs in tests/python/go1_sdk_probe.py inside a private network namespace (quadctl.netns),
on 127.0.0.1 only; data goes through .npz files in tmp_path. Part c needs no network.
"""
import ctypes
import platform
import shutil
import sys

import numpy as np
import pytest

from conftest import REPO, tool_env
from quadctl import _core as q

PROBE = REPO / "tests" / "python" / "go1_sdk_probe.py"
WHEEL_PLATFORM = sys.version_info[:2] == (3, 11) and platform.machine() == "x86_64"  # the pinned wheel

try:
    from unitree_legged_sdk import robot_interface as sdk
except ImportError as e:  # only a platform without the pinned wheel may skip
    if WHEEL_PLATFORM:
        raise ImportError(f"the Go1 SDK reference is not installed ({e}): run tools/setup.sh --test") from e
    pytest.skip(f"Unitree's SDK binding has no pinned wheel for Python {platform.python_version()} on "
                f"{platform.machine()} (tools/requirements-sdk.txt pins cp311 x86_64)", allow_module_level=True)

f32 = np.float32


@pytest.fixture(scope="module")
def netns():
    from quadctl import netns
    assert shutil.which("unshare") is not None, "unshare is needed for the private network namespace"
    ok, why = netns.available()
    assert ok, f"cannot make a private network namespace: {why}"
    return netns


def run_probe(netns, mode, inp, out):
    r = netns.run([sys.executable, str(PROBE), mode, str(inp), str(out)], env=tool_env(), capture_output=True,
                  text=True, timeout=600)
    assert r.returncode == 0, f"probe {mode} failed:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
    return np.load(out)


# ---- a. LowCmd -----------------------------------------------------------------------------------

CMD_FIELDS = ("head", "levelFlag", "frameReserve", "SN", "version", "bandWidth", "bms_off", "bms_reserve",
              "wirelessRemote", "reserve", "mode", "q", "dq", "tau", "Kp", "Kd", "motor_reserve", "encrypt")


def random_commands(rng, n):
    u32 = lambda *shape: rng.integers(0, 2**32, shape, dtype=np.uint64).astype(np.uint32)  # noqa: E731
    d = {
        "head": np.tile(np.array([0xFE, 0xEF], np.uint8), (n, 1)),
        "levelFlag": np.full(n, 0xFF, np.uint8),
        "frameReserve": rng.integers(0, 256, n).astype(np.uint8),
        "SN": u32(n, 2), "version": u32(n, 2),
        "bandWidth": rng.integers(0, 2**16, n).astype(np.uint16),
        "bms_off": rng.integers(0, 0xA5, n).astype(np.uint8),  # 0xA5: an edge case of its own
        "bms_reserve": rng.integers(0, 256, (n, 3)).astype(np.uint8),
        "wirelessRemote": rng.integers(0, 256, (n, 40)).astype(np.uint8),
        "reserve": u32(n),
        "mode": rng.choice(np.array([0x0A, 0x00, 0x0A, 0x08, 0x01], np.uint8), (n, 20)),
        "q": rng.uniform(-3.5, 3.5, (n, 20)).astype(f32),
        "dq": rng.uniform(-40, 40, (n, 20)).astype(f32),
        "tau": rng.uniform(-128, 127.99, (n, 20)).astype(f32),
        "Kp": rng.uniform(0, 1023.9, (n, 20)).astype(f32),
        "Kd": rng.uniform(0, 2047.9, (n, 20)).astype(f32),
        "motor_reserve": u32(n, 20, 3),
        "encrypt": rng.random(n) < 0.1,  # SetSend("[encryptCRC]") after SetSend(cmd)
    }
    stop = rng.random((n, 20))
    d["q"][stop < 0.2] = f32(2.146e9)
    d["dq"][rng.random((n, 20)) < 0.2] = f32(16000.0)
    small = rng.random((n, 20)) < 0.5  # the gains and torques a controller really sends
    d["tau"][small] = rng.uniform(-25, 25, small.sum()).astype(f32)
    d["Kp"][small] = rng.uniform(0, 80, small.sum()).astype(f32)
    d["Kd"][small] = rng.uniform(0, 5, small.sum()).astype(f32)
    exact = rng.random((n, 20)) < 0.1  # on a quantisation step, and zeros
    d["tau"][exact] = (rng.integers(-32768, 32768, exact.sum()) / 256).astype(f32)
    d["Kp"][exact] = 0
    return d


def edge_commands():
    """(command dict of one entry per case, the values we expect in its clamped twin)."""
    cases = [  # (motor, field, value)
        (0, "tau", -128.5), (1, "Kp", 2100.0), (2, "Kd", 4100.0), (3, "Kp", -5.0), (4, "Kd", -1.0),
        (5, "tau", 128.5), (6, "tau", 1e6), (7, "Kp", 1e9), (8, "tau", float("nan")), (9, "Kp", float("nan")),
        (10, "Kd", float("inf")), (11, "tau", float("-inf")), (0, "tau", -128.0), (1, "tau", 127.99609375),
        (2, "Kp", 1023.96875), (3, "Kd", 2047.9375), (4, "Kp", 1024.0), (5, "Kd", 2048.0), (6, "tau", 128.0),
        (7, "tau", -0.65), (8, "Kp", 0.25), (9, "Kd", 0.06), (10, "tau", 0.655),
    ]
    return cases


def clamp(field, v):
    lo, hi = {"tau": (q.WIRE_TAU_MIN, q.WIRE_TAU_MAX), "Kp": (0.0, q.WIRE_KP_MAX), "Kd": (0.0, q.WIRE_KD_MAX)}[field]
    return 0.0 if np.isnan(v) else float(min(max(v, lo), hi))


def one(d, k):
    return {name: d[name][k] for name in CMD_FIELDS}


def stack(entries):
    return {name: np.stack([e[name] for e in entries]) for name in CMD_FIELDS}


def ours(c):
    """Our Go1LowCmd for command entry c; our bytes and clamps."""
    cmd = q.Go1LowCmd()
    cmd.head = c["head"]
    cmd.levelFlag = int(c["levelFlag"])
    cmd.frameReserve = int(c["frameReserve"])
    cmd.SN = c["SN"]
    cmd.version = c["version"]
    cmd.bandWidth = int(c["bandWidth"])
    cmd.bms_off = int(c["bms_off"])
    cmd.bms_reserve = c["bms_reserve"]
    cmd.wirelessRemote = c["wirelessRemote"]
    cmd.reserve = int(c["reserve"])
    for i, m in enumerate(cmd.motorCmd):
        m.mode = int(c["mode"][i])
        m.q, m.dq = float(c["q"][i]), float(c["dq"][i])
        m.tau, m.Kp, m.Kd = float(c["tau"][i]), float(c["Kp"][i]), float(c["Kd"][i])
        m.reserve = c["motor_reserve"][i]
    data, clamps = q.encode_low_cmd(cmd, encrypted_crc=bool(c["encrypt"]))
    return np.frombuffer(data, np.uint8), clamps


def counts(datagram, motor, field):
    off = 22 + 27 * motor + {"tau": 9, "Kp": 11, "Kd": 13}[field]
    return int(datagram[off]) | int(datagram[off + 1]) << 8  # the low 16 bits, unsigned


@pytest.fixture(autouse=True)
def _the_sdks_prints_stay_with_their_test():
    """The SDK's Safety prints "Error: Power Protection." through C stdio, which buffers it until
    the process exits, after pytest's capture: flushed at the end of each test, it is captured with
    the test's own output (shown only if the test fails) instead of burying the summary."""
    yield
    ctypes.CDLL(None).fflush(None)


def test_low_cmd_bytes_equal_the_sdk(netns, tmp_path, rng):
    n_random = 2500
    rand = random_commands(rng, n_random)
    # edge cases: each out-of-range value alone in a zero command, and its clamped twin
    base = one(random_commands(np.random.default_rng(1), 1), 0)
    base.update(encrypt=False, bms_off=np.uint8(0))
    for name in ("tau", "Kp", "Kd"):
        base[name] = np.zeros(20, f32)
    edges, twins = [], []
    for motor, field, value in edge_commands():
        e = {k: np.copy(v) for k, v in base.items()}
        e[field][motor] = value
        t = {k: np.copy(v) for k, v in base.items()}
        t[field][motor] = clamp(field, value)
        edges.append(e)
        twins.append(t)
    battery = {k: np.copy(v) for k, v in base.items()}
    battery["bms_off"] = np.uint8(0xA5)
    entries = [one(rand, k) for k in range(n_random)] + edges + twins + [battery, base]
    inp = tmp_path / "cmds.npz"
    np.savez(inp, **stack(entries))
    sent = run_probe(netns, "lowcmd", inp, tmp_path / "sent.npz")["sent"]
    assert sent.shape == (len(entries), 614)

    # random commands, all in range: our bytes are the SDK's, and nothing was clamped
    compared = mismatches = 0
    clamped = 0
    for k in range(n_random):
        mine, clamps = ours(entries[k])
        compared += mine.size
        mismatches += int(np.count_nonzero(mine != sent[k]))
        clamped += clamps.total()
    n_enc = int(rand["encrypt"].sum())
    # edge cases: ours(out of range) == SDK(clamped twin); the SDK's own bytes wrap
    ne = len(edges)
    edge_compared = edge_mismatches = 0
    for k, (_motor, field, value) in enumerate(edge_commands()):
        mine, clamps = ours(edges[k])
        sdk_twin = sent[n_random + ne + k]
        edge_compared += mine.size
        edge_mismatches += int(np.count_nonzero(mine != sdk_twin))
        out_of_range = np.isnan(value) or clamp(field, value) != value
        assert clamps.total() == (1 if out_of_range else 0), (field, value)
        if not out_of_range:  # in range: the SDK's bytes for the command itself are ours too
            assert np.array_equal(sent[n_random + k], mine), (field, value)
    sdk_edge = sent[n_random: n_random + ne]
    cases = edge_commands()
    wrapped = {(c[1], str(c[2])): counts(sdk_edge[k], c[0], c[1]) for k, c in enumerate(cases)}
    assert wrapped[("tau", "-128.5")] == 0x7F80  # +127.5 N m on a signed reader
    assert wrapped[("Kp", "2100.0")] == 0x0680  # 52 N m/rad
    assert wrapped[("Kd", "4100.0")] == 0x0040  # 4 N m s/rad
    assert wrapped[("Kp", "-5.0")] == 0xFF60  # 2043 N m/rad on an unsigned reader
    assert wrapped[("tau", "128.5")] == 0x8080  # -127.5 N m
    assert wrapped[("Kp", "1024.0")] == 0x8000  # -1024 on a signed reader
    print("\n[go1 sdk] the SDK's own counts for out-of-range values (low 16 bits): " +
          ", ".join(f"{f} {v}: 0x{c:04X}" for (f, v), c in wrapped.items()))
    # the battery: the SDK sends 0xA5 (battery off) as given; we send 0, otherwise the same bytes
    sdk_battery, sdk_base = sent[-2], sent[-1]
    assert sdk_battery[562] == 0xA5
    mine_battery, _ = ours(battery)
    assert mine_battery[562] == 0 and np.array_equal(mine_battery, sdk_base)

    print(f"\n[go1 sdk] LowCmd: {n_random} random commands ({n_enc} with the encrypted CRC): "
          f"{compared} bytes compared, {mismatches} mismatches, {clamped} clamps; "
          f"{ne} edge cases vs the SDK's clamped twins: {edge_compared} bytes, {edge_mismatches} mismatches")
    assert mismatches == 0 and edge_mismatches == 0 and clamped == 0


# ---- b. LowState ---------------------------------------------------------------------------------

def random_state(rng):
    s = q.Go1LowState()
    s.frameReserve = int(rng.integers(0, 256))
    s.SN = rng.integers(0, 2**32, 2, dtype=np.uint64)
    s.version = rng.integers(0, 2**32, 2, dtype=np.uint64)
    s.bandWidth = int(rng.integers(0, 2**16))
    s.imu.quaternion = rng.normal(size=4).astype(f32)
    s.imu.gyroscope = rng.normal(0, 5, 3).astype(f32)
    s.imu.accelerometer = rng.normal(0, 10, 3).astype(f32)
    s.imu.rpy = rng.uniform(-3.2, 3.2, 3).astype(f32)
    s.imu.temperature = int(rng.integers(-128, 128))
    for m in s.motorState:
        m.mode = int(rng.integers(0, 256))
        m.q, m.dq = float(f32(rng.uniform(-3, 3))), float(f32(rng.uniform(-30, 30)))
        m.ddq, m.ddq_raw = float(rng.integers(-32768, 32768)), float(rng.integers(-32768, 32768))
        m.tauEst = float(rng.integers(-32768, 32768)) / 256
        m.q_raw, m.dq_raw = float(f32(rng.normal())), float(f32(rng.normal(0, 10)))
        m.temperature = int(rng.integers(-128, 128))
        m.reserve = rng.integers(0, 2**32, 2, dtype=np.uint64)
    b = s.bms
    b.version_h, b.version_l, b.bms_status, b.SOC = (int(x) for x in rng.integers(0, 256, 4))
    b.current = int(rng.integers(-2**31, 2**31))
    b.cycle = int(rng.integers(0, 2**16))
    b.BQ_NTC = rng.integers(-128, 128, 2)
    b.MCU_NTC = rng.integers(-128, 128, 2)
    b.cell_vol = rng.integers(0, 256, 10) * 32
    s.footForce = rng.integers(-32768, 32768, 4)
    s.footForceEst = rng.integers(-32768, 32768, 4)
    s.tick = int(rng.integers(0, 2**32))
    s.wirelessRemote = rng.integers(0, 256, 40)
    s.reserve = int(rng.integers(0, 2**32))
    return s


def expected_fields(s):
    """What GetRecv should give for our state s (the probe's field names)."""
    ms = s.motorState
    return {
        "head": s.head, "levelFlag": s.levelFlag, "frameReserve": s.frameReserve, "SN": s.SN,
        "version": s.version, "bandWidth": s.bandWidth, "quaternion": s.imu.quaternion,
        "gyroscope": s.imu.gyroscope, "accelerometer": s.imu.accelerometer, "rpy": s.imu.rpy,
        "imu_temperature": s.imu.temperature,
        **{f"m_{f}": [getattr(m, f) for m in ms]
           for f in ("mode", "q", "dq", "ddq", "tauEst", "q_raw", "dq_raw", "ddq_raw", "temperature")},
        "m_reserve": [m.reserve for m in ms],
        **{f: getattr(s.bms, f) for f in ("version_h", "version_l", "bms_status", "SOC", "current", "cycle",
                                          "BQ_NTC", "MCU_NTC", "cell_vol")},
        "footForce": s.footForce, "footForceEst": s.footForceEst, "tick": s.tick,
        "wirelessRemote": s.wirelessRemote, "reserve": s.reserve,
    }


def test_low_state_accepted_and_read_by_the_sdk(netns, tmp_path, rng):
    n_states = 600
    datagrams, kinds, sources = [], [], []  # kinds: good, corrupt, short, padded
    states = []

    def add(data, kind):
        datagrams.append(bytes(data))
        kinds.append(kind)
        sources.append(len(states) - 1)  # the state it was made from

    for k in range(n_states):
        s = random_state(rng)
        states.append(s)
        good = bytearray(q.encode_low_state(s))
        assert q.decode_low_state(bytes(good))[0] == q.WireStatus.Ok
        add(good, "good")
        if k % 5 == 0:  # flip a bit of a motor's q inside the CRC-covered range
            bad = bytearray(good)
            bad[75 + 32 * int(rng.integers(0, 20)) + 1 + int(rng.integers(0, 4))] ^= 1 << int(rng.integers(0, 8))
            add(bad, "corrupt")
        if k % 7 == 0:
            add(good[: int(rng.integers(700, 807))], "short")
        if k % 11 == 0:  # zero-padded to 820 bytes, as some robots send
            states.append(random_state(rng))
            add(q.encode_low_state(states[-1]) + bytes(13), "padded")
    lengths = np.array([len(x) for x in datagrams])
    data = np.zeros((len(datagrams), 820), np.uint8)
    for k, x in enumerate(datagrams):
        data[k, : len(x)] = np.frombuffer(x, np.uint8)
    inp = tmp_path / "states.npz"
    np.savez(inp, data=data, lengths=lengths)
    got = run_probe(netns, "lowstate", inp, tmp_path / "recv.npz")
    codes = got["codes"]

    fields_compared = 0
    last_good = None
    for k, kind in enumerate(kinds):
        if kind in ("good", "padded"):
            assert codes[k] == 0, f"the SDK refused our LowState {k} ({kind}): Recv {codes[k]}"
            last_good = k
            want = expected_fields(states[sources[k]])
        else:
            assert codes[k] == -3, f"the SDK took a {kind} LowState: Recv {codes[k]}"  # its CRC error
            st, _ = q.decode_low_state(datagrams[k])
            assert st == (q.WireStatus.BadCrc if kind == "corrupt" else q.WireStatus.Short)
            want = {name: got[name][last_good] for name in want}  # GetRecv still gives the last good one
        for name, value in want.items():
            a, b = np.asarray(got[name][k]), np.asarray(value).astype(got[name].dtype)
            assert np.array_equal(a, b), f"datagram {k} ({kind}) field {name}: SDK {a} ours {b}"
            fields_compared += a.size
    counts_ = {kind: kinds.count(kind) for kind in ("good", "corrupt", "short", "padded")}
    print(f"\n[go1 sdk] LowState: {counts_} datagrams; {fields_compared} values GetRecv read compared, 0 mismatches")


# ---- c. Safety -----------------------------------------------------------------------------------

LIMITS = [(-1.047, 1.047), (-0.663, 2.966), (-2.721, -0.837)]


def test_safety_equals_the_sdk(rng):
    theirs_cls = lambda: sdk.Safety(sdk.LeggedType.Go1)  # noqa: E731
    steps = tripped = protected = 0
    for seq in range(40):
        theirs, mine = theirs_cls(), q.Go1Safety()
        factor = int(rng.integers(-2, 13))
        limit_w = 1000 * min(max(factor, 1), 10) / 10
        margin = float(rng.choice([0.087, 0.0, 0.2, -0.05, rng.uniform(-0.1, 0.3)]))
        level = rng.uniform(0.7, 1.3)  # this sequence's mean power over the limit
        for step in range(60):
            # a state: angles around the limits (and past them), power around the limit
            st_s, st_o = sdk.LowState(), q.Go1LowState()
            ms_s = st_s.motorState
            power = limit_w * level * rng.uniform(0.8, 1.2)
            share = rng.dirichlet(np.ones(12))
            near = set(rng.choice(20, int(rng.integers(0, 3)), replace=False))  # the others well inside
            for i in range(20):
                lo, hi = LIMITS[i % 3]
                if rng.random() < 0.01:
                    qv = f32(np.nan)
                elif i not in near:
                    qv = f32(rng.uniform(lo + 0.35, hi - 0.35))
                elif rng.random() < 0.5:  # the float neighbours of the trip point
                    edge = f32(hi - margin) if rng.random() < 0.5 else f32(lo + margin)
                    qv = edge
                    for _ in range(int(rng.integers(-2, 3))):
                        qv = np.nextafter(qv, f32(10))
                    for _ in range(int(rng.integers(0, 3))):
                        qv = np.nextafter(qv, f32(-10))
                else:
                    qv = f32(rng.choice([lo, hi]) + rng.normal(0, 0.1))
                tau = f32(int(rng.integers(-8000, 8000)) / 256 or 1 / 256)
                dq = f32(share[i] * power / abs(float(tau)) * rng.choice([-1, 1])) if i < 12 else f32(rng.normal(0, 50))
                ms_s[i].q, ms_s[i].tauEst, ms_s[i].dq = float(qv), float(tau), float(dq)
                m = st_o.motorState[i]
                m.q, m.tauEst, m.dq = float(qv), float(tau), float(dq)
            st_s.motorState = ms_s
            # a command: angles around and beyond the limits, PosStopF sometimes
            c_s, c_o = sdk.LowCmd(), q.Go1LowCmd()
            mc_s = c_s.motorCmd
            for i in range(20):
                lo, hi = LIMITS[i % 3]
                qv = f32(2.146e9) if rng.random() < 0.1 else f32(rng.uniform(lo - 0.5, hi + 0.5))
                mode = int(rng.choice([0x0A, 0x00]))
                vals = dict(mode=mode, q=float(qv), dq=float(f32(rng.normal(0, 5))), tau=float(f32(rng.normal())),
                            Kp=float(f32(rng.uniform(0, 50))), Kd=float(f32(rng.uniform(0, 3))))
                for k, v in vals.items():
                    setattr(mc_s[i], k, v)
                    setattr(c_o.motorCmd[i], k, v)
            c_s.motorCmd = mc_s
            which = step % 3  # the three checks in turn, each on a fresh command
            if which == 0:
                theirs.PositionLimit(c_s)
                mine.position_limit(c_o)
                r_s = r_o = None
            elif which == 1:
                r_s, r_o = theirs.PowerProtect(c_s, st_s, factor), mine.power_protect(c_o, st_o, factor)
                tripped += r_o == -1
            else:
                r_s, r_o = theirs.PositionProtect(c_s, st_s, margin), mine.position_protect(c_o, st_o, margin)
                protected += r_o == -1
            assert r_s == r_o, f"sequence {seq} step {step}: SDK {r_s}, ours {r_o}"
            for i in range(20):
                a, b = c_s.motorCmd[i], c_o.motorCmd[i]
                for k in ("mode", "q", "dq", "tau", "Kp", "Kd"):
                    x, y = getattr(a, k), getattr(b, k)
                    assert x == y or (np.isnan(x) and np.isnan(y)), f"seq {seq} step {step} motor {i} {k}: {x} {y}"
            steps += 1
    # the sequences reached both outcomes of both protections
    assert 0 < tripped < steps // 3 and 0 < protected < steps // 3
    print(f"\n[go1 sdk] Safety: {steps} steps in 40 sequences equal the SDK "
          f"(PowerProtect -1 on {tripped}, PositionProtect -1 on {protected})")


def test_power_protect_counter_on_long_sequences(rng):
    """The counter driven up and down around the trip point by runs of over- and under-limit calls."""
    theirs, mine = sdk.Safety(sdk.LeggedType.Go1), q.Go1Safety()
    codes = []
    over = True
    for step in range(2000):
        if rng.random() < 0.15:
            over = not over
        st_s, st_o = sdk.LowState(), q.Go1LowState()
        i = int(rng.integers(0, 12))
        dq = float(f32(100 * (rng.uniform(1.0, 1.1) if over else rng.uniform(0.9, 1.0))))
        ms = st_s.motorState
        ms[i].tauEst, ms[i].dq = 1.0, dq
        st_s.motorState = ms
        st_o.motorState[i].tauEst, st_o.motorState[i].dq = 1.0, dq
        c_s, c_o = sdk.LowCmd(), q.Go1LowCmd()
        mc = c_s.motorCmd
        for m in mc:
            m.mode = 0x0A
        c_s.motorCmd = mc
        r_s, r_o = theirs.PowerProtect(c_s, st_s, 1), mine.power_protect(c_o, st_o, 1)
        assert r_s == r_o, f"step {step}"
        assert [m.mode for m in c_s.motorCmd] == [m.mode for m in c_o.motorCmd], f"step {step}"
        codes.append(r_o)
    assert codes.count(-1) > 50 and codes.count(1) > 50


# ---- d. HighCmd (sport mode) ---------------------------------------------------------------------

F32_SPECIALS = np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 3.4028235e38, -3.4028235e38, 1e-45, -1e-45,
                         1.1754944e-38, 2.146e9, 16000.0, 1.5, -1.1, 4.0, -0.13, 0.03], f32)


def random_f32(rng, shape):
    """Float32s a field may carry: plausible values, any bit pattern (signalling NaNs made quiet: a
    float -> double conversion on the way through Python would quiet them) and the specials."""
    shape = (shape,) if isinstance(shape, int) else shape
    out = rng.uniform(-5, 5, shape).astype(f32)
    bits = rng.integers(0, 2**32, shape, dtype=np.uint64).astype(np.uint32)
    nan = (bits & 0x7F800000) == 0x7F800000
    bits[nan & ((bits & 0x007FFFFF) != 0)] |= 0x00400000
    pick = rng.random(shape)
    out[pick < 0.25] = bits.view(f32)[pick < 0.25]
    special = pick > 0.85
    out[special] = rng.choice(F32_SPECIALS, int(special.sum()))
    return out


def f32_bits(x):
    return np.ascontiguousarray(np.asarray(x, f32)).view(np.uint32)


HIGH_CMD_FIELDS = ("head", "levelFlag", "frameReserve", "SN", "version", "bandWidth", "mode", "gaitType",
                   "speedLevel", "footRaiseHeight", "bodyHeight", "position", "euler", "velocity", "yawSpeed",
                   "bms_off", "bms_reserve", "led", "wirelessRemote", "reserve")


def random_high_commands(rng, n):
    u32 = lambda *shape: rng.integers(0, 2**32, shape, dtype=np.uint64).astype(np.uint32)  # noqa: E731
    u8 = lambda *shape: rng.integers(0, 256, shape).astype(np.uint8)  # noqa: E731
    d = {
        "head": np.tile(np.array([0xFE, 0xEF], np.uint8), (n, 1)),
        "levelFlag": np.full(n, 0xEE, np.uint8),
        "frameReserve": u8(n), "SN": u32(n, 2), "version": u32(n, 2),
        "bandWidth": rng.integers(0, 2**16, n).astype(np.uint16),
        "mode": rng.choice(np.array([0, 1, 2, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 255], np.uint8), n),
        "gaitType": rng.choice(np.array([0, 1, 2, 3, 4, 5, 255], np.uint8), n),
        "speedLevel": u8(n),
        "footRaiseHeight": random_f32(rng, n), "bodyHeight": random_f32(rng, n),
        "position": random_f32(rng, (n, 2)), "euler": random_f32(rng, (n, 3)),
        "velocity": random_f32(rng, (n, 2)), "yawSpeed": random_f32(rng, n),
        "bms_off": rng.integers(0, 0xA5, n).astype(np.uint8),  # 0xA5: an edge case of its own
        "bms_reserve": u8(n, 3), "led": u8(n, 4, 3), "wirelessRemote": u8(n, 40), "reserve": u32(n),
    }
    # edge values of the integer fields in a few commands
    d["frameReserve"][:2], d["bandWidth"][:2], d["reserve"][:2] = (0, 255), (0, 65535), (0, 2**32 - 1)
    d["SN"][:2], d["version"][:2] = [[0, 0], [2**32 - 1] * 2], [[0, 0], [2**32 - 1] * 2]
    d["bms_off"][2] = 0xA4
    d["levelFlag"][3], d["head"][4] = 0x00, (0x00, 0x00)  # the SDK sends what InitCmdData was overwritten with
    return d


def our_high_cmd(c):
    cmd = q.Go1HighCmd()
    for name in HIGH_CMD_FIELDS:
        v = c[name]
        setattr(cmd, name, int(v) if v.ndim == 0 and v.dtype.kind == "u" else (float(v) if v.ndim == 0 else v))
    return cmd


def test_high_cmd_bytes_equal_the_sdk(netns, tmp_path, rng):
    n = 500
    d = random_high_commands(rng, n)
    zero = {name: np.zeros_like(v[0]) for name, v in d.items()}
    zero.update(head=np.array([0xFE, 0xEF], np.uint8), levelFlag=np.uint8(0xEE))
    battery = dict(zero, bms_off=np.uint8(0xA5))
    entries = [{name: d[name][k] for name in HIGH_CMD_FIELDS} for k in range(n)] + [zero, battery]
    inp = tmp_path / "high_cmds.npz"
    np.savez(inp, **{name: np.stack([e[name] for e in entries]) for name in HIGH_CMD_FIELDS})
    sent = run_probe(netns, "highcmd", inp, tmp_path / "high_sent.npz")["sent"]
    assert sent.shape == (len(entries), 129)

    compared = mismatches = 0
    first_mismatch = None
    for k in range(n):
        mine = np.frombuffer(q.encode_high_cmd(our_high_cmd(entries[k])), np.uint8)
        compared += mine.size
        bad = np.flatnonzero(mine != sent[k])
        mismatches += bad.size
        if bad.size and first_mismatch is None:
            first_mismatch = f"command {k}: bytes {bad.tolist()} differ: SDK {sent[k][bad]} ours {mine[bad]}"
        # and the robot's side reads the SDK's datagram back into the same fields
        st, back = q.decode_high_cmd(sent[k].tobytes())
        if entries[k]["head"].tolist() == [0xFE, 0xEF] and entries[k]["levelFlag"] == 0xEE:
            assert st == q.WireStatus.Ok
            assert np.array_equal(np.frombuffer(q.encode_high_cmd(back), np.uint8), sent[k])
        else:
            assert st in (q.WireStatus.BadHead, q.WireStatus.BadLevel)
    # the test vector: InitCmdData on a zeroed HighCmd, CRC 0xD8FC0F0B at 125
    assert sent[-2][125:].tobytes() == bytes.fromhex("0b0ffcd8")
    assert np.frombuffer(q.encode_high_cmd(q.Go1HighCmd()), np.uint8).tobytes() == sent[-2].tobytes()
    # the battery: the SDK sends 0xA5 (battery off) as given; we send 0, otherwise the same bytes
    assert sent[-1][65] == 0xA5
    mine_battery = np.frombuffer(q.encode_high_cmd(our_high_cmd(battery)), np.uint8)
    assert mine_battery[65] == 0 and np.array_equal(mine_battery, sent[-2])
    nonfinite = sum(int(np.count_nonzero(~np.isfinite(d[f]))) for f in
                    ("footRaiseHeight", "bodyHeight", "position", "euler", "velocity", "yawSpeed"))
    print(f"\n[go1 sdk] HighCmd: {n} random commands ({nonfinite} non-finite floats among them) + the "
          f"InitCmdData vector + bms_off 0xA5: {compared} bytes compared, {mismatches} mismatches")
    assert mismatches == 0, first_mismatch


# ---- e. HighState (sport mode): accepted, read, rejected as the SDK ------------------------------

def random_high_state(rng):
    s = q.Go1HighState()
    s.frameReserve = int(rng.integers(0, 256))
    s.SN = rng.integers(0, 2**32, 2, dtype=np.uint64)
    s.version = rng.integers(0, 2**32, 2, dtype=np.uint64)
    s.bandWidth = int(rng.integers(0, 2**16))
    s.imu.quaternion, s.imu.gyroscope = random_f32(rng, 4), random_f32(rng, 3)
    s.imu.accelerometer, s.imu.rpy = random_f32(rng, 3), random_f32(rng, 3)
    s.imu.temperature = int(rng.integers(-128, 128))
    for m in s.motorState:
        m.mode = int(rng.integers(0, 256))
        m.q, m.dq, m.ddq, m.tauEst, m.q_raw, m.dq_raw, m.ddq_raw = (float(x) for x in random_f32(rng, 7))
        m.temperature = int(rng.integers(-128, 128))
        m.reserve = rng.integers(0, 2**32, 2, dtype=np.uint64)
    b = s.bms
    b.version_h, b.version_l, b.bms_status, b.SOC = (int(x) for x in rng.integers(0, 256, 4))
    b.current = int(rng.integers(-2**31, 2**31))
    b.cycle = int(rng.integers(0, 2**16))
    b.BQ_NTC, b.MCU_NTC = rng.integers(-128, 128, 2), rng.integers(-128, 128, 2)
    b.cell_vol = rng.integers(0, 2**16, 10)  # any u16 on this wire (LowState: bytes x 32)
    s.footForce, s.footForceEst = rng.integers(-32768, 32768, 4), rng.integers(-32768, 32768, 4)
    s.mode = int(rng.choice([0, 1, 2, 5, 6, 7, 8, int(rng.integers(0, 256))]))
    s.progress = float(random_f32(rng, 1)[0])
    s.gaitType = int(rng.integers(0, 256))
    s.footRaiseHeight, s.bodyHeight, s.yawSpeed = (float(x) for x in random_f32(rng, 3))
    s.position, s.velocity = random_f32(rng, 3), random_f32(rng, 3)
    s.rangeObstacle = random_f32(rng, 4)
    s.footPosition2Body, s.footSpeed2Body = random_f32(rng, (4, 3)), random_f32(rng, (4, 3))
    s.wirelessRemote = rng.integers(0, 256, 40)
    s.reserve = int(rng.integers(0, 2**32))
    return s


def high_fields(s):
    """The probe's HIGH_STATE_FIELDS of our Go1HighState s."""
    ms = s.motorState
    return {
        "head": s.head, "levelFlag": s.levelFlag, "frameReserve": s.frameReserve, "SN": s.SN,
        "version": s.version, "bandWidth": s.bandWidth, "quaternion": s.imu.quaternion,
        "gyroscope": s.imu.gyroscope, "accelerometer": s.imu.accelerometer, "rpy": s.imu.rpy,
        "imu_temperature": s.imu.temperature,
        **{f"m_{f}": [getattr(m, f) for m in ms]
           for f in ("mode", "q", "dq", "ddq", "tauEst", "q_raw", "dq_raw", "ddq_raw", "temperature")},
        "m_reserve": [m.reserve for m in ms],
        **{f: getattr(s.bms, f) for f in ("version_h", "version_l", "bms_status", "SOC", "current", "cycle",
                                          "BQ_NTC", "MCU_NTC", "cell_vol")},
        **{f: getattr(s, f) for f in ("footForce", "footForceEst", "wirelessRemote", "reserve", "mode", "progress",
                                      "gaitType", "footRaiseHeight", "position", "bodyHeight", "velocity",
                                      "yawSpeed", "rangeObstacle", "footPosition2Body", "footSpeed2Body")},
    }


def same_value(sdk_value, ours_value, dtype):
    """Equal, floats bit for bit (NaN, -0.0)."""
    if dtype == np.float32:
        return np.array_equal(f32_bits(sdk_value), f32_bits(np.asarray(ours_value, np.float64)))
    return np.array_equal(np.asarray(sdk_value), np.asarray(ours_value).astype(dtype))


def with_crc(data, encrypted):
    """data (>= 1087 bytes) with the CRC of its first 1087 bytes made right, in the given form."""
    out = bytearray(data)
    crc = q.go1_packet_crc(bytes(out[:1087]))
    out[1083:1087] = int(q.go1_encrypt_crc(crc) if encrypted else crc).to_bytes(4, "little")
    return bytes(out)


def test_high_state_accepted_read_and_rejected_as_the_sdk(netns, tmp_path, rng):
    n_states = 300
    datagrams, kinds, sources, states = [], [], [], []

    def add(data, kind):
        datagrams.append(bytes(data))
        kinds.append(kind)
        sources.append(len(states) - 1)

    for k in range(n_states):
        s = random_high_state(rng)
        states.append(s)
        good = q.encode_high_state(s)
        assert len(good) == 1087 and q.decode_high_state(good)[0] == q.WireStatus.Ok
        add(good, "good")
        case = k % 10
        if case == 0:
            add(with_crc(good, encrypted=False), "plain_crc")
        elif case == 1:  # one byte of the CRC-covered range after the head
            bad = bytearray(good)
            bad[int(rng.integers(2, 1080))] ^= int(rng.integers(1, 256))
            add(bad, "flipped_covered")
        elif case == 2:  # one byte of the stored CRC
            bad = bytearray(good)
            bad[int(rng.integers(1083, 1087))] ^= int(rng.integers(1, 256))
            add(bad, "flipped_crc")
        elif case == 3 and k < 120:  # the head, with the CRC made right for it
            bad = bytearray(good)
            bad[int(rng.integers(0, 2))] ^= int(rng.integers(1, 256))
            add(with_crc(bad, encrypted=True), "bad_head")
        elif case == 4:
            add(good[: int(rng.choice([2, 3, 22, 129, 614, 807, 1000, 1079, 1083, 1086, rng.integers(2, 1087)]))],
                "short")
        elif case == 5:  # another level byte, the CRC right in either form
            bad = bytearray(good)
            bad[2] = int(rng.choice([0xFF, 0x00, 0xF0, int(rng.integers(0, 0xEE))]))
            add(with_crc(bad, encrypted=bool(k % 20 < 10)), "level_encrypted" if k % 20 < 10 else "level_plain")
        elif case == 6:  # bytes 1080-1082 (reserve's upper three): outside the CRC
            bad = bytearray(good)
            bad[int(rng.integers(1080, 1083))] ^= int(rng.integers(1, 256))
            add(bad, "flipped_uncovered")
        elif case == 7:
            add(good + rng.integers(0, 256, int(rng.integers(1, 200))).astype(np.uint8).tobytes(), "padded")
    for tiny in (b"", b"\xfe"):  # too short to hold the head
        add(tiny, "short")
    lengths = np.array([len(x) for x in datagrams])
    data = np.zeros((len(datagrams), int(lengths.max())), np.uint8)
    for k, x in enumerate(datagrams):
        data[k, : len(x)] = np.frombuffer(x, np.uint8)
    inp = tmp_path / "high_states.npz"
    np.savez(inp, data=data, lengths=lengths)
    got = run_probe(netns, "highstate", inp, tmp_path / "high_recv.npz")
    codes = got["codes"]

    names = list(high_fields(states[0]))
    dtypes = {name: got[name].dtype for name in names}
    sdk_codes = {}  # kind -> {Recv code: count}
    ours_status = {}  # kind -> {status: count}
    fields_compared = 0
    last_accepted = None
    for k, kind in enumerate(kinds):
        st, decoded = q.decode_high_state(datagrams[k])
        c = sdk_codes.setdefault(kind, {})
        c[int(codes[k])] = c.get(int(codes[k]), 0) + 1
        o = ours_status.setdefault(kind, {})
        o[q.wire_status_name(st)] = o.get(q.wire_status_name(st), 0) + 1
        sdk_ok = codes[k] == 0
        if kind == "level_plain":
            # The SDK's one laxity: the level byte only picks the CRC form, so a datagram with another
            # level and a plain CRC is taken as a HighState. We refuse it (BadLevel), deliberately.
            assert sdk_ok and st == q.WireStatus.BadLevel, f"datagram {k} ({kind}): Recv {codes[k]}, ours {st}"
            want = dict(high_fields(states[sources[k]]), levelFlag=datagrams[k][2])
        else:
            assert sdk_ok == (st == q.WireStatus.Ok), f"datagram {k} ({kind}): SDK Recv {codes[k]}, ours {st}"
            want = high_fields(decoded) if sdk_ok else {name: got[name][last_accepted] for name in names}
        if kind in ("good", "padded"):
            assert sdk_ok, f"the SDK refused our HighState {k} ({kind}): Recv {codes[k]}"
            ours_fields = high_fields(states[sources[k]])  # what we encoded, read back by the SDK
            for name in names:
                assert same_value(got[name][k], ours_fields[name], dtypes[name]), f"{k} ({kind}) {name}"
        if sdk_ok:
            last_accepted = k
        for name in names:
            assert same_value(got[name][k], want[name], dtypes[name]), \
                f"datagram {k} ({kind}) field {name}: SDK {got[name][k]}, ours {want[name]}"
            fields_compared += got[name][k].size
    # what the SDK does with each (docs/go1-protocol.md §9.2): -3 is its CRC error, -1 "nothing
    # queued" (the datagram dropped without a count of its own)
    expected_codes = {"good": {0}, "padded": {0}, "flipped_uncovered": {0}, "level_plain": {0},
                      "plain_crc": {-3}, "flipped_covered": {-3}, "flipped_crc": {-3}, "level_encrypted": {-3},
                      "bad_head": {-1}, "short": {-3, -1}}
    for kind, seen in sdk_codes.items():
        assert set(seen) <= expected_codes[kind], f"{kind}: the SDK's Recv codes {seen}"
    for k, kind in enumerate(kinds):
        if kind == "short":  # -1 exactly when the head is not there
            assert codes[k] == (-1 if len(datagrams[k]) < 2 else -3), (len(datagrams[k]), codes[k])
    print(f"\n[go1 sdk] HighState: {len(datagrams)} datagrams from {n_states} random states; "
          f"{fields_compared} values GetRecv read compared with ours, 0 mismatches")
    for kind in sdk_codes:
        print(f"  {kind:18s} {sum(sdk_codes[kind].values()):4d}: SDK Recv {sdk_codes[kind]}, ours {ours_status[kind]}")
