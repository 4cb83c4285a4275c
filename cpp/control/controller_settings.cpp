#include "control/controller_settings.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace quadctl {

namespace {

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw std::invalid_argument(key + ": " + what);
}

template <typename T>
void core_check(const T& core, const char* key) {  // the core's own validate, named by section
  try {
    validate(core);
  } catch (const std::invalid_argument& e) {
    fail(key, e.what());
  }
}

}  // namespace

void validate(const ControllerSettings& s) {
  for (const auto& section : controller_schema()) schema::check_keys(section, s);  // every key's range
  const GaitSettings& g = s.gait;
  if (g.step_limits.max_frequency < g.step_limits.min_frequency)
    fail("gait.max_frequency", "must be >= gait.min_frequency");
  core_check(g.step_limits, "gait");
  core_check(s.body_gains, "body_controller");
  core_check(s.impedance, "impedance");

  if (s.modes.pose_source == PoseSource::Estimator) validate(s.estimator);

  if (s.modes.velocity_source == VelocitySource::Path && s.path.type == PathType::None)
    fail("path", "the path follower (controller.velocity_source path) needs a path");
  // what a run adds
  if (!s.constant_velocity.allFinite()) fail("--velocity", "must be finite");
  check_range(s.fixed_step_length, closed(0.0, g.step_limits.max_length),
              "--fixed-step length (<= gait.max_step_length)");
  if (!std::isfinite(s.fixed_step_direction)) fail("--fixed-step direction", "must be finite");
  check_range(s.fixed_step_frequency, open_closed(0.0, 5.0), "--fixed-step frequency");
}

}  // namespace quadctl
