#include "control/controller_settings.hpp"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

#include "control/command_checks.hpp"

namespace quadctl {

namespace {

// A closed or open interval, and the check of one value against it naming the config key.
struct Range {
  double lo, hi;
  bool lo_open = false, hi_open = false;
};
constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }
constexpr Range open(double lo, double hi) { return {lo, hi, true, true}; }
constexpr Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw std::invalid_argument(key + ": " + what);
}

void check(double v, const Range& r, const std::string& key) {
  const bool below = r.lo_open ? !(v > r.lo) : !(v >= r.lo);
  const bool above = r.hi_open ? !(v < r.hi) : !(v <= r.hi);
  if (std::isfinite(v) && !below && !above) return;
  std::ostringstream os;
  os << "value " << v << " is out of range " << (r.lo_open ? "(" : "[") << r.lo << ", " << r.hi
     << (r.hi_open ? ")" : "]");
  fail(key, os.str());
}

// The range an operator may set a run-time parameter to over LCM (parameter_ranges, with the
// default CommandLimits): the config's keys for the same quantities take the same range, so a
// value is accepted or refused the same way from the file and from the network.
Range parameter_range(const char* name) {
  for (const ParameterRange& r : parameter_ranges(CommandLimits{}))
    if (std::strcmp(r.name, name) == 0) return {r.lo, r.hi, r.lo_open, r.hi_open};
  throw std::logic_error(std::string("no parameter range named ") + name);
}

void check_each(const Eigen::Vector3d& v, const Range& r, const std::string& key) {
  for (int i = 0; i < 3; ++i) check(v[i], r, key + "[" + std::to_string(i) + "]");
}

// K_xd, B_xd: symmetric, the diagonal in the parameter's range, off-diagonal entries within
// +- its upper end.
void check_gain(const Eigen::Matrix3d& M, const Range& diagonal, const std::string& key) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      check(M(r, c), r == c ? diagonal : closed(-diagonal.hi, diagonal.hi),
            key + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
  if (!M.isApprox(M.transpose(), 1e-12)) fail(key, "the matrix must be symmetric");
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
  const GaitSettings& g = s.gait;
  check(g.occupancy, parameter_range("occupancy"), "gait.occupancy");
  check(g.curve_support_share, open(0.0, 1.0), "gait.curve_support_share");
  check(g.step_height, parameter_range("step_height"), "gait.step_height");
  check(g.base_height, closed(0.05, 1.0), "gait.base_height");
  check(g.step_limits.max_length, open_closed(0.0, 1.0), "gait.max_step_length");
  check(g.step_limits.min_frequency, open_closed(0.0, 10.0), "gait.min_frequency");
  check(g.step_limits.max_frequency, open_closed(0.0, 10.0), "gait.max_frequency");
  if (g.step_limits.max_frequency < g.step_limits.min_frequency)
    fail("gait.max_frequency", "must be >= gait.min_frequency");
  core_check(g.step_limits, "gait");

  check(s.body_gains.k_x, parameter_range("k_x"), "body_controller.k_x");
  check(s.body_gains.k_y, parameter_range("k_y"), "body_controller.k_y");
  check(s.body_gains.k_theta, parameter_range("k_theta"), "body_controller.k_theta");
  check(s.body_gains.min_speed_for_heading, closed(0.0, 1.0), "body_controller.min_speed_for_heading");
  core_check(s.body_gains, "body_controller");

  check_gain(s.impedance.K, parameter_range("stiffness"), "impedance.stiffness");
  check_gain(s.impedance.B, parameter_range("damping"), "impedance.damping");
  check(s.impedance.inverse.epsilon, open_closed(0.0, 1.0), "impedance.inverse_epsilon");
  check(s.impedance.inverse.lambda_max, open_closed(0.0, 1.0), "impedance.inverse_lambda_max");
  core_check(s.impedance, "impedance");
  check(s.stance_force.ramp, open_closed(0.0, 1.0), "impedance.stance_force_ramp");

  const ModeSettings& m = s.modes;
  check(m.stand_up_duration, closed(0.1, 60.0), "controller.stand_up_duration");
  check(m.lie_down_duration, closed(0.1, 60.0), "controller.lie_down_duration");
  check(m.gait_blend_duration, closed(0.01, 10.0), "controller.gait_blend_duration");
  check(m.gait_switch_duration, closed(0.01, 10.0), "controller.gait_switch_duration");
  check(m.auto_walk_delay, closed(0.0, 60.0), "controller.auto_walk_delay");
  check_each(m.lying_joint_angles, closed(-M_PI, M_PI), "controller.lying_joint_angles");

  const SafetySettings& f = s.safety;
  check(f.max_tilt, open(0.0, M_PI / 2), "safety.max_tilt");
  check(f.joint_limit_margin, closed(0.0, 0.5), "safety.joint_limit_margin");
  check(f.command_timeout, open_closed(0.0, 60.0), "safety.command_timeout");
  check(f.max_stale_ticks, closed(0, 1000), "safety.max_stale_ticks");
  check_each(f.max_velocity, closed(0.0, 5.0), "safety.max_velocity");

  const VelocityLoopSettings& v = s.velocity_loop;  // ours: checked whether enabled or not
  check(v.filter_time_constant, closed(0.0, 5.0), "velocity_loop.filter_time_constant");
  check_each(v.kp, closed(0.0, 5.0), "velocity_loop.kp");
  check_each(v.ki, closed(0.0, 20.0), "velocity_loop.ki");
  check_each(v.integrator_limit, closed(0.0, 1.0), "velocity_loop.integrator_limit");
  check(v.heading_gain, closed(0.0, 10.0), "velocity_loop.heading_gain");
  check(v.settle_time, closed(0.0, 10.0), "velocity_loop.settle_time");
  check(v.response_time, closed(0.0, 5.0), "velocity_loop.response_time");

  const RecoverySettings& r = s.recovery;  // ours: checked whether enabled or not
  check(r.attitude_gain, closed(0.0, 2.0), "recovery.attitude_gain");
  check(r.attitude_limit, closed(0.0, 0.3), "recovery.attitude_limit");
  check(r.placement_gain, closed(0.0, 1.0), "recovery.placement_gain");
  check(r.placement_limit, closed(0.0, 0.1), "recovery.placement_limit");
  check(r.swing_clearance, closed(0.0, 0.06), "recovery.swing_clearance");

  if (m.pose_source == PoseSource::Estimator) validate(s.estimator);

  if (m.velocity_source == VelocitySource::Path && s.path.type == PathType::None)
    fail("path", "the path follower (controller.velocity_source path) needs a path");
  // what a run adds
  if (!s.constant_velocity.allFinite()) fail("--velocity", "must be finite");
  check(s.fixed_step_length, closed(0.0, g.step_limits.max_length),
        "--fixed-step length (<= gait.max_step_length)");
  if (!std::isfinite(s.fixed_step_direction)) fail("--fixed-step direction", "must be finite");
  check(s.fixed_step_frequency, open_closed(0.0, 5.0), "--fixed-step frequency");
}

}  // namespace quadctl
