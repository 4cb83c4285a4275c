// libFuzzer target: the config loader on the bytes as the file's content: read as a run reads it
// (read_input_file with the config's size limit, from an in-memory file), then
// load_config_from_string() of app/config.hpp with the repository's models/go1 as the base
// directory (so the seed corpus' configs name the real URDF and MJCF). A config that passes every check loads
// the URDF (about a millisecond: see docs/development.md, "Fuzzing", for the cost per input). Invariants: it
// returns a config or throws std::runtime_error starting "config '<source>': " (never a YAML or other
// exception, never a crash); a returned config has its model loaded, its settings pass validate() again, and
// its path passes the bridge's path check.
#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

#include "app/config.hpp"
#include "app/input_file.hpp"
#include "app/source_dir.hpp"
#include "control/command_checks.hpp"
#include "fuzz_check.hpp"
#include "mem_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace quadctl;
  static const std::string base_dir = std::string(quadctl::source_dir()) + "/models/go1";
  static fuzz::MemFile file("fuzz_config");
  file.set(data, size);
  std::string yaml;
  try {
    yaml = read_input_file(file.name, kMaxConfigFileBytes, "config");
  } catch (const std::runtime_error& e) {  // only a file over the limit (libFuzzer's inputs are smaller)
    FUZZ_CHECK(size > kMaxConfigFileBytes);
    return 0;
  }
  FUZZ_CHECK(yaml.size() == size &&
             std::equal(yaml.begin(), yaml.end(), reinterpret_cast<const char*>(data)));
  QuadctlConfig c;
  try {
    c = load_config_from_string(yaml, base_dir, "fuzz");
  } catch (const YAML::Exception& e) {  // a std::runtime_error too: must not escape unwrapped
    fuzz::fail("fuzz_config", e.what());
  } catch (const std::runtime_error& e) {
    FUZZ_CHECK(std::string(e.what()).rfind("config 'fuzz': ", 0) == 0);
    return 0;
  }
  FUZZ_CHECK(c.model != nullptr);
  FUZZ_CHECK(!c.urdf_path.empty() && !c.mjcf_path.empty());
  try {
    validate(c.controller);
  } catch (const std::exception& e) {
    fuzz::fail("fuzz_config: accepted settings fail validate()", e.what());
  }
  FUZZ_CHECK(check_path_spec(c.controller.path, command_limits(c.controller.safety.max_velocity)).empty());
  return 0;
}
