#include "control/body_motion.hpp"

#include "control/controller_settings.hpp"
#include "control/mode_machine.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadctl {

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
        throw std::invalid_argument("path: waypoint count must be in [2, " + std::to_string(kMaxWaypoints) +
                                    "]");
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
        if constexpr (std::is_same_v<std::decay_t<decltype(x)>, std::monostate>) return nullptr;
        else return &x;
      },
      p);
}

PlanarPose robot_frame_pose(const BodyEstimate& e, const Vector3& frame_point) {
  const Eigen::Vector3d p = e.position + e.orientation * frame_point;
  return {p.x(), p.y(), e.yaw};
}

BodyMotion::BodyMotion(const ControllerSettings& s)
    : settings_(s), source_(s.modes.velocity_source), path_spec_(s.path) {
  if (s.path.type != PathType::None) path_ = make_path(s.path);  // validates
}

void BodyMotion::command_velocity(const Eigen::Vector3d& v, double time, ControlMode mode,
                                  ControllerOutput& out) {
  for (int i = 0; i < 3; ++i)
    command_[i] = std::clamp(v[i], -settings_.safety.max_velocity[i], settings_.safety.max_velocity[i]);
  last_command_time_ = time;
  if (source_ != VelocitySource::Command) {
    source_ = VelocitySource::Command;
    add_event(out, time, Severity::Info, mode, "velocity_source",
              "body velocity commands take over from the path");
  }
}

void BodyMotion::command_path(const PathSpec& spec, double time, ControlMode mode, ControllerOutput& out) {
  path_spec_ = spec;
  source_ = VelocitySource::Path;
  path_ = std::monostate{};  // placed when it starts (now, if already walking)
  add_event(out, time, Severity::Info, mode, "velocity_source", "following the commanded path");
  if (is_gait_mode(mode)) path_needs_placing_ = true;
}

void BodyMotion::gait_started(double time) {
  path_needs_placing_ = true;
  last_command_time_ = time;  // the watchdog counts from the gait start
  watchdog_tripped_ = false;
  command_.setZero();  // no stale command from before the stand
  pose_refused_ = false;
}

void BodyMotion::gait_resumed(double time) {
  watchdog_tripped_ = false;
  last_command_time_ = time;
}

void BodyMotion::place_path(const PlanarPose& pose, double time) {
  walk_start_ = time;
  path_time_ = 0.0;
  path_clock_ = time;
  path_rate_ = 1.0;
  // The path as specified, then moved so that it starts at the robot frame, tangent to its heading.
  PathPlacement placement;
  if (settings_.path_from_start && path_spec_.type != PathType::None) {
    try {
      const AnyPath raw = make_path(path_spec_);
      const PathSample start = path_of(raw)->sample(0.0);
      const double tangent =
          start.velocity.norm() > 1e-9 ? std::atan2(start.velocity.y(), start.velocity.x()) : 0.0;
      placement.rotation = pose.theta - tangent;
      placement.origin =
          Eigen::Vector2d(pose.x, pose.y) - Eigen::Rotation2Dd(placement.rotation) * start.position;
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

double BodyMotion::path_rate(const PathSample& ref, const VelocityCap& envelope) const {
  const Eigen::Vector3d own(ref.velocity.norm(), 0.0, ref.turn_rate);  // facing along the path
  const double share = settings_.path_envelope_share;
  double rate = std::min(1.0, share * envelope.headroom(own));  // Eq. P1
  for (int i = 0; i < 3; ++i)
    if (std::abs(own[i]) > 0.0)
      rate = std::min(rate, share * settings_.safety.max_velocity[i] / std::abs(own[i]));
  return rate;
}

Eigen::Vector3d BodyMotion::update(const PlanarPose* pose, const BodyControllerGains& gains, double time,
                                   bool stopping, ControlMode mode, ControllerOutput& out, bool& stop,
                                   const VelocityCap* envelope) {
  stop = false;
  Telemetry& tel = out.telemetry;
  Eigen::Vector3d twist = Eigen::Vector3d::Zero();
  if (source_ == VelocitySource::Path) {
    if (pose == nullptr) {
      // No pose, no path following: say so and stop, rather than command a silent zero twist.
      if (!pose_refused_ && !stopping) {
        add_event(out, time, Severity::Warning, mode, "no_pose",
                  "the path follower has no valid pose estimate (controller.pose_source %s): stopping",
                  pose_source_name(settings_.modes.pose_source));
        pose_refused_ = true;
        stop = true;
      }
    } else {
      if (path_needs_placing_) {
        place_path(*pose, time);
        path_needs_placing_ = false;
      }
      const ReferencePath* path = path_of(path_);
      if (path != nullptr) {
        // Ours (Eq. P1, body_controller.path_time_scaling): the path's time tau runs at the rate
        // lambda that keeps its own twist inside the step envelope, so the reference slows where
        // the robot must (a tight turn) instead of running ahead of it; the follower is given
        // p_d(tau) and d p_d / dt = lambda v_d(tau). Off: tau is the time since the walk began.
        const bool scaled = settings_.path_time_scaling && envelope != nullptr;
        if (scaled) {
          path_time_ += path_rate_ * std::max(0.0, time - path_clock_);
          path_clock_ = time;
        }
        const double t_path = scaled ? path_time_ : time - walk_start_;
        PathSample ref = path->sample(t_path);
        if (scaled) {
          path_rate_ = path_rate(ref, *envelope);
          ref.velocity *= path_rate_;
        }
        const BodyControlOutput bc = body_control(gains, *pose, ref.position, ref.velocity);
        twist = bc.twist;  // Eq. 44
        // A waypoint path ends: once the robot has arrived (or 3 s after the end), stop and stand.
        if (!stopping && std::holds_alternative<WaypointPath>(path_) && t_path > path->duration() &&
            (std::hypot(bc.error[0], bc.error[1]) < 0.05 || t_path > path->duration() + 3.0)) {
          add_event(out, time, Severity::Info, mode, "path_done", "end of the waypoint path: stopping");
          stop = true;
        }
        tel.ref_position = ref.position;
        tel.ref_velocity = ref.velocity;
        tel.auxiliary = bc.auxiliary;
        tel.heading_ref = bc.heading_reference;
      }
    }
  } else if (source_ == VelocitySource::Constant) {
    twist = settings_.constant_velocity;
  } else if (source_ == VelocitySource::Command) {
    if (time - last_command_time_ > settings_.safety.command_timeout) {
      if (!stopping && !watchdog_tripped_) {
        add_event(out, time, Severity::Warning, mode, "watchdog", "no velocity command: stopping to stand");
        watchdog_tripped_ = true;
        stop = true;
      }
      command_.setZero();
    } else {
      watchdog_tripped_ = false;
    }
    twist = command_;
  }
  for (int i = 0; i < 3; ++i)  // every source within the safety limits
    twist[i] = std::clamp(twist[i], -settings_.safety.max_velocity[i], settings_.safety.max_velocity[i]);
  return twist;
}

}  // namespace quadctl
