#include "control/safety_monitor.hpp"

#include "control/controller_settings.hpp"
#include "control/mode_machine.hpp"

#include <cmath>
#include <cstdio>

#include "control/mode_machine.hpp"

namespace quadctl {

namespace {
bool fail(SafetyFault& f, const char* code) {
  f.code = code;
  return true;
}
}  // namespace

SafetyMonitor::SafetyMonitor(const QuadrupedModel& model, const ControllerSettings& settings)
    : model_(model), settings_(settings) {}

bool SafetyMonitor::bad_state(const RobotState& s, SafetyFault& f) const {
  bool ok = std::isfinite(s.time) && s.imu.orientation.coeffs().allFinite() && s.imu.gyro.allFinite();
  for (int j = 0; j < kNumJoints; ++j) ok = ok && std::isfinite(s.q[j]) && std::isfinite(s.dq[j]);
  // The ground truth only when the controller walks on it: with the estimator nothing of it is
  // read, so a bad one cannot fault the robot either.
  if (s.has_ground_truth && settings_.modes.pose_source == PoseSource::GroundTruth)
    ok = ok && s.base_position.allFinite() && s.base_orientation.coeffs().allFinite() &&
         s.base_linear_velocity.allFinite();
  if (ok) return false;
  std::snprintf(f.text, sizeof(f.text), "non-finite joint or IMU reading");
  return fail(f, "bad_state");
}

bool SafetyMonitor::robot_fault(const RobotState& s, SafetyFault& f) const {
  if (s.fault == RobotFault::None) return false;
  if (s.fault_joint >= 0 && s.fault_joint < kNumJoints)
    std::snprintf(f.text, sizeof(f.text), "the robot backend reports %s (%s)", robot_fault_name(s.fault),
                  model_.legs[s.fault_joint / 3].joint_names[s.fault_joint % 3].c_str());
  else std::snprintf(f.text, sizeof(f.text), "the robot backend reports %s", robot_fault_name(s.fault));
  return fail(f, robot_fault_name(s.fault));
}

bool SafetyMonitor::stale_state(const RobotState& s, SafetyFault& f) {
  stale_ticks_ = s.fresh ? 0 : stale_ticks_ + 1;
  if (stale_ticks_ <= settings_.safety.max_stale_ticks) return false;
  std::snprintf(f.text, sizeof(f.text), "no fresh robot state for %ld ticks (safety.max_stale_ticks %d)",
                stale_ticks_, settings_.safety.max_stale_ticks);
  return fail(f, "stale_state");
}

bool SafetyMonitor::unsafe_state(const RobotState& s, ControlMode mode, double roll, double pitch,
                                 SafetyFault& f) const {
  if (!legs_loaded(mode)) return false;
  if (std::abs(roll) > settings_.safety.max_tilt || std::abs(pitch) > settings_.safety.max_tilt) {
    std::snprintf(f.text, sizeof(f.text), "fall: roll %.2f rad, pitch %.2f rad beyond %.2f", roll, pitch,
                  settings_.safety.max_tilt);
    return fail(f, "fall");
  }
  // A measured joint angle past its limit (plus a margin: a lying robot rests its calves
  // slightly past the soft stop) while the legs are driven: a leg is caught or broken loose.
  const double m = settings_.safety.joint_limit_margin;
  for (int j = 0; j < kNumJoints; ++j) {
    const JointLimits& lim = model_.legs[j / 3].limits[j % 3];
    if (s.q[j] < lim.lower - m || s.q[j] > lim.upper + m) {
      std::snprintf(f.text, sizeof(f.text),
                    "%s at %.3f rad, beyond its limits [%.3f, %.3f] by more than %.2f",
                    model_.legs[j / 3].joint_names[j % 3].c_str(), s.q[j], lim.lower, lim.upper, m);
      return fail(f, "joint_limit");
    }
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const JointLimits& lim = model_.legs[j / 3].limits[j % 3];
    if (!(std::abs(s.dq[j]) <= lim.velocity)) {
      std::snprintf(f.text, sizeof(f.text), "%s turning at %.2f rad/s, beyond its velocity limit %.2f",
                    model_.legs[j / 3].joint_names[j % 3].c_str(), s.dq[j], lim.velocity);
      return fail(f, "joint_speed");
    }
  }
  return false;
}

bool SafetyMonitor::unsafe_command(const MotorCommands& c, SafetyFault& f) const {
  for (int j = 0; j < kNumJoints; ++j) {
    const MotorCommand& m = c.joint[j];
    const JointLimits& lim = model_.legs[j / 3].limits[j % 3];
    const bool finite = std::isfinite(m.q) && std::isfinite(m.dq) && std::isfinite(m.kp) &&
                        std::isfinite(m.kd) && std::isfinite(m.tau);
    const bool in_limits = m.kp == 0.0 || (m.q >= lim.lower - 1e-9 && m.q <= lim.upper + 1e-9);
    const bool torque_ok = std::abs(m.tau) <= lim.effort + 1e-9;
    const bool speed_ok = m.kd == 0.0 || std::abs(m.dq) <= lim.velocity;
    if (finite && in_limits && torque_ok && speed_ok) continue;
    std::snprintf(f.text, sizeof(f.text), "unsafe command on %s: %s",
                  model_.legs[j / 3].joint_names[j % 3].c_str(),
                  !finite      ? "non-finite"
                  : !in_limits ? "joint angle beyond its limits"
                  : !torque_ok ? "torque beyond the effort limit"
                               : "commanded joint speed beyond the velocity limit");
    return fail(f, "unsafe_command");
  }
  return false;
}

}  // namespace quadctl
