#include "app/config_reader.hpp"

#include "common/quote.hpp"

#include <cmath>
#include <fstream>

namespace quadctl {

YAML::Node ConfigReader::section(const YAML::Node& parent, const std::string& name,
                                 const std::set<std::string>& keys) const {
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

double ConfigReader::value(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const {
  const std::string full = sec_name + "." + key;
  const YAML::Node n = sec[key];
  if (!n.IsScalar()) fail(full, "expected a number");
  if (n.Tag() == "!") fail(full, "expected a number, got the quoted string " + quoted(n.Scalar()));
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    fail(full, "expected a number, got " + quoted(n.Scalar()));
  }
}

double ConfigReader::number(const YAML::Node& sec, const std::string& sec_name, const std::string& key,
                            const Range& r) const {
  const double v = value(sec, sec_name, key);
  if (!in_range(v, r))
    fail(sec_name + "." + key, "value " + sec[key].Scalar() + " is out of range " + range_text(r));
  return v;
}

int ConfigReader::integer(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const {
  const double v = value(sec, sec_name, key);
  if (v != std::floor(v) || std::abs(v) > 1e9)
    fail(sec_name + "." + key, "expected a whole number, got " + sec[key].Scalar());
  return static_cast<int>(v);
}

uint64_t ConfigReader::seed(const YAML::Node& sec, const std::string& sec_name,
                            const std::string& key) const {
  const int v = integer(sec, sec_name, key);
  if (v < 0) fail(sec_name + "." + key, "expected a whole number >= 0, got " + sec[key].Scalar());
  return static_cast<uint64_t>(v);
}

bool ConfigReader::boolean(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const {
  const YAML::Node n = sec[key];
  try {
    if (n.IsScalar()) return n.as<bool>();
  } catch (const YAML::Exception&) {
  }
  fail(sec_name + "." + key, "expected true or false");
}

std::string ConfigReader::text(const YAML::Node& sec, const std::string& sec_name,
                               const std::string& key) const {
  const YAML::Node n = sec[key];
  if (!n.IsScalar() || n.Scalar().empty()) fail(sec_name + "." + key, "expected a non-empty string");
  return n.Scalar();
}

void ConfigReader::read_list(const YAML::Node& sec, const std::string& sec_name, const std::string& key,
                             std::size_t n, double* out) const {
  const std::string full = sec_name + "." + key;
  const YAML::Node list = sec[key];
  if (!list.IsSequence() || list.size() != n)
    fail(full, "expected a list of " + std::to_string(n) + " numbers");
  for (std::size_t i = 0; i < n; ++i) {
    YAML::Node wrap;
    wrap["v"] = list[i];
    out[i] = value(wrap, full + "[" + std::to_string(i) + "]", "v");
  }
}

Eigen::Matrix3d ConfigReader::gain_matrix(const YAML::Node& sec, const std::string& sec_name,
                                          const std::string& key) const {
  const std::string full = sec_name + "." + key;
  const YAML::Node n = sec[key];
  if (!n.IsSequence() || n.size() != 3) fail(full, "expected 3 numbers (a diagonal) or 3 rows of 3 numbers");
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  if (n[0].IsSequence()) {
    for (int r = 0; r < 3; ++r) {
      if (!n[r].IsSequence() || n[r].size() != 3) fail(full, "each row must have 3 numbers");
      YAML::Node wrap;
      wrap["row"] = n[r];
      const std::array<double, 3> row = values<3>(wrap, full, "row");
      for (int c = 0; c < 3; ++c) M(r, c) = row[c];
    }
  } else {
    const std::array<double, 3> d = values<3>(sec, sec_name, key);
    for (int i = 0; i < 3; ++i) M(i, i) = d[i];
  }
  return M;
}

std::string ConfigReader::model_file(const YAML::Node& sec, const std::string& sec_name,
                                     const std::string& key) const {
  std::string p = text(sec, sec_name, key);
  if (p[0] != '/') p = base_dir_ + "/" + p;
  if (!std::ifstream(p).good()) fail(sec_name + "." + key, "model file '" + p + "' cannot be opened");
  return p;
}

}  // namespace quadctl
