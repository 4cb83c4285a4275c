#include "control/high_level_controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "common/range.hpp"
#include "estimation/state_estimator.hpp"

namespace quadctl {

const char* sport_command_name(SportCommand c) {
  switch (c) {
    case SportCommand::Idle: return "idle";
    case SportCommand::StandUp: return "stand_up";
    case SportCommand::Stand: return "stand";
    case SportCommand::Walk: return "walk";
    case SportCommand::StandDown: return "stand_down";
    case SportCommand::Damping: return "damping";
  }
  return "unknown";
}

const char* high_level_fault_name(HighLevelFault f) {
  switch (f) {
    case HighLevelFault::None: return "none";
    case HighLevelFault::LinkLost: return "link_lost";
    case HighLevelFault::StaleState: return "stale_state";
  }
  return "unknown";
}

void validate(const HighLevelSettings& s) {
  check_range(s.stand_up_time, closed(0.0, 30.0), "high level: stand_up_time");
  check_range(s.stand_up_timeout, closed(s.stand_up_time, 60.0), "high level: stand_up_timeout");
  check_range(s.stop_time, closed(0.0, 10.0), "high level: stop_time");
  check_range(s.stand_down_time, closed(0.0, 30.0), "high level: stand_down_time");
}

namespace {
const ControllerSettings& validated(const ControllerSettings& s) {
  validate(s);
  return s;
}
const HighLevelSettings& validated(const HighLevelSettings& s) {
  validate(s);
  return s;
}
// The robot reports that it stands (Go1HighMode idle, force stand or velocity walking).
bool reports_standing(uint8_t robot_mode) { return robot_mode <= 2; }
}  // namespace

HighLevelController::HighLevelController(const ControllerSettings& settings,
                                         const HighLevelSettings& high_level, const Vector3& frame_point)
    : settings_(validated(settings)),
      high_level_(validated(high_level)),
      frame_point_(frame_point),
      gains_(settings_.body_gains),
      body_(settings_) {
  if (settings_.modes.velocity_source == VelocitySource::FixedStep)
    throw std::invalid_argument("high level: the fixed-step leg test needs the legs (go1-low or sim)");
  if (settings_.auto_walk)
    throw std::invalid_argument(
        "high level: the walk never starts by itself (an LCM mode command or --at T:trot)");
  auto_stand_pending_ = settings_.auto_stand;
}

void HighLevelController::enter(ControlMode mode, double time, ControllerOutput& out, Severity sev,
                                const char* code, const char* text) {
  const ControlMode previous = mode_;
  mode_ = mode;
  mode_start_ = time;
  if (mode != ControlMode::Walk && mode != ControlMode::Trot) stopping_ = false;
  add_event(out, time, sev, mode, code, "%s -> %s: %s", control_mode_name(previous), control_mode_name(mode),
            text);
}

void HighLevelController::stop(LocomotionPhase then, double time) {
  if (!stopping_) stop_start_ = time;
  stopping_ = true;
  stop_then_ = then;
}

void HighLevelController::step(const HighLevelState& s, const CommandState& c, double time,
                               HighLevelCommand& cmd, ControllerOutput& out) noexcept {
  out.num_events = 0;
  out.commands = MotorCommands{};
  out.commands.damping = true;  // not used: the robot's own gait drives its motors
  out.telemetry = Telemetry{};
  out.telemetry.time = time;
  out.telemetry.tick = tick_++;
  cmd = HighLevelCommand{};
  try {
    check_state(s, time, out);  // safety before: link and freshness
    update_estimate(s);
    read_commands(c, time, out);
    run_mode(s, time, cmd, out);
  } catch (const std::exception&) {
    // A core function refused its input: the robot stops where it is.
    if (is_gait_mode(mode_) || mode_ == ControlMode::StandUp) {
      enter(ControlMode::Stand, time, out, Severity::Fault, "internal_error",
            "a controller computation rejected its input: standing");
    }
    cmd.mode = SportCommand::Stand;
    cmd.twist.setZero();
  }
  // Safety after: a walking twist is finite and the robot frame's (Eq. 44, what the limits are for)
  // within safety.max_velocity, else the robot stands. (The trunk's may differ by omega x r; the
  // backend clamps it into the sport mode's ranges.)
  if (cmd.mode == SportCommand::Walk) {
    const Eigen::Vector3d& planned = out.telemetry.twist_cmd;
    bool ok = cmd.twist.allFinite() && planned.allFinite();
    for (int i = 0; i < 3 && ok; ++i) ok = std::abs(planned[i]) <= settings_.safety.max_velocity[i] + 1e-12;
    if (!ok) {
      enter(ControlMode::Stand, time, out, Severity::Fault, "unsafe_command",
            "a body twist that is not finite or beyond safety.max_velocity: standing");
      cmd.mode = SportCommand::Stand;
      cmd.twist.setZero();
    }
  }
  fill_telemetry(s, out);
}

void HighLevelController::check_state(const HighLevelState& s, double time, ControllerOutput& out) {
  // A link lost or a stale state: the odometry cannot be trusted, so nothing may walk on it. The
  // robot stops (zero velocity for stop_time), then stands; it stays standing when the state is
  // fresh again (the operator asks for the walk again).
  const HighLevelFault f = s.fault;
  if (f != fault_) {
    if (f != HighLevelFault::None) {
      add_event(out, time, Severity::Warning, mode_, high_level_fault_name(f), "%s (state %.3f s old): %s",
                f == HighLevelFault::LinkLost ? "no valid state from the robot"
                                              : "the robot's state is not refreshed",
                s.state_age, is_gait_mode(mode_) ? "stopping, then standing" : "holding");
    } else {
      add_event(out, time, Severity::Info, mode_, "state", "the robot's state is fresh again (was %s)",
                high_level_fault_name(fault_));
    }
    fault_ = f;
  }
  if (f == HighLevelFault::None) return;
  if (is_gait_mode(mode_)) stop(LocomotionPhase::StoppingToStand, time);
}

void HighLevelController::update_estimate(const HighLevelState& s) {
  // The robot's odometry as the estimate: position and velocity from its own estimator, attitude
  // from its IMU; valid while the state is fresh and finite.
  BodyEstimate& e = estimate_;
  const bool finite =
      s.position.allFinite() && s.velocity.allFinite() && s.imu.orientation.coeffs().allFinite();
  e.valid = finite && s.fault == HighLevelFault::None;
  e.status = !finite ? EstimateStatus::BadInput : e.valid ? EstimateStatus::Ok : EstimateStatus::NoContact;
  if (!finite) return;
  e.position = s.position;
  e.orientation = s.imu.orientation.normalized();
  roll_pitch_yaw(e.orientation, e.roll, e.pitch, e.yaw);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(e.yaw).toRotationMatrix();
  e.linear_velocity << R * s.velocity.head<2>(), 0.0;
  e.angular_velocity = s.imu.gyro;
  if (e.valid) pose_ = robot_frame_pose(e, frame_point_);
}

void HighLevelController::read_commands(const CommandState& c, double time, ControllerOutput& out) {
  inbox_.take(c, news_);
  if (news_.velocity) body_.command_velocity(c.velocity, time, mode_, out);
  if (news_.path) body_.command_path(c.path, time, mode_, out);
  if (news_.params) {
    const ParameterUpdate& p = news_.params_changed;
    if (std::isfinite(p.k_x)) gains_.k_x = p.k_x;  // Eq. 45 gains: at once
    if (std::isfinite(p.k_y)) gains_.k_y = p.k_y;
    if (std::isfinite(p.k_theta)) gains_.k_theta = p.k_theta;
    const bool legs = std::isfinite(p.step_height) || std::isfinite(p.occupancy) ||
                      std::isfinite(p.stiffness) || std::isfinite(p.damping);
    add_event(out, time, legs ? Severity::Warning : Severity::Info, mode_, "parameters", "%s",
              legs ? "body gains updated; step and leg parameters ignored (the robot's own gait steps)"
                   : "body gains updated");
  }
  if (news_.estop) request_mode(ModeRequest::EStop, time, out);  // before the mode request: latched
  if (news_.mode != ModeRequest::None) request_mode(news_.mode, time, out);
}

void HighLevelController::request_mode(ModeRequest r, double time, ControllerOutput& out) {
  const LocomotionPhase phase = !is_gait_mode(mode_) ? LocomotionPhase::Idle
                                : stopping_          ? stop_then_
                                                     : LocomotionPhase::Stepping;
  const ModeTransition t = next_mode(mode_, r, phase);
  switch (t.action) {
    case ModeAction::None: return;
    case ModeAction::Ignore: add_event(out, time, t.severity, mode_, t.code, "%s", t.text); return;
    case ModeAction::EStop:
      lying_ = true;
      enter(t.mode, time, out, t.severity, t.code, t.text);
      return;
    case ModeAction::Resume: enter(t.mode, time, out, t.severity, t.code, t.text); return;
    case ModeAction::StandUpFromMeasured:
    case ModeAction::StandUpFromReference: enter(t.mode, time, out, t.severity, t.code, t.text); return;
    case ModeAction::LieDown: enter(t.mode, time, out, t.severity, t.code, t.text); return;
    case ModeAction::StartGait:
      if (fault_ != HighLevelFault::None) {
        add_event(out, time, Severity::Warning, mode_, "ignored", "no walk while the robot's state is %s",
                  high_level_fault_name(fault_));
        return;
      }
      body_.gait_started(time);
      // Walk or trot: the robot's own trot (its sport mode has no static walk).
      enter(ControlMode::Trot, time, out, t.severity, t.code,
            t.mode == ControlMode::Walk ? "walking (the robot's own trot: it has no static walk)"
                                        : "walking (the robot's own trot)");
      return;
    case ModeAction::SwitchGait:  // the robot has one gait: as asking for the running one again
    case ModeAction::KeepGait:
      stopping_ = false;
      body_.gait_resumed(time);
      return;
    case ModeAction::StopGait: stop(t.phase, time); return;
  }
}

void HighLevelController::run_mode(const HighLevelState& s, double time, HighLevelCommand& cmd,
                                   ControllerOutput& out) {
  Telemetry& tel = out.telemetry;
  switch (mode_) {
    case ControlMode::Passive:
      cmd.mode = lying_ ? SportCommand::StandDown : SportCommand::Idle;
      if (auto_stand_pending_) {
        auto_stand_pending_ = false;
        enter(ControlMode::StandUp, time, out, Severity::Info, "mode", "auto: standing up");
      }
      return;
    case ControlMode::Damping: cmd.mode = SportCommand::Damping; return;
    case ControlMode::StandUp: {
      const double t = time - mode_start_;
      cmd.mode = t < high_level_.stand_up_time ? SportCommand::StandUp : SportCommand::Stand;
      // Standing once the robot says so in a state refreshed since the stand-up began (also when
      // refreshed slowly: standing is no motion).
      if (t >= high_level_.stand_up_time && reports_standing(s.robot_mode) && s.state_age < t &&
          s.fault != HighLevelFault::LinkLost) {
        lying_ = false;
        enter(ControlMode::Stand, time, out, Severity::Info, "mode", "standing");
      } else if (t >= high_level_.stand_up_timeout) {
        lying_ = false;
        enter(ControlMode::Stand, time, out, Severity::Warning, "mode",
              "the robot did not report standing in time; commanding the stand");
      }
      return;
    }
    case ControlMode::Stand: cmd.mode = SportCommand::Stand; return;
    case ControlMode::LieDown:
      cmd.mode = SportCommand::StandDown;
      if (time - mode_start_ >= high_level_.stand_down_time) {
        lying_ = true;
        enter(ControlMode::Passive, time, out, Severity::Info, "mode", "lying");
      }
      return;
    case ControlMode::Walk:
    case ControlMode::Trot: {
      bool stop_now = false;
      Eigen::Vector3d twist =
          body_.update(estimate_.valid ? &pose_ : nullptr, gains_, time, stopping_, mode_, out, stop_now);
      if (stop_now) stop(LocomotionPhase::StoppingToStand, time);
      if (stopping_) twist.setZero();
      tel.twist_cmd = twist;      // Eq. 44's: of the robot frame
      tel.twist_planned = twist;  // the Go1's own gait plans it (no step envelope of ours)
      cmd.mode = SportCommand::Walk;
      // The robot walks at the velocity of its trunk: the robot frame's point r (the front
      // shoulders, Eq. 33, or the body centre) moves at v_r = v_trunk + omega x r.
      cmd.twist = Eigen::Vector3d(twist[0] + twist[2] * frame_point_.y(),
                                  twist[1] - twist[2] * frame_point_.x(), twist[2]);
      if (stopping_ && time - stop_start_ >= high_level_.stop_time) {
        if (stop_then_ == LocomotionPhase::StoppingToLieDown) {
          enter(ControlMode::LieDown, time, out, Severity::Info, "mode", "stopped, lying down");
          cmd.mode = SportCommand::StandDown;
        } else {
          enter(ControlMode::Stand, time, out, Severity::Info, "mode", "stopped");
          cmd.mode = SportCommand::Stand;
        }
        cmd.twist.setZero();
      }
      return;
    }
  }
}

void HighLevelController::fill_telemetry(const HighLevelState& s, ControllerOutput& out) const {
  Telemetry& tel = out.telemetry;
  tel.mode = mode_;
  tel.gait = GaitType::Trot;
  tel.velocity_source = body_.source();
  if (estimate_.valid) {  // the pose the body controller used
    tel.x = pose_.x;
    tel.y = pose_.y;
    tel.yaw = pose_.theta;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    tel.q[j] = s.q[j];
    tel.dq[j] = s.dq[j];
    tel.tau[j] = s.tau[j];
  }
  tel.roll = estimate_.roll;
  tel.pitch = estimate_.pitch;
  // The odometry goes out as the estimate (QUADCTL_ESTIMATE): what the body controller walked on.
  tel.has_estimate = true;
  static const LegContacts kNoContacts{};
  static const RobotState kNoGroundTruth{};
  fill_estimate_telemetry(estimate_, kNoContacts, s.fresh, 0.0, kNoGroundTruth, tel.estimate);
}

}  // namespace quadctl
