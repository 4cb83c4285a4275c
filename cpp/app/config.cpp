#include "app/config.hpp"

#include "app/model_file.hpp"
#include "control/command_checks.hpp"
#include "control/quadruped_controller.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

namespace quadctl {

namespace {

class Reader {
 public:
  // `what_file` starts every message, e.g. "config 'models/go1/quadctl.yaml'".
  explicit Reader(std::string what_file) : source_(std::move(what_file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(source_ + ": " + key + ": " + what);
  }
  [[noreturn]] void fail_at(const std::string& key_and_what) const {  // "key: problem"
    throw std::runtime_error(source_ + ": " + key_and_what);
  }

  // A mapping with exactly the given keys.
  YAML::Node section(const YAML::Node& parent, const std::string& name, const std::set<std::string>& keys) {
    const std::string where = name.empty() ? "(top level)" : name;
    const YAML::Node node = name.empty() ? parent : parent[name];
    if (!node) fail(where, "missing section");
    if (!node.IsMap()) fail(where, "expected a mapping of keys");
    std::set<std::string> seen;
    for (const auto& kv : node) {
      // A list or mapping as a key (YAML's "? [a, b]: ..."): as<std::string>() would throw a bare
      // yaml-cpp "bad conversion" naming neither file nor key (found by tests/fuzz/fuzz_config).
      if (!kv.first.IsScalar()) fail(where, "a key must be a name, not a list or mapping");
      const std::string k = kv.first.as<std::string>();
      if (!seen.insert(k).second)
        fail(name.empty() ? k : name + "." + k, "appears twice (only one value may be given)");
      if (!keys.count(k)) {
        std::string known;
        for (const auto& s : keys) known += (known.empty() ? "" : ", ") + s;
        fail(name.empty() ? k : name + "." + k, "unknown key (known: " + known + ")");
      }
    }
    for (const auto& k : keys)
      if (!node[k]) fail(name.empty() ? k : name + "." + k, "missing key");
    return node;
  }

  // A number, any value (non-finite included): validate(ControllerSettings) checks the ranges of
  // the controller's keys.
  double value(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const {
    const std::string full = sec_name + "." + key;
    const YAML::Node n = sec[key];
    if (!n.IsScalar()) fail(full, "expected a number");
    if (n.Tag() == "!") fail(full, "expected a number, got the quoted string '" + n.Scalar() + "'");
    try {
      return n.as<double>();
    } catch (const YAML::Exception&) {
      fail(full, "expected a number, got '" + n.Scalar() + "'");
    }
  }

  // A finite number within [lo, hi] (or open ends): the keys outside the controller's settings.
  double number(const YAML::Node& sec, const std::string& sec_name, const std::string& key, double lo,
                double hi, bool lo_open = false, bool hi_open = false) const {
    const double v = value(sec, sec_name, key);
    const bool below = lo_open ? !(v > lo) : !(v >= lo);
    const bool above = hi_open ? !(v < hi) : !(v <= hi);
    if (!std::isfinite(v) || below || above) {
      std::ostringstream os;
      os << "value " << sec[key].Scalar() << " is out of range " << (lo_open ? "(" : "[") << lo << ", " << hi
         << (hi_open ? ")" : "]");
      fail(sec_name + "." + key, os.str());
    }
    return v;
  }

  int integer(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const {
    const double v = value(sec, sec_name, key);
    if (v != std::floor(v) || std::abs(v) > 1e9)
      fail(sec_name + "." + key, "expected a whole number, got " + sec[key].Scalar());
    return static_cast<int>(v);
  }

  Eigen::Vector3d values3(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const {
    const std::string full = sec_name + "." + key;
    const YAML::Node n = sec[key];
    if (!n.IsSequence() || n.size() != 3) fail(full, "expected a list of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      YAML::Node wrap;
      wrap["v"] = n[i];
      out[i] = value(wrap, full + "[" + std::to_string(i) + "]", "v");
    }
    return out;
  }

  // A list of exactly N numbers (any value: the caller's validate checks the ranges).
  template <std::size_t N>
  std::array<double, N> values(const YAML::Node& sec, const std::string& sec_name,
                               const std::string& key) const {
    const std::string full = sec_name + "." + key;
    const YAML::Node n = sec[key];
    if (!n.IsSequence() || n.size() != N) fail(full, "expected a list of " + std::to_string(N) + " numbers");
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      YAML::Node wrap;
      wrap["v"] = n[i];
      out[i] = value(wrap, full + "[" + std::to_string(i) + "]", "v");
    }
    return out;
  }

  bool boolean(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const {
    const YAML::Node n = sec[key];
    try {
      if (n.IsScalar()) return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
    fail(sec_name + "." + key, "expected true or false");
  }

  std::string text(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const {
    const YAML::Node n = sec[key];
    if (!n.IsScalar() || n.Scalar().empty()) fail(sec_name + "." + key, "expected a non-empty string");
    return n.Scalar();
  }

  template <typename Parse>
  auto choice(const YAML::Node& sec, const std::string& sec_name, const std::string& key, Parse parse) const {
    const std::string s = text(sec, sec_name, key);
    try {
      return parse(s);
    } catch (const std::invalid_argument& e) {
      fail(sec_name + "." + key, e.what());
    }
  }

  std::array<double, 3> triple(const YAML::Node& sec, const std::string& sec_name, const std::string& key,
                               double lo, double hi) const {
    const std::string full = sec_name + "." + key;
    const YAML::Node n = sec[key];
    if (!n.IsSequence() || n.size() != 3) fail(full, "expected a list of 3 numbers");
    std::array<double, 3> out{};
    for (int i = 0; i < 3; ++i) {
      YAML::Node wrap;
      wrap["v"] = n[i];
      out[i] = number(wrap, full, "v", lo, hi);
    }
    return out;
  }

  // A 3x3 gain: 3 numbers (diagonal) or 3 lists of 3 numbers (full); validate() checks it.
  Eigen::Matrix3d gain_matrix(const YAML::Node& sec, const std::string& sec_name,
                              const std::string& key) const {
    const std::string full = sec_name + "." + key;
    const YAML::Node n = sec[key];
    if (!n.IsSequence() || n.size() != 3)
      fail(full, "expected 3 numbers (a diagonal) or 3 rows of 3 numbers");
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    if (n[0].IsSequence()) {
      for (int r = 0; r < 3; ++r) {
        if (!n[r].IsSequence() || n[r].size() != 3) fail(full, "each row must have 3 numbers");
        YAML::Node wrap;
        wrap["row"] = n[r];
        M.row(r) = values3(wrap, full, "row").transpose();
      }
    } else {
      M.diagonal() = values3(sec, sec_name, key);
    }
    return M;
  }

  std::string model_file(const YAML::Node& sec, const std::string& sec_name, const std::string& key,
                         const std::string& base_dir) const {
    std::string p = text(sec, sec_name, key);
    if (p[0] != '/') p = base_dir + "/" + p;
    if (!std::ifstream(p).good()) fail(sec_name + "." + key, "model file '" + p + "' cannot be opened");
    return p;
  }

 private:
  std::string source_;
};

PathConfig read_path(Reader& r, const YAML::Node& parent, const std::string& name) {
  const std::string where = name.empty() ? "(top level)" : name;
  const YAML::Node node = name.empty() ? parent : parent[name];
  if (!node || !node.IsMap()) r.fail(where, "expected a mapping with a 'type'");
  const std::string prefix = name.empty() ? "" : name + ".";
  if (!node["type"]) r.fail(prefix + "type", "missing key");
  const std::string type = node["type"].IsScalar() ? node["type"].Scalar() : "";
  PathConfig out;
  PathSpec& p = out.spec;
  const std::string sec = name.empty() ? "path" : name;
  if (type == "lemniscate") {
    r.section(parent, name, {"type", "from_start", "length", "angular_speed", "start_phase"});
    p.type = PathType::Lemniscate;
    p.p0 = r.number(node, sec, "length", 0.0, 100.0, true);
    p.p1 = r.number(node, sec, "angular_speed", -10.0, 10.0);
    if (p.p1 == 0.0) r.fail(sec + ".angular_speed", "must be non-zero");
    p.p2 = r.number(node, sec, "start_phase", -100.0, 100.0);
  } else if (type == "circle") {
    r.section(parent, name, {"type", "from_start", "radius", "speed", "start_angle"});
    p.type = PathType::Circle;
    p.p0 = r.number(node, sec, "radius", 0.0, 100.0, true);
    p.p1 = r.number(node, sec, "speed", -5.0, 5.0);
    if (p.p1 == 0.0) r.fail(sec + ".speed", "must be non-zero");
    p.p2 = r.number(node, sec, "start_angle", -100.0, 100.0);
  } else if (type == "line") {
    r.section(parent, name, {"type", "from_start", "speed"});
    p.type = PathType::Line;
    p.p0 = r.number(node, sec, "speed", 0.0, 5.0);
  } else if (type == "waypoints") {
    r.section(parent, name, {"type", "from_start", "speed", "points"});
    p.type = PathType::Waypoints;
    p.p0 = r.number(node, sec, "speed", 0.0, 5.0, true);
    const YAML::Node pts = node["points"];
    if (!pts.IsSequence() || pts.size() < 2 || pts.size() > static_cast<size_t>(kMaxWaypoints))
      r.fail(sec + ".points", "expected a list of 2 to " + std::to_string(kMaxWaypoints) + " [x, y] points");
    p.num_waypoints = static_cast<int>(pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      const std::string key = sec + ".points[" + std::to_string(i) + "]";
      if (!pts[i].IsSequence() || pts[i].size() != 2) r.fail(key, "expected [x, y]");
      for (int k = 0; k < 2; ++k) {
        YAML::Node wrap;
        wrap["v"] = pts[i][k];
        p.waypoints[i][k] = r.number(wrap, key, "v", -1e4, 1e4);
      }
    }
  } else {
    r.fail(prefix + "type",
           "unknown path type '" + type + "' (expected lemniscate, circle, line or waypoints)");
  }
  out.from_start = r.boolean(node, sec, "from_start");
  try {
    make_path(p);  // the core's own validation (e.g. coinciding waypoints)
  } catch (const std::invalid_argument& e) {
    r.fail(sec, e.what());
  }
  return out;
}

}  // namespace

PathConfig load_path_from_string(const std::string& yaml, const std::string& source) {
  Reader r(source);
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    r.fail("(file)", std::string("not valid YAML: ") + e.what());
  }
  // The file holds what the config's "path" section holds: read it as that section, so the
  // messages name the keys the same way (path.radius, ...).
  YAML::Node wrapper;
  wrapper["path"] = root;
  return read_path(r, wrapper, "path");
}

bool parse_decimal(const std::string& text, double& out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front())) ||
      text.find_first_of("xXpP") != std::string::npos)
    return false;
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  double x = 0.0;
  in >> x;
  if (in.fail() || !in.eof() || !std::isfinite(x)) return false;
  out = x;
  return true;
}

PathConfig load_path_file(const std::string& path) {
  std::ifstream in(path, std::ios::ate);
  if (!in) throw std::runtime_error("path file '" + path + "': cannot open the file");
  // A path holds at most kMaxWaypoints points: a few kB. Refuse a huge file before parsing it.
  constexpr std::streamoff kMaxPathFileBytes = 1 << 20;
  if (in.tellg() > kMaxPathFileBytes)
    throw std::runtime_error("path file '" + path + "': " + std::to_string(in.tellg()) +
                             " bytes, more than " + std::to_string(kMaxPathFileBytes) +
                             " (a path has at most " + std::to_string(kMaxWaypoints) + " waypoints)");
  in.seekg(0);
  std::stringstream ss;
  ss << in.rdbuf();
  return load_path_from_string(ss.str(), "path file '" + path + "'");
}

namespace {

// `KEY=VALUE` overrides (KEY = section.name) applied to the parsed tree in place, so that the
// strict reader sees each value as it was typed (a quoted number stays a quoted string).
void apply_overrides(YAML::Node& root, const std::vector<std::string>& overrides) {
  for (const std::string& kv : overrides) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::runtime_error("--set '" + kv + "': expected KEY=VALUE");
    const std::string key = kv.substr(0, eq), val = kv.substr(eq + 1);
    const auto dot = key.find('.');
    if (dot == std::string::npos) throw std::runtime_error("--set '" + kv + "': KEY is section.name");
    const std::string sec = key.substr(0, dot), name = key.substr(dot + 1);
    if (!root.IsMap() || !root[sec] || !root[sec].IsMap())
      throw std::runtime_error("--set " + key + ": unknown section '" + sec + "'");
    if (!root[sec][name]) throw std::runtime_error("--set " + key + ": unknown key");
    try {
      root[sec][name] = YAML::Load(val);
    } catch (const YAML::Exception& e) {
      throw std::runtime_error("--set " + key + ": value is not valid YAML: " + e.what());
    }
  }
}

}  // namespace

QuadctlConfig load_config_from_string(const std::string& yaml, const std::string& base_dir,
                                      const std::string& source, const std::vector<std::string>& overrides) {
  Reader r("config '" + source + "'");
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    r.fail("(file)", std::string("not valid YAML: ") + e.what());
  }
  apply_overrides(root, overrides);
  QuadctlConfig c;
  c.source = source;
  r.section(root, "",
            {"model", "gait", "body_controller", "impedance", "controller", "safety", "velocity_loop",
             "recovery", "estimator", "path", "sensors", "sim", "terrain"});

  const YAML::Node model = r.section(root, "model", {"urdf", "mjcf", "rotor_armature"});
  c.urdf_path = r.model_file(model, "model", "urdf", base_dir);
  c.mjcf_path = r.model_file(model, "model", "mjcf", base_dir);
  c.rotor_armature = r.triple(model, "model", "rotor_armature", 0.0, 1.0);

  ControllerSettings& k = c.controller;  // filled directly; validate() checks every range below
  const YAML::Node gait =
      r.section(root, "gait",
                {"type", "occupancy", "curve_support_share", "step_height", "base_height", "max_step_length",
                 "min_frequency", "max_frequency", "support_stroke_matches_speed"});
  k.gait.type = r.choice(gait, "gait", "type", gait_from_name);
  k.gait.occupancy = r.value(gait, "gait", "occupancy");
  k.gait.curve_support_share = r.value(gait, "gait", "curve_support_share");
  k.gait.step_height = r.value(gait, "gait", "step_height");
  k.gait.base_height = r.value(gait, "gait", "base_height");
  k.gait.step_limits.max_length = r.value(gait, "gait", "max_step_length");
  k.gait.step_limits.min_frequency = r.value(gait, "gait", "min_frequency");
  k.gait.step_limits.max_frequency = r.value(gait, "gait", "max_frequency");
  k.gait.support_stroke_matches_speed = r.boolean(gait, "gait", "support_stroke_matches_speed");  // ours

  const YAML::Node body =
      r.section(root, "body_controller", {"frame", "k_x", "k_y", "k_theta", "min_speed_for_heading"});
  k.body_frame = r.choice(body, "body_controller", "frame", body_frame_from_name);
  k.body_gains.k_x = r.value(body, "body_controller", "k_x");
  k.body_gains.k_y = r.value(body, "body_controller", "k_y");
  k.body_gains.k_theta = r.value(body, "body_controller", "k_theta");
  k.body_gains.min_speed_for_heading = r.value(body, "body_controller", "min_speed_for_heading");

  const YAML::Node imp =
      r.section(root, "impedance",
                {"mode", "stiffness", "damping", "feed_forward", "joint_coupling_feed_forward",
                 "stance_force_feed_forward", "stance_force_ramp", "inverse_epsilon", "inverse_lambda_max"});
  k.impedance.mode = r.choice(imp, "impedance", "mode", impedance_mode_from_name);
  k.impedance.K = r.gain_matrix(imp, "impedance", "stiffness");
  k.impedance.B = r.gain_matrix(imp, "impedance", "damping");
  k.impedance.feed_forward = r.boolean(imp, "impedance", "feed_forward");
  k.impedance.joint_coupling_feed_forward = r.boolean(imp, "impedance", "joint_coupling_feed_forward");
  k.stance_force.feed_forward = r.boolean(imp, "impedance", "stance_force_feed_forward");  // ours
  k.stance_force.ramp = r.value(imp, "impedance", "stance_force_ramp");                    // ours
  k.impedance.inverse.epsilon = r.value(imp, "impedance", "inverse_epsilon");
  k.impedance.inverse.lambda_max = r.value(imp, "impedance", "inverse_lambda_max");

  const YAML::Node ctl =
      r.section(root, "controller",
                {"stand_up_duration", "lie_down_duration", "gait_blend_duration", "gait_switch_duration",
                 "lying_joint_angles", "velocity_source", "pose_source", "auto_walk_delay"});
  k.modes.stand_up_duration = r.value(ctl, "controller", "stand_up_duration");
  k.modes.lie_down_duration = r.value(ctl, "controller", "lie_down_duration");
  k.modes.gait_blend_duration = r.value(ctl, "controller", "gait_blend_duration");
  k.modes.gait_switch_duration = r.value(ctl, "controller", "gait_switch_duration");
  k.modes.auto_walk_delay = r.value(ctl, "controller", "auto_walk_delay");
  k.modes.lying_joint_angles = r.values3(ctl, "controller", "lying_joint_angles");
  k.modes.velocity_source = r.choice(ctl, "controller", "velocity_source", [](const std::string& v) {
    if (v == "path") return VelocitySource::Path;
    if (v == "command") return VelocitySource::Command;
    throw std::invalid_argument("unknown velocity source '" + v + "' (expected path or command)");
  });
  k.modes.pose_source = r.choice(ctl, "controller", "pose_source", pose_source_from_name);

  const YAML::Node saf =
      r.section(root, "safety",
                {"max_tilt", "joint_limit_margin", "command_timeout", "max_stale_ticks", "max_velocity"});
  k.safety.max_tilt = r.value(saf, "safety", "max_tilt");
  k.safety.joint_limit_margin = r.value(saf, "safety", "joint_limit_margin");
  k.safety.command_timeout = r.value(saf, "safety", "command_timeout");
  k.safety.max_stale_ticks = r.integer(saf, "safety", "max_stale_ticks");
  k.safety.max_velocity = r.values3(saf, "safety", "max_velocity");

  const YAML::Node vl = r.section(root, "velocity_loop",  // ours: command mode's closed loop
                                  {"enabled", "static_walk", "filter_time_constant", "kp", "ki",
                                   "integrator_limit", "heading_gain", "settle_time", "response_time"});
  k.velocity_loop.enabled = r.boolean(vl, "velocity_loop", "enabled");
  k.velocity_loop.static_walk = r.boolean(vl, "velocity_loop", "static_walk");
  k.velocity_loop.filter_time_constant = r.value(vl, "velocity_loop", "filter_time_constant");
  k.velocity_loop.kp = r.values3(vl, "velocity_loop", "kp");
  k.velocity_loop.ki = r.values3(vl, "velocity_loop", "ki");
  k.velocity_loop.integrator_limit = r.values3(vl, "velocity_loop", "integrator_limit");
  k.velocity_loop.heading_gain = r.value(vl, "velocity_loop", "heading_gain");
  k.velocity_loop.settle_time = r.value(vl, "velocity_loop", "settle_time");
  k.velocity_loop.response_time = r.value(vl, "velocity_loop", "response_time");

  const YAML::Node rec =
      r.section(root, "recovery",  // ours: swing clearance, attitude hold, step placement
                {"enabled", "attitude_hold", "attitude_gain", "attitude_limit", "step_placement",
                 "placement_gain", "placement_limit", "swing_clearance"});
  k.recovery.enabled = r.boolean(rec, "recovery", "enabled");
  k.recovery.attitude_hold = r.boolean(rec, "recovery", "attitude_hold");
  k.recovery.attitude_gain = r.value(rec, "recovery", "attitude_gain");
  k.recovery.attitude_limit = r.value(rec, "recovery", "attitude_limit");
  k.recovery.step_placement = r.boolean(rec, "recovery", "step_placement");
  k.recovery.placement_gain = r.value(rec, "recovery", "placement_gain");
  k.recovery.placement_limit = r.value(rec, "recovery", "placement_limit");
  k.recovery.swing_clearance = r.value(rec, "recovery", "swing_clearance");

  const YAML::Node est =
      r.section(root, "estimator",
                {"accelerometer_noise", "foot_slip_noise", "swing_noise_scale", "kinematics_noise",
                 "foot_velocity_noise", "foot_height_noise", "foot_radius", "gyro_bias_window", "still_rate",
                 "max_velocity_std", "max_speed", "force_threshold_fraction"});
  EstimatorSettings& e = k.estimator;
  e.accelerometer_noise = r.value(est, "estimator", "accelerometer_noise");
  e.foot_slip_noise = r.value(est, "estimator", "foot_slip_noise");
  e.swing_noise_scale = r.value(est, "estimator", "swing_noise_scale");
  e.kinematics_noise = r.value(est, "estimator", "kinematics_noise");
  e.foot_velocity_noise = r.value(est, "estimator", "foot_velocity_noise");
  e.foot_height_noise = r.value(est, "estimator", "foot_height_noise");
  e.foot_radius = r.value(est, "estimator", "foot_radius");
  e.gyro_bias_window = r.value(est, "estimator", "gyro_bias_window");
  e.still_rate = r.value(est, "estimator", "still_rate");
  e.max_velocity_std = r.value(est, "estimator", "max_velocity_std");
  e.max_speed = r.value(est, "estimator", "max_speed");
  e.contact.force_threshold_fraction = r.value(est, "estimator", "force_threshold_fraction");
  try {
    validate(e);  // whichever pose source runs: a config is complete and in range
  } catch (const std::invalid_argument& ex) {
    r.fail_at(ex.what());
  }

  // The simulator's sensors (sim only; validate(SensorSettings) checks every range).
  const YAML::Node sen = r.section(root, "sensors",
                                   {"model",
                                    "seed",
                                    "latency_ticks",
                                    "gyro_noise_density",
                                    "gyro_bias_initial",
                                    "gyro_bias_random_walk",
                                    "accelerometer_noise_density",
                                    "accelerometer_bias_initial",
                                    "accelerometer_bias_random_walk",
                                    "attitude_tilt_error",
                                    "attitude_tilt_time_constant",
                                    "attitude_yaw_drift_rate",
                                    "attitude_yaw_random_walk",
                                    "joint_encoder_resolution",
                                    "joint_velocity_noise",
                                    "foot_force_sensors",
                                    "foot_force_offset",
                                    "foot_force_gain",
                                    "foot_force_drift",
                                    "foot_force_noise",
                                    "foot_contact_threshold"});
  SensorSettings& ss = c.sensors;
  ss.model = r.choice(sen, "sensors", "model", sensor_model_from_name);
  const int seed = r.integer(sen, "sensors", "seed");
  if (seed < 0) r.fail("sensors.seed", "expected a whole number >= 0, got " + sen["seed"].Scalar());
  ss.seed = static_cast<uint64_t>(seed);
  ss.latency_ticks = r.integer(sen, "sensors", "latency_ticks");
  ss.gyro_noise_density = r.value(sen, "sensors", "gyro_noise_density");
  ss.gyro_bias_initial = r.value(sen, "sensors", "gyro_bias_initial");
  ss.gyro_bias_random_walk = r.value(sen, "sensors", "gyro_bias_random_walk");
  ss.accelerometer_noise_density = r.value(sen, "sensors", "accelerometer_noise_density");
  ss.accelerometer_bias_initial = r.value(sen, "sensors", "accelerometer_bias_initial");
  ss.accelerometer_bias_random_walk = r.value(sen, "sensors", "accelerometer_bias_random_walk");
  ss.attitude_tilt_error = r.value(sen, "sensors", "attitude_tilt_error");
  ss.attitude_tilt_time_constant = r.value(sen, "sensors", "attitude_tilt_time_constant");
  ss.attitude_yaw_drift_rate = r.value(sen, "sensors", "attitude_yaw_drift_rate");
  ss.attitude_yaw_random_walk = r.value(sen, "sensors", "attitude_yaw_random_walk");
  ss.joint_encoder_resolution = r.values<3>(sen, "sensors", "joint_encoder_resolution");
  ss.joint_velocity_noise = r.value(sen, "sensors", "joint_velocity_noise");
  ss.foot_force_sensors = r.boolean(sen, "sensors", "foot_force_sensors");
  ss.foot_force_offset = r.values<kNumLegs>(sen, "sensors", "foot_force_offset");
  ss.foot_force_gain = r.values<kNumLegs>(sen, "sensors", "foot_force_gain");
  ss.foot_force_drift = r.value(sen, "sensors", "foot_force_drift");
  ss.foot_force_noise = r.value(sen, "sensors", "foot_force_noise");
  ss.foot_contact_threshold = r.value(sen, "sensors", "foot_contact_threshold");
  try {
    validate(ss);
  } catch (const std::invalid_argument& e) {
    r.fail_at(e.what());
  }

  // The simulated world (sim only; validate(SimWorldSettings) checks every range).
  const YAML::Node sim = r.section(root, "sim", {"floor_friction", "payload_mass", "payload_position"});
  SimWorldSettings& w = c.world;
  w.floor_friction = r.values<3>(sim, "sim", "floor_friction");
  w.payload_mass = r.value(sim, "sim", "payload_mass");
  w.payload_position = r.values<3>(sim, "sim", "payload_position");
  const YAML::Node ter = r.section(root, "terrain",
                                   {"type", "start", "length", "width", "step_height", "ramp_angle",
                                    "rough_amplitude", "rough_seed", "patch_friction"});
  TerrainSettings& t = w.terrain;
  t.type = r.choice(ter, "terrain", "type", terrain_type_from_name);
  t.start = r.value(ter, "terrain", "start");
  t.length = r.value(ter, "terrain", "length");
  t.width = r.value(ter, "terrain", "width");
  t.step_height = r.value(ter, "terrain", "step_height");
  t.ramp_angle = r.value(ter, "terrain", "ramp_angle");
  t.rough_amplitude = r.value(ter, "terrain", "rough_amplitude");
  const int terrain_seed = r.integer(ter, "terrain", "rough_seed");
  if (terrain_seed < 0)
    r.fail("terrain.rough_seed", "expected a whole number >= 0, got " + ter["rough_seed"].Scalar());
  t.rough_seed = static_cast<uint64_t>(terrain_seed);
  t.patch_friction = r.value(ter, "terrain", "patch_friction");
  try {
    validate(w);
  } catch (const std::invalid_argument& e) {
    r.fail_at(e.what());
  }
  if (t.type != TerrainType::Flat) {  // its scene beside model.mjcf
    const std::string scene = terrain_scene_path(c.mjcf_path, t.type);
    if (!std::ifstream(scene).good())
      r.fail("terrain.type", std::string(terrain_type_name(t.type)) + ": its scene '" + scene +
                                 "' cannot be opened (terrain_<type>.xml beside model.mjcf)");
  }

  const PathConfig path = read_path(r, root, "path");
  k.path = path.spec;
  k.path_from_start = path.from_start;
  try {
    validate(k);  // every range, named by its key
  } catch (const std::invalid_argument& e) {
    r.fail_at(e.what());
  }
  // The path as the bridge would check a path command (the same limits, the same words).
  const std::string path_problem = check_path_spec(k.path, command_limits(k.safety.max_velocity));
  if (!path_problem.empty()) r.fail("path", path_problem);
  // The settings against the robot: the stance, the lying pose and the step envelope within the
  // reach and joint limits of the config's own URDF, loaded here once for the whole run.
  QuadrupedModel robot = load_quadruped_model(c.urdf_path);
  set_armature(robot, c.rotor_armature);
  try {
    check_settings_reachable(robot, k);
  } catch (const std::invalid_argument& e) {
    r.fail("(settings)", e.what());
  }
  try {  // safety.max_velocity within the step envelope the gait limits allow
    check_velocity_envelope(robot, k);
  } catch (const std::invalid_argument& e) {
    r.fail_at(e.what());
  }
  c.model = std::make_shared<const QuadrupedModel>(std::move(robot));
  return c;
}

QuadctlConfig load_config(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("config '" + path + "': cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return load_config_from_string(ss.str(), dir, path, overrides);
}

}  // namespace quadctl
