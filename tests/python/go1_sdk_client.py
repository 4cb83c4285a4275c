"""A low-level client of the Go1 written with Unitree's own SDK binding (unitree_legged_sdk, the
reference nobody in this project wrote), for tests/python/test_go1_emulator.py. Run it inside the
same private network namespace as `quadctl emulate-go1`, on 127.0.0.1 only.

    python go1_sdk_client.py '{"steps": 100, "mode": "zero", "out": "/tmp/x.jsonl"}'

Per step: SetSend + Send of a LowCmd, then Recv until a datagram is there (the binding's Recv is
non-blocking and returns -1 while nothing has arrived) or `recv_timeout` passes, GetRecv, and one
JSON line {"k", "ret", "sent", "state"} in `out`. Modes:
  zero  InitCmdData's command (servo mode, q = PosStopF, dq = VelStopF, no gains, no torque);
  hold  every motor servoed to `target` (12 angles) with `kp`, `kd`, and the SDK example's hip
        feed-forward (-0.65 N m on FR/RR, +0.65 on FL/RL);
  ramp  the SDK's example_position: `init_steps` zero-torque steps read the start angles, then the
        joints in `joints` go linearly from there to `target` over `ramp_steps` (the others hold
        their start angle), with `kp`, `kd` and the hip feed-forward.
"""
import json
import sys
import time

from unitree_legged_sdk import robot_interface as sdk

LOWLEVEL = 0xFF
POS_STOP_F = 2.146e9
VEL_STOP_F = 16000.0
HIP_FF = [-0.65, 0.65, -0.65, 0.65]  # FR, FL, RR, RL (example_position.cpp)


def state_dict(s):
    return {
        "tick": s.tick,
        "SN": list(s.SN),
        "imu": {"quaternion": list(s.imu.quaternion), "gyroscope": list(s.imu.gyroscope),
                "accelerometer": list(s.imu.accelerometer), "rpy": list(s.imu.rpy),
                "temperature": s.imu.temperature},
        "motors": [{"mode": m.mode, "q": m.q, "dq": m.dq, "ddq": m.ddq, "tauEst": m.tauEst,
                    "temperature": m.temperature} for m in list(s.motorState)[:12]],
        "footForce": list(s.footForce),
        "bms": {"bms_status": s.bms.bms_status, "SOC": s.bms.SOC, "current": s.bms.current,
                "cell_vol": list(s.bms.cell_vol)},
    }


def main():
    cfg = json.loads(sys.argv[1])
    udp = sdk.UDP(LOWLEVEL, cfg.get("local_port", 8090), "127.0.0.1", cfg.get("port", 8007))
    cmd = sdk.LowCmd()
    state = sdk.LowState()
    udp.InitCmdData(cmd)
    mode = cfg.get("mode", "zero")
    kp, kd = cfg.get("kp", 5.0), cfg.get("kd", 1.0)
    target = cfg.get("target")
    joints = cfg.get("joints", list(range(12)))
    init_steps, ramp_steps = cfg.get("init_steps", 10), cfg.get("ramp_steps", 1000)
    timeout = cfg.get("recv_timeout", 0.5)
    q_init = None
    with open(cfg["out"], "w") as out:
        for k in range(cfg["steps"]):
            sent = None
            if mode == "hold" or (mode == "ramp" and k >= init_steps and q_init is not None):
                if mode == "hold":
                    q_des = list(target)
                else:
                    rate = min(1.0, (k - init_steps + 1) / ramp_steps)
                    q_des = [(1 - rate) * q_init[j] + rate * target[j] if j in joints else q_init[j]
                             for j in range(12)]
                for j in range(12):
                    m = cmd.motorCmd[j]
                    m.mode = 0x0A
                    m.q = q_des[j]
                    m.dq = 0.0
                    m.Kp = kp
                    m.Kd = kd
                    m.tau = HIP_FF[j // 3] if j % 3 == 0 else 0.0
                sent = q_des
            udp.SetSend(cmd)
            udp.Send()
            t0 = time.monotonic()
            while True:
                ret = udp.Recv()
                if ret != -1 or time.monotonic() - t0 > timeout:
                    break
                time.sleep(0.0002)
            line = {"k": k, "ret": ret, "sent": sent}
            if ret == 0:
                udp.GetRecv(state)
                line["state"] = state_dict(state)
                if mode == "ramp" and k == init_steps - 1:
                    q_init = [m["q"] for m in line["state"]["motors"]]
            out.write(json.dumps(line) + "\n")


if __name__ == "__main__":
    main()
