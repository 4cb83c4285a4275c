"""A high-level (sport mode) client of the Go1 written with Unitree's own SDK binding
(unitree_legged_sdk), for tests/python/test_go1_emulator.py. Run it inside the same private network
namespace as `quadctl emulate-go1 --level high`, on 127.0.0.1 only.

    python go1_sdk_high_client.py '{"phases": [{"steps": 1500, "mode": 0}, ...], "out": "/tmp/x.jsonl"}'

As the SDK's example_walk: per step a zeroed HighCmd (InitCmdData) with the phase's mode, gaitType,
velocity and yawSpeed, SetSend + Send, then Recv until a datagram is there (the binding's Recv is
non-blocking and returns -1 while nothing has arrived) or `recv_timeout` passes, GetRecv, and one
JSON line {"k", "ret", "state"} in `out` (every step; the state only when ret is 0).
"""
import json
import sys
import time

from unitree_legged_sdk import robot_interface as sdk

HIGHLEVEL = 0xEE


def state_dict(s):
    return {
        "mode": s.mode,
        "gaitType": s.gaitType,
        "position": list(s.position),
        "velocity": list(s.velocity),
        "yawSpeed": s.yawSpeed,
        "bodyHeight": s.bodyHeight,
        "quaternion": list(s.imu.quaternion),
        "gyroscope": list(s.imu.gyroscope),
        "footForce": list(s.footForce),
        "motor_modes": [m.mode for m in list(s.motorState)[:12]],
        "q": [m.q for m in list(s.motorState)[:12]],
    }


def main():
    cfg = json.loads(sys.argv[1])
    udp = sdk.UDP(HIGHLEVEL, cfg.get("local_port", 8090), "127.0.0.1", cfg.get("port", 8082))
    state = sdk.HighState()
    timeout = cfg.get("recv_timeout", 0.5)
    k = 0
    with open(cfg["out"], "w") as out:
        for phase in cfg["phases"]:
            for _ in range(phase["steps"]):
                cmd = sdk.HighCmd()
                udp.InitCmdData(cmd)
                cmd.mode = phase.get("mode", 0)
                cmd.gaitType = phase.get("gaitType", 0)
                cmd.velocity = phase.get("velocity", [0.0, 0.0])
                cmd.yawSpeed = phase.get("yawSpeed", 0.0)
                udp.SetSend(cmd)
                udp.Send()
                t0 = time.monotonic()
                while True:
                    ret = udp.Recv()
                    if ret != -1 or time.monotonic() - t0 > timeout:
                        break
                    time.sleep(0.0002)
                line = {"k": k, "ret": ret}
                if ret == 0:
                    udp.GetRecv(state)
                    line["state"] = state_dict(state)
                out.write(json.dumps(line) + "\n")
                k += 1


if __name__ == "__main__":
    main()
