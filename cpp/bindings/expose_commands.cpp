// Operator commands (control/controller_io.hpp, control/command_checks.hpp): the limits and the
// checks the LCM bridge applies to every command, and the names the controller gives its modes
// and mode requests, so that the Python tools refuse what the controller refuses and say what it
// says.
#include "bindings/expose.hpp"

#include <cmath>
#include <cstring>

#include "control/command_checks.hpp"
#include "control/controller_io.hpp"

namespace quadctl::bindings {

namespace {

// The controller's name of an enum value, a ValueError for a value it does not name.
template <typename E>
std::string name_of(const char* (*name)(E), const char* what, int value) {
  const char* n = value >= 0 && value <= 255 ? name(static_cast<E>(value)) : "?";
  if (std::strcmp(n, "?") == 0)
    throw std::invalid_argument(std::string(what) + ": unknown value " + std::to_string(value));
  return n;
}

}  // namespace

void expose_commands(py::module_& m) {
  m.attr("MAX_PATH_WAYPOINTS") = kMaxPathWaypoints;  // path_command_t MAX_WAYPOINTS
  py::class_<CommandLimits>(m, "CommandLimits",
                            "What an LCM command may ask for (the bridge rejects anything outside); "
                            "quadctl sim sets max_vx, max_vy, max_wz and max_path_speed from "
                            "safety.max_velocity, the rest are these defaults.")
      .def(py::init<>())
      .def_readonly("max_vx", &CommandLimits::max_vx, "|v_x| [m/s]")
      .def_readonly("max_vy", &CommandLimits::max_vy, "|v_y| [m/s]")
      .def_readonly("max_wz", &CommandLimits::max_wz, "|omega_z| [rad/s]")
      .def_readonly("max_path_speed", &CommandLimits::max_path_speed, "peak speed along a path [m/s]")
      .def_readonly("max_path_extent", &CommandLimits::max_path_extent,
                    "|origin|, |waypoints|, radius, half length [m]")
      .def_readonly("min_step_height", &CommandLimits::min_step_height, "[m], closed range")
      .def_readonly("max_step_height", &CommandLimits::max_step_height, "[m], closed range")
      .def_readonly("min_occupancy", &CommandLimits::min_occupancy, "beta_t, open range")
      .def_readonly("max_occupancy", &CommandLimits::max_occupancy, "beta_t, open range")
      .def_readonly("max_stiffness", &CommandLimits::max_stiffness, "K_xd in (0, max] [N/m]")
      .def_readonly("max_damping", &CommandLimits::max_damping, "B_xd in [0, max] [N s/m]")
      .def_readonly("max_body_gain", &CommandLimits::max_body_gain, "k_x, k_y, k_theta in (0, max] [1/s]");
  m.def("command_limits", &command_limits, py::arg("max_velocity"),
        "The limits quadctl sim commands with for a configuration's safety.max_velocity [v_x, v_y, "
        "omega_z]: those three, the peak path speed hypot(v_x, v_y), the rest the defaults. Raises "
        "ValueError unless finite and >= 0.");

  const CommandLimits defaults;
  m.def("check_velocity_command", &check_velocity_command, py::arg("vx"), py::arg("vy"), py::arg("wz"),
        py::arg("limits") = defaults,
        "Why the LCM bridge would refuse the velocity command [v_x, v_y, omega_z], or '' if it "
        "accepts it.");
  m.def("check_push_command", &check_push_command, py::arg("fx"), py::arg("fy"), py::arg("fz"),
        py::arg("duration"),
        "Why a push command (force [N] world frame, duration [s]) is invalid, or '' (simulation only).");
  m.def("check_mode_request", &check_mode_request, py::arg("mode"),
        "Why the LCM bridge would refuse a mode command with this value (mode_command_t), or ''.");
  m.def(
      "check_path_command",
      [](int type, double p0, double p1, double p2, const std::vector<std::array<double, 2>>& waypoints,
         const Eigen::Vector2d& origin, double rotation, const CommandLimits& limits) {
        PathCommand c;
        c.type = type;
        c.p0 = p0;
        c.p1 = p1;
        c.p2 = p2;
        c.origin = origin;
        c.rotation = rotation;
        c.num_waypoints = static_cast<int>(waypoints.size());
        for (const auto& w : waypoints) {
          c.waypoints_x.push_back(w[0]);
          c.waypoints_y.push_back(w[1]);
        }
        return check_path_command(c, limits);
      },
      py::arg("type"), py::arg("p0"), py::arg("p1"), py::arg("p2"),
      py::arg("waypoints") = std::vector<std::array<double, 2>>{}, py::arg("origin") = PathCommand{}.origin,
      py::arg("rotation") = PathCommand{}.rotation, py::arg("limits") = defaults,
      "Why the LCM bridge would refuse this path command (the fields of path_command_t; waypoints "
      "[[x, y], ...]), or ''.");
  const ParameterUpdate unchanged;  // NaN: leave unchanged
  m.def(
      "check_parameter_update",
      [](double step_height, double occupancy, double stiffness, double damping, double k_x, double k_y,
         double k_theta, const CommandLimits& limits) {
        return check_parameter_update(
            ParameterUpdate{step_height, occupancy, stiffness, damping, k_x, k_y, k_theta}, limits);
      },
      py::arg("step_height") = unchanged.step_height, py::arg("occupancy") = unchanged.occupancy,
      py::arg("stiffness") = unchanged.stiffness, py::arg("damping") = unchanged.damping,
      py::arg("k_x") = unchanged.k_x, py::arg("k_y") = unchanged.k_y, py::arg("k_theta") = unchanged.k_theta,
      py::arg("limits") = defaults,
      "Why the LCM bridge would refuse this parameter command (NaN = unchanged, as "
      "parameter_command_t), or ''.");
  m.def(
      "parameter_ranges",
      [](const CommandLimits& limits) {
        py::dict d;
        for (const ParameterRange& r : parameter_ranges(limits)) d[r.name] = interval_text(r);
        return d;
      },
      py::arg("limits") = defaults,
      "{parameter: interval} of what a parameter command may set, e.g. {'occupancy': '(0, 1)', ...}.");

  m.def(
      "control_mode_name", [](int mode) { return name_of(&control_mode_name, "control_mode_name", mode); },
      py::arg("mode"),
      "The controller's name of a mode (controller_state_t MODE_*), e.g. 'stand_up'; ValueError "
      "for a value that is not a mode.");
  m.def(
      "mode_request_name",
      [](int request) { return name_of(&mode_request_name, "mode_request_name", request); },
      py::arg("request"),
      "The controller's name of a mode request (mode_command_t, 0 = none), e.g. 'lie_down'; "
      "ValueError for a value that is not a request.");
}

}  // namespace quadctl::bindings
