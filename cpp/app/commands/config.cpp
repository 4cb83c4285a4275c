// quadctl config: a config file checked as a run loads it (every key there, of its type, in its
// range, the model files found), and --describe: every key of the schema (app/config_schema.hpp)
// with its type, range, unit, the value the file gives it and its description; --json the same
// as JSON, from which tools/config_reference.py writes docs/configuration.md's reference (and in
// which each range's exact ends, "bounds", are what tests/python/test_config_limits.py probes).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands/commands.hpp"
#include "app/config_schema.hpp"
#include "app/data_dir.hpp"

namespace quadctl {

namespace {

using json = nlohmann::ordered_json;

struct ConfigOptions {
  std::string config = default_config_path();
  std::vector<std::string> sets;
  bool describe = false;
  bool json = false;
};

json value_json(const Eigen::Matrix3d& M) {
  if (M.isDiagonal()) return {M(0, 0), M(1, 1), M(2, 2)};  // as the file writes a diagonal gain
  return {{M(0, 0), M(0, 1), M(0, 2)}, {M(1, 0), M(1, 1), M(1, 2)}, {M(2, 0), M(2, 1), M(2, 2)}};
}
json value_json(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }
template <typename T>
json value_json(const T& v) {
  return v;
}

// A range's ends exactly (the text rounds them, e.g. [-3.14159, 3.14159]): min, max (null when
// unbounded) and whether each end is open; for a test or a tool that probes the limits.
json bounds_json(const Range& r) {
  auto end = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"min", end(r.lo)}, {"max", end(r.hi)}, {"min_open", r.lo_open}, {"max_open", r.hi_open}};
}

// A key as the reference shows it; `root` null: no value (a path type the file does not use).
template <class Root>
json key_json(const schema::Key<Root>& k, const Root* root, const std::string& config_dir) {
  json value = nullptr;
  if (root != nullptr) {
    value = std::visit([&](const auto& f) { return value_json(f.get(*root)); }, k.value);
    if (value.is_string()) {  // a model file: as the file names it, relative to its folder
      const std::string s = value.get<std::string>();
      if (s.rfind(config_dir + "/", 0) == 0) value = s.substr(config_dir.size() + 1);
    }
  }
  json row = {
      {"key", k.name},  {"type", schema::type_text(k)}, {"range", schema::range_text(k)}, {"unit", k.unit},
      {"value", value}, {"description", k.help}};
  if (!row["range"].get<std::string>().empty()) row["bounds"] = bounds_json(k.range);
  return row;
}

json path_json(const QuadctlConfig& c) {
  json keys = json::array();
  keys.push_back({{"key", "type"},
                  {"type", path_type_names()},
                  {"range", ""},
                  {"unit", ""},
                  {"value", nullptr},
                  {"description", "the path's shape; its keys follow"}});
  const PathConfig path{c.controller.path, c.controller.path_from_start};
  std::set<std::string> listed;  // from_start: once, for every type
  for (const PathVariant& v : path_schema()) {
    const bool used = v.type == path.spec.type;
    if (used) keys[0]["value"] = v.name;
    for (const auto& k : v.section.keys) {
      json row = key_json(k, used ? &path : nullptr, "");
      if (k.name == std::string("from_start")) {
        if (!listed.insert(k.name).second) continue;
        row["value"] = path.from_start;
      } else {
        row["path_type"] = v.name;
      }
      keys.push_back(row);
    }
    for (const ListedKey& k : v.by_hand)
      keys.push_back({{"key", k.name},
                      {"type", k.type},
                      {"range", range_text(k.range)},
                      {"unit", k.unit},
                      {"value", nullptr},
                      {"description", k.help},
                      {"path_type", v.name},
                      {"bounds", bounds_json(k.range)}});
  }
  return {{"name", "path"}, {"keys", keys}};
}

// Every section in file order (the path after the estimator), with the values of `c`.
json describe(const QuadctlConfig& c, const std::string& config_path) {
  const auto slash = config_path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : config_path.substr(0, slash);
  json sections = json::array();
  for_each_section(c, [&](const auto& s, const auto& root) {
    json keys = json::array();
    for (const auto& k : s.keys) keys.push_back(key_json(k, &root, dir));
    sections.push_back({{"name", s.name}, {"keys", keys}});
    if (s.name == std::string("estimator")) sections.push_back(path_json(c));
  });
  return {{"config", config_path},
          {"values", "the config file's (every key is required: the structs' defaults are not used)"},
          {"sections", sections}};
}

// A value as the YAML file writes it: 0.8, trot, [0.36, 0.3, 0.9]; "-" for none.
std::string value_text(const json& v) {
  if (v.is_null()) return "-";
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_array()) return v.dump();
  std::string out = "[";
  for (const json& e : v) out += (out.size() > 1 ? ", " : "") + value_text(e);
  return out + "]";
}

void print_text(const json& d) {
  std::printf("Every key of a quadctl config: type, range, unit, value in %s, description.\n",
              d["config"].get<std::string>().c_str());
  for (const json& s : d["sections"]) {
    std::printf("\n%s\n", s["name"].get<std::string>().c_str());
    for (const json& k : s["keys"]) {
      const std::string type =
          k["type"].get<std::string>() +
          (k["range"].get<std::string>().empty() ? "" : " " + k["range"].get<std::string>());
      const std::string when = k.contains("path_type") ? "(" + k["path_type"].get<std::string>() + ") " : "";
      std::printf("  %-30s %-34s %-16s %-20s %s%s\n", k["key"].get<std::string>().c_str(), type.c_str(),
                  k["unit"].get<std::string>().c_str(), value_text(k["value"]).c_str(), when.c_str(),
                  k["description"].get<std::string>().c_str());
    }
  }
}

int run_config(const ConfigOptions& o) {
  const QuadctlConfig c = load_config(o.config, o.sets);
  if (!o.describe) {
    std::printf("config '%s': every key given, of its type and in its range\n", o.config.c_str());
    return 0;
  }
  const json d = describe(c, o.config);
  if (o.json) std::printf("%s\n", d.dump(1).c_str());
  else print_text(d);
  return 0;
}

}  // namespace

void add_config_command(CLI::App& app, CommandRunner& run) {
  auto o = std::make_shared<ConfigOptions>();
  CLI::App* sub = add_subcommand(app, "config",
                                 "Check a config file as a run loads it, or describe every key (--describe): "
                                 "type, range, unit, value and description.");
  cli::add_text(*sub, "--config", o->config, "FILE",
                "the config (default: models/go1/quadctl.yaml: PREFIX/share/quadctl/ of an installed "
                "quadctl, else the source tree)");
  cli::add_each(
      *sub, "--set", [o](const std::string& v) { o->sets.push_back(v); }, "KEY=VALUE",
      "override one config key, e.g. --set gait.type=walk (repeatable)");
  CLI::Option* describe = sub->add_flag("--describe", o->describe,
                                        "every key: type, range, unit, value in the file, description");
  sub->add_flag("--json", o->json, "with --describe: as JSON (tools/config_reference.py reads it)")
      ->needs(describe);
  sub->callback([o, &run] { run = [o] { return run_config(*o); }; });
}

}  // namespace quadctl
