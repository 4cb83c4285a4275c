// The run configuration and the path files (YAML), read by the executable's own loader.
#include "bindings/expose.hpp"

#include "app/config.hpp"

namespace quadctl::bindings {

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
      .def_property_readonly(
          "sensors",
          [](const QuadctlConfig& c) {
            const SensorSettings& s = c.sensors;
            py::dict d;  // the config's keys
            d["model"] = sensor_model_name(s.model);
            d["seed"] = s.seed;
            d["latency_ticks"] = s.latency_ticks;
            d["gyro_noise_density"] = s.gyro_noise_density;
            d["gyro_bias_initial"] = s.gyro_bias_initial;
            d["gyro_bias_random_walk"] = s.gyro_bias_random_walk;
            d["accelerometer_noise_density"] = s.accelerometer_noise_density;
            d["accelerometer_bias_initial"] = s.accelerometer_bias_initial;
            d["accelerometer_bias_random_walk"] = s.accelerometer_bias_random_walk;
            d["attitude_tilt_error"] = s.attitude_tilt_error;
            d["attitude_tilt_time_constant"] = s.attitude_tilt_time_constant;
            d["attitude_yaw_drift_rate"] = s.attitude_yaw_drift_rate;
            d["attitude_yaw_random_walk"] = s.attitude_yaw_random_walk;
            d["joint_encoder_resolution"] = s.joint_encoder_resolution;
            d["joint_velocity_noise"] = s.joint_velocity_noise;
            d["foot_force_sensors"] = s.foot_force_sensors;
            d["foot_force_offset"] = s.foot_force_offset;
            d["foot_force_gain"] = s.foot_force_gain;
            d["foot_force_drift"] = s.foot_force_drift;
            d["foot_force_noise"] = s.foot_force_noise;
            d["foot_contact_threshold"] = s.foot_contact_threshold;
            return d;
          },
          "the sensors section (simulated sensors, docs/model-choices.md §5) as a dict of its keys")
      .def_property_readonly(
          "velocity_loop",
          [](const QuadctlConfig& c) {
            const VelocityLoopSettings& v = c.controller.velocity_loop;
            py::dict d;  // the config's keys
            d["enabled"] = v.enabled;
            d["static_walk"] = v.static_walk;
            d["filter_time_constant"] = v.filter_time_constant;
            d["kp"] = v.kp;
            d["ki"] = v.ki;
            d["integrator_limit"] = v.integrator_limit;
            d["heading_gain"] = v.heading_gain;
            d["settle_time"] = v.settle_time;
            d["response_time"] = v.response_time;
            return d;
          },
          "ours: the velocity_loop section (command mode's closed loop) as a dict of its keys")
      .def_property_readonly(
          "recovery",
          [](const QuadctlConfig& c) {
            const RecoverySettings& r = c.controller.recovery;
            py::dict d;  // the config's keys
            d["enabled"] = r.enabled;
            d["attitude_hold"] = r.attitude_hold;
            d["attitude_gain"] = r.attitude_gain;
            d["attitude_limit"] = r.attitude_limit;
            d["step_placement"] = r.step_placement;
            d["placement_gain"] = r.placement_gain;
            d["placement_limit"] = r.placement_limit;
            d["swing_clearance"] = r.swing_clearance;
            return d;
          },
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
