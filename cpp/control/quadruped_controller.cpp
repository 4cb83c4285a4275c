#include "control/quadruped_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace quadctl {

const char* control_mode_name(ControlMode m) {
  switch (m) {
    case ControlMode::Passive: return "passive";
    case ControlMode::StandUp: return "stand_up";
    case ControlMode::Stand: return "stand";
    case ControlMode::Walk: return "walk";
    case ControlMode::Trot: return "trot";
    case ControlMode::LieDown: return "lie_down";
    case ControlMode::Damping: return "damping";
  }
  return "?";
}

const char* mode_request_name(ModeRequest r) {
  switch (r) {
    case ModeRequest::None: return "none";
    case ModeRequest::Stand: return "stand";
    case ModeRequest::Walk: return "walk";
    case ModeRequest::Trot: return "trot";
    case ModeRequest::LieDown: return "lie_down";
    case ModeRequest::EStop: return "estop";
    case ModeRequest::Resume: return "resume";
  }
  return "?";
}

const char* backend_status_name(BackendStatus s) {
  switch (s) {
    case BackendStatus::Ok: return "ok";
    case BackendStatus::Timeout: return "timeout";
    case BackendStatus::Error: return "error";
  }
  return "?";
}

// ---- paths --------------------------------------------------------------------------------------

AnyPath make_path(const PathSpec& spec, const PathPlacement& placement) {
  const Eigen::Rotation2Dd R(placement.rotation);
  const PathPlacement p{placement.origin + R * spec.origin, placement.rotation + spec.rotation};
  switch (spec.type) {
    case PathType::None: return std::monostate{};
    case PathType::Lemniscate: return LemniscatePath(spec.p0, spec.p1, spec.p2, p);
    case PathType::Circle: return CirclePath(spec.p0, spec.p1, spec.p2, p);
    case PathType::Line: return LinePath(spec.p0, p);
    case PathType::Waypoints: {
      if (spec.num_waypoints < 2 || spec.num_waypoints > kMaxWaypoints)
        throw std::invalid_argument("path: waypoint count must be in [2, " +
                                    std::to_string(kMaxWaypoints) + "]");
      std::array<Eigen::Vector2d, kMaxWaypoints> w;
      for (int i = 0; i < spec.num_waypoints; ++i) w[i] = placement.origin + R * spec.waypoints[i];
      return WaypointPath(w.data(), spec.num_waypoints, spec.p0);
    }
  }
  throw std::invalid_argument("path: unknown path type");
}

const ReferencePath* path_of(const AnyPath& p) {
  return std::visit(
      [](const auto& x) -> const ReferencePath* {
        if constexpr (std::is_same_v<std::decay_t<decltype(x)>, std::monostate>)
          return nullptr;
        else
          return &x;
      },
      p);
}

// ---- settings -------------------------------------------------------------------------------------

void validate(const ControllerSettings& s) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("controller settings: ") + what);
  };
  need(s.occupancy > 0 && s.occupancy < 1, "occupancy must be in (0, 1)");
  need(s.curve_support_share > 0 && s.curve_support_share < 1, "curve_support_share must be in (0, 1)");
  need(std::isfinite(s.step_height) && s.step_height >= 0, "step_height must be >= 0");
  need(std::isfinite(s.base_height) && s.base_height > 0, "base_height must be > 0");
  validate(s.step_limits);
  validate(s.body_gains);
  validate(s.impedance);
  need(s.stand_up_duration > 0 && s.lie_down_duration > 0, "stand-up/lie-down durations must be > 0");
  need(s.gait_blend_duration > 0 && s.gait_switch_duration > 0, "gait blend/switch durations must be > 0");
  need(s.stance_force_ramp > 0 && s.stance_force_ramp <= 1, "stance_force_ramp must be in (0, 1] s");
  need(s.lying_joint_angles.allFinite(), "lying joint angles must be finite");
  need(s.auto_walk_delay >= 0, "auto_walk_delay must be >= 0");
  need(s.max_tilt > 0 && s.max_tilt < M_PI / 2, "max_tilt must be in (0, pi/2)");
  need(s.joint_limit_margin >= 0 && s.joint_limit_margin <= 0.5, "joint_limit_margin must be in [0, 0.5] rad");
  need(s.command_timeout > 0, "command_timeout must be > 0");
  need(s.max_velocity.allFinite() && (s.max_velocity.array() >= 0).all(), "max_velocity must be >= 0");
  if (s.velocity_source == VelocitySource::Path)
    need(s.path.type != PathType::None, "the path follower needs a path");
  need(s.constant_velocity.allFinite(), "constant velocity must be finite");
  need(std::isfinite(s.fixed_step_length) && s.fixed_step_length >= 0 &&
           s.fixed_step_length <= s.step_limits.max_length,
       "fixed step length must be in [0, max_step_length]");
  need(std::isfinite(s.fixed_step_direction), "fixed step direction must be finite");
  need(std::isfinite(s.fixed_step_frequency) && s.fixed_step_frequency > 0 && s.fixed_step_frequency <= 5,
       "fixed step frequency must be in (0, 5] Hz");
}

namespace {

double smoothstep(double a) {  // minimum-jerk profile 0 -> 1 on [0, 1]
  a = std::clamp(a, 0.0, 1.0);
  return a * a * a * (10.0 + a * (-15.0 + 6.0 * a));
}
double smoothstep_rate(double a) {  // d/da
  if (a <= 0.0 || a >= 1.0) return 0.0;
  return 30.0 * a * a * (1.0 - a) * (1.0 - a);
}
double smoothstep_accel(double a) {  // d2/da2
  if (a <= 0.0 || a >= 1.0) return 0.0;
  return 60.0 * a * (1.0 - a) * (1.0 - 2.0 * a);
}

void roll_pitch_yaw(const Eigen::Quaterniond& q, double& roll, double& pitch, double& yaw) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
  yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

bool gait_mode(ControlMode m) { return m == ControlMode::Walk || m == ControlMode::Trot; }
ControlMode mode_of(GaitType g) { return g == GaitType::Trot ? ControlMode::Trot : ControlMode::Walk; }

double wrap01(double x) {
  x -= std::floor(x);
  return x >= 1.0 ? 0.0 : x;
}

}  // namespace

// ---- controller -------------------------------------------------------------------------------

QuadrupedController::QuadrupedController(const QuadrupedModel& model, const ControllerSettings& s)
    : model_(model), settings_(s), gait_(s.gait),
      curves_{StepCurve(s.curve_support_share), StepCurve(s.curve_support_share),
              StepCurve(s.curve_support_share), StepCurve(s.curve_support_share)} {
  validate(s);
  last_saturation_event_.fill(-INFINITY);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    nominal_feet_[leg] = nominal_foot_position(model.legs[leg], s.base_height);
    if (leg_inverse_kinematics(model.legs[leg], nominal_feet_[leg]).status != IkStatus::Ok)
      throw std::invalid_argument(std::string("controller settings: base_height ") +
                                  std::to_string(s.base_height) + " puts the " + leg_name(leg) +
                                  " foot out of reach");
    for (int j = 0; j < kJointsPerLeg; ++j)
      if (s.lying_joint_angles[j] < model.legs[leg].limits[j].lower || s.lying_joint_angles[j] > model.legs[leg].limits[j].upper)
        throw std::invalid_argument("controller settings: lying joint angle of " + model.legs[leg].joint_names[j] +
                                    " is beyond its limits");
    leg_forward_kinematics(model.legs[leg], s.lying_joint_angles, ws_[leg]);
    lying_feet_[leg] = ws_[leg].foot;
  }
  geometry_ = body_geometry_from_feet(nominal_feet_);  // L, C from the nominal feet
  if (!step_envelope_reachable(s.step_height))
    throw std::invalid_argument("controller settings: step_height " + std::to_string(s.step_height) +
                                " with max_step_length " + std::to_string(s.step_limits.max_length) +
                                " takes a foot out of reach or beyond the joint limits");
  if (s.body_frame == BodyFrame::FrontShoulders)
    frame_point_ = Vector3(0.5 * (nominal_feet_[FR].x() + nominal_feet_[FL].x()),
                           0.5 * (nominal_feet_[FR].y() + nominal_feet_[FL].y()), 0.0);
  else
    frame_point_ = Vector3(0.25 * (nominal_feet_[0].x() + nominal_feet_[1].x() + nominal_feet_[2].x() + nominal_feet_[3].x()),
                           0.25 * (nominal_feet_[0].y() + nominal_feet_[1].y() + nominal_feet_[2].y() + nominal_feet_[3].y()), 0.0);
  path_spec_ = s.path;
  if (s.path.type != PathType::None) path_ = make_path(s.path);  // validates
  offsets_ = offsets_to_ = offsets_from_ = gait_phase_offsets(gait_);
  from_feet_ = nominal_feet_;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    x_d_[leg] = nominal_feet_[leg];
    xd_d_[leg].setZero();
    xdd_d_[leg].setZero();
    stance_force_[leg].setZero();
  }
}

void QuadrupedController::enter(ControlMode mode, double time, ControllerOutput& out, Severity sev,
                                const char* code, const char* text) {
  const ControlMode previous = mode_;
  mode_ = mode;
  mode_start_ = time;
  if (out.num_events < (sev == Severity::Fault ? kMaxEventsPerStep : kMaxEventsPerStep - 1)) {
    StatusEvent& e = out.events[out.num_events++];
    e.time = time;
    e.severity = sev;
    e.mode = mode;
    std::snprintf(e.code, sizeof(e.code), "%s", code);
    std::snprintf(e.text, sizeof(e.text), "%s -> %s: %s", control_mode_name(previous),
                  control_mode_name(mode), text);
  }
}

namespace {
void event(ControllerOutput& out, double time, Severity sev, ControlMode mode, const char* code,
           const char* text) {
  if (out.num_events >= (sev == Severity::Fault ? kMaxEventsPerStep : kMaxEventsPerStep - 1)) return;
  StatusEvent& e = out.events[out.num_events++];
  e.time = time;
  e.severity = sev;
  e.mode = mode;
  std::snprintf(e.code, sizeof(e.code), "%s", code);
  std::snprintf(e.text, sizeof(e.text), "%s", text);
}
}  // namespace

void QuadrupedController::passive_commands(MotorCommands& c) const {
  c.damping = false;
  for (auto& j : c.joint) j = MotorCommand{};  // PosStopF, VelStopF, zero gains and torque
}

bool QuadrupedController::state_is_sane(const RobotState& s, ControllerOutput& out, double time) {
  bool ok = std::isfinite(s.time) && s.imu.orientation.coeffs().allFinite() &&
            s.imu.gyro.allFinite();
  for (int j = 0; j < kNumJoints; ++j) ok = ok && std::isfinite(s.q[j]) && std::isfinite(s.dq[j]);
  if (s.has_ground_truth)
    ok = ok && s.base_position.allFinite() && s.base_orientation.coeffs().allFinite() &&
         s.base_linear_velocity.allFinite();
  if (!ok && mode_ != ControlMode::Damping)
    enter(ControlMode::Damping, time, out, Severity::Fault, "bad_state",
          "non-finite joint or IMU reading");
  return ok;
}

void QuadrupedController::planar_pose(const RobotState& s, PlanarPose& pose) const {
  // PoseSource::GroundTruth (the only source so far; an estimator adds a case here): the robot
  // frame point of the planar model, from the simulator.
  double roll, pitch, yaw;
  roll_pitch_yaw(s.base_orientation, roll, pitch, yaw);
  const Eigen::Vector3d p = s.base_position + s.base_orientation * frame_point_;
  pose.x = p.x();
  pose.y = p.y();
  pose.theta = yaw;
}

void QuadrupedController::place_path(const RobotState& s, double time) {
  walk_start_ = time;
  PlanarPose pose;
  planar_pose(s, pose);
  // The path as specified, then moved so that it starts at the robot frame, tangent to its heading.
  PathPlacement placement;
  if (settings_.path_from_start && path_spec_.type != PathType::None) {
    try {
      const AnyPath raw = make_path(path_spec_);
      const PathSample start = path_of(raw)->sample(0.0);
      const double tangent = start.velocity.norm() > 1e-9
                                 ? std::atan2(start.velocity.y(), start.velocity.x())
                                 : 0.0;
      placement.rotation = pose.theta - tangent;
      placement.origin = Eigen::Vector2d(pose.x, pose.y) - Eigen::Rotation2Dd(placement.rotation) * start.position;
    } catch (const std::invalid_argument&) {
      placement = PathPlacement{};
    }
  }
  try {
    path_ = make_path(path_spec_, placement);
  } catch (const std::invalid_argument&) {
    path_ = std::monostate{};
  }
}

void QuadrupedController::handle_commands(const CommandState& c, double time, ControllerOutput& out) {
  if (c.velocity_seq != seen_velocity_seq_) {
    seen_velocity_seq_ = c.velocity_seq;
    for (int i = 0; i < 3; ++i)
      command_velocity_[i] = std::clamp(c.velocity[i], -settings_.max_velocity[i], settings_.max_velocity[i]);
    last_velocity_time_ = time;
    if (settings_.velocity_source != VelocitySource::Command) {
      settings_.velocity_source = VelocitySource::Command;
      event(out, time, Severity::Info, mode_, "velocity_source", "body velocity commands take over from the path");
    }
  }
  if (c.path_seq != seen_path_seq_) {
    seen_path_seq_ = c.path_seq;
    path_spec_ = c.path;
    settings_.velocity_source = VelocitySource::Path;
    path_ = std::monostate{};  // placed when it starts (now, if already walking)
    event(out, time, Severity::Info, mode_, "velocity_source", "following the commanded path");
    if (gait_mode(mode_)) path_needs_placing_ = true;
  }
  if (c.params_seq != seen_params_seq_) {
    seen_params_seq_ = c.params_seq;
    // The bridge merges every parameter message into one state (so two messages within a tick
    // are both kept): act only on the fields that changed since the last one seen.
    auto fresh = [](double now, double& seen) {
      const bool changed = std::isfinite(now) && !(now == seen);
      seen = now;
      return changed ? now : NAN;
    };
    ParameterUpdate p;
    p.stiffness = fresh(c.params.stiffness, seen_params_.stiffness);
    p.damping = fresh(c.params.damping, seen_params_.damping);
    p.step_height = fresh(c.params.step_height, seen_params_.step_height);
    p.occupancy = fresh(c.params.occupancy, seen_params_.occupancy);
    p.k_x = fresh(c.params.k_x, seen_params_.k_x);
    p.k_y = fresh(c.params.k_y, seen_params_.k_y);
    p.k_theta = fresh(c.params.k_theta, seen_params_.k_theta);
    if (std::isfinite(p.k_x)) settings_.body_gains.k_x = p.k_x;  // Eq. 45 gains: at once
    if (std::isfinite(p.k_y)) settings_.body_gains.k_y = p.k_y;
    if (std::isfinite(p.k_theta)) settings_.body_gains.k_theta = p.k_theta;
    if (std::isfinite(p.stiffness)) settings_.impedance.K = p.stiffness * Eigen::Matrix3d::Identity();
    if (std::isfinite(p.damping)) settings_.impedance.B = p.damping * Eigen::Matrix3d::Identity();
    // The step shape and timing change the foot reference: they wait until no gait is running.
    if (std::isfinite(p.step_height) || std::isfinite(p.occupancy)) {
      if (std::isfinite(p.step_height)) pending_params_.step_height = p.step_height;
      if (std::isfinite(p.occupancy)) pending_params_.occupancy = p.occupancy;
      params_pending_ = true;
    }
    event(out, time, Severity::Info, mode_, "parameters",
          gait_mode(mode_) && params_pending_ ? "gains updated; step height / occupancy at the next stand"
                                              : "parameters updated");
  }
  if (c.estop_seq != seen_estop_seq_) {  // latched: a later mode message cannot hide it
    seen_estop_seq_ = c.estop_seq;
    if (mode_ != ControlMode::Damping)
      enter(ControlMode::Damping, time, out, Severity::Warning, "estop", "e-stop requested");
  }
  if (c.mode_seq == seen_mode_seq_) return;
  seen_mode_seq_ = c.mode_seq;
  const ModeRequest r = c.mode;
  if (r == ModeRequest::EStop) {
    if (mode_ != ControlMode::Damping)
      enter(ControlMode::Damping, time, out, Severity::Warning, "estop", "e-stop requested");
    return;
  }
  if (mode_ == ControlMode::Damping) {
    if (r == ModeRequest::Resume)
      enter(ControlMode::Passive, time, out, Severity::Info, "resume", "resumed from damping");
    else
      event(out, time, Severity::Warning, mode_, "ignored", "in damping mode: send resume first");
    return;
  }
  switch (r) {
    case ModeRequest::Stand:
      if (mode_ == ControlMode::Passive || mode_ == ControlMode::LieDown) {
        from_feet_ = mode_ == ControlMode::Passive ? measured_feet_ : x_d_;
        enter(ControlMode::StandUp, time, out, Severity::Info, "mode", "stand requested");
      } else if (gait_mode(mode_)) {
        stopping_ = true;
        blend_target_ = 0.0;
        lie_after_stop_ = false;  // a stand request cancels a pending lie-down
      }
      break;
    case ModeRequest::Walk:
    case ModeRequest::Trot: {
      const GaitType g = r == ModeRequest::Trot ? GaitType::Trot : GaitType::StaticWalk;
      if (mode_ == ControlMode::Stand) {
        start_gait(g, time, out, "gait started");
      } else if (gait_mode(mode_)) {
        if (g != gait_) {
          gait_ = g;
          offsets_from_ = offsets_;
          offsets_to_ = gait_phase_offsets(g);
          switch_start_ = time;
          enter(mode_of(g), time, out, Severity::Info, "mode", "gait switch");
        }
        stopping_ = false;
        lie_after_stop_ = false;
        watchdog_tripped_ = false;
        last_velocity_time_ = time;
        blend_target_ = 1.0;
      } else {
        event(out, time, Severity::Warning, mode_, "ignored", "walk/trot needs the robot standing");
      }
      break;
    }
    case ModeRequest::LieDown:
      if (mode_ == ControlMode::Stand || mode_ == ControlMode::StandUp) {
        for (int leg = 0; leg < kNumLegs; ++leg) from_feet_[leg] = x_d_[leg];
        enter(ControlMode::LieDown, time, out, Severity::Info, "mode", "lie down requested");
      } else if (gait_mode(mode_)) {
        stopping_ = true;
        blend_target_ = 0.0;
        lie_after_stop_ = true;
      }
      break;
    case ModeRequest::Resume:
      event(out, time, Severity::Info, mode_, "ignored", "resume: not in damping mode");
      break;
    default:
      break;
  }
}

void QuadrupedController::start_gait(GaitType g, double time, ControllerOutput& out, const char* text) {
  gait_ = g;
  offsets_ = offsets_from_ = offsets_to_ = gait_phase_offsets(g);
  switch_start_ = -1.0;
  clock_phase_ = 0.0;
  blend_ = 0.0;  // the step curves fade in from P3
  blend_target_ = 1.0;
  stopping_ = false;
  lie_after_stop_ = false;
  path_needs_placing_ = true;
  last_velocity_time_ = time;  // the watchdog counts from the gait start
  watchdog_tripped_ = false;
  command_velocity_.setZero();  // no stale command from before the stand
  enter(mode_of(g), time, out, Severity::Info, "mode", text);
}

bool QuadrupedController::step_envelope_reachable(double h) {
  // The step curve of the longest step in 8 directions, sampled in u, on every leg. Runs only
  // when no gait is running, so it borrows the first leg's curve (no allocation).
  StepCurve& curve = curves_[0];
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int k = 0; k < 8; ++k) {
      curve.set_shape({nominal_feet_[leg], settings_.step_limits.max_length, h, k * M_PI / 4.0});
      for (int i = 0; i <= 40; ++i)
        if (leg_inverse_kinematics(model_.legs[leg], curve.position_at(i / 40.0)).status != IkStatus::Ok)
          return false;
    }
  }
  return true;
}

void QuadrupedController::apply_pending_parameters(double time, ControllerOutput& out) {
  if (!params_pending_) return;
  params_pending_ = false;
  const ParameterUpdate p = pending_params_;
  pending_params_ = ParameterUpdate{};
  if (std::isfinite(p.step_height)) {
    if (p.step_height >= 0.0 && step_envelope_reachable(p.step_height)) {
      settings_.step_height = p.step_height;
    } else {
      event(out, time, Severity::Warning, mode_, "bad_parameter",
            "step height rejected: the step curve would leave the leg's reach");
    }
  }
  if (std::isfinite(p.occupancy)) {
    if (p.occupancy > 0.0 && p.occupancy < 1.0)
      settings_.occupancy = p.occupancy;
    else
      event(out, time, Severity::Warning, mode_, "bad_parameter", "occupancy rejected: must be in (0, 1)");
  }
}

void QuadrupedController::gait_references(const RobotState& s, double time, ControllerOutput& out) {
  Telemetry& tel = out.telemetry;
  const double dt = std::max(0.0, time - last_time_);
  // 1. Body velocity: the path follower (Eq. 43-47) or the commanded twist.
  Eigen::Vector3d twist = Eigen::Vector3d::Zero();
  if (settings_.velocity_source == VelocitySource::Path) {
    if (path_needs_placing_) {
      place_path(s, time);
      path_needs_placing_ = false;
    }
    const ReferencePath* path = path_of(path_);
    if (path != nullptr && s.has_ground_truth) {
      PlanarPose pose;
      planar_pose(s, pose);
      const PathSample ref = path->sample(time - walk_start_);
      const BodyControlOutput bc = body_control(settings_.body_gains, pose, ref.position, ref.velocity);
      twist = bc.twist;  // Eq. 44
      // A waypoint path ends: once the robot has arrived (or 3 s after the end), stop and stand.
      const double t_path = time - walk_start_;
      if (!stopping_ && std::holds_alternative<WaypointPath>(path_) && t_path > path->duration() &&
          (std::hypot(bc.error[0], bc.error[1]) < 0.05 || t_path > path->duration() + 3.0)) {
        event(out, time, Severity::Info, mode_, "path_done", "end of the waypoint path: stopping");
        stopping_ = true;
        blend_target_ = 0.0;
      }
      tel.ref_position = ref.position;
      tel.ref_velocity = ref.velocity;
      tel.auxiliary = bc.auxiliary;
      tel.heading_ref = bc.heading_reference;
    }
  } else if (settings_.velocity_source == VelocitySource::Constant) {
    twist = settings_.constant_velocity;
  } else if (settings_.velocity_source == VelocitySource::Command) {
    if (time - last_velocity_time_ > settings_.command_timeout) {
      if (!stopping_ && !watchdog_tripped_) {
        event(out, time, Severity::Warning, mode_, "watchdog", "no velocity command: stopping to stand");
        watchdog_tripped_ = true;
        stopping_ = true;
        blend_target_ = 0.0;
      }
      command_velocity_.setZero();
    } else {
      watchdog_tripped_ = false;
    }
    twist = command_velocity_;
  }
  for (int i = 0; i < 3; ++i)  // every source within the safety limits
    twist[i] = std::clamp(twist[i], -settings_.max_velocity[i], settings_.max_velocity[i]);
  // Stopping: the twist fades with the step curves, so the step length shrinks smoothly
  // (a sudden zero would make the support feet jump back to P3).
  if (stopping_) twist *= smoothstep(blend_);
  tel.twist_cmd = twist;

  // 2. Leg speeds and directions (Eq. 38/40-42), step frequency and lengths (Alg. 1, Eq. 21).
  const Eigen::Vector4d sides = body_inverse_kinematics(settings_.body_frame, geometry_, twist);
  LegVelocities lv = leg_velocities(sides);
  StepPlan plan = plan_steps(lv.speed, settings_.step_limits);
  if (settings_.velocity_source == VelocitySource::FixedStep) {
    plan.frequency = settings_.fixed_step_frequency;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      plan.length[leg] = settings_.fixed_step_length * (stopping_ ? smoothstep(blend_) : 1.0);
      lv.direction[leg] = settings_.fixed_step_direction;
      lv.speed[leg] = plan.length[leg] * plan.frequency;
    }
  }
  tel.leg_speed = lv.speed;
  tel.leg_direction = lv.direction;
  tel.step_frequency = plan.frequency;

  // 3. Shared gait clock and relative phases (moving between gaits during a switch).
  clock_phase_ = wrap01(clock_phase_ + plan.frequency * dt);
  if (switch_start_ >= 0.0) {
    const double w = smoothstep((time - switch_start_) / settings_.gait_switch_duration);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      double d = offsets_to_[leg] - offsets_from_[leg];
      d -= std::round(d);  // shortest way round the cycle
      offsets_[leg] = wrap01(offsets_from_[leg] + w * d);
    }
    if (w >= 1.0) {
      offsets_ = offsets_to_;
      switch_start_ = -1.0;
    }
  }
  // 4. Fade the step curves in (gait start) or out (stop) around P3.
  const double rate = 1.0 / settings_.gait_blend_duration;
  double dblend = 0.0;
  if (blend_ < blend_target_) {
    blend_ = std::min(blend_target_, blend_ + rate * dt);
    dblend = blend_ < blend_target_ ? rate : 0.0;
  } else if (blend_ > blend_target_) {
    blend_ = std::max(blend_target_, blend_ - rate * dt);
    dblend = blend_ > blend_target_ ? -rate : 0.0;
  }
  const double b = smoothstep(blend_), db = smoothstep_rate(blend_) * dblend,
               ddb = smoothstep_accel(blend_) * dblend * dblend;

  // 5. Step curves (Eq. 19, 15, 20) per leg, in the trunk frame.
  // Ours (gait.support_stroke_matches_speed): Eq. 19's support stroke P2 -> P4 is 1.4 d, covered in
  // beta_t / f; the curve gets d beta_t / 1.4 so that the foot moves at v = d f (Eq. 21) relative
  // to the trunk while in support. Not for --fixed-step, where d is the curve's own (Fig. 8).
  const double stroke_scale =
      settings_.support_stroke_matches_speed && settings_.velocity_source != VelocitySource::FixedStep
          ? settings_.occupancy / kStepSupportStroke
          : 1.0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vector3& p3 = nominal_feet_[leg];
    curves_[leg].set_shape({p3, plan.length[leg] * stroke_scale, settings_.step_height, lv.direction[leg]});
    const double s_leg = leg_phase(clock_phase_, offsets_[leg]);
    FootReference ref;
    curves_[leg].evaluate(s_leg, plan.frequency, settings_.occupancy, ref);
    const Vector3 rel = ref.position - p3;
    x_d_[leg] = p3 + b * rel;
    xd_d_[leg] = b * ref.velocity + db * rel;
    xdd_d_[leg] = b * ref.acceleration + 2.0 * db * ref.velocity + ddb * rel;
    // Ours (stance force): standing weight 1 blended into the gait's support window with the curves.
    stance_weight_[leg] =
        (1.0 - b) + b * stance_weight(s_leg, settings_.occupancy, plan.frequency * settings_.stance_force_ramp);
    LegTelemetry& lt = tel.legs[leg];
    lt.phase = s_leg;
    lt.support = ref.support;
    lt.step_length = plan.length[leg];
    lt.step_direction = lv.direction[leg];
  }
  if (stopping_ && blend_ <= 0.0) {
    stopping_ = false;
    from_feet_ = x_d_;
    if (lie_after_stop_) {
      lie_after_stop_ = false;
      enter(ControlMode::LieDown, time, out, Severity::Info, "mode", "stopped, lying down");
    } else {
      enter(ControlMode::Stand, time, out, Severity::Info, "mode", "stopped");
    }
  }
}

void QuadrupedController::legs_to_commands(const RobotState& s, ControllerOutput& out, double time) {
  bool ok = true;
  // Gravity in the trunk frame (the legs' dynamics are those of a chain fixed to the trunk): the
  // model's world gravity turned by the IMU's orientation, so g(q) stays right when tilted.
  const Vector3 gravity = s.imu.orientation.conjugate() * model_.gravity;
  // Ours (impedance.stance_force_feed_forward): the support feet push the robot's weight down
  // (along the IMU's gravity), shared by the planned support and confirmed by measured contact.
  if (settings_.stance_force_feed_forward) {
    std::array<double, kNumLegs> confirmed;
    for (int leg = 0; leg < kNumLegs; ++leg) confirmed[leg] = stance_scale_ * smoothstep(contact_ramp_[leg]);
    stance_foot_forces(stance_weight_, confirmed, model_.total_mass, gravity, stance_force_);
  } else {
    for (Vector3& f : stance_force_) f.setZero();  // the paper
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegVector q(s.q[3 * leg], s.q[3 * leg + 1], s.q[3 * leg + 2]);
    const LegVector qd(s.dq[3 * leg], s.dq[3 * leg + 1], s.dq[3 * leg + 2]);
    ImpedanceOutput imp;
    impedance_control(model_.legs[leg], gravity, settings_.impedance, q, qd, x_d_[leg],
                      xd_d_[leg], xdd_d_[leg], stance_force_[leg], ws_[leg], imp);  // Eq. 48-50 (+ ours)
    ok = ok && imp.ok;
    const LegMotorCommand& c = imp.command;
    for (int j = 0; j < kJointsPerLeg; ++j) {
      MotorCommand& m = out.commands.joint[3 * leg + j];
      m.q = c.q_des[j];
      m.dq = c.qd_des[j];
      m.kp = c.kp[j];
      m.kd = c.kd[j];
      m.tau = c.tau_ff[j];
      out.telemetry.tau_cmd[3 * leg + j] = imp.tau_expected[j];
      out.telemetry.saturated[3 * leg + j] = imp.clamped[j];
      // Saturation is reported (status warning, at most once a second per joint), not a fault:
      // the motor clamps the torque and the leg gets less than the impedance law asks for.
      if (imp.clamped[j] && imp.ok && time - last_saturation_event_[3 * leg + j] >= 1.0) {
        last_saturation_event_[3 * leg + j] = time;
        char text[kStatusTextSize];
        std::snprintf(text, sizeof(text), "%s: the command asks for more than the %.2f N m effort limit (clamped)",
                      model_.legs[leg].joint_names[j].c_str(), model_.legs[leg].limits[j].effort);
        event(out, time, Severity::Warning, mode_, "torque_limit", text);
      }
    }
    LegTelemetry& lt = out.telemetry.legs[leg];
    lt.foot_des = x_d_[leg];
    lt.foot_vel_des = xd_d_[leg];
    lt.foot = imp.foot;
    lt.foot_vel = imp.foot_velocity;
    lt.error = imp.error;
    lt.tau_ff = imp.tau_ff + imp.tau_stance;  // Eq. 48 (+ ours: the stance force J^T f)
    lt.tau_fb = imp.tau_fb;
    lt.q_des = c.q_des;
    lt.qd_des = c.qd_des;
    lt.kp = c.kp;
    lt.kd = c.kd;
  }
  if (!ok && mode_ != ControlMode::Damping) {
    enter(ControlMode::Damping, time, out, Severity::Fault, "unreachable",
          "a foot reference is out of reach or beyond the joint limits");
    out.commands.damping = true;
  }
}

void QuadrupedController::step(const RobotState& s, const CommandState& cmd, double time,
                               ControllerOutput& out) noexcept {
  try {
    step_unchecked(s, cmd, time, out);
  } catch (const std::exception&) {
    // A core function refused its input (it validates and throws): never let that end the
    // process with the last command applied. The motors go to damping.
    passive_commands(out.commands);
    out.commands.damping = true;
    if (mode_ != ControlMode::Damping)
      enter(ControlMode::Damping, time, out, Severity::Fault, "internal_error",
            "a controller computation rejected its input");
    out.telemetry.mode = mode_;
    last_time_ = time;
  }
}

void QuadrupedController::step_unchecked(const RobotState& s, const CommandState& cmd, double time,
                                         ControllerOutput& out) {
  out.num_events = 0;
  out.commands.damping = false;
  Telemetry& tel = out.telemetry;
  tel = Telemetry{};
  tel.time = time;
  tel.tick = tick_++;
  if (!have_time_) {
    last_time_ = time;
    have_time_ = true;
  }

  // ---- safety before the step: a sane state, not fallen -----------------------------------
  const bool sane = state_is_sane(s, out, time);
  if (sane) {
    // Feet of the measured joint angles clamped into the limits (a lying robot rests its calves
    // slightly past the soft stop): where a stand-up starts.
    for (int leg = 0; leg < kNumLegs; ++leg) {
      LegVector q;
      for (int j = 0; j < kJointsPerLeg; ++j) {
        const JointLimits& lim = model_.legs[leg].limits[j];
        q[j] = std::clamp(s.q[3 * leg + j], lim.lower + 1e-6, lim.upper - 1e-6);
      }
      leg_forward_kinematics(model_.legs[leg], q, ws_[leg]);
      measured_feet_[leg] = ws_[leg].foot;
      // Where the feet are; legs_to_commands overwrites both with the impedance law's values
      // (passive, damping: no reference, so the reference reported is the foot itself).
      tel.legs[leg].foot = measured_feet_[leg];
      tel.legs[leg].foot_des = measured_feet_[leg];
      // Ours (stance force): measured contact, ramped over stance_force_ramp so it never jumps.
      const double step = std::max(0.0, time - last_time_) / settings_.stance_force_ramp;
      contact_ramp_[leg] = std::clamp(contact_ramp_[leg] + (s.foot_contact[leg] ? step : -step), 0.0, 1.0);
    }
    handle_commands(cmd, time, out);
    double roll, pitch, yaw;
    roll_pitch_yaw(s.imu.orientation, roll, pitch, yaw);
    tel.roll = roll;
    tel.pitch = pitch;
    const bool loaded = mode_ == ControlMode::Stand || gait_mode(mode_) ||
                        mode_ == ControlMode::StandUp || mode_ == ControlMode::LieDown;
    if (loaded && (std::abs(roll) > settings_.max_tilt || std::abs(pitch) > settings_.max_tilt)) {
      char text[kStatusTextSize];
      std::snprintf(text, sizeof(text), "fall: roll %.2f rad, pitch %.2f rad beyond %.2f", roll,
                    pitch, settings_.max_tilt);
      enter(ControlMode::Damping, time, out, Severity::Fault, "fall", text);
    }
    // A measured joint angle past its limit (plus a margin: a lying robot rests its calves
    // slightly past the soft stop) while the legs are driven: a leg is caught or broken loose.
    for (int j = 0; j < kNumJoints && loaded && mode_ != ControlMode::Damping; ++j) {
      const JointLimits& lim = model_.legs[j / 3].limits[j % 3];
      const double m = settings_.joint_limit_margin;
      if (s.q[j] < lim.lower - m || s.q[j] > lim.upper + m) {
        char text[kStatusTextSize];
        std::snprintf(text, sizeof(text), "%s at %.3f rad, beyond its limits [%.3f, %.3f] by more than %.2f",
                      model_.legs[j / 3].joint_names[j % 3].c_str(), s.q[j], lim.lower, lim.upper, m);
        enter(ControlMode::Damping, time, out, Severity::Fault, "joint_limit", text);
      }
    }
  }

  // ---- the step -----------------------------------------------------------------------------
  switch (mode_) {
    case ControlMode::Passive:
      passive_commands(out.commands);
      if ((settings_.auto_walk || settings_.auto_stand) && !auto_started_) {
        auto_started_ = true;
        from_feet_ = measured_feet_;
        enter(ControlMode::StandUp, time, out, Severity::Info, "mode", "auto: standing up");
      }
      break;
    case ControlMode::Damping:
      passive_commands(out.commands);
      out.commands.damping = true;
      break;
    case ControlMode::StandUp:
    case ControlMode::LieDown: {
      const bool up = mode_ == ControlMode::StandUp;
      const double T = up ? settings_.stand_up_duration : settings_.lie_down_duration;
      const double a = (time - mode_start_) / T;
      const double w = smoothstep(a), dw = smoothstep_rate(a) / T;
      const auto& target = up ? nominal_feet_ : lying_feet_;
      for (int leg = 0; leg < kNumLegs; ++leg) {
        const Vector3 delta = target[leg] - from_feet_[leg];
        x_d_[leg] = from_feet_[leg] + w * delta;
        xd_d_[leg] = dw * delta;
        xdd_d_[leg].setZero();
        stance_weight_[leg] = 1.0;
      }
      stance_scale_ = up ? w : 1.0 - w;  // ours: the stance force fades in / out with the motion
      legs_to_commands(s, out, time);
      if (a >= 1.0 && mode_ != ControlMode::Damping) {
        if (up) {
          from_feet_ = nominal_feet_;
          enter(ControlMode::Stand, time, out, Severity::Info, "mode", "standing");
        } else {
          enter(ControlMode::Passive, time, out, Severity::Info, "mode", "lying");
        }
      }
      break;
    }
    case ControlMode::Stand: {
      apply_pending_parameters(time, out);
      // settle from wherever the feet were (end of a gait) to the nominal stance
      const double a = (time - mode_start_) / settings_.gait_blend_duration;
      const double w = smoothstep(a), dw = smoothstep_rate(a) / settings_.gait_blend_duration;
      for (int leg = 0; leg < kNumLegs; ++leg) {
        const Vector3 delta = nominal_feet_[leg] - from_feet_[leg];
        x_d_[leg] = from_feet_[leg] + w * delta;
        xd_d_[leg] = dw * delta;
        xdd_d_[leg].setZero();
        stance_weight_[leg] = 1.0;  // ours: every foot carries its share
      }
      stance_scale_ = 1.0;
      legs_to_commands(s, out, time);
      if (settings_.auto_walk && !auto_walk_started_ && mode_ == ControlMode::Stand &&
          time - mode_start_ >= settings_.auto_walk_delay) {
        auto_walk_started_ = true;
        start_gait(settings_.gait, time, out, "auto: gait started");
      }
      break;
    }
    case ControlMode::Walk:
    case ControlMode::Trot:
      stance_scale_ = 1.0;
      gait_references(s, time, out);
      legs_to_commands(s, out, time);
      break;
  }

  // ---- safety after the step: every command finite and within the limits ------------------
  if (!out.commands.damping && mode_ != ControlMode::Passive) {
    for (int leg = 0; leg < kNumLegs && !out.commands.damping; ++leg) {
      for (int j = 0; j < kJointsPerLeg; ++j) {
        const MotorCommand& m = out.commands.joint[3 * leg + j];
        const JointLimits& lim = model_.legs[leg].limits[j];
        const bool finite = std::isfinite(m.q) && std::isfinite(m.dq) && std::isfinite(m.kp) &&
                            std::isfinite(m.kd) && std::isfinite(m.tau);
        const bool in_limits = m.kp == 0.0 || (m.q >= lim.lower - 1e-9 && m.q <= lim.upper + 1e-9);
        const bool torque_ok = std::abs(m.tau) <= lim.effort + 1e-9;
        const bool speed_ok = std::abs(s.dq[3 * leg + j]) <= lim.velocity &&
                              (m.kd == 0.0 || std::abs(m.dq) <= lim.velocity);
        if (!finite || !in_limits || !torque_ok || !speed_ok) {
          char text[kStatusTextSize];
          std::snprintf(text, sizeof(text), "unsafe command on %s: %s", model_.legs[leg].joint_names[j].c_str(),
                        !finite      ? "non-finite"
                        : !in_limits ? "joint angle beyond its limits"
                        : !torque_ok ? "torque beyond the effort limit"
                                     : "joint speed beyond the velocity limit");
          enter(ControlMode::Damping, time, out, Severity::Fault, "unsafe_command", text);
          passive_commands(out.commands);
          out.commands.damping = true;
          break;
        }
      }
    }
  }

  // ---- telemetry ----------------------------------------------------------------------------
  tel.mode = mode_;
  tel.gait = gait_;
  tel.velocity_source = settings_.velocity_source;
  if (s.has_ground_truth) {
    PlanarPose pose;
    planar_pose(s, pose);
    tel.x = pose.x;
    tel.y = pose.y;
    tel.yaw = pose.theta;
    tel.base_position = s.base_position;
    tel.base_velocity = s.base_linear_velocity;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    tel.q[j] = s.q[j];
    tel.dq[j] = s.dq[j];
    tel.tau[j] = s.tau[j];
  }
  for (int leg = 0; leg < kNumLegs; ++leg) tel.legs[leg].contact = s.foot_contact[leg];
  last_time_ = time;
}

}  // namespace quadctl
