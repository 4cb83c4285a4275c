"""Names of the values the LCM messages carry, for every tool: one table each, derived from the
constants of the generated types (the `const` declarations of lcm_types/*.lcm, which
cpp/comm/lcm_messages.cpp static_asserts equal to the C++ enums of cpp/control/controller_io.hpp).

Each table maps value -> name, the constant's name in lower case without its prefix
(controller_state_t.MODE_STAND_UP -> MODES[1] == "stand_up"), in value order. Compare values with
the generated constants themselves (controller_state_t.MODE_TROT), never with bare numbers.
"""
from quadctl.msgs import quadctl_lcm
from quadctl.msgs.quadctl_lcm import controller_state_t

# The fields whose values are a type's constants: (type, field) -> (type holding them, prefix,
# constants that are not values of the field). The tables below and the export's JSON Schemas
# (mcap_export.py) are made from it.
ENUM_FIELDS = {
    ("controller_state_t", "mode"): ("controller_state_t", "MODE_", ()),
    ("controller_state_t", "gait"): ("controller_state_t", "GAIT_", ()),
    ("controller_state_t", "velocity_source"): ("controller_state_t", "SOURCE_", ()),
    ("status_t", "severity"): ("status_t", "", ()),
    ("status_t", "mode"): ("controller_state_t", "MODE_", ()),
    ("body_estimate_t", "status"): ("body_estimate_t", "STATUS_", ()),
    ("mode_command_t", "mode"): ("mode_command_t", "", ()),
    ("path_command_t", "type"): ("path_command_t", "", ("MAX_WAYPOINTS",)),
}


def named(constants, type_name, field):
    """{value: name} of the constants ({NAME: value}: a generated type's, or parsed out of its .lcm
    file) that are the values of the field (ENUM_FIELDS): names without the prefix, lower case, in
    value order. ValueError when two share a value or there is none."""
    owner, prefix, exclude = ENUM_FIELDS[(type_name, field)]
    found = {}
    for key, value in constants.items():
        if not (key.isupper() and key.startswith(prefix) and key not in exclude and isinstance(value, int)):
            continue
        if value in found:
            raise ValueError(f"{owner}: {prefix}{found[value].upper()} and {key} share the value {value}")
        found[value] = key[len(prefix):].lower()
    if not found:
        raise ValueError(f"{owner} has no {prefix}* constants (lcm_types/{owner}.lcm)")
    return dict(sorted(found.items()))


def _names(type_name, field):
    """named() of the constants of the generated type holding them (ImportError when wrong)."""
    try:
        return named(vars(getattr(quadctl_lcm, ENUM_FIELDS[(type_name, field)][0])), type_name, field)
    except ValueError as e:
        raise ImportError(str(e)) from None


MODES = _names("controller_state_t", "mode")                  # controller_state_t.mode, status_t.mode
GAITS = _names("controller_state_t", "gait")                  # controller_state_t.gait
VELOCITY_SOURCES = _names("controller_state_t", "velocity_source")
MODE_REQUESTS = _names("mode_command_t", "mode")              # mode_command_t.mode (0, none, is not sent)
PATH_TYPES = _names("path_command_t", "type")                 # path_command_t.type
SEVERITIES = _names("status_t", "severity")                   # status_t.severity
ESTIMATE_STATUSES = _names("body_estimate_t", "status")       # body_estimate_t.status

# The modes in which the gait runs (the robot walks or trots).
GAIT_MODES = (controller_state_t.MODE_WALK, controller_state_t.MODE_TROT)


def shown(table):
    """The names in capitals with dashes, as the text tools show them: {1: 'STAND-UP', ...}."""
    return {v: n.upper().replace("_", "-") for v, n in table.items()}


def name_of(table, value):
    """The value's name, or the number as text for a value the table does not know."""
    return table.get(value, str(value))
