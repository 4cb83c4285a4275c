// The loop of `quadctl go1-high`, written against HighLevelBackend only: read the robot's odometry
// -> the body-control stage (HighLevelController) -> write the mode and twist -> wait for the next
// tick, with the same LCM commands, --at schedule, telemetry, log and statistics as the 1 kHz loop
// (app/control_loop.hpp, whose schedule, walking metrics and pacing it shares). Always real time.
// Never allocates, locks or does I/O in the loop: the bridge's threads do the LCM and the log.
#pragma once

#include "app/control_loop.hpp"
#include "control/high_level_controller.hpp"
#include "robot/high_level_io.hpp"

namespace quadctl {

class HighLevelLoop {
 public:
  // Everything must outlive the loop.
  HighLevelLoop(HighLevelBackend& backend, HighLevelController& controller, LcmBridge& bridge,
                const ControlLoopOptions& options);

  // activate(), then ticks until max_ticks, `stop` or a backend Error, then deactivate() (zero
  // velocity, then the stand). Returns 0, or 1 when the backend failed. Call once.
  int run(const std::atomic<bool>& stop, ControlLoopProgress* progress = nullptr);

  const ControlLoopStats& stats() const { return stats_; }

 private:
  void report_backend_error(double time, const char* what);

  HighLevelBackend& backend_;
  HighLevelController& controller_;
  LcmBridge& bridge_;
  ControlLoopOptions options_;
  ControlLoopStats stats_;
  ModeSchedule schedule_;
  WalkMetrics walk_;
};

// The robot state the telemetry's robot_state_t carries for a high-level robot: its joints, IMU
// and feet (no ground truth, no commands of ours).
void to_robot_state(const HighLevelState& s, RobotState& out);

}  // namespace quadctl
