#include "app/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace quadctl {

namespace {

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error("config '" + source_ + "': " + key + ": " + what);
  }

  // A mapping with exactly the given keys.
  YAML::Node section(const YAML::Node& parent, const std::string& name,
                     const std::set<std::string>& keys) {
    const std::string where = name.empty() ? "(top level)" : name;
    const YAML::Node node = name.empty() ? parent : parent[name.substr(name.rfind('.') + 1)];
    if (!node) fail(where, "missing section");
    if (!node.IsMap()) fail(where, "expected a mapping of keys");
    for (const auto& kv : node) {
      const std::string k = kv.first.as<std::string>();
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

  double number(const YAML::Node& sec, const std::string& sec_name, const std::string& key,
                double lo, double hi, bool lo_open = false, bool hi_open = false) const {
    const std::string full = sec_name + "." + key;
    const YAML::Node n = sec[key];
    double v;
    if (!n.IsScalar()) fail(full, "expected a number");
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(full, "expected a number, got '" + n.Scalar() + "'");
    }
    const bool below = lo_open ? !(v > lo) : !(v >= lo);
    const bool above = hi_open ? !(v < hi) : !(v <= hi);
    if (!std::isfinite(v) || below || above) {
      std::ostringstream os;
      os << "value " << n.Scalar() << " is out of range " << (lo_open ? "(" : "[") << lo << ", "
         << hi << (hi_open ? ")" : "]");
      fail(full, os.str());
    }
    return v;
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
  auto choice(const YAML::Node& sec, const std::string& sec_name, const std::string& key,
              Parse parse) const {
    const std::string s = text(sec, sec_name, key);
    try {
      return parse(s);
    } catch (const std::invalid_argument& e) {
      fail(sec_name + "." + key, e.what());
    }
  }

  std::array<double, 3> triple(const YAML::Node& sec, const std::string& sec_name,
                               const std::string& key, double lo, double hi) const {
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

  // A 3x3 gain: 3 numbers (diagonal) or 3 lists of 3 numbers (full, symmetric).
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
        const auto row = triple(wrap, full, "row", -1e7, 1e7);
        for (int c = 0; c < 3; ++c) M(r, c) = row[c];
      }
      if (!M.isApprox(M.transpose(), 1e-12)) fail(full, "the matrix must be symmetric");
    } else {
      const auto d = triple(sec, sec_name, key, 0.0, 1e7);
      M.diagonal() << d[0], d[1], d[2];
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

}  // namespace

QuadctlConfig load_config_from_string(const std::string& yaml, const std::string& base_dir,
                                      const std::string& source) {
  Reader r(source);
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    r.fail("(file)", std::string("not valid YAML: ") + e.what());
  }
  QuadctlConfig c;
  c.source = source;
  r.section(root, "", {"model", "gait", "body_controller", "impedance"});

  const YAML::Node model = r.section(root, "model", {"urdf", "mjcf", "rotor_armature"});
  c.urdf_path = r.model_file(model, "model", "urdf", base_dir);
  c.mjcf_path = r.model_file(model, "model", "mjcf", base_dir);
  c.rotor_armature = r.triple(model, "model", "rotor_armature", 0.0, 1.0);

  const YAML::Node gait = r.section(root, "gait",
                                    {"type", "occupancy", "curve_support_share", "step_height",
                                     "base_height", "max_step_length", "min_frequency",
                                     "max_frequency"});
  c.gait.type = r.choice(gait, "gait", "type", gait_from_name);
  c.gait.occupancy = r.number(gait, "gait", "occupancy", 0.0, 1.0, true, true);
  c.gait.curve_support_share = r.number(gait, "gait", "curve_support_share", 0.0, 1.0, true, true);
  c.gait.step_height = r.number(gait, "gait", "step_height", 0.0, 0.3);
  c.gait.base_height = r.number(gait, "gait", "base_height", 0.05, 1.0);
  c.gait.step_limits.max_length = r.number(gait, "gait", "max_step_length", 0.0, 1.0, true);
  c.gait.step_limits.min_frequency = r.number(gait, "gait", "min_frequency", 0.0, 10.0, true);
  c.gait.step_limits.max_frequency = r.number(gait, "gait", "max_frequency", 0.0, 10.0, true);
  if (c.gait.step_limits.max_frequency < c.gait.step_limits.min_frequency)
    r.fail("gait.max_frequency", "must be >= gait.min_frequency");

  const YAML::Node body = r.section(root, "body_controller",
                                    {"frame", "k_x", "k_y", "k_theta", "min_speed_for_heading"});
  c.body_frame = r.choice(body, "body_controller", "frame", body_frame_from_name);
  c.body_controller.k_x = r.number(body, "body_controller", "k_x", 0.0, 100.0);
  c.body_controller.k_y = r.number(body, "body_controller", "k_y", 0.0, 100.0);
  c.body_controller.k_theta = r.number(body, "body_controller", "k_theta", 0.0, 100.0);
  c.body_controller.min_speed_for_heading =
      r.number(body, "body_controller", "min_speed_for_heading", 0.0, 1.0);

  const YAML::Node imp = r.section(root, "impedance",
                                   {"mode", "stiffness", "damping", "feed_forward",
                                    "inverse_epsilon", "inverse_lambda_max"});
  c.impedance.mode = r.choice(imp, "impedance", "mode", impedance_mode_from_name);
  c.impedance.K = r.gain_matrix(imp, "impedance", "stiffness");
  c.impedance.B = r.gain_matrix(imp, "impedance", "damping");
  c.impedance.feed_forward = r.boolean(imp, "impedance", "feed_forward");
  c.impedance.inverse.epsilon = r.number(imp, "impedance", "inverse_epsilon", 0.0, 1.0, true);
  c.impedance.inverse.lambda_max = r.number(imp, "impedance", "inverse_lambda_max", 0.0, 1.0, true);
  try {
    validate(c.impedance);
  } catch (const std::invalid_argument& e) {
    r.fail("impedance", e.what());
  }
  return c;
}

QuadctlConfig load_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("config '" + path + "': cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  return load_config_from_string(ss.str(), dir, path);
}

}  // namespace quadctl
