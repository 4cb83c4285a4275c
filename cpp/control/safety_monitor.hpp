// The safety checks around every controller step (Cheetah-Software's SafetyChecker idea): before
// the step on the state read (finite, fresh, not fallen, joints within their limits and speeds),
// after it on the motor commands (finite, within the joint, effort and velocity limits). A check
// that fails gives a fault; the controller goes to Damping with the fault's code and text.
//   bad_state       a non-finite joint, IMU or ground-truth reading
//   robot_fault     the backend reports a fault of its own (RobotFault: link_lost, power_protect,
//                   position_protect, motor_overheat, motor_off): the code is the fault's name
//   stale_state     more than safety.max_stale_ticks ticks without a fresh state (lost packets)
//   fall            |roll| or |pitch| (IMU) beyond safety.max_tilt while the legs carry the robot
//   joint_limit     a measured angle more than safety.joint_limit_margin past its URDF limit
//   joint_speed     a measured joint speed beyond its URDF velocity limit
//   unsafe_command  a command that is non-finite or beyond the joint, effort or velocity limits
#pragma once

#include "control/controller_io.hpp"
#include "core/leg_model.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

struct ControllerSettings;

struct SafetyFault {
  const char* code = nullptr;  // nullptr: no fault
  char text[kStatusTextSize] = {0};
  explicit operator bool() const { return code != nullptr; }
};

class SafetyMonitor {
 public:
  // The model and the settings must outlive the monitor.
  SafetyMonitor(const QuadrupedModel& model, const ControllerSettings& settings);

  // Before the step. Each returns true (and fills `fault`) when the check fails.
  bool bad_state(const RobotState& s, SafetyFault& fault) const;
  bool robot_fault(const RobotState& s, SafetyFault& fault) const;
  bool stale_state(const RobotState& s, SafetyFault& fault);  // counts consecutive stale ticks
  // fall, joint_limit, joint_speed: only while the legs carry the robot (legs_loaded(mode)).
  bool unsafe_state(const RobotState& s, ControlMode mode, double roll, double pitch,
                    SafetyFault& fault) const;
  // After the step, on what is about to go to the motors (not in Passive or Damping).
  bool unsafe_command(const MotorCommands& c, SafetyFault& fault) const;

  long stale_ticks() const { return stale_ticks_; }

 private:
  const QuadrupedModel& model_;
  const ControllerSettings& settings_;
  long stale_ticks_ = 0;
};

}  // namespace quadctl
