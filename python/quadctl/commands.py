"""The commands a quadctl controller takes over LCM: their messages, built in one place, and the
checks the controller's LCM bridge applies to them (quadctl._core.check_*, with the limits quadctl
sim derives from the run configuration's safety.max_velocity), so that a bad value is refused
before anything is sent.

Used by `send` (commander.py), `teleop` and quadctl.Robot (client.py). Every check raises
UsageError (a ValueError) with the bridge's text.
"""
import time

from quadctl import _core, input_files, lcm_names, robot_config

# Mode requests by their command-line names (mode_command_t's constants): {"stand": 1, ...,
# "lie-down": 4, ...}.
MODES = {n.replace("_", "-"): v for v, n in lcm_names.MODE_REQUESTS.items()}

class UsageError(ValueError):
    """A bad argument: reported, exit 2, nothing sent."""



# ---- limits ---------------------------------------------------------------------------------

def command_limits(max_velocity):
    """The limits the LCM bridge of `quadctl sim` checks commands against, for a run configuration
    with this safety.max_velocity [vx, vy, wz]."""
    return _core.command_limits(list(max_velocity))


def load_max_velocity(config=None):
    """safety.max_velocity [vx, vy, wz] of the run configuration (default: models/go1/quadctl.yaml),
    read by the executable's own strict loader."""
    try:
        return robot_config.max_velocity(config)
    except ValueError as e:
        raise UsageError(f"--config: {e}") from e


# ---- messages -----------------------------------------------------------------------------------

def now_us():
    return int(time.time() * 1e6)


def mode_message(name, target=0):
    from quadctl.msgs.quadctl_lcm import mode_command_t
    m = mode_command_t()
    m.utime = now_us()
    m.target = target
    m.mode = MODES[name]
    return m


def velocity_message(vx, vy, wz, target=0):
    from quadctl.msgs.quadctl_lcm import velocity_command_t
    m = velocity_command_t()
    m.utime = now_us()
    m.target = target
    m.vx, m.vy, m.wz = float(vx), float(vy), float(wz)
    return m


def check_velocity(v, limits):
    """UsageError unless the controller (run with safety.max_velocity = limits) accepts the
    velocity command v = (vx, vy, wz): the LCM bridge's own check."""
    why = _core.check_velocity_command(*v, command_limits(limits))
    if why:
        raise UsageError(f"{why} (safety.max_velocity of the run configuration)")


def checked_mode_message(name, target=0):
    """mode_message, after the bridge's check of the request (UsageError)."""
    m = mode_message(name, target)
    why = _core.check_mode_request(m.mode)
    if why:
        raise UsageError(why)
    return m


PARAMETER_FIELDS = ("step_height", "occupancy", "stiffness", "damping", "k_x", "k_y", "k_theta")


def parameter_message(**given):
    """parameter_command_t of the fields given (PARAMETER_FIELDS; None or absent: unchanged, sent as
    NaN), after the bridge's check (UsageError)."""
    from quadctl.msgs.quadctl_lcm import parameter_command_t
    unknown = set(given) - set(PARAMETER_FIELDS)
    if unknown:
        raise UsageError(f"unknown parameters {sorted(unknown)}")
    fields = {k: float("nan") if given.get(k) is None else float(given[k]) for k in PARAMETER_FIELDS}
    why = _core.check_parameter_update(**fields)
    if why:
        raise UsageError(why)
    m = parameter_command_t()
    m.utime = now_us()
    for k, v in fields.items():
        setattr(m, k, v)
    return m


def push_message(fx, fy, fz, duration):
    """push_command_t, after the bridge's check (UsageError)."""
    from quadctl.msgs.quadctl_lcm import push_command_t
    why = _core.check_push_command(fx, fy, fz, duration)
    if why:
        raise UsageError(why)
    m = push_command_t()
    m.utime = now_us()
    m.force = [float(fx), float(fy), float(fz)]
    m.duration = float(duration)
    return m


# ---- paths ---------------------------------------------------------------------------------------

def check_path_limits(p, limits, origin=(0.0, 0.0), rotation=0.0):
    """UsageError unless the controller (run with safety.max_velocity = limits) accepts the path p
    (a dict of load_path_file: type, p0, p1, p2, waypoints) placed at origin, rotation [rad]: the
    LCM bridge's own check (its peak speed limit is v_x of safety.max_velocity: the robot faces the way it walks)."""
    why = _core.check_path_command(p["type"], p["p0"], p["p1"], p["p2"], p["waypoints"], origin,
                                   rotation, command_limits(limits))
    if why:
        raise UsageError(why)


def parse_path_spec(spec):
    """A dict in the path file format read by the executable's own strict reader
    (cpp/app/config.cpp): {type, p0, p1, p2, waypoints, from_start}; raises UsageError naming the
    key. Checks the file format only, not the robot's limits (check_path_limits)."""
    import yaml
    if not isinstance(spec, dict):
        raise UsageError("path: expected a mapping with a 'type'")
    try:
        return _core.load_path_from_string(yaml.safe_dump(spec))
    except RuntimeError as e:
        raise UsageError(str(e).removeprefix("path: ")) from None


def path_from_spec(spec, limits, origin=(0.0, 0.0), rotation=0.0):
    """path_command_t fields (type, p0, p1, p2, waypoints) from a dict in the path file format,
    read by parse_path_spec and checked by check_path_limits; raises UsageError."""
    p = parse_path_spec(spec)
    check_path_limits(p, limits, origin, rotation)
    return p["type"], p["p0"], p["p1"], p["p2"], p["waypoints"]


def load_path_file(path, limits, origin=(0.0, 0.0), rotation=0.0):
    """The path file `path` (read with the path loader's limit, 1 MB, then by the executable's own
    strict reader as text), checked by check_path_limits; raises UsageError."""
    try:
        text = input_files.read_text(path, "--file")
        p = _core.load_path_from_string(text)
    except input_files.InputError as e:
        raise UsageError(str(e)) from None
    except RuntimeError as e:
        raise UsageError(input_files.one_line(f"--file '{path}': {str(e).removeprefix('path: ')}")) from None
    check_path_limits(p, limits, origin, rotation)
    return p["type"], p["p0"], p["p1"], p["p2"], p["waypoints"]


def path_message(t, p0, p1, p2, waypoints, origin=(0.0, 0.0), rotation=0.0):
    from quadctl.msgs.quadctl_lcm import path_command_t
    m = path_command_t()
    m.utime = now_us()
    m.type = t
    m.p0, m.p1, m.p2 = float(p0), float(p1), float(p2)
    m.origin = [float(origin[0]), float(origin[1])]
    m.rotation = float(rotation)
    m.num_waypoints = len(waypoints)
    m.waypoints_x = [float(p[0]) for p in waypoints]
    m.waypoints_y = [float(p[1]) for p in waypoints]
    return m
