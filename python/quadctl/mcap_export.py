"""An LCM log as an MCAP file for Foxglove: python -m quadctl export LOG --mcap run.mcap.

Every quadctl channel of the log becomes an MCAP channel of the same name, its messages JSON with a
JSON Schema generated from the message definition (lcm_types/*.lcm: field names, types, array
sizes, the comments and the type's constants as descriptions), so Foxglove plots every field with
no plugin. Derived channels in Foxglove's well-known types (JSON encoding) add the 3D view and the
log: `/robot_description` (the URDF's text, once, which Foxglove's URDF layer reads),
`/transforms` (foxglove.FrameTransforms: world -> trunk and every URDF joint's parent link -> child
link, one message per robot_state_t), `/feet` (foxglove.SceneUpdate: the feet's references
and measured positions as spheres in the trunk frame, one per controller_state_t) and `/log`
(foxglove.Log: one per status_t event). docs/foxglove.md says how to open it.

Time: log_time is the LCM event's time stamp; publish_time the message's own utime (every quadctl
type has one; a negative utime, which only a command's sender could write, gives the log time).
Channels the log holds but quadctl does not know, and messages that do not decode, are skipped and
counted (printed). A log with several controllers' telemetry is refused unless --instance ID picks
one (docs/design.md, "Instances"). Bad input exits 2 with a one-line message.
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import re
import sys
import time
import xml.etree.ElementTree as ET

import orjson

from . import arg_types, input_files, lcm_log, safe_output
from . import lcm_channels as ch

REPO = pathlib.Path(__file__).resolve().parents[2]
LCM_TYPES = REPO / "lcm_types"
DEFAULT_URDF = REPO / "models" / "go1" / "go1.urdf"
LEGS = ("FR", "FL", "RR", "RL")
JOINTS = ("hip", "thigh", "calf")  # q[3 * leg + joint], docs/design.md §6; names as in the URDF
WORLD_FRAME = "world"
TRANSFORMS_TOPIC, FEET_TOPIC, LOG_TOPIC = "/transforms", "/feet", "/log"
ROBOT_DESCRIPTION_TOPIC = "/robot_description"  # the topic Foxglove's URDF layer reads the robot from


class ExportError(ValueError):
    """Bad input (the MCAP file, the URDF, a message definition): the message names it. A bad LCM
    log raises lcm_log's errors."""


def _obj(props, description=""):
    return {"type": "object", "description": description, "properties": props, "required": list(props)}


# ---- JSON Schemas of the LCM types ----------------------------------------------------------------

_INTEGER_RANGES = {"int8_t": (-2**7, 2**7 - 1), "int16_t": (-2**15, 2**15 - 1), "int32_t": (-2**31, 2**31 - 1),
                   "int64_t": (-2**63, 2**63 - 1), "byte": (0, 255)}


def _scalar_schema(lcm_type):
    if lcm_type == "double" or lcm_type == "float":
        # JSON has no NaN or infinity: such a value is written as null. The type stays "number":
        # Foxglove's JSON Schema reader takes one type per field (no ["number", "null"]).
        return {"type": "number"}
    if lcm_type == "boolean":
        return {"type": "boolean"}
    if lcm_type == "string":
        return {"type": "string"}
    if lcm_type in _INTEGER_RANGES:
        lo, hi = _INTEGER_RANGES[lcm_type]
        return {"type": "integer", "minimum": lo, "maximum": hi}
    raise ExportError(f"LCM type '{lcm_type}' has no JSON Schema here")


# Types whose enum fields the controller itself writes: their values are always one of the constants,
# so the schema lists them as oneOf/const, which Foxglove shows by name. A command's fields hold what
# a sender sent (a rejected value is logged too): their values are named in the description only.
_ENUMS_AS_ONE_OF = {"controller_state_t", "status_t", "body_estimate_t"}
AXES = ("x", "y", "z")


def _to_list(v):
    return list(v)


def _to_vectors(v):
    return [{"x": a[0], "y": a[1], "z": a[2]} for a in v]


def json_schema(name, lcm_dir=LCM_TYPES):
    """(JSON Schema (draft 2020-12) of the LCM type `name` from lcm_types/NAME.lcm, {field: function
    that turns lcm's decoded value into the schema's}) for the fields whose value changes form:
    boolean arrays (lcm's decoder gives a map) and [n][3] arrays, whose rows become {x, y, z}
    objects (Foxglove's JSON Schema reader has no arrays of arrays)."""
    from . import lcm_names
    definitions = {}

    def read(type_name):
        if type_name not in definitions:
            definitions[type_name] = lcm_log.definition(type_name, lcm_dir)
        return definitions[type_name]

    intro, fields, consts = read(name)
    props, convert = {}, {}
    for lcm_type, field, dims, comment in fields:
        s = _scalar_schema(lcm_type)
        text = comment
        if (name, field) in lcm_names.ENUM_FIELDS:
            owner = lcm_names.ENUM_FIELDS[(name, field)][0]
            values = lcm_names.named(read(owner)[2], name, field).items()
            text = f"{text}; values: {', '.join(f'{v} = {n}' for v, n in values)}".lstrip("; ")
            if name in _ENUMS_AS_ONE_OF:
                s = {"oneOf": [{"title": n, "const": v} for v, n in values]}
        if lcm_type in ("double", "float"):
            text = f"{text} (null: NaN or infinite)".strip()
        if len(dims) == 2:
            if dims[1] != 3:
                raise ExportError(f"lcm_types/{name}.lcm: {field}{dims}: only [n][3] arrays are exported")
            s = _obj({a: s for a in AXES}, "x, y, z")
            convert[field] = _to_vectors
            dims = dims[:1]
        elif len(dims) > 2:
            raise ExportError(f"lcm_types/{name}.lcm: {field}{dims}: arrays of more than 2 dimensions")
        if dims:
            d = dims[0]
            s = {"type": "array", "items": s}
            if isinstance(d, int):
                s.update(minItems=d, maxItems=d)
            else:
                s["description"] = f"{d} elements"
            if lcm_type == "boolean":
                convert[field] = _to_list
        if text:
            s["description"] = f"{text}; {s['description']}" if "description" in s else text
        props[field] = s
    description = intro
    if consts:
        description += " Constants: " + ", ".join(f"{k} = {v}" for k, v in consts.items()) + "."
    schema = {"$schema": "https://json-schema.org/draft/2020-12/schema", "title": f"quadctl_lcm.{name}",
              "description": description.strip(), "type": "object", "properties": props,
              "required": list(props), "additionalProperties": False}
    return schema, convert


def lcm_types():
    """{channel: generated LCM class} of every channel quadctl writes or reads."""
    return lcm_log.message_types()


# ---- Foxglove's well-known types, as JSON Schemas (docs.foxglove.dev, "Message schemas") -------

_NUM = {"type": "number"}
_TIME = _obj({"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0,
                                                                  "maximum": 999999999}}, "time")
_VEC3 = _obj({"x": _NUM, "y": _NUM, "z": _NUM})
_QUAT = _obj({"x": _NUM, "y": _NUM, "z": _NUM, "w": _NUM})
_COLOR = _obj({"r": _NUM, "g": _NUM, "b": _NUM, "a": _NUM})
_FRAME_TRANSFORM = _obj({"timestamp": _TIME, "parent_frame_id": {"type": "string"},
                         "child_frame_id": {"type": "string"}, "translation": _VEC3, "rotation": _QUAT},
                        "A transform between two reference frames in 3D space")
_ARRAY = {"type": "array", "items": _obj({}, "not used here")}  # Foxglove's reader wants `items`
_SPHERE = _obj({"pose": _obj({"position": _VEC3, "orientation": _QUAT}), "size": _VEC3, "color": _COLOR})
_SCENE_ENTITY = _obj({"timestamp": _TIME, "frame_id": {"type": "string"}, "id": {"type": "string"},
                      "lifetime": _obj({"sec": {"type": "integer"}, "nsec": {"type": "integer"}}),
                      "frame_locked": {"type": "boolean"}, "metadata": _ARRAY, "arrows": _ARRAY, "cubes": _ARRAY,
                      "spheres": {"type": "array", "items": _SPHERE}, "cylinders": _ARRAY, "lines": _ARRAY,
                      "triangles": _ARRAY, "texts": _ARRAY, "models": _ARRAY})
FOXGLOVE_SCHEMAS = {  # and one of ROS's:
    # the URDF text, as ROS's std_msgs/String carries it (the `data` field is what Foxglove reads)
    "std_msgs/String": _obj({"data": {"type": "string", "description": "the robot's URDF"}}, "The URDF"),
    "foxglove.FrameTransforms": _obj({"transforms": {"type": "array", "items": _FRAME_TRANSFORM}},
                                     "An array of FrameTransform messages"),
    "foxglove.SceneUpdate": _obj({"deletions": _ARRAY, "entities": {"type": "array", "items": _SCENE_ENTITY}},
                                 "An update to the entities displayed in a 3D scene"),
    "foxglove.Log": _obj({"timestamp": _TIME,
                          "level": {"type": "integer", "minimum": 0, "maximum": 5,
                                    "description": "0 unknown, 1 debug, 2 info, 3 warning, 4 error, 5 fatal"},
                          "message": {"type": "string"}, "name": {"type": "string"}, "file": {"type": "string"},
                          "line": {"type": "integer", "minimum": 0}}, "A log message"),
}
# status_t.severity -> foxglove.Log level: info -> INFO, warning -> WARNING, fault -> ERROR
LOG_LEVELS = {0: 2, 1: 3, 2: 4}


def _stamp(ns):
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


# ---- the URDF's joints and their transforms -------------------------------------------------------

def _quat_mul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw)


def _quat_rpy(r, p, y):
    """The URDF's fixed-axis roll-pitch-yaw: R = Rz(y) Ry(p) Rx(r), as [w, x, y, z]."""
    yaw = (math.cos(y / 2), 0.0, 0.0, math.sin(y / 2))
    pitch = (math.cos(p / 2), 0.0, math.sin(p / 2), 0.0)
    return _quat_mul(_quat_mul(yaw, pitch), (math.cos(r / 2), math.sin(r / 2), 0.0, 0.0))


def _numbers(text, what):
    """The three numbers of a URDF attribute ("x y z"); ValueError quoting it briefly otherwise."""
    try:
        v = tuple(float(x) for x in text.split())
    except ValueError:
        v = ()
    if len(v) != 3 or not all(map(math.isfinite, v)):
        raise ValueError(f"{what} {input_files.brief(text)} is not three finite numbers")
    return v


class UrdfJoints:
    """The URDF's joints, parent link -> child link: each one's origin (xyz, rpy) and, for a revolute
    or continuous joint, its axis and its index in q[] (3 * leg + joint)."""

    def __init__(self, path):
        path = pathlib.Path(path)
        try:  # at most input_files.MAX_MODEL_BYTES (16 MB)
            text = input_files.read_text(path, "URDF", input_files.MAX_MODEL_BYTES)
        except input_files.InputError as exc:
            raise ExportError(str(exc)) from None
        try:
            root = ET.fromstring(text)
        except ET.ParseError as exc:
            raise ExportError(f"URDF {path}: {exc}") from None
        try:
            self._read(path, root)
        except ExportError:
            raise
        except ValueError as exc:  # a number that is not one
            raise ExportError(f"URDF {path}: {exc}") from None
        self.text = text
        indices = sorted(i for *_, i in self.joints if i is not None)
        if indices != list(range(12)):
            raise ExportError(f"URDF {path}: the 12 leg joints are not all there")
        # what does not change from tick to tick, made once: each joint's translation, and a fixed
        # joint's rotation
        self._constant = [({"x": xyz[0], "y": xyz[1], "z": xyz[2]},
                           None if axis is not None else {"x": quat[1], "y": quat[2], "z": quat[3], "w": quat[0]})
                          for _, _, _, xyz, quat, axis, _ in self.joints]

    def _read(self, path, root):
        b = input_files.brief
        links = [e.get("name") for e in root.findall("link")]
        self.joints = []  # (name, parent, child, xyz, quaternion [w, x, y, z], axis or None, q index or None)
        for j in root.findall("joint"):
            name, kind = j.get("name"), j.get("type")
            o = j.find("origin")
            xyz = _numbers(o.get("xyz", "0 0 0") if o is not None else "0 0 0", f"joint {b(name)} origin xyz")
            rpy = _numbers(o.get("rpy", "0 0 0") if o is not None else "0 0 0", f"joint {b(name)} origin rpy")
            parent, child = (j.find(k).get("link") if j.find(k) is not None else None for k in ("parent", "child"))
            if not (parent and child):
                raise ExportError(f"URDF {path}: joint {b(name)} lacks its parent or child link")
            axis = index = None
            if kind in ("revolute", "continuous"):
                a = j.find("axis")
                axis = _numbers(a.get("xyz") if a is not None else "1 0 0", f"joint {b(name)} axis")
                norm = math.sqrt(sum(c * c for c in axis))
                if norm == 0.0:
                    raise ExportError(f"URDF {path}: joint {b(name)} has a zero axis")
                axis = tuple(c / norm for c in axis)
                m = re.fullmatch(r"(FR|FL|RR|RL)_(hip|thigh|calf)_joint", name or "")
                if not m:
                    raise ExportError(f"URDF {path}: moving joint {b(name)} is none of <LEG>_<hip|thigh|calf>_joint")
                index = 3 * LEGS.index(m.group(1)) + JOINTS.index(m.group(2))
            elif kind != "fixed":
                raise ExportError(f"URDF {path}: joint {b(name)} of type {b(kind)} (only revolute, continuous, fixed)")
            self.joints.append((name, parent, child, xyz, _quat_rpy(*rpy), axis, index))
        children = {c for _, _, c, *_ in self.joints}
        roots = [n for n in links if n not in children]
        if len(roots) != 1:
            raise ExportError(f"URDF {path}: {len(roots)} root links ({b(', '.join(map(str, roots)))}), want one")
        self.root = roots[0]

    def transforms(self, q, stamp):
        """foxglove.FrameTransform dicts of every joint at joint angles q[12]: the origin's rotation
        times the rotation by q about the joint's axis."""
        out = []
        for (_, parent, child, _, quat, axis, index), (translation, rotation) in zip(self.joints, self._constant):
            if rotation is None:
                h = q[index] / 2
                c, s = math.cos(h), math.sin(h)
                w, x, y, z = _quat_mul(quat, (c, axis[0] * s, axis[1] * s, axis[2] * s))
                rotation = {"x": x, "y": y, "z": z, "w": w}
            out.append({"timestamp": stamp, "parent_frame_id": parent, "child_frame_id": child,
                        "translation": translation, "rotation": rotation})
        return out


def _transform(stamp, parent, child, xyz, wxyz):
    return {"timestamp": stamp, "parent_frame_id": parent, "child_frame_id": child,
            "translation": {"x": xyz[0], "y": xyz[1], "z": xyz[2]},
            "rotation": {"x": wxyz[1], "y": wxyz[2], "z": wxyz[3], "w": wxyz[0]}}


# ---- the export -----------------------------------------------------------------------------------

def to_json(d):
    """The JSON text of a message dict: orjson writes each double as the shortest text that reads
    back to the same double (exact), NaN and infinities as null (JSON has neither)."""
    return orjson.dumps(d)


class _Base:
    """Picks the trunk's pose for each robot_state_t: its ground truth when it has one, else the
    estimate of the same tick (the last valid body_estimate_t: a log at a lower --log-rate for the
    estimate gives an older one), else the controller's planar pose of the last tick (x, y, yaw of
    the robot frame, at height 0: a rough placement for a log with neither)."""

    def __init__(self):
        self.estimate = None  # the last valid body_estimate_t
        self.controller = None  # the last controller_state_t
        self.counts = {"ground_truth": 0, "estimate": 0, "controller": 0}

    def pose(self, robot):
        if robot.has_ground_truth:
            self.counts["ground_truth"] += 1
            return tuple(robot.base_position), tuple(robot.base_orientation)
        e = self.estimate
        if e is not None:
            self.counts["estimate"] += 1
            return tuple(e.position), tuple(e.orientation)
        self.counts["controller"] += 1
        c = self.controller
        x, y, yaw = (c.x, c.y, c.yaw) if c is not None else (0.0, 0.0, 0.0)
        return (x, y, 0.0), (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))


def export(log, out, urdf=DEFAULT_URDF, instance=None, compression="zstd", feet=True):
    """Writes the MCAP file `out` of the LCM log `log`; returns what it wrote: {"channels": {topic:
    messages}, "skipped": {channel: events}, "undecodable": {channel: events}, "base_pose": {source:
    transforms messages}}."""
    from mcap.writer import CompressionType, Writer

    from . import discovery

    lcm_log.check_log(log)
    out = pathlib.Path(out)
    safe_output.check_output(out, "--mcap")  # a folder, a socket: refused; a device or FIFO: in place
    safe_output.check_distinct([("LOG", log), ("--mcap", out), ("--urdf", urdf)])
    types = lcm_types()
    joints = UrdfJoints(urdf)

    # pass 1: which channels, which controllers (the last 8 bytes of the telemetry, discovery.instance_of)
    counts, present, first_time = {}, {}, None
    for ev in lcm_log.events(log):
        present[ev.channel] = present.get(ev.channel, 0) + 1
        first_time = ev.timestamp if first_time is None else min(first_time, ev.timestamp)
        if ev.channel in ch.PUBLISHED_CHANNELS:
            i = discovery.instance_of(ev.channel, ev.data)
            if i is not None:
                counts[i] = counts.get(i, 0) + 1
    if not present:
        raise ExportError(f"LCM log '{log}' has no events")
    keep = lcm_log.pick_instance(counts, instance, f"LCM log '{log}'")
    known = [c for c in present if c in types]
    if not known:
        raise ExportError(f"LCM log '{log}' has no quadctl channel (it has {', '.join(present)})")

    stats = {"channels": {}, "skipped": {c: n for c, n in present.items() if c not in types},
             "undecodable": {}, "other_instance": 0}
    base = _Base()
    with safe_output.writing(out, "--mcap") as tmp:  # renamed over a file, copied into a device or FIFO
        with open(tmp, "wb") as f:
            w = Writer(f, compression={"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                                       "none": CompressionType.NONE}[compression])
            w.start(profile="", library="quadctl export (mcap-python)")
            chan, convert = {}, {}
            for c in known:
                name = types[c].__name__
                schema, convert[c] = json_schema(name)
                sid = w.register_schema(name=f"quadctl_lcm.{name}", encoding="jsonschema",
                                        data=json.dumps(schema).encode())
                chan[c] = w.register_channel(c, "json", sid, {"lcm_type": f"quadctl_lcm.{name}"})
            derived = {}
            wanted = [(TRANSFORMS_TOPIC, "foxglove.FrameTransforms", ch.ROBOT_STATE in known),
                      (FEET_TOPIC, "foxglove.SceneUpdate", feet and ch.CONTROLLER_STATE in known),
                      (LOG_TOPIC, "foxglove.Log", ch.STATUS in known)]
            for topic, schema_name, on in wanted:
                if on:
                    sid = w.register_schema(name=schema_name, encoding="jsonschema",
                                            data=json.dumps(FOXGLOVE_SCHEMAS[schema_name]).encode())
                    derived[topic] = w.register_channel(topic, "json", sid)
            sid = w.register_schema(name="std_msgs/String", encoding="jsonschema",
                                    data=json.dumps(FOXGLOVE_SCHEMAS["std_msgs/String"]).encode())
            derived[ROBOT_DESCRIPTION_TOPIC] = w.register_channel(ROBOT_DESCRIPTION_TOPIC, "json", sid,
                                                                  {"source": str(urdf)})
            n = dict.fromkeys(list(chan) + list(derived), 0)
            # the URDF once, at the log's first time stamp
            n[ROBOT_DESCRIPTION_TOPIC] = 1
            start = first_time * 1000
            w.add_message(derived[ROBOT_DESCRIPTION_TOPIC], start, to_json({"data": joints.text}), publish_time=start,
                          sequence=1)
            fields = {c: types[c].__slots__ for c in known}
            pending = None  # the robot_state_t whose transforms wait for its tick's estimate

            def emit_transforms(robot, log_time):
                position, orientation = base.pose(robot)
                stamp = _stamp(robot.utime * 1000 if robot.utime >= 0 else log_time)
                tfs = [_transform(stamp, WORLD_FRAME, joints.root, position, orientation)]
                tfs += joints.transforms(robot.q, stamp)
                n[TRANSFORMS_TOPIC] += 1
                w.add_message(derived[TRANSFORMS_TOPIC], log_time, to_json({"transforms": tfs}),
                              publish_time=stamp["sec"] * 1_000_000_000 + stamp["nsec"],
                              sequence=n[TRANSFORMS_TOPIC])

            for ev in lcm_log.events(log):
                c = ev.channel
                if c not in chan:
                    continue
                try:
                    m = types[c].decode(ev.data)
                except Exception:  # noqa: BLE001 - lcm's decoders raise ValueError, struct.error, ...
                    stats["undecodable"][c] = stats["undecodable"].get(c, 0) + 1
                    continue
                if keep is not None and not lcm_log.addressed_to(m, keep):
                    stats["other_instance"] += 1
                    continue
                log_time = ev.timestamp * 1000
                d = {k: getattr(m, k) for k in fields[c]}
                for k, f in convert[c].items():
                    d[k] = f(d[k])
                utime = d["utime"]
                publish = utime * 1000 if utime >= 0 else log_time
                n[c] += 1
                w.add_message(chan[c], log_time, to_json(d), publish_time=publish, sequence=n[c])
                if c == ch.ROBOT_STATE and TRANSFORMS_TOPIC in derived:
                    if pending is not None:
                        emit_transforms(*pending)
                    pending = (m, log_time)
                elif c == ch.ESTIMATE:
                    base.estimate = m if m.valid else None
                    if pending is not None:  # the estimate of the pending state's tick
                        emit_transforms(*pending)
                        pending = None
                elif c == ch.CONTROLLER_STATE:
                    base.controller = m
                    if pending is not None and not (ch.ESTIMATE in known and not pending[0].has_ground_truth):
                        emit_transforms(*pending)  # no estimate to wait for
                        pending = None
                    if FEET_TOPIC in derived:
                        n[FEET_TOPIC] += 1
                        w.add_message(derived[FEET_TOPIC], log_time, to_json(_feet(m, publish)),
                                      publish_time=publish, sequence=n[FEET_TOPIC])
                elif c == ch.STATUS:
                    n[LOG_TOPIC] += 1
                    text = {"timestamp": _stamp(publish), "level": LOG_LEVELS.get(m.severity, 0),
                            "message": f"{m.code}: {m.text}", "name": "quadctl", "file": "", "line": 0}
                    w.add_message(derived[LOG_TOPIC], log_time, to_json(text), publish_time=publish,
                                  sequence=n[LOG_TOPIC])
            if pending is not None:
                emit_transforms(*pending)
            w.finish()
        stats["bytes"] = tmp.stat().st_size
    stats["channels"] = n
    stats["base_pose"] = {k: v for k, v in base.counts.items() if v}
    return stats


FOOT_COLORS = {"desired": {"r": 0.1, "g": 0.8, "b": 0.2, "a": 0.8},   # the reference x_d
               "measured": {"r": 0.9, "g": 0.2, "b": 0.1, "a": 0.8}}  # the feet by FK of the measured q
FOOT_DIAMETER = 0.04  # [m]


def _feet(m, publish_ns):
    """foxglove.SceneUpdate of the feet of one controller_state_t: foot_des and foot, both in the
    trunk frame (the legs' FK, cpp/core/leg_model.hpp), as spheres."""
    stamp = _stamp(publish_ns)
    size = {"x": FOOT_DIAMETER, "y": FOOT_DIAMETER, "z": FOOT_DIAMETER}
    entities = []
    for kind, feet in (("desired", m.foot_des), ("measured", m.foot)):
        spheres = [{"pose": {"position": {"x": p[0], "y": p[1], "z": p[2]},
                             "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                    "size": size, "color": FOOT_COLORS[kind]} for p in feet]
        entities.append({"timestamp": stamp, "frame_id": "trunk", "id": f"feet_{kind}",
                         "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": True, "metadata": [], "arrows": [],
                         "cubes": [], "spheres": spheres, "cylinders": [], "lines": [], "triangles": [], "texts": [],
                         "models": []})
    return {"deletions": [], "entities": entities}


def _os_error_text(exc):
    """An OSError as 'FILE: what went wrong' (the system's words), anything else as its message."""
    if isinstance(exc, OSError) and exc.strerror:
        return f"{exc.filename}: {exc.strerror}" if exc.filename else exc.strerror
    return str(exc)


def run(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m quadctl export", description=__doc__.split("\n\n")[0])
    p.add_argument("log", type=arg_types.file_name, help="LCM log written by quadctl sim --log (or lcm-logger)")
    p.add_argument("--mcap", type=arg_types.file_name, required=True, metavar="FILE",
                   help="the MCAP file to write (a device or FIFO is written in place)")
    p.add_argument("--urdf", type=arg_types.file_name, default=DEFAULT_URDF,
                   help="the URDF whose joints give the /transforms (default: models/go1/go1.urdf)")
    p.add_argument("--instance", type=int, default=None, metavar="ID",
                   help="the controller to export, when the log holds several (without it such a log is refused)")
    p.add_argument("--compression", choices=("zstd", "lz4", "none"), default="zstd", help="MCAP chunk compression")
    p.add_argument("--no-feet", action="store_true", help="leave out the /feet spheres")
    try:
        args = p.parse_args(argv)
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 2
    t0 = time.monotonic()
    try:
        stats = export(args.log, args.mcap, args.urdf, args.instance, args.compression, not args.no_feet)
    except (OSError, ValueError) as exc:  # ExportError, MixedInstancesError, OutputError are ValueErrors
        print(f"error: {input_files.one_line(_os_error_text(exc))}", file=sys.stderr)
        return 2
    seconds = time.monotonic() - t0
    size = stats["bytes"]
    print(f"export: {args.mcap} ({size / 1e6:.1f} MB, {sum(stats['channels'].values())} messages, {seconds:.1f} s)")
    for topic, count in stats["channels"].items():
        print(f"  {topic:<26}{count:>8}")
    if stats["base_pose"]:
        print("  trunk pose from " + ", ".join(f"{k} ({v})" for k, v in stats["base_pose"].items()))
    for c, count in stats["skipped"].items():
        print(f"  skipped: {count} events of channel {c}, not a quadctl channel")
    for c, count in stats["undecodable"].items():
        print(f"  skipped: {count} events of {c} that do not decode as its type")
    if stats["other_instance"]:
        print(f"  skipped: {stats['other_instance']} messages of other instances (--instance {args.instance})")
    return 0
