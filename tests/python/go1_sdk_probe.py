"""Drive Unitree's compiled SDK binding over UDP on 127.0.0.1 (test_go1_sdk.py runs this script
inside a private network namespace: quadctl.netns). Data in and out through .npz files.

    go1_sdk_probe.py lowcmd IN.npz OUT.npz     the SDK's LowCmd datagrams (InitCmdData, the fields,
                                               SetSend, Send) for each command of IN, captured by a
                                               socket bound on 127.0.0.1
    go1_sdk_probe.py lowstate IN.npz OUT.npz   each datagram of IN sent to the SDK's port; the Recv
                                               code and every field GetRecv gives afterwards
    go1_sdk_probe.py highcmd IN.npz OUT.npz    as lowcmd, the HighCmd datagrams of a HIGHLEVEL UDP
    go1_sdk_probe.py highstate IN.npz OUT.npz  as lowstate, HighState datagrams to a HIGHLEVEL UDP

The SDK is the reference (docs/go1-protocol.md §15): this script only feeds it and records it.
"""
import socket
import sys
import time

import numpy as np
from unitree_legged_sdk import robot_interface as sdk

SDK_PORT = 8090  # the SDK's local port (the examples' figure)
PEER_PORT = 8007  # the "robot": our socket
HIGH_PEER_PORT = 8082  # the sport mode's port


def lowcmd(inp, out):
    d = dict(np.load(inp))  # read once (an NpzFile re-reads the file on every access)
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", PEER_PORT))
    rx.settimeout(2.0)
    udp = sdk.UDP(0xFF, SDK_PORT, "127.0.0.1", PEER_PORT)
    n = len(d["mode"])
    sent = np.zeros((n, 614), np.uint8)
    for k in range(n):
        cmd = sdk.LowCmd()
        udp.InitCmdData(cmd)
        cmd.head = [int(x) for x in d["head"][k]]
        cmd.levelFlag = int(d["levelFlag"][k])
        cmd.frameReserve = int(d["frameReserve"][k])
        cmd.SN = [int(x) for x in d["SN"][k]]
        cmd.version = [int(x) for x in d["version"][k]]
        cmd.bandWidth = int(d["bandWidth"][k])
        bms = cmd.bms
        bms.off = int(d["bms_off"][k])
        bms.reserve = [int(x) for x in d["bms_reserve"][k]]
        cmd.bms = bms
        cmd.wirelessRemote = [int(x) for x in d["wirelessRemote"][k]]
        cmd.reserve = int(d["reserve"][k])
        motors = cmd.motorCmd
        for i in range(20):
            m = motors[i]
            m.mode = int(d["mode"][k, i])
            m.q = float(d["q"][k, i])  # float32 values: exact through the double
            m.dq = float(d["dq"][k, i])
            m.tau = float(d["tau"][k, i])
            m.Kp = float(d["Kp"][k, i])
            m.Kd = float(d["Kd"][k, i])
            m.reserve = [int(x) for x in d["motor_reserve"][k, i]]
        cmd.motorCmd = motors
        udp.SetSend(cmd)
        if d["encrypt"][k]:
            udp.SetSend("[encryptCRC]")
        if udp.Send() != 614:
            raise SystemExit(f"SDK Send failed on command {k}")
        data, _ = rx.recvfrom(4096)
        if len(data) != 614:
            raise SystemExit(f"command {k}: the SDK sent {len(data)} bytes")
        sent[k] = np.frombuffer(data, np.uint8)
    np.savez(out, sent=sent)


STATE_FIELDS = {  # name: (shape per datagram, dtype)
    "head": ((2,), np.uint8), "levelFlag": ((), np.uint8), "frameReserve": ((), np.uint8),
    "SN": ((2,), np.uint32), "version": ((2,), np.uint32), "bandWidth": ((), np.uint16),
    "quaternion": ((4,), np.float32), "gyroscope": ((3,), np.float32),
    "accelerometer": ((3,), np.float32), "rpy": ((3,), np.float32), "imu_temperature": ((), np.int8),
    "m_mode": ((20,), np.uint8), "m_q": ((20,), np.float32), "m_dq": ((20,), np.float32),
    "m_ddq": ((20,), np.float32), "m_tauEst": ((20,), np.float32), "m_q_raw": ((20,), np.float32),
    "m_dq_raw": ((20,), np.float32), "m_ddq_raw": ((20,), np.float32),
    "m_temperature": ((20,), np.int8), "m_reserve": ((20, 2), np.uint32),
    "version_h": ((), np.uint8), "version_l": ((), np.uint8), "bms_status": ((), np.uint8),
    "SOC": ((), np.uint8), "current": ((), np.int32), "cycle": ((), np.uint16),
    "BQ_NTC": ((2,), np.int8), "MCU_NTC": ((2,), np.int8), "cell_vol": ((10,), np.uint16),
    "footForce": ((4,), np.int16), "footForceEst": ((4,), np.int16), "tick": ((), np.uint32),
    "wirelessRemote": ((40,), np.uint8), "reserve": ((), np.uint32),
}


def record(st, rec, k):
    imu, bms, ms = st.imu, st.bms, st.motorState
    values = {
        "head": st.head, "levelFlag": st.levelFlag, "frameReserve": st.frameReserve, "SN": st.SN,
        "version": st.version, "bandWidth": st.bandWidth, "quaternion": imu.quaternion,
        "gyroscope": imu.gyroscope, "accelerometer": imu.accelerometer, "rpy": imu.rpy,
        "imu_temperature": imu.temperature,
        "m_mode": [m.mode for m in ms], "m_q": [m.q for m in ms], "m_dq": [m.dq for m in ms],
        "m_ddq": [m.ddq for m in ms], "m_tauEst": [m.tauEst for m in ms],
        "m_q_raw": [m.q_raw for m in ms], "m_dq_raw": [m.dq_raw for m in ms],
        "m_ddq_raw": [m.ddq_raw for m in ms], "m_temperature": [m.temperature for m in ms],
        "m_reserve": [m.reserve for m in ms],
        "version_h": bms.version_h, "version_l": bms.version_l, "bms_status": bms.bms_status,
        "SOC": bms.SOC, "current": bms.current, "cycle": bms.cycle, "BQ_NTC": bms.BQ_NTC,
        "MCU_NTC": bms.MCU_NTC, "cell_vol": bms.cell_vol, "footForce": st.footForce,
        "footForceEst": st.footForceEst, "tick": st.tick, "wirelessRemote": st.wirelessRemote,
        "reserve": st.reserve,
    }
    for name, v in values.items():
        rec[name][k] = v


def feed(inp, out, level, peer_port, fields, make_state, record_state, wait):
    """Each datagram of IN to the SDK's port; its Recv code (the first that is not -1, "nothing
    queued", within `wait` seconds; else -1) and the fields GetRecv gives afterwards."""
    d = dict(np.load(inp))
    data, lengths = d["data"], d["lengths"]
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tx.bind(("127.0.0.1", peer_port))
    udp = sdk.UDP(level, SDK_PORT, "127.0.0.1", peer_port)
    n = len(lengths)
    codes = np.zeros(n, np.int32)
    rec = {name: np.zeros((n, *shape), dtype) for name, (shape, dtype) in fields.items()}
    st = make_state()
    for k in range(n):
        tx.sendto(data[k, : lengths[k]].tobytes(), ("127.0.0.1", SDK_PORT))
        deadline = time.monotonic() + wait
        while True:  # the SDK's Recv does not block: -1 until the datagram is there
            codes[k] = udp.Recv()
            if codes[k] != -1 or time.monotonic() > deadline:
                break
            time.sleep(0.0002)
        udp.GetRecv(st)
        record_state(st, rec, k)
    np.savez(out, codes=codes, **rec)


def lowstate(inp, out):
    feed(inp, out, 0xFF, PEER_PORT, STATE_FIELDS, sdk.LowState, record, 2.0)


def highcmd(inp, out):
    d = dict(np.load(inp))
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", HIGH_PEER_PORT))
    rx.settimeout(2.0)
    udp = sdk.UDP(0xEE, SDK_PORT, "127.0.0.1", HIGH_PEER_PORT)
    n = len(d["mode"])
    sent = np.zeros((n, 129), np.uint8)
    for k in range(n):
        cmd = sdk.HighCmd()
        udp.InitCmdData(cmd)
        cmd.head = [int(x) for x in d["head"][k]]
        cmd.levelFlag = int(d["levelFlag"][k])
        cmd.frameReserve = int(d["frameReserve"][k])
        cmd.SN = [int(x) for x in d["SN"][k]]
        cmd.version = [int(x) for x in d["version"][k]]
        cmd.bandWidth = int(d["bandWidth"][k])
        cmd.mode = int(d["mode"][k])
        cmd.gaitType = int(d["gaitType"][k])
        cmd.speedLevel = int(d["speedLevel"][k])
        cmd.footRaiseHeight = float(d["footRaiseHeight"][k])  # float32 values: exact through the double
        cmd.bodyHeight = float(d["bodyHeight"][k])
        cmd.position = [float(x) for x in d["position"][k]]
        cmd.euler = [float(x) for x in d["euler"][k]]
        cmd.velocity = [float(x) for x in d["velocity"][k]]
        cmd.yawSpeed = float(d["yawSpeed"][k])
        bms = cmd.bms
        bms.off = int(d["bms_off"][k])
        bms.reserve = [int(x) for x in d["bms_reserve"][k]]
        cmd.bms = bms
        leds = cmd.led
        for i in range(4):
            leds[i].r, leds[i].g, leds[i].b = (int(x) for x in d["led"][k, i])
        cmd.led = leds
        cmd.wirelessRemote = [int(x) for x in d["wirelessRemote"][k]]
        cmd.reserve = int(d["reserve"][k])
        udp.SetSend(cmd)
        if udp.Send() != 129:
            raise SystemExit(f"SDK Send failed on command {k}")
        data, _ = rx.recvfrom(4096)
        if len(data) != 129:
            raise SystemExit(f"command {k}: the SDK sent {len(data)} bytes")
        sent[k] = np.frombuffer(data, np.uint8)
    np.savez(out, sent=sent)


HIGH_STATE_FIELDS = {  # the LowState's header, imu, motors and bms, then the sport mode's fields
    **{k: v for k, v in STATE_FIELDS.items() if k not in ("tick",)},
    "mode": ((), np.uint8), "progress": ((), np.float32), "gaitType": ((), np.uint8),
    "footRaiseHeight": ((), np.float32), "position": ((3,), np.float32), "bodyHeight": ((), np.float32),
    "velocity": ((3,), np.float32), "yawSpeed": ((), np.float32), "rangeObstacle": ((4,), np.float32),
    "footPosition2Body": ((4, 3), np.float32), "footSpeed2Body": ((4, 3), np.float32),
}


def record_high(st, rec, k):
    imu, bms, ms = st.imu, st.bms, st.motorState
    values = {
        "head": st.head, "levelFlag": st.levelFlag, "frameReserve": st.frameReserve, "SN": st.SN,
        "version": st.version, "bandWidth": st.bandWidth, "quaternion": imu.quaternion,
        "gyroscope": imu.gyroscope, "accelerometer": imu.accelerometer, "rpy": imu.rpy,
        "imu_temperature": imu.temperature,
        "m_mode": [m.mode for m in ms], "m_q": [m.q for m in ms], "m_dq": [m.dq for m in ms],
        "m_ddq": [m.ddq for m in ms], "m_tauEst": [m.tauEst for m in ms],
        "m_q_raw": [m.q_raw for m in ms], "m_dq_raw": [m.dq_raw for m in ms],
        "m_ddq_raw": [m.ddq_raw for m in ms], "m_temperature": [m.temperature for m in ms],
        "m_reserve": [m.reserve for m in ms],
        "version_h": bms.version_h, "version_l": bms.version_l, "bms_status": bms.bms_status,
        "SOC": bms.SOC, "current": bms.current, "cycle": bms.cycle, "BQ_NTC": bms.BQ_NTC,
        "MCU_NTC": bms.MCU_NTC, "cell_vol": bms.cell_vol, "footForce": st.footForce,
        "footForceEst": st.footForceEst, "wirelessRemote": st.wirelessRemote, "reserve": st.reserve,
        "mode": st.mode, "progress": st.progress, "gaitType": st.gaitType,
        "footRaiseHeight": st.footRaiseHeight, "position": st.position, "bodyHeight": st.bodyHeight,
        "velocity": st.velocity, "yawSpeed": st.yawSpeed, "rangeObstacle": st.rangeObstacle,
        "footPosition2Body": [[c.x, c.y, c.z] for c in st.footPosition2Body],
        "footSpeed2Body": [[c.x, c.y, c.z] for c in st.footSpeed2Body],
    }
    for name, v in values.items():
        rec[name][k] = v


def highstate(inp, out):
    # A short wait: a datagram the SDK drops without a code of its own (-1 as "nothing queued")
    # costs this much; on loopback a datagram is there within microseconds.
    feed(inp, out, 0xEE, HIGH_PEER_PORT, HIGH_STATE_FIELDS, sdk.HighState, record_high, 0.3)


if __name__ == "__main__":
    modes = {"lowcmd": lowcmd, "lowstate": lowstate, "highcmd": highcmd, "highstate": highstate}
    modes[sys.argv[1]](sys.argv[2], sys.argv[3])
