#include "control/quadruped_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace quadctl {

namespace {

const ControllerSettings& validated(const ControllerSettings& s) {
  validate(s);
  return s;
}

// P3 of each leg: the nominal (standing) feet at the base height, each within reach.
std::array<Vector3, kNumLegs> standing_feet(const QuadrupedModel& model, const ControllerSettings& s) {
  std::array<Vector3, kNumLegs> feet;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    feet[leg] = nominal_foot_position(model.legs[leg], s.gait.base_height);
    if (leg_inverse_kinematics(model.legs[leg], feet[leg]).status != IkStatus::Ok)
      throw std::invalid_argument(std::string("controller settings: base_height ") +
                                  std::to_string(s.gait.base_height) + " puts the " + leg_name(leg) +
                                  " foot out of reach");
  }
  return feet;
}

// Where lie-down takes the feet: the lying joint angles, each within its limits.
std::array<Vector3, kNumLegs> lying_feet(const QuadrupedModel& model, const ControllerSettings& s) {
  std::array<Vector3, kNumLegs> feet;
  LegWorkspace ws;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int j = 0; j < kJointsPerLeg; ++j)
      if (s.modes.lying_joint_angles[j] < model.legs[leg].limits[j].lower ||
          s.modes.lying_joint_angles[j] > model.legs[leg].limits[j].upper)
        throw std::invalid_argument("controller settings: lying joint angle of " +
                                    model.legs[leg].joint_names[j] + " is beyond its limits");
    leg_forward_kinematics(model.legs[leg], s.modes.lying_joint_angles, ws);
    feet[leg] = ws.foot;
  }
  return feet;
}

// The robot frame of the planar model in the trunk frame: between the front shoulders (Eq. 33)
// or at the body centre (Eq. 39), from the nominal feet.
Vector3 robot_frame_point(BodyFrame frame, const std::array<Vector3, kNumLegs>& f) {
  if (frame == BodyFrame::FrontShoulders)
    return Vector3(0.5 * (f[FR].x() + f[FL].x()), 0.5 * (f[FR].y() + f[FL].y()), 0.0);
  return Vector3(0.25 * (f[0].x() + f[1].x() + f[2].x() + f[3].x()),
                 0.25 * (f[0].y() + f[1].y() + f[2].y() + f[3].y()), 0.0);
}

std::string envelope_error(const ControllerSettings& s) {
  return "controller settings: step_height " + std::to_string(s.gait.step_height) + " with max_step_length " +
         std::to_string(s.gait.step_limits.max_length) +
         " takes a foot out of reach or beyond the joint limits";
}

// The highest step the trot may plan for a step height h: h, plus Eq. R3's clearance when recovery
// is on (ours).
double recovery_step_height(const ControllerSettings& s, double h) {
  return h + (s.recovery.enabled ? s.recovery.swing_clearance : 0.0);
}

std::string recovery_error(const ControllerSettings& s) {
  return "recovery.swing_clearance: " + std::to_string(s.recovery.swing_clearance) + " on gait.step_height " +
         std::to_string(s.gait.step_height) + " takes a foot out of reach or beyond the joint limits";
}

GaitType gait_of(ControlMode m) { return m == ControlMode::Trot ? GaitType::Trot : GaitType::StaticWalk; }

}  // namespace

void check_settings_reachable(const QuadrupedModel& model, const ControllerSettings& s) {
  validate(s);
  const std::array<Vector3, kNumLegs> nominal = standing_feet(model, s);
  lying_feet(model, s);
  StepCurve scratch(s.gait.curve_support_share);
  if (!step_envelope_reachable(model, nominal, s.gait.step_limits.max_length, s.gait.step_height, scratch))
    throw std::invalid_argument(envelope_error(s));
  if (!step_envelope_reachable(model, nominal, s.gait.step_limits.max_length,
                               recovery_step_height(s, s.gait.step_height), scratch))
    throw std::invalid_argument(recovery_error(s));
}

Eigen::Vector3d velocity_envelope(const QuadrupedModel& model, const ControllerSettings& s) {
  return twist_envelope(s.body_frame, body_geometry_from_feet(standing_feet(model, s)), s.gait.step_limits);
}

void check_velocity_envelope(const QuadrupedModel& model, const ControllerSettings& s) {
  validate(s);
  const Eigen::Vector3d envelope = velocity_envelope(model, s);
  static const char* axis[3] = {"|v_x| alone", "|v_y| alone", "|omega_z| alone"};
  static const char* unit[3] = {"m/s", "m/s", "rad/s"};
  for (int i = 0; i < 3; ++i) {
    if (s.safety.max_velocity[i] <= envelope[i]) continue;
    char text[320];
    std::snprintf(text, sizeof text,
                  "safety.max_velocity[%d]: value %g is beyond the step envelope %.4g %s (%s: the fastest "
                  "leg reaches gait.max_step_length %g m x gait.max_frequency %g Hz = %g m/s; "
                  "body_controller.frame %s)",
                  i, s.safety.max_velocity[i], envelope[i], unit[i], axis[i], s.gait.step_limits.max_length,
                  s.gait.step_limits.max_frequency, max_leg_speed(s.gait.step_limits),
                  body_frame_name(s.body_frame));
    throw std::invalid_argument(text);
  }
}

Vector3 robot_frame_point(const QuadrupedModel& model, const ControllerSettings& s) {
  return robot_frame_point(s.body_frame, standing_feet(model, s));
}

// ---- controller -------------------------------------------------------------------------------

QuadrupedController::QuadrupedController(const QuadrupedModel& model, const ControllerSettings& s)
    : model_(model),
      settings_(validated(s)),
      nominal_feet_(standing_feet(model, settings_)),
      lying_feet_(lying_feet(model, settings_)),
      geometry_(body_geometry_from_feet(nominal_feet_)),  // L, C from the nominal feet
      frame_point_(robot_frame_point(settings_.body_frame, nominal_feet_)),
      runtime_{settings_.body_gains, settings_.impedance, settings_.gait.step_height,
               settings_.gait.occupancy},
      safety_(model, settings_),
      estimator_(make_state_estimator(settings_.modes.pose_source, model_, settings_.estimator)),
      body_(settings_),
      locomotion_(settings_, nominal_feet_),
      legs_(model, settings_),
      cap_(settings_.body_frame, geometry_, settings_.gait.step_limits),
      vloop_(settings_.velocity_loop, settings_.body_frame, geometry_, settings_.gait.step_limits,
             settings_.safety.max_velocity),
      recovery_(settings_.recovery) {
  check_velocity_envelope(model, settings_);
  if (!locomotion_.step_envelope_reachable(model, settings_.gait.step_height))
    throw std::invalid_argument(envelope_error(settings_));
  if (!locomotion_.step_envelope_reachable(model,
                                           recovery_step_height(settings_, settings_.gait.step_height)))
    throw std::invalid_argument(recovery_error(settings_));
  ref_.position = nominal_feet_;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    ref_.velocity[leg].setZero();
    ref_.acceleration[leg].setZero();
  }
  all_support_.fill(1.0);
  auto_stand_pending_ = settings_.auto_walk || settings_.auto_stand;
  auto_walk_pending_ = settings_.auto_walk;
}

void QuadrupedController::enter(ControlMode mode, double time, ControllerOutput& out, Severity sev,
                                const char* code, const char* text) {
  const ControlMode previous = mode_;
  mode_ = mode;
  mode_start_ = time;
  add_event(out, time, sev, mode, code, "%s -> %s: %s", control_mode_name(previous), control_mode_name(mode),
            text);
}

void QuadrupedController::fault(const SafetyFault& f, double time, ControllerOutput& out) {
  enter(ControlMode::Damping, time, out, Severity::Fault, f.code, f.text);
}

void QuadrupedController::step(const RobotState& s, const CommandState& cmd, double time,
                               ControllerOutput& out) noexcept {
  try {
    step_unchecked(s, cmd, time, out);
  } catch (const std::exception&) {
    // A core function refused its input (it validates and throws): never let that end the
    // process with the last command applied. The motors go to damping.
    LegDriver::damping(out.commands);
    if (mode_ != ControlMode::Damping)
      enter(ControlMode::Damping, time, out, Severity::Fault, "internal_error",
            "a controller computation rejected its input");
    out.telemetry.mode = mode_;
    fill_estimate_telemetry(s, out);  // the estimator may have run: the log still gets its tick
    last_time_ = time;
  }
}

void QuadrupedController::step_unchecked(const RobotState& s, const CommandState& cmd, double time,
                                         ControllerOutput& out) {
  out.num_events = 0;
  out.commands.damping = false;
  out.telemetry = Telemetry{};
  out.telemetry.time = time;
  out.telemetry.tick = tick_++;
  if (!have_time_) {
    last_time_ = time;
    have_time_ = true;
  }
  const double dt = std::max(0.0, time - last_time_);
  estimate_updated_ = false;

  // safety before the step: a sane, fresh state -> estimate -> commands -> not fallen, joints in range
  SafetyFault f;
  if (safety_.bad_state(s, f)) {
    estimate_.valid = false;
    if (mode_ != ControlMode::Damping) fault(f, time, out);
  } else {
    if (safety_.robot_fault(s, f) && mode_ != ControlMode::Damping) fault(f, time, out);
    if (safety_.stale_state(s, f) && mode_ != ControlMode::Damping) fault(f, time, out);
    update_estimate(s, time, dt, out);
    // The feet on the ground for the stance force: with the estimator, its contact probability
    // (force, plan, height and speed fused: it works without foot sensors, and from the first
    // tick, where the Go1's raw-count flag needs a first swing); the backend's flag otherwise.
    contact_ = s.foot_contact;
    if (estimator_->source() == PoseSource::Estimator)
      for (int leg = 0; leg < kNumLegs; ++leg) contact_[leg] = estimate_.contact_probability[leg] > 0.5;
    legs_.measure(s, contact_, dt, out.telemetry);
    read_commands(cmd, time, out);
    double roll, pitch, yaw;
    roll_pitch_yaw(s.imu.orientation, roll, pitch, yaw);  // the IMU's own attitude, not the estimate
    out.telemetry.roll = roll;
    out.telemetry.pitch = pitch;
    if (safety_.unsafe_state(s, mode_, roll, pitch, f)) fault(f, time, out);
  }
  // the mode's step: body motion -> gait or foot transition -> legs
  run_mode(s, time, dt, out);
  cap_.report(time, mode_, out);  // velocity_capped, at most once a second
  // safety after the step: every command finite and within the limits
  if (!out.commands.damping && mode_ != ControlMode::Passive && safety_.unsafe_command(out.commands, f)) {
    fault(f, time, out);
    LegDriver::damping(out.commands);
  }
  fill_telemetry(s, out);
  last_time_ = time;
}

void QuadrupedController::update_estimate(const RobotState& s, double time, double dt,
                                          ControllerOutput& out) {
  LegContacts& contacts = contacts_;
  const bool gait = is_gait_mode(mode_);
  contacts.standing = mode_ == ControlMode::Stand;
  contacts.motors_off = mode_ == ControlMode::Passive;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    // planned: the gait's support weight (last tick's), every foot on the ground otherwise
    contacts.planned_weight[leg] = gait ? locomotion_.support_weight()[leg] : 1.0;
  }
  const EstimateStatus before = estimate_.status;
  const bool was_valid = estimate_.valid;
  estimator_->update(s, contacts, dt, estimate_);
  estimate_updated_ = true;
  estimate_dt_ = dt;
  if (estimate_.valid) pose_ = robot_frame_pose(estimate_, frame_point_);
  if (estimate_.status != before && tick_ > 1 && (was_valid || estimate_.valid))
    add_event(out, time, estimate_.valid ? Severity::Info : Severity::Warning, mode_, "estimate",
              "pose estimate (%s) %s: %s", pose_source_name(estimator_->source()),
              estimate_.valid ? "valid again" : "not valid", estimate_status_name(estimate_.status));
}

void QuadrupedController::read_commands(const CommandState& c, double time, ControllerOutput& out) {
  inbox_.take(c, news_);
  if (news_.velocity) body_.command_velocity(c.velocity, time, mode_, out);
  if (news_.path) body_.command_path(c.path, time, mode_, out);
  if (news_.params) apply_parameters(news_.params_changed, time, out);
  if (news_.estop) request_mode(ModeRequest::EStop, time, out);  // before the mode request: latched
  if (news_.mode != ModeRequest::None) request_mode(news_.mode, time, out);
}

void QuadrupedController::apply_parameters(const ParameterUpdate& p, double time, ControllerOutput& out) {
  if (std::isfinite(p.k_x)) runtime_.body_gains.k_x = p.k_x;  // Eq. 45 gains: at once
  if (std::isfinite(p.k_y)) runtime_.body_gains.k_y = p.k_y;
  if (std::isfinite(p.k_theta)) runtime_.body_gains.k_theta = p.k_theta;
  if (std::isfinite(p.stiffness)) runtime_.impedance.K = p.stiffness * Eigen::Matrix3d::Identity();
  if (std::isfinite(p.damping)) runtime_.impedance.B = p.damping * Eigen::Matrix3d::Identity();
  // The step shape and timing change the foot reference: they wait until no gait is running.
  if (std::isfinite(p.step_height) || std::isfinite(p.occupancy)) {
    if (std::isfinite(p.step_height)) pending_params_.step_height = p.step_height;
    if (std::isfinite(p.occupancy)) pending_params_.occupancy = p.occupancy;
    params_pending_ = true;
  }
  add_event(out, time, Severity::Info, mode_, "parameters", "%s",
            is_gait_mode(mode_) && params_pending_
                ? "gains updated; step height / occupancy at the next stand"
                : "parameters updated");
}

void QuadrupedController::apply_pending_parameters(double time, ControllerOutput& out) {
  if (!params_pending_) return;
  params_pending_ = false;
  const ParameterUpdate p = pending_params_;
  pending_params_ = ParameterUpdate{};
  if (std::isfinite(p.step_height)) {
    if (p.step_height >= 0.0 && locomotion_.step_envelope_reachable(model_, p.step_height) &&
        locomotion_.step_envelope_reachable(model_, recovery_step_height(settings_, p.step_height)))
      runtime_.step_height = p.step_height;
    else
      add_event(out, time, Severity::Warning, mode_, "bad_parameter",
                "step height rejected: the step curve would leave the leg's reach");
  }
  if (std::isfinite(p.occupancy)) {
    if (p.occupancy > 0.0 && p.occupancy < 1.0) runtime_.occupancy = p.occupancy;
    else
      add_event(out, time, Severity::Warning, mode_, "bad_parameter",
                "occupancy rejected: must be in (0, 1)");
  }
}

void QuadrupedController::request_mode(ModeRequest r, double time, ControllerOutput& out) {
  const ModeTransition t = next_mode(mode_, r, locomotion_phase());
  switch (t.action) {
    case ModeAction::None: return;
    case ModeAction::Ignore: add_event(out, time, t.severity, mode_, t.code, "%s", t.text); return;
    case ModeAction::EStop:
    case ModeAction::Resume: enter(t.mode, time, out, t.severity, t.code, t.text); return;
    case ModeAction::StandUpFromMeasured:
    case ModeAction::StandUpFromReference:
      transition_.begin(t.action == ModeAction::StandUpFromMeasured ? legs_.measured_feet() : ref_.position,
                        nominal_feet_, time, settings_.modes.stand_up_duration);
      enter(t.mode, time, out, t.severity, t.code, t.text);
      return;
    case ModeAction::LieDown:
      transition_.begin(ref_.position, lying_feet_, time, settings_.modes.lie_down_duration);
      enter(t.mode, time, out, t.severity, t.code, t.text);
      return;
    case ModeAction::StartGait: start_gait(gait_of(t.mode), time, out, t.text); return;
    case ModeAction::SwitchGait:
      locomotion_.switch_to(gait_of(t.mode), time);
      enter(t.mode, time, out, t.severity, t.code, t.text);
      body_.gait_resumed(time);
      vloop_.reset();  // the other gait: its own gain error
      return;
    case ModeAction::KeepGait:
      locomotion_.keep();
      body_.gait_resumed(time);
      return;
    case ModeAction::StopGait: locomotion_.stop(t.phase); return;
  }
}

void QuadrupedController::start_gait(GaitType g, double time, ControllerOutput& out, const char* text) {
  locomotion_.start(g);
  body_.gait_started(time);
  vloop_.reset();
  recovery_.reset();
  enter(gait_mode_of(g), time, out, Severity::Info, "mode", text);
}

void QuadrupedController::run_mode(const RobotState& s, double time, double dt, ControllerOutput& out) {
  switch (mode_) {
    case ControlMode::Passive:
      LegDriver::passive(out.commands);
      if (auto_stand_pending_) {
        auto_stand_pending_ = false;
        transition_.begin(legs_.measured_feet(), nominal_feet_, time, settings_.modes.stand_up_duration);
        enter(ControlMode::StandUp, time, out, Severity::Info, "mode", "auto: standing up");
      }
      break;
    case ControlMode::Damping: LegDriver::damping(out.commands); break;
    case ControlMode::StandUp:
    case ControlMode::LieDown: {
      const bool up = mode_ == ControlMode::StandUp;
      double w = 0.0;
      const double a = transition_.evaluate(time, ref_, &w);
      drive_legs(s, up ? w : 1.0 - w, all_support_, time,
                 out);  // ours: the stance force fades with the motion
      if (a >= 1.0 && mode_ != ControlMode::Damping) {
        if (up) {
          transition_.begin(nominal_feet_, nominal_feet_, time, settings_.modes.gait_blend_duration);
          enter(ControlMode::Stand, time, out, Severity::Info, "mode", "standing");
        } else {
          enter(ControlMode::Passive, time, out, Severity::Info, "mode", "lying");
        }
      }
      break;
    }
    case ControlMode::Stand:
      apply_pending_parameters(time, out);
      transition_.evaluate(time, ref_);  // settle from wherever the feet were (end of a gait)
      drive_legs(s, 1.0, all_support_, time, out);
      if (auto_walk_pending_ && mode_ == ControlMode::Stand &&
          time - mode_start_ >= settings_.modes.auto_walk_delay) {
        auto_walk_pending_ = false;
        start_gait(settings_.gait.type, time, out, "auto: gait started");
      }
      break;
    case ControlMode::Walk:
    case ControlMode::Trot: run_gait(s, time, dt, out); break;
  }
}

void QuadrupedController::run_gait(const RobotState& s, double time, double dt, ControllerOutput& out) {
  Telemetry& tel = out.telemetry;
  // 1. Body motion: the path follower (Eq. 43-47) or the commanded twist.
  bool stop = false;
  Eigen::Vector3d twist = body_.update(estimate_.valid ? &pose_ : nullptr, runtime_.body_gains, time,
                                       locomotion_.stopping(), mode_, out, stop, &cap_);
  if (stop) locomotion_.stop(LocomotionPhase::StoppingToStand);
  // Stopping: the twist fades with the step curves, so the step length shrinks smoothly
  // (a sudden zero would make the support feet jump back to P3).
  if (locomotion_.stopping()) twist *= locomotion_.fade();
  tel.twist_cmd = twist;
  // Within the step envelope: the whole twist scaled by one factor (direction kept), not each leg
  // capped by Algorithm 1 on its own (control/velocity_cap.hpp).
  twist = cap_.plan(twist);
  const bool twist_in_place = twist[0] == 0.0 && twist[1] == 0.0;  // Eq. R2a, V3b: stepping in place
  // Ours (velocity_loop): in command mode the twist planned is corrected by the twist measured
  // from the estimate, within the envelope (control/velocity_loop.hpp); with path_follower also
  // under the path follower, as an inner rate loop inside Eq. 45's pose loop (without the heading
  // and place holds: the pose loop holds both). Never for a fixed step.
  // Ours (recovery, docs/terrain-and-pushes.md): in command mode, trotting, the swing raised by a
  // clearance (Eq. R3), the references turned against the trunk's tilt (Eq. R1) and the landing
  // points moved by the velocity error (Eq. R2).
  const VelocitySource source = body_.source();
  const bool command_mode = source == VelocitySource::Command || source == VelocitySource::Constant;
  const bool path_loop = settings_.velocity_loop.path_follower && source == VelocitySource::Path;
  const bool looping = settings_.velocity_loop.enabled && (command_mode || path_loop) &&
                       (mode_ == ControlMode::Trot || settings_.velocity_loop.static_walk);
  const bool recovering = settings_.recovery.enabled && command_mode && mode_ == ControlMode::Trot;
  // Eq. V1, the twist measured from the estimate: for the loop and for Eq. R2 alike
  const Eigen::Vector3d measured = (looping || recovering) && estimate_.valid
                                       ? heading_frame_twist(estimate_, frame_point_)
                                       : Eigen::Vector3d::Constant(std::nan(""));
  if (looping) {
    const bool stopping = locomotion_.stopping();
    const VelocityLoopOutput v =
        vloop_.update(twist, measured, estimate_.yaw, estimate_.valid, dt, stopping,
                      stopping ? locomotion_.fade() : 1.0, Eigen::Vector2d(pose_.x, pose_.y),
                      !path_loop);  // the path follower holds heading and place itself (Eq. 45)
    if (!v.measurement_ok && !vloop_lost_) {
      add_event(
          out, time, Severity::Warning, mode_, "velocity_loop",
          "no valid velocity estimate (controller.pose_source %s): the twist is open loop until it is back",
          pose_source_name(settings_.modes.pose_source));
      vloop_lost_ = true;
    } else if (v.measurement_ok && vloop_lost_) {
      add_event(out, time, Severity::Info, mode_, "velocity_loop",
                "velocity estimate back: closed loop again");
      vloop_lost_ = false;
    }
    tel.velocity_loop = v.measurement_ok;
    tel.twist_measured = v.measured;
    tel.twist_correction = v.correction;
    twist = v.planned;
  } else {
    vloop_.reset();
  }
  tel.twist_planned = twist;

  // 2. Leg speeds and directions (Eq. 38/40-42), step frequency and lengths (Alg. 1, Eq. 21).
  const Eigen::Vector4d sides = body_inverse_kinematics(settings_.body_frame, geometry_, twist);
  LegVelocities lv = leg_velocities(sides);
  StepPlan plan = plan_steps(lv.speed, settings_.gait.step_limits);
  const bool fixed_step = source == VelocitySource::FixedStep;
  if (fixed_step) {
    plan.frequency = settings_.fixed_step_frequency;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      plan.length[leg] = settings_.fixed_step_length * (locomotion_.stopping() ? locomotion_.fade() : 1.0);
      lv.direction[leg] = settings_.fixed_step_direction;
      lv.speed[leg] = plan.length[leg] * plan.frequency;
    }
  }
  tel.leg_speed = lv.speed;
  tel.leg_direction = lv.direction;
  tel.step_frequency = plan.frequency;

  // 3. The gait clock, phases and step curves (Eq. 19, 15, 20).
  // Ours (gait.support_stroke_matches_speed): Eq. 19's support stroke P2 -> P4 is 1.4 d, covered in
  // beta_t / f; the curve gets d beta_t / 1.4 so that the foot moves at v = d f (Eq. 21) relative
  // to the trunk while in support. Not for --fixed-step, where d is the curve's own (Fig. 8).
  const double stroke_scale = settings_.gait.support_stroke_matches_speed && !fixed_step
                                  ? runtime_.occupancy / kStepSupportStroke
                                  : 1.0;
  const double step_height =
      recovery_.step_height(runtime_.step_height, recovering, dt, settings_.modes.gait_blend_duration);
  const LocomotionPhase ended =
      locomotion_.update(plan, lv, dt, time, stroke_scale, step_height, runtime_.occupancy, ref_, tel);
  if (ended == LocomotionPhase::StoppingToLieDown) {
    transition_.begin(ref_.position, lying_feet_, time, settings_.modes.lie_down_duration);
    enter(ControlMode::LieDown, time, out, Severity::Info, "mode", "stopped, lying down");
  } else if (ended == LocomotionPhase::StoppingToStand) {
    transition_.begin(ref_.position, nominal_feet_, time, settings_.modes.gait_blend_duration);
    enter(ControlMode::Stand, time, out, Severity::Info, "mode", "stopped");
  }
  if (recovering) {
    std::array<double, kNumLegs> phase;
    for (int leg = 0; leg < kNumLegs; ++leg) phase[leg] = tel.legs[leg].phase;
    const Eigen::Vector2d error = measured.allFinite() ? Eigen::Vector2d(measured.head<2>() - twist.head<2>())
                                                       : Eigen::Vector2d::Constant(std::nan(""));
    TerrainInputs terrain;  // Eq. R4: the pose source's trunk pose, the feet measured
    terrain.valid = estimate_.valid;
    terrain.position = estimate_.position;
    terrain.orientation = estimate_.orientation;
    terrain.feet = &legs_.measured_feet();
    terrain.contact = contact_;
    recovery_.follow_terrain(terrain, phase, runtime_.occupancy, locomotion_.fade(),
                             locomotion_.support_weight(), dt, ref_);
    recovery_.apply(tel.roll, tel.pitch, error, phase, runtime_.occupancy, locomotion_.fade(), twist_in_place,
                    locomotion_.support_weight(), ref_);
  } else {
    recovery_.reset();
  }
  // 4. The legs.
  drive_legs(s, 1.0, locomotion_.support_weight(), time, out);
}

void QuadrupedController::drive_legs(const RobotState& s, double stance_scale,
                                     const std::array<double, kNumLegs>& support, double time,
                                     ControllerOutput& out) {
  if (!legs_.drive(s, ref_, support, stance_scale, runtime_.impedance, time, mode_, out) &&
      mode_ != ControlMode::Damping) {
    enter(ControlMode::Damping, time, out, Severity::Fault, "unreachable",
          "a foot reference is out of reach or beyond the joint limits");
    out.commands.damping = true;
  }
}

void QuadrupedController::fill_telemetry(const RobotState& s, ControllerOutput& out) const {
  Telemetry& tel = out.telemetry;
  tel.mode = mode_;
  tel.gait = locomotion_.gait();
  tel.velocity_source = body_.source();
  if (estimate_.valid) {  // the pose the controller used
    tel.x = pose_.x;
    tel.y = pose_.y;
    tel.yaw = pose_.theta;
  }
  if (s.has_ground_truth) {
    tel.base_position = s.base_position;
    tel.base_velocity = s.base_linear_velocity;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    tel.q[j] = s.q[j];
    tel.dq[j] = s.dq[j];
    tel.tau[j] = s.tau[j];
  }
  for (int leg = 0; leg < kNumLegs; ++leg) tel.legs[leg].contact = s.foot_contact[leg];
  fill_estimate_telemetry(s, out);
}

void QuadrupedController::fill_estimate_telemetry(const RobotState& s, ControllerOutput& out) const {
  Telemetry& tel = out.telemetry;
  tel.has_estimate = estimator_->source() == PoseSource::Estimator;
  if (tel.has_estimate)
    quadctl::fill_estimate_telemetry(estimate_, contacts_, estimate_updated_,
                                     estimate_updated_ ? estimate_dt_ : 0.0, s, tel.estimate);
}

}  // namespace quadctl
