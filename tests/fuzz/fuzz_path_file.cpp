// libFuzzer target: the path-file reader (`quadctl sim --path FILE`), load_path_file() of
// app/config.hpp, on the bytes as the file's content. The file is an in-memory file (memfd),
// opened by its /proc/self/fd name, so the reader's own open / size check / read run.
// Invariants: the reader returns a path or throws std::runtime_error naming the file (never a
// YAML or other exception, never a crash); a returned path has finite numbers, a known type, at
// most kMaxWaypoints waypoints and builds (make_path).
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

#include "app/config.hpp"
#include "control/body_motion.hpp"
#include "fuzz_check.hpp"
#include "mem_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace quadctl;
  static fuzz::MemFile file("fuzz_path_file");
  file.set(data, size);
  PathConfig p;
  try {
    p = load_path_file(file.name);
  } catch (const YAML::Exception& e) {  // a std::runtime_error too: must not escape unwrapped
    fuzz::fail("fuzz_path_file", e.what());
  } catch (const std::runtime_error& e) {
    FUZZ_CHECK(std::string(e.what()).rfind("path file '" + file.name + "': ", 0) == 0);
    return 0;
  }
  const PathSpec& s = p.spec;
  FUZZ_CHECK(s.type == PathType::Lemniscate || s.type == PathType::Circle || s.type == PathType::Line ||
             s.type == PathType::Waypoints);
  FUZZ_CHECK(std::isfinite(s.p0) && std::isfinite(s.p1) && std::isfinite(s.p2) && s.origin.allFinite() &&
             std::isfinite(s.rotation));
  FUZZ_CHECK(s.num_waypoints >= 0 && s.num_waypoints <= kMaxWaypoints);
  FUZZ_CHECK((s.type == PathType::Waypoints) == (s.num_waypoints >= 2));
  for (int i = 0; i < s.num_waypoints; ++i) FUZZ_CHECK(s.waypoints[i].allFinite());
  try {
    make_path(s);
  } catch (const std::exception& e) {
    fuzz::fail("fuzz_path_file: an accepted path does not build", e.what());
  }
  return 0;
}
