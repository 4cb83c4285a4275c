// The run configuration and the path files (YAML), read by the executable's own loader.
#include "bindings/expose.hpp"

#include "app/config.hpp"
#include "app/config_schema.hpp"

namespace quadctl::bindings {

namespace {

// A section of the config as {key: value} from its schema (a choice by its name).
py::dict section_dict(const QuadctlConfig& c, const std::string& name) {
  py::dict d;
  bool found = false;
  for_each_section(c, [&](const auto& section, const auto& root) {
    using Root = std::decay_t<decltype(root)>;
    if (name != section.name) return;
    found = true;
    for (const schema::Key<Root>& k : section.keys)
      std::visit([&](const auto& f) { d[k.name] = f.get(root); }, k.value);
  });
  if (!found) throw py::key_error("no config section '" + name + "' (the path: load_path_file)");
  return d;
}

}  // namespace

void expose_config(py::module_& m) {
  // ---- Run configuration (YAML) ---------------------------------------------------------------
  py::class_<GaitSettings>(m, "GaitSettings", "The gait section of a run configuration.")
      .def_readonly("type", &GaitSettings::type)
      .def_readonly("occupancy", &GaitSettings::occupancy, "beta_t")
      .def_readonly("curve_support_share", &GaitSettings::curve_support_share, "beta_u")
      .def_readonly("step_height", &GaitSettings::step_height)
      .def_readonly("base_height", &GaitSettings::base_height)
      .def_readonly("step_limits", &GaitSettings::step_limits)
      .def_readonly("support_stroke_matches_speed", &GaitSettings::support_stroke_matches_speed,
                    "ours: the curve's d = Eq. 21's d beta_t / 1.4 (false = paper)");
  py::class_<SafetySettings>(m, "SafetySettings", "The safety section of a run configuration.")
      .def_readonly("max_tilt", &SafetySettings::max_tilt)
      .def_readonly("joint_limit_margin", &SafetySettings::joint_limit_margin)
      .def_readonly("command_timeout", &SafetySettings::command_timeout)
      .def_readonly("max_stale_ticks", &SafetySettings::max_stale_ticks)
      .def_readonly("max_velocity", &SafetySettings::max_velocity, "|v_x|, |v_y| [m/s], |omega_z| [rad/s]");
  // The sections are the controller's settings, which the loader fills directly.
  py::class_<QuadctlConfig>(m, "QuadctlConfig", "A validated run configuration.")
      .def_readonly("source", &QuadctlConfig::source)
      .def_readonly("urdf_path", &QuadctlConfig::urdf_path)
      .def_readonly("mjcf_path", &QuadctlConfig::mjcf_path)
      .def_readonly("rotor_armature", &QuadctlConfig::rotor_armature)
      .def_property_readonly("gait", [](const QuadctlConfig& c) { return c.controller.gait; })
      .def_property_readonly("body_frame", [](const QuadctlConfig& c) { return c.controller.body_frame; })
      .def_property_readonly("body_controller",
                             [](const QuadctlConfig& c) { return c.controller.body_gains; })
      .def_property_readonly("impedance", [](const QuadctlConfig& c) { return c.controller.impedance; })
      .def_property_readonly(
          "stance_force_feed_forward",
          [](const QuadctlConfig& c) { return c.controller.stance_force.feed_forward; },
          "ours: impedance.stance_force_feed_forward (false = paper)")
      .def_property_readonly(
          "stance_force_ramp", [](const QuadctlConfig& c) { return c.controller.stance_force.ramp; },
          "ours: impedance.stance_force_ramp [s]")
      .def_property_readonly("safety", [](const QuadctlConfig& c) { return c.controller.safety; })
      .def("section", &section_dict, py::arg("name"),
           "any section but the path as a dict of its keys (from its schema), e.g. section('sensors')")
      .def_property_readonly(
          "sensors", [](const QuadctlConfig& c) { return section_dict(c, "sensors"); },
          "the sensors section (simulated sensors, docs/model-choices.md §5) as a dict of its keys")
      .def_property_readonly(
          "velocity_loop", [](const QuadctlConfig& c) { return section_dict(c, "velocity_loop"); },
          "ours: the velocity_loop section (the twist's closed loop) as a dict of its keys")
      .def_property_readonly(
          "recovery", [](const QuadctlConfig& c) { return section_dict(c, "recovery"); },
          "ours: the recovery section (attitude hold, step placement; command mode) as a dict of its keys")
      .def_property_readonly(
          "estimator", [](const QuadctlConfig& c) { return c.controller.estimator; },
          "the estimator section: EstimatorSettings (a copy)")
      .def_property_readonly(
          "pose_source",
          [](const QuadctlConfig& c) {
            return std::string(pose_source_name(c.controller.modes.pose_source));
          },
          "controller.pose_source: 'ground_truth' or 'estimator'");
  auto path_dict = [](const PathConfig& p) {
    py::dict d;
    d["type"] = static_cast<int>(p.spec.type);  // a PathType: path_command_t NONE .. WAYPOINTS
    d["p0"] = p.spec.p0;
    d["p1"] = p.spec.p1;
    d["p2"] = p.spec.p2;
    py::list pts;
    for (int i = 0; i < p.spec.num_waypoints; ++i)
      pts.append(py::make_tuple(p.spec.waypoints[i].x(), p.spec.waypoints[i].y()));
    d["waypoints"] = pts;
    d["from_start"] = p.from_start;
    return d;
  };
  m.def(
      "load_path_file", [path_dict](const std::string& f) { return path_dict(load_path_file(f)); },
      py::arg("path"),
      "Read and validate a path file (the format of `quadctl sim --path`): a dict with type, p0, p1, "
      "p2, waypoints, from_start; raises RuntimeError naming the key.");
  m.def(
      "load_path_from_string",
      [path_dict](const std::string& text) { return path_dict(load_path_from_string(text)); },
      py::arg("yaml"), "load_path_file for YAML text.");
  m.def("load_config", &load_config, py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
        "Read and validate a quadctl YAML config; overrides: ['section.key=VALUE', ...] as by "
        "`quadctl --set`; raises RuntimeError naming the key or file.");
  m.def("load_config_from_string", &load_config_from_string, py::arg("yaml"), py::arg("base_dir"),
        py::arg("source_name") = "<string>", py::arg("overrides") = std::vector<std::string>{},
        "load_config for YAML text; relative model paths resolve against base_dir.");
}

}  // namespace quadctl::bindings
