// The strict YAML reader of the config and path files (app/config.cpp, app/path_config.cpp): a
// section's keys exactly (none missing, none unknown, none twice), each value of its schema's type
// (a quoted number is a string, not a number), every message "<file>: <key>: <problem>".
// read_section() reads a section from its schema (common/settings_schema.hpp); the ranges are
// checked afterwards, on the struct, by the section's validate() (schema::check_keys).
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>

#include <array>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "common/settings_schema.hpp"

namespace quadctl {

class ConfigReader {
 public:
  // `what_file` starts every message, e.g. "config 'models/go1/quadctl.yaml'"; relative model
  // files resolve against `base_dir`.
  explicit ConfigReader(std::string what_file, std::string base_dir = ".")
      : source_(std::move(what_file)), base_dir_(std::move(base_dir)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(source_ + ": " + key + ": " + what);
  }
  [[noreturn]] void fail_at(const std::string& key_and_what) const {  // "key: problem"
    throw std::runtime_error(source_ + ": " + key_and_what);
  }

  // The mapping `name` of `parent` (the top level if empty) with exactly the given keys.
  YAML::Node section(const YAML::Node& parent, const std::string& name,
                     const std::set<std::string>& keys) const;

  // The values of key `key` of the section `sec` (named `sec_name`). Numbers come as typed, any
  // value (the ranges are validate()'s); number() also checks a range, naming the value as written.
  double value(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const;
  double number(const YAML::Node& sec, const std::string& sec_name, const std::string& key,
                const Range& r) const;
  int integer(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const;
  uint64_t seed(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const;
  bool boolean(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const;
  std::string text(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const;
  // A list of exactly N numbers.
  template <std::size_t N>
  std::array<double, N> values(const YAML::Node& sec, const std::string& sec_name,
                               const std::string& key) const {
    std::array<double, N> out{};
    read_list(sec, sec_name, key, N, out.data());
    return out;
  }
  // A 3x3 gain: 3 numbers (its diagonal) or 3 rows of 3 numbers.
  Eigen::Matrix3d gain_matrix(const YAML::Node& sec, const std::string& sec_name,
                              const std::string& key) const;
  // A model file's path (relative: to base_dir), which must exist.
  std::string model_file(const YAML::Node& sec, const std::string& sec_name, const std::string& key) const;

 private:
  void read_list(const YAML::Node& sec, const std::string& sec_name, const std::string& key, std::size_t n,
                 double* out) const;

  std::string source_;
  std::string base_dir_;
};

// One key of a schema from the section's YAML mapping into the struct, as its type says.
template <class Root>
void read_key(const ConfigReader& r, const YAML::Node& node, const std::string& sec,
              const schema::Key<Root>& k, Root& out) {
  std::visit(
      [&](const auto& f) {
        using F = std::decay_t<decltype(f)>;
        if constexpr (std::is_same_v<F, schema::Choice<Root>>) {
          const std::string name = r.text(node, sec, k.name);
          try {
            f.set(out, name);
          } catch (const std::invalid_argument& e) {
            r.fail(sec + "." + k.name, e.what());
          }
        } else {
          auto& v = f.at(out);
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, double>) v = r.value(node, sec, k.name);
          if constexpr (std::is_same_v<T, int>) v = r.integer(node, sec, k.name);
          if constexpr (std::is_same_v<T, uint64_t>) v = r.seed(node, sec, k.name);
          if constexpr (std::is_same_v<T, bool>) v = r.boolean(node, sec, k.name);
          if constexpr (std::is_same_v<T, std::string>) v = r.model_file(node, sec, k.name);
          if constexpr (std::is_same_v<T, Eigen::Vector3d>)
            v = Eigen::Map<const Eigen::Vector3d>(r.values<3>(node, sec, k.name).data());
          if constexpr (std::is_same_v<T, std::array<double, 3>>) v = r.values<3>(node, sec, k.name);
          if constexpr (std::is_same_v<T, std::array<double, 4>>) v = r.values<4>(node, sec, k.name);
          if constexpr (std::is_same_v<T, Eigen::Matrix3d>) v = r.gain_matrix(node, sec, k.name);
        }
      },
      k.value);
}

template <class Root>
std::set<std::string> key_names(const schema::Section<Root>& s) {
  std::set<std::string> names;
  for (const schema::Key<Root>& k : s.keys) names.insert(k.name);
  return names;
}

// The section `s` of `parent` into `out`, every key of its schema (ranges unchecked).
template <class Root>
YAML::Node read_section(const ConfigReader& r, const YAML::Node& parent, const schema::Section<Root>& s,
                        Root& out) {
  const YAML::Node node = r.section(parent, s.name, key_names(s));
  for (const schema::Key<Root>& k : s.keys) read_key(r, node, s.name, k, out);
  return node;
}

// The path section `name` of `parent` (its keys at parent's top level if name is empty), by the
// keys of its type (app/path_config.cpp).
struct PathConfig;
PathConfig read_path(const ConfigReader& r, const YAML::Node& parent, const std::string& name);

}  // namespace quadctl
