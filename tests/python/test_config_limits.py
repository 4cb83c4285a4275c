"""Every range the run configuration and a path file accept, at each end: the end itself (accepted
when the range is closed there, refused when open) and the next double past it (refused when closed;
inside, so accepted, when open); whole numbers one past. The rows are generated from `quadctl config
--describe --json`, whose "bounds" are the ranges' exact ends (its "range" text rounds them): a key
added to the schema gets its rows here without an edit. Through the loaders a run uses
(quadctl._core.load_config with --set overrides; load_path_from_string / load_path_file for a
`quadctl sim --path` file, whose keys are the config's path section's). A refusal must name the key
and say "out of range", not fail for another reason.

Some ends are legal for their own key but a check across keys refuses them (the legs cannot reach,
the speed is beyond the step envelope): CONTEXT gives a row the other keys that make its end legal,
and CROSS_CHECKED lists the ends no other keys can make legal, with the words of the check that
refuses them (a row there that loads fails too: the schema's range is then right again).
The path's other limits are rows of PATH_LIMITS: the number of waypoints, the file's size.
"""
import functools
import json
import math
import subprocess

import pytest

from conftest import REPO, tool_env
from quadctl import _core as c

CONFIG = REPO / "models" / "go1" / "quadctl.yaml"


@functools.lru_cache(maxsize=None)
def describe():
    r = subprocess.run([str(REPO / "build" / "quadctl"), "config", "--describe", "--json"], env=tool_env(),
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def fmt(v):
    """v as YAML that reads back exactly."""
    return str(v) if isinstance(v, int) else repr(float(v))


def ends(bounds, whole=False):
    """(value, accepted, which) at each finite end of a range and one step past it."""
    for end, is_open, outward in ((bounds["min"], bounds["min_open"], -1), (bounds["max"], bounds["max_open"], 1)):
        if end is None:
            continue
        if whole:
            yield int(end), not is_open, "end"
            yield int(end) + (-outward if is_open else outward), is_open, "inside" if is_open else "past"
        else:
            yield end, not is_open, "end"
            step = math.nextafter(end, -outward * math.inf if is_open else outward * math.inf)
            yield step, is_open, "inside" if is_open else "past"


# Keys whose elements have ranges of their own (the schema's range is their union): element ->
# bounds, as validate() checks them (cpp/backends/mujoco/sim_world.cpp).
ELEMENTS = {
    "sim.floor_friction": {0: {"min": 0.0, "max": 5.0, "min_open": True, "max_open": False},
                           1: {"min": 0.0, "max": 1.0, "min_open": False, "max_open": False},
                           2: {"min": 0.0, "max": 1.0, "min_open": False, "max_open": False}},
}

# Other keys that make an end legal where a check across keys refuses it: key -> {value: [--set]}.
CONTEXT = {
    "gait.min_frequency": {10.0: ["gait.max_frequency=10"]},  # min_frequency <= max_frequency
    "gait.max_frequency": {math.nextafter(0.0, 1.0): ["gait.min_frequency=5e-324"]},
}

# Ends within a key's own range that no other keys make legal: (key, value) -> the check's words.
# What the schema's range promises and the loader refuses (each a finding of issue 32, left as is).
REACH = "takes a foot out of reach or beyond the joint limits"
ENVELOPE = "is beyond the step envelope"
CROSS_CHECKED = {
    # Eq. 20's u_i must be distinct: near 0 or 1 the step curve's fit has too few (a message that does
    # not name gait.curve_support_share)
    ("gait.curve_support_share", math.nextafter(0.0, 1.0)): "BezierFit: the parameters u_i do not determine",
    ("gait.curve_support_share", math.nextafter(1.0, 0.0)): "BezierFit: the parameters u_i do not determine",
    ("gait.step_height", 0.3): REACH,  # the Go1's legs (0.213 m + 0.213 m) cannot lift a foot 0.3 m
    ("gait.base_height", 0.05): "puts the FR foot out of reach",
    ("gait.base_height", 1.0): "puts the FR foot out of reach",
    ("gait.max_step_length", 1.0): REACH,
    ("gait.max_step_length", math.nextafter(0.0, 1.0)): ENVELOPE,  # safety.max_velocity beyond it
    ("gait.max_frequency", math.nextafter(0.0, 1.0)): ENVELOPE,
    ("safety.max_velocity", 5.0): ENVELOPE,  # 5 m/s would need steps the legs cannot reach
    # no forward speed: the config's own path (the lemniscate) cannot be walked (paths go at v_x)
    ("safety.max_velocity", 0.0): "path command: peak speed 0.261799 m/s exceeds the limit 0 m/s",
    # the range is any angle; the hip's joint limits are +-1.047
    ("controller.lying_joint_angles", -math.pi): "lying joint angle of FR_hip_joint is beyond its limits",
    ("controller.lying_joint_angles", math.pi): "lying joint angle of FR_hip_joint is beyond its limits",
}


def config_rows():
    rows = []
    for section in describe()["sections"]:
        if section["name"] == "path":
            continue  # path_rows
        for key in section["keys"]:
            if "bounds" not in key:
                continue
            name = f"{section['name']}.{key['key']}"
            whole = key["type"].startswith("whole number")
            scalar = key["type"] in ("number", "whole number")
            for element, bounds in ELEMENTS.get(name, {None if scalar else 0: key["bounds"]}).items():
                for v, accepted, which in ends(bounds, whole):
                    label = name if element is None else f"{name}[{element}]"
                    rows.append(pytest.param(name, key, element, v, accepted, id=f"{label}={v!r}({which})"))
    return rows


def set_value(key, element, v):
    """The --set value of `key` with `v` (in `element` of a list; the others as the file has them)."""
    if element is None:
        return fmt(v)
    current = list(key["value"])
    current[element] = v
    return "[" + ", ".join(fmt(x) for x in current) + "]"


def element_label(key, element):
    if element is None:
        return ""
    return f"[{element}][{element}]" if key["type"] == "3x3 gain" else f"[{element}]"


@pytest.mark.parametrize("name, key, element, value, accepted", config_rows())
def test_each_config_range_at_its_ends(name, key, element, value, accepted):
    overrides = [*CONTEXT.get(name, {}).get(value, []), f"{name}={set_value(key, element, value)}"]
    cross = CROSS_CHECKED.get((name, value)) if accepted else None
    if accepted and cross is None:
        c.load_config(str(CONFIG), overrides)
        return
    with pytest.raises(RuntimeError) as e:
        c.load_config(str(CONFIG), overrides)
    if cross is not None:
        assert cross in str(e.value), str(e.value)
    else:
        label = name + element_label(key, element)
        assert f"{label}: value " in str(e.value) and " is out of range " in str(e.value), str(e.value)


def test_the_tables_name_only_keys_that_exist():
    names = {f"{s['name']}.{k['key']}" for s in describe()["sections"] for k in s["keys"]}
    assert {k for k, _ in CROSS_CHECKED} | set(CONTEXT) | set(ELEMENTS) <= names


# ---- path files (and the config's path section: the same reader) -----------------------------------

# A legal path of each type; a row changes one key.
PATH_BASE = {
    "lemniscate": {"length": "2", "angular_speed": "0.2", "start_phase": "0"},
    "circle": {"radius": "1", "speed": "0.2", "start_angle": "0"},
    "line": {"speed": "0.2"},
    "waypoints": {"speed": "0.2", "points": "[[0, 0], [1, 0]]"},
}


def path_text(path_type, **keys):
    values = {"type": path_type, "from_start": "true", **PATH_BASE[path_type], **keys}
    return "".join(f"{k}: {v}\n" for k, v in values.items())


# Ends within a key's own range that the path's own checks refuse: (type, key, value) -> their words.
PATH_CROSS_CHECKED = {}


def path_rows():
    rows = []
    keys = [k for s in describe()["sections"] if s["name"] == "path" for k in s["keys"] if "bounds" in k]
    assert {k["path_type"] for k in keys} == set(PATH_BASE)
    for key in keys:
        for v, accepted, which in ends(key["bounds"]):
            rows.append(pytest.param(key["path_type"], key["key"], v, accepted,
                                     id=f"{key['path_type']}.{key['key']}={v!r}({which})"))
    return rows


@pytest.mark.parametrize("path_type, key, value, accepted", path_rows())
def test_each_path_range_at_its_ends(path_type, key, value, accepted):
    if key == "points":  # each coordinate of a waypoint: the second one's x
        text, label = path_text(path_type, points=f"[[0, 0], [{fmt(value)}, 0]]"), "path.points[1]"
    else:
        text, label = path_text(path_type, **{key: fmt(value)}), f"path.{key}"
    cross = PATH_CROSS_CHECKED.get((path_type, key, value)) if accepted else None
    if accepted and cross is None:
        c.load_path_from_string(text)
        return
    with pytest.raises(RuntimeError) as e:
        c.load_path_from_string(text)
    if cross is not None:
        assert cross in str(e.value), str(e.value)
    else:
        assert label in str(e.value) and " is out of range " in str(e.value), str(e.value)


def points(n):
    return "[" + ", ".join(f"[{0.1 * i!r}, 0]" for i in range(n)) + "]"


MAX_FILE = 1 << 20  # bytes (cpp/app/path_config.cpp: a path of 64 waypoints is a few kB)

# (what, path file text or its size, accepted, the refusal's words)
PATH_LIMITS = [
    ("the most waypoints", path_text("waypoints", points=points(c.MAX_PATH_WAYPOINTS)), True, ""),
    ("one waypoint more", path_text("waypoints", points=points(c.MAX_PATH_WAYPOINTS + 1)), False,
     f"path.points: expected a list of 2 to {c.MAX_PATH_WAYPOINTS} [x, y] points"),
    ("the fewest waypoints", path_text("waypoints", points=points(2)), True, ""),
    ("one waypoint", path_text("waypoints", points=points(1)), False, "path.points: expected a list of 2 to"),
    ("the largest file", MAX_FILE, True, ""),
    ("one byte more", MAX_FILE + 1, False, f"more than {MAX_FILE} bytes (the limit of a path file)"),
]


@pytest.mark.parametrize("what, text, accepted, words", PATH_LIMITS, ids=[r[0] for r in PATH_LIMITS])
def test_each_path_file_limit(tmp_path, what, text, accepted, words):
    if isinstance(text, int):  # a legal path, padded with a comment to that many bytes
        head = path_text("line")
        text = head + "#" * (text - len(head) - 1) + "\n"
    f = tmp_path / "path.yaml"
    f.write_text(text)
    if accepted:
        assert c.load_path_file(str(f))["type"] > 0
    else:
        with pytest.raises(RuntimeError, match=".*") as e:
            c.load_path_file(str(f))
        assert words in str(e.value), str(e.value)
