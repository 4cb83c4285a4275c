// The 1 kHz loop of the full stack (quadctl sim, go1-low): the tick loop (app/tick_loop.hpp) with
// the low level: a RobotBackend (MuJoCo, the Go1 over UDP, a fake in the unit tests) and the
// QuadrupedController that sends it 12 motor commands a tick. Its stop is damping on every motor.
#pragma once

#include "app/loop_parts.hpp"
#include "app/tick_loop.hpp"
#include "control/quadruped_controller.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

// The tick loop's level for a RobotBackend (app/tick_loop.hpp says what a level provides).
class LowLevel {
 public:
  static constexpr bool kHasGroundTruth = true;  // a simulation's; a robot's state says it has none
  LowLevel(RobotBackend& backend, QuadrupedController& controller)
      : backend_(&backend), controller_(&controller) {}
  RobotBackend& backend() { return *backend_; }
  BackendStatus read() { return backend_->read(state_); }
  bool stale(BackendStatus read) const { return read == BackendStatus::Timeout; }  // state.fresh = false
  void step(const CommandState& command, double time, ControllerOutput& out) {
    controller_->step(state_, command, time, out);
  }
  BackendStatus write(const ControllerOutput& out) { return backend_->write(out.commands); }
  BackendStatus wait_next_tick() { return backend_->wait_next_tick(); }
  bool push_trunk(const TrunkPush& p) { return backend_->push_trunk(p.force, p.duration); }
  const RobotState& robot_state() const { return state_; }
  ControlMode mode() const { return controller_->mode(); }
  ControlMode error_mode() const { return ControlMode::Damping; }  // what deactivate() left the motors in
  const BodyEstimate& estimate() const { return controller_->estimate(); }
  const Vector3& frame_point() const { return controller_->frame_point(); }

 private:
  RobotBackend* backend_;
  QuadrupedController* controller_;
  RobotState state_;
};

class ControlLoop : public TickLoop<LowLevel> {
 public:
  // Everything must outlive the loop.
  ControlLoop(RobotBackend& backend, QuadrupedController& controller, LcmBridge& bridge,
              const ControlLoopOptions& options)
      : TickLoop<LowLevel>(LowLevel(backend, controller), bridge, options) {}
};

extern template class TickLoop<LowLevel>;

}  // namespace quadctl
