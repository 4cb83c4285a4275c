// The body-control stage alone (Sec. 2.6, Eq. 43-47), for a robot that walks by itself: the
// paper's Fig. 25 experiment, where the planar body controller drove the Go1 through Unitree's
// high-level interface and Unitree's own trot did the stepping. One step per tick:
//   safety before (a link lost or a stale state stops the robot, then it stands)
//   -> estimate (the robot's odometry: HighState position, velocity and IMU attitude)
//   -> commands (CommandInbox, next_mode: the same LCM commands as the full controller)
//   -> body motion (BodyMotion: the path follower Eq. 43-47, LCM velocity or a constant twist)
//   -> the mode's command to the robot (SportCommand and the twist) -> safety after -> telemetry.
// The mode machine is the full controller's (control/mode_machine.hpp): Walk and Trot both ask
// for the robot's trot. No allocation, no I/O.
#pragma once

#include "control/body_motion.hpp"
#include "control/command_inbox.hpp"
#include "control/controller_io.hpp"
#include "control/controller_settings.hpp"
#include "control/mode_machine.hpp"
#include "robot/high_level_io.hpp"

namespace quadctl {

struct HighLevelSettings {
  double stand_up_time = 2.0;      // [s] of stand-up command before the robot may report standing
  double stand_up_timeout = 10.0;  // [s] without the robot reporting standing -> Stand, a warning
  double stop_time = 1.0;          // [s] of zero velocity before a walk ends in the stand
  double stand_down_time = 2.0;    // [s] of stand-down before the robot counts as lying
};
void validate(const HighLevelSettings& s);  // throws std::invalid_argument naming the field

class HighLevelController {
 public:
  // `frame_point`: the robot frame of the planar model in the trunk frame (robot_frame_point()).
  // The settings are validated (std::invalid_argument).
  HighLevelController(const ControllerSettings& settings, const HighLevelSettings& high_level,
                      const Vector3& frame_point);

  // One tick. Deterministic: the same inputs give the same outputs. `out.commands` is not used
  // (left in damping: nothing here drives a motor); telemetry and status events are filled.
  void step(const HighLevelState& state, const CommandState& command, double time, HighLevelCommand& cmd,
            ControllerOutput& out) noexcept;

  ControlMode mode() const { return mode_; }
  bool stopping() const { return stopping_; }
  const BodyEstimate& estimate() const { return estimate_; }
  const Vector3& frame_point() const { return frame_point_; }  // the robot frame, in the trunk frame
  const ControllerSettings& settings() const { return settings_; }
  VelocitySource velocity_source() const { return body_.source(); }

 private:
  void enter(ControlMode mode, double time, ControllerOutput& out, Severity sev, const char* code,
             const char* text);
  void check_state(const HighLevelState& s, double time, ControllerOutput& out);
  void update_estimate(const HighLevelState& s);
  void read_commands(const CommandState& c, double time, ControllerOutput& out);
  void request_mode(ModeRequest r, double time, ControllerOutput& out);
  void stop(LocomotionPhase then, double time);
  void run_mode(const HighLevelState& s, double time, HighLevelCommand& cmd, ControllerOutput& out);
  void fill_telemetry(const HighLevelState& s, ControllerOutput& out) const;

  const ControllerSettings settings_;
  const HighLevelSettings high_level_;
  const Vector3 frame_point_;
  BodyControllerGains gains_;
  CommandInbox inbox_;
  BodyMotion body_;

  ControlMode mode_ = ControlMode::Passive;
  double mode_start_ = 0.0;
  uint64_t tick_ = 0;
  bool lying_ = false;  // Passive after a stand-down or damping: hold the robot down
  bool auto_stand_pending_ = false;
  // a walk that is ending: zero velocity since stop_start_, then `stop_then_`
  bool stopping_ = false;
  double stop_start_ = 0.0;
  LocomotionPhase stop_then_ = LocomotionPhase::StoppingToStand;
  HighLevelFault fault_ = HighLevelFault::None;  // the fault reported last tick
  BodyEstimate estimate_;
  PlanarPose pose_;
  CommandNews news_;
};

}  // namespace quadctl
