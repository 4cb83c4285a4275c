// The path: the config's "path" section and the path files (the same keys at their top level),
// read from path_schema() (app/config_schema.cpp).
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "app/config.hpp"
#include "app/config_reader.hpp"
#include "app/config_schema.hpp"
#include "app/input_file.hpp"
#include "control/body_motion.hpp"

namespace quadctl {

PathConfig read_path(const ConfigReader& r, const YAML::Node& parent, const std::string& name) {
  const std::string where = name.empty() ? "(top level)" : name;
  const YAML::Node node = name.empty() ? parent : parent[name];
  if (!node || !node.IsMap()) r.fail(where, "expected a mapping with a 'type'");
  const std::string prefix = name.empty() ? "" : name + ".";
  if (!node["type"]) r.fail(prefix + "type", "missing key");
  const std::string type = node["type"].IsScalar() ? node["type"].Scalar() : "";
  const std::string sec = name.empty() ? "path" : name;
  const PathVariant* variant = nullptr;
  for (const PathVariant& v : path_schema())
    if (type == v.name) variant = &v;
  if (variant == nullptr)
    r.fail(prefix + "type",
           "unknown path type '" + type + "' (expected lemniscate, circle, line or waypoints)");

  std::set<std::string> keys = key_names(variant->section);
  keys.insert("type");
  for (const ListedKey& k : variant->by_hand) keys.insert(k.name);
  r.section(parent, name, keys);
  PathConfig out;
  PathSpec& p = out.spec;
  p.type = variant->type;
  for (const auto& k : variant->section.keys) {
    if (const auto* f = std::get_if<schema::Field<PathConfig, double>>(&k.value))
      f->at(out) = r.number(node, sec, k.name, k.range);  // the value as written in the message
    else read_key(r, node, sec, k, out);
  }
  if (p.type == PathType::Lemniscate && p.p1 == 0.0) r.fail(sec + ".angular_speed", "must be non-zero");
  if (p.type == PathType::Circle && p.p1 == 0.0) r.fail(sec + ".speed", "must be non-zero");
  if (p.type == PathType::Waypoints) {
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
        p.waypoints[i][k] = r.number(wrap, key, "v", kWaypointRange);
      }
    }
  }
  try {
    make_path(p);  // the core's own validation (e.g. coinciding waypoints)
  } catch (const std::invalid_argument& e) {
    r.fail(sec, e.what());
  }
  return out;
}

PathConfig load_path_from_string(const std::string& yaml, const std::string& source) {
  ConfigReader r(source);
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

PathConfig load_path_file(const std::string& path) {
  // A path holds at most kMaxWaypoints points: a few kB. A huge file is refused before parsing.
  return load_path_from_string(read_input_file(path, kMaxPathFileBytes, "path file"),
                               "path file '" + path + "'");
}

}  // namespace quadctl
