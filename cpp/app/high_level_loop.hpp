// The loop of quadctl go1-high: the tick loop (app/tick_loop.hpp) with the high level: a
// HighLevelBackend (the robot walks by itself; its odometry in) and the body-control stage
// (HighLevelController: the body twist out). Always run in real time. Its stop is zero velocity,
// then the robot's stand.
#pragma once

#include "app/loop_parts.hpp"
#include "app/tick_loop.hpp"
#include "control/high_level_controller.hpp"
#include "robot/high_level_io.hpp"

namespace quadctl {

// The robot state the telemetry's robot_state_t carries for a high-level robot: its joints, IMU
// and feet (no ground truth, no commands of ours).
void to_robot_state(const HighLevelState& s, RobotState& out);

// The tick loop's level for a HighLevelBackend (app/tick_loop.hpp says what a level provides).
class HighLevel {
 public:
  static constexpr bool kHasGroundTruth = false;  // the robot's own odometry only
  HighLevel(HighLevelBackend& backend, HighLevelController& controller)
      : backend_(&backend), controller_(&controller) {}
  HighLevelBackend& backend() { return *backend_; }
  BackendStatus read() {
    const BackendStatus r = backend_->read(state_);
    to_robot_state(state_, robot_);
    return r;
  }
  bool stale(BackendStatus) const {
    return !state_.fresh;
  }  // no refreshed HighState (normal between refreshes)
  void step(const CommandState& command, double time, ControllerOutput& out) {
    controller_->step(state_, command, time, command_, out);
  }
  BackendStatus write(const ControllerOutput&) { return backend_->write(command_); }
  BackendStatus wait_next_tick() { return BackendStatus::Ok; }  // the robot steps by itself
  bool push_trunk(const TrunkPush&) { return false; }           // a robot cannot push itself
  const RobotState& robot_state() const { return robot_; }
  ControlMode mode() const { return controller_->mode(); }
  ControlMode error_mode() const { return controller_->mode(); }
  const BodyEstimate& estimate() const { return controller_->estimate(); }
  const Vector3& frame_point() const { return controller_->frame_point(); }

 private:
  HighLevelBackend* backend_;
  HighLevelController* controller_;
  HighLevelState state_;
  HighLevelCommand command_;
  RobotState robot_;
};

class HighLevelLoop : public TickLoop<HighLevel> {
 public:
  // Everything must outlive the loop.
  HighLevelLoop(HighLevelBackend& backend, HighLevelController& controller, LcmBridge& bridge,
                const ControlLoopOptions& options)
      : TickLoop<HighLevel>(HighLevel(backend, controller), bridge, options) {}
};

extern template class TickLoop<HighLevel>;

}  // namespace quadctl
