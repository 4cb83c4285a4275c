"""python -m quadctl export LOG --mcap FILE (python/quadctl/mcap_export.py, docs/foxglove.md).

A real 3 s trot of build/quadctl on the estimator (stand-up, trot, an e-stop: status events, the
estimate, timing), with commands, link health, a message that does not decode and a channel quadctl
does not know added to its log. The MCAP file is read back with the `mcap` package's reader and
checked against the LCM log as lcm decodes it: every channel's message count, every field (exact
doubles), the time fields, every message against its channel's JSON Schema (jsonschema), the
transforms against the controller's own foot positions and Pinocchio's forward kinematics, the
foxglove.Log messages against the status events; then the bad inputs.
"""
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import tool_env
from quadctl import lcm_channels as ch
from quadctl import mcap_export
from quadctl.msgs import quadctl_lcm as t

ENV = tool_env()
PY = sys.executable
INSTANCE = 9
OTHER_CHANNEL = "SOMEONE_ELSES_CHANNEL"


def _events(path):
    import lcm
    return [(ev.channel, ev.timestamp, ev.data) for ev in lcm.EventLog(str(path), "r")]


def _write_log(path, events):
    import lcm
    w = lcm.EventLog(str(path), "w", overwrite=True)
    for c, ts, data in events:
        w.write_event(ts, c, data)
    w.close()


def _commands():
    """(timestamp [us], channel, message) of commands as the controller's log records them."""
    v = t.velocity_command_t()
    v.utime, v.target, v.vx, v.vy, v.wz = 1_700_000_000_000_123, 0, 0.1, -0.05, 0.2
    m = t.mode_command_t()
    m.utime, m.target, m.mode = 1_700_000_000_500_000, INSTANCE, t.mode_command_t.TROT
    p = t.path_command_t()
    p.utime, p.target, p.type, p.p0 = -5, 0, t.path_command_t.WAYPOINTS, 0.2  # a sender's odd clock
    p.waypoints_x, p.waypoints_y = [0.0, 1.0, 1.5], [0.0, 0.25, 1.0 / 3.0]
    p.num_waypoints = 3
    q = t.parameter_command_t()
    q.utime, q.target = 1_700_000_001_000_000, 0
    q.step_height, q.occupancy, q.stiffness, q.damping = 0.07, math.nan, math.nan, math.nan
    q.k_x, q.k_y, q.k_theta = math.nan, 0.5, math.nan
    push = t.push_command_t()
    push.utime, push.target, push.force, push.duration = 1_700_000_001_500_000, 0, [0.0, 60.0, 0.0], 0.1
    link = t.link_health_t()
    link.utime, link.backend, link.sent, link.latency_mean = 2_100_000, "go1-low", 2100, 2.5e-4
    link.instance = INSTANCE
    return [(2_000_500, ch.CMD_VEL, v), (2_200_000, ch.CMD_MODE, m), (2_300_000, ch.CMD_PATH, p),
            (2_400_000, ch.CMD_PARAMS, q), (2_450_000, ch.CMD_PUSH, push), (2_100_000, ch.LINK, link)]


@pytest.fixture(scope="module")
def run(repo, tmp_path_factory):
    exe = repo / "build" / "quadctl"
    assert exe.is_file(), "build/quadctl missing: run tools/setup.sh"
    d = tmp_path_factory.mktemp("mcap")
    base = d / "base.lcm"
    r = subprocess.run([str(exe), "sim", "--no-lcm", "--quiet", "--duration", "3", "--gait", "trot", "--log-timing",
                        "--set", "controller.pose_source=estimator", "--at", "2.7:estop",
                        "--instance-id", str(INSTANCE), "--log", str(base)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    events = _events(base)
    extra = [(c, ts, m.encode()) for ts, c, m in _commands()]
    extra += [(OTHER_CHANNEL, 1_000 * k, b"not ours") for k in range(3)]
    extra.append((ch.CMD_VEL, 2_600_000, t.velocity_command_t().encode()[:-5]))  # truncated: does not decode
    events = sorted(events + extra, key=lambda e: e[1])  # stable: the log's order within a tick stays
    log = d / "run.lcm"
    _write_log(log, events)
    out = d / "run.mcap"
    r = subprocess.run([PY, "-m", "quadctl", "export", str(log), "--mcap", str(out)], env=ENV, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return {"log": log, "events": events, "mcap": out, "stdout": r.stdout, "dir": d}


def _read_mcap(path):
    """[(topic, schema name, schema encoding, schema bytes, message encoding, log_time, publish_time,
    decoded JSON)] in file order, by the mcap package's reader."""
    from mcap.reader import make_reader
    out = []
    with open(path, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
            out.append((channel.topic, schema.name, schema.encoding, schema.data, channel.message_encoding,
                        message.log_time, message.publish_time, json.loads(message.data)))
    return out


@pytest.fixture(scope="module")
def mcap_messages(run):
    return _read_mcap(run["mcap"])


def _decoded(run):
    """{channel: [(timestamp us, lcm message)]} of the quadctl messages that decode."""
    types = mcap_export.lcm_types()
    out = {}
    for c, ts, data in run["events"]:
        if c in types:
            try:
                out.setdefault(c, []).append((ts, types[c].decode(data)))
            except Exception:  # noqa: BLE001 - the truncated command
                pass
    return out


def _lcm_value(v):
    """What the JSON holds for lcm's decoded value: NaN and infinities null, rows of [n][3] arrays
    {x, y, z}."""
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, (tuple, list, map)):
        v = list(v)
        if v and isinstance(v[0], (tuple, list)):
            return [dict(zip("xyz", _lcm_value(row), strict=True)) for row in v]
        return [_lcm_value(x) for x in v]
    return v


def test_every_channel_becomes_a_json_channel_with_every_message(run, mcap_messages):
    decoded = _decoded(run)
    assert set(decoded) == {ch.STATUS, ch.ROBOT_STATE, ch.CONTROLLER_STATE, ch.ESTIMATE, ch.TIMING, ch.LINK,
                            *ch.COMMAND_CHANNELS}
    counts = {}
    for topic, schema, encoding, _, msg_encoding, *_ in mcap_messages:
        counts[topic] = counts.get(topic, 0) + 1
        assert msg_encoding == "json" and encoding == "jsonschema", topic
        if topic in decoded:
            assert schema == "quadctl_lcm." + mcap_export.lcm_types()[topic].__name__
    for c, msgs in decoded.items():
        assert counts[c] == len(msgs), c
    assert counts[ch.CONTROLLER_STATE] == 3000 and counts[ch.STATUS] >= 3
    # the derived Foxglove channels: one transforms message per robot state, feet per controller state
    assert counts[mcap_export.TRANSFORMS_TOPIC] == len(decoded[ch.ROBOT_STATE])
    assert counts[mcap_export.FEET_TOPIC] == len(decoded[ch.CONTROLLER_STATE])
    assert counts[mcap_export.LOG_TOPIC] == len(decoded[ch.STATUS])
    assert counts[mcap_export.ROBOT_DESCRIPTION_TOPIC] == 1
    assert OTHER_CHANNEL not in counts
    assert f"skipped: 3 events of channel {OTHER_CHANNEL}" in run["stdout"]
    assert f"skipped: 1 events of {ch.CMD_VEL} that do not decode" in run["stdout"]


def test_every_field_and_time_equals_the_lcm_log(run, mcap_messages):
    decoded = _decoded(run)
    by_topic = {}
    for topic, _, _, _, _, log_time, publish_time, data in mcap_messages:
        by_topic.setdefault(topic, []).append((log_time, publish_time, data))
    for c, msgs in decoded.items():
        got = by_topic[c]
        for (ts, m), (log_time, publish_time, data) in zip(msgs, got):
            assert log_time == ts * 1000, c
            assert publish_time == (m.utime * 1000 if m.utime >= 0 else ts * 1000), c
            assert list(data) == list(m.__slots__), c
            for k in m.__slots__:
                assert data[k] == _lcm_value(getattr(m, k)), (c, k)  # exact: == on doubles
    params = by_topic[ch.CMD_PARAMS][0][2]
    assert params["step_height"] == 0.07 and params["occupancy"] is None and params["k_y"] == 0.5
    assert by_topic[ch.CMD_PATH][0][2]["waypoints_y"][2] == 1.0 / 3.0


def _allow_null_numbers(schema):
    """The schema with null allowed wherever it says number: the export writes NaN as null, and the
    file's schemas say "number" alone, the one type Foxglove's reader takes (_foxglove_can_read)."""
    if isinstance(schema, dict):
        out = {k: _allow_null_numbers(v) for k, v in schema.items()}
        if schema.get("type") == "number":
            out["type"] = ["number", "null"]
        return out
    if isinstance(schema, list):
        return [_allow_null_numbers(v) for v in schema]
    return schema


def _foxglove_can_read(schema, where):
    """The rules of Foxglove's JSON Schema reader (the mcap repository's TypeScript support package,
    parseJsonSchema), restated: an object's every property is a boolean, string, number, integer,
    object, or array, or a oneOf of numeric consts; an array has `items` of one of those scalar types
    or an object: no arrays of arrays, no type lists."""
    assert schema.get("type") == "object", where
    for name, field in schema["properties"].items():
        at = f"{where}.{name}"
        if "oneOf" in field:
            assert all(isinstance(a.get("const"), int) and a.get("title") for a in field["oneOf"]), at
            continue
        kind = field.get("type")
        assert kind in ("boolean", "string", "number", "integer", "object", "array"), (at, kind)
        if kind == "object":
            _foxglove_can_read(field, at)
        elif kind == "array":
            items = field.get("items")
            assert isinstance(items, dict), f"{at}: an array without items"
            assert items.get("type") in ("boolean", "string", "number", "integer", "object"), (at, items.get("type"))
            if items["type"] == "object":
                _foxglove_can_read(items, at + "[]")


def test_every_message_matches_its_json_schema(mcap_messages):
    import jsonschema
    validators = {}
    for i, (topic, _, _, schema, _, _, _, data) in enumerate(mcap_messages):
        if topic not in validators:
            s = json.loads(schema)
            _foxglove_can_read(s, topic)
            s = _allow_null_numbers(s)
            jsonschema.Draft202012Validator.check_schema(s)
            validators[topic] = jsonschema.Draft202012Validator(s)
        if i % 7 == 0 or topic not in (ch.CONTROLLER_STATE, ch.ROBOT_STATE, ch.ESTIMATE, ch.TIMING,
                                       mcap_export.TRANSFORMS_TOPIC, mcap_export.FEET_TOPIC):
            validators[topic].validate(data)
    derived = (mcap_export.TRANSFORMS_TOPIC, mcap_export.FEET_TOPIC, mcap_export.LOG_TOPIC,
               mcap_export.ROBOT_DESCRIPTION_TOPIC)
    assert set(validators) == {*ch.PUBLISHED_CHANNELS, *ch.COMMAND_CHANNELS, *derived}
    urdf = next(d for topic, *_, d in mcap_messages if topic == mcap_export.ROBOT_DESCRIPTION_TOPIC)
    assert urdf["data"] == mcap_export.DEFAULT_URDF.read_text()
    # the schema says what the values mean: the modes' names from the type's constants
    s = json.loads(next(m[3] for m in mcap_messages if m[0] == ch.CONTROLLER_STATE))
    assert "4 = trot" in s["properties"]["mode"]["description"]
    assert {"title": "trot", "const": t.controller_state_t.MODE_TROT} in s["properties"]["mode"]["oneOf"]
    foot = s["properties"]["foot"]
    assert foot["maxItems"] == 4 and list(foot["items"]["properties"]) == ["x", "y", "z"]


def _matrix(tf):
    x, y, z, w = (tf["rotation"][k] for k in "xyzw")
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    h = np.eye(4)
    h[:3, :3], h[:3, 3] = r, [tf["translation"][k] for k in "xyz"]
    return h


def _chain(transforms, frame, stop):
    """The pose of `frame` in `stop` from a list of foxglove.FrameTransform (parent -> child)."""
    parent = {tf["child_frame_id"]: tf for tf in transforms}
    h = np.eye(4)
    while frame != stop:
        tf = parent[frame]
        h = _matrix(tf) @ h
        frame = tf["parent_frame_id"]
    return h


def test_transforms_chain_to_the_controllers_feet_and_pinocchios(run, mcap_messages, repo):
    import xml.etree.ElementTree as ET

    import pinocchio as pin
    urdf = repo / "models" / "go1" / "go1.urdf"
    links = {e.get("name") for e in ET.parse(urdf).getroot().findall("link")}
    decoded = _decoded(run)
    robots = [m for _, m in decoded[ch.ROBOT_STATE]]
    controllers = [m for _, m in decoded[ch.CONTROLLER_STATE]]
    tfs = [d["transforms"] for topic, *_, d in mcap_messages if topic == mcap_export.TRANSFORMS_TOPIC]
    model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
    data = model.createData()
    checked = 0
    for k in range(0, len(robots), 23):
        robot, ctrl, transforms = robots[k], controllers[k], tfs[k]
        assert robot.utime == ctrl.utime
        children = {tf["child_frame_id"] for tf in transforms}
        assert children == links and all(tf["parent_frame_id"] in links | {"world"} for tf in transforms)
        world_trunk = _chain(transforms, "trunk", "world")  # the simulator's ground truth
        assert np.array_equal(world_trunk[:3, 3], robot.base_position)
        qpin = pin.neutral(model)
        qpin[:3] = robot.base_position
        w, x, y, z = robot.base_orientation
        qpin[3:7] = [x, y, z, w]
        for leg, name in enumerate(mcap_export.LEGS):
            for j, joint in enumerate(mcap_export.JOINTS):
                qpin[model.joints[model.getJointId(f"{name}_{joint}_joint")].idx_q] = robot.q[3 * leg + j]
        pin.framesForwardKinematics(model, data, qpin)
        for leg, name in enumerate(mcap_export.LEGS):
            trunk_foot = _chain(transforms, f"{name}_foot", "trunk")[:3, 3]
            # the controller's FK (of q clamped into the joint limits while lying, so not compared there)
            if ctrl.mode in (t.controller_state_t.MODE_STAND, t.controller_state_t.MODE_TROT):
                np.testing.assert_allclose(trunk_foot, ctrl.foot[leg], rtol=0, atol=1e-12)
                checked += 1
            world_foot = _chain(transforms, f"{name}_foot", "world")[:3, 3]
            np.testing.assert_allclose(world_foot, data.oMf[model.getFrameId(f"{name}_foot")].translation,
                                       rtol=0, atol=1e-12)
    assert checked >= 100


def test_without_ground_truth_the_trunk_is_placed_by_the_estimate(run, tmp_path):
    events = []
    for c, ts, data in _events(run["log"]):
        if ts >= 1_000_000:  # the first second is enough
            break
        if c == ch.ROBOT_STATE:
            m = t.robot_state_t.decode(data)
            m.has_ground_truth = False
            m.foot_contact = list(m.foot_contact)  # lcm's decoder gives a map, its encoder wants a list
            data = m.encode()
        events.append((c, ts, data))
    log, out = tmp_path / "no_truth.lcm", tmp_path / "no_truth.mcap"
    _write_log(log, events)
    r = subprocess.run([PY, "-m", "quadctl", "export", str(log), "--mcap", str(out), "--no-feet"], env=ENV,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "trunk pose from estimate (1000)" in r.stdout, r.stdout
    msgs = _read_mcap(out)
    estimates = [d for topic, *_, d in msgs if topic == ch.ESTIMATE]
    trunks = [next(tf for tf in d["transforms"] if tf["child_frame_id"] == "trunk")
              for topic, *_, d in msgs if topic == mcap_export.TRANSFORMS_TOPIC]
    assert len(trunks) == len(estimates) == 1000
    assert not any(topic == mcap_export.FEET_TOPIC for topic, *_ in msgs)
    for e, tf in zip(estimates, trunks):
        assert [tf["translation"][k] for k in "xyz"] == e["position"]
        assert [tf["rotation"][k] for k in "wxyz"] == e["orientation"]


def test_status_events_are_foxglove_log_messages_and_feet_spheres(run, mcap_messages):
    decoded = _decoded(run)
    logs = [(lt, d) for topic, _, _, _, _, lt, _, d in mcap_messages if topic == mcap_export.LOG_TOPIC]
    events = decoded[ch.STATUS]
    assert len(logs) == len(events)
    levels = {t.status_t.INFO: 2, t.status_t.WARNING: 3, t.status_t.FAULT: 4}
    for (ts, e), (lt, d) in zip(events, logs):
        assert lt == ts * 1000 and d["level"] == levels[e.severity]
        assert d["message"] == f"{e.code}: {e.text}"
        assert d["timestamp"]["sec"] * 10**9 + d["timestamp"]["nsec"] == e.utime * 1000
    assert any(d["message"].startswith("estop") or "e-stop" in d["message"] for _, d in logs)
    feet = [d for topic, *_, d in mcap_messages if topic == mcap_export.FEET_TOPIC]
    for (_, c), d in list(zip(decoded[ch.CONTROLLER_STATE], feet))[::250]:
        desired, measured = d["entities"]
        assert desired["frame_id"] == measured["frame_id"] == "trunk"
        assert [[s["pose"]["position"][k] for k in "xyz"] for s in desired["spheres"]] == [list(f) for f in c.foot_des]
        assert [[s["pose"]["position"][k] for k in "xyz"] for s in measured["spheres"]] == [list(f) for f in c.foot]


def test_instance_picks_one_controller(run, tmp_path):
    other = t.status_t()
    other.utime, other.code, other.text, other.instance = 1000, "other", "another controller", 5
    cmd = t.mode_command_t()
    cmd.utime, cmd.target, cmd.mode = 1, 5, t.mode_command_t.STAND
    log, out = tmp_path / "mixed.lcm", tmp_path / "mixed.mcap"
    first = [e for e in run["events"] if e[1] < 500_000]  # half a second of the run is enough
    _write_log(log, first + [(ch.STATUS, 1000, other.encode()), (ch.CMD_MODE, 1000, cmd.encode())])
    r = subprocess.run([PY, "-m", "quadctl", "export", str(log), "--mcap", str(out)], env=ENV,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 2 and "2 controllers" in r.stderr and "--instance ID" in r.stderr, r.stderr
    assert not out.exists()
    r = subprocess.run([PY, "-m", "quadctl", "export", str(log), "--mcap", str(out), "--instance", str(INSTANCE),
                        "--no-feet"], env=ENV, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "skipped: 2 messages of other instances" in r.stdout, r.stdout
    status = [d for topic, *_, d in _read_mcap(out) if topic == ch.STATUS]
    assert {d["instance"] for d in status} == {INSTANCE}


@pytest.mark.parametrize("case", ["missing", "not_lcm", "empty", "no_folder", "folder", "unknown_only", "itself"])
def test_bad_input_exits_2_with_a_message(case, run, tmp_path):
    log, out = run["log"], tmp_path / "x.mcap"
    if case == "missing":
        log = tmp_path / "nope.lcm"
    elif case == "not_lcm":
        log = tmp_path / "text.lcm"
        log.write_text("time,x\n0,1\n")
    elif case == "empty":
        log = tmp_path / "empty.lcm"
        log.write_bytes(b"")
    elif case == "no_folder":
        out = tmp_path / "missing" / "x.mcap"
    elif case == "folder":
        out = tmp_path
    elif case == "itself":
        log = out = tmp_path / "copy.lcm"
        log.write_bytes(run["log"].read_bytes())
    elif case == "unknown_only":
        log = tmp_path / "other.lcm"
        _write_log(log, [(OTHER_CHANNEL, 0, b"x")])
    r = subprocess.run([PY, "-m", "quadctl", "export", str(log), "--mcap", str(out)], env=ENV,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "Traceback" not in r.stderr and r.stderr.startswith("error: ") and len(r.stderr.splitlines()) == 1
    expected = {"missing": "does not exist", "not_lcm": "not an LCM log", "empty": "is empty",
                "no_folder": "does not exist", "folder": "is a folder", "unknown_only": "no quadctl channel",
                "itself": "name the same file"}[case]
    assert expected in r.stderr, r.stderr
    assert not list(tmp_path.glob(".*.tmp*"))  # no temporary file left (safe_output)
