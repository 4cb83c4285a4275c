// The planar body-motion stage (Sec. 2.6): the body twist [v_rx, v_ry, omega_r] the legs are
// to produce this tick, from one of the velocity sources: the built-in path follower (Eq. 43-47
// on the estimated pose), LCM velocity commands (with the watchdog), a constant twist, or none
// (fixed-step leg tests). Every source is held within safety.max_velocity.
#pragma once

#include <variant>

#include "control/controller_io.hpp"
#include "control/velocity_cap.hpp"
#include "core/body_controller.hpp"
#include "core/reference_paths.hpp"
#include "estimation/state_estimator.hpp"

namespace quadctl {

struct ControllerSettings;

// A concrete reference path by value (fixed size, no heap).
using AnyPath = std::variant<std::monostate, LemniscatePath, CirclePath, LinePath, WaypointPath>;
// The path a PathSpec describes, placed by `placement` (composed with the spec's own origin and
// rotation). Throws std::invalid_argument for an invalid spec. Does not allocate except for the
// exception on failure.
AnyPath make_path(const PathSpec& spec, const PathPlacement& placement = {});
const ReferencePath* path_of(const AnyPath& p);  // nullptr for none

// The planar pose of the robot frame (the point `frame_point` of the trunk frame: the front
// shoulders' or the body centre's, Eq. 33/39) from a body estimate.
PlanarPose robot_frame_pose(const BodyEstimate& estimate, const Vector3& frame_point);

class BodyMotion {
 public:
  // The settings must outlive it. Throws std::invalid_argument for an invalid configured path.
  explicit BodyMotion(const ControllerSettings& settings);

  VelocitySource source() const { return source_; }

  // Operator commands (the events they cause go to `out`, stamped with `mode`).
  void command_velocity(const Eigen::Vector3d& twist, double time, ControlMode mode, ControllerOutput& out);
  void command_path(const PathSpec& spec, double time, ControlMode mode, ControllerOutput& out);

  // A gait starts: the path is placed at the robot on the next update, the watchdog counts from
  // now, no stale velocity command from before the stand is kept.
  void gait_started(double time);
  // The running gait was asked again (or switched): the watchdog counts from now.
  void gait_resumed(double time);

  // The twist this tick (robot frame, within the safety limits; not yet faded for a stop). Sets
  // `stop` when the source wants the gait to stop: the watchdog, the end of a waypoint path, or a
  // path follower without a valid pose estimate (each reported once, with a status event).
  // `pose`: the robot frame's planar pose from the estimate, null when the estimate is not valid.
  // `envelope`: the step envelope the path's time is scaled into (Eq. P1, with
  // body_controller.path_time_scaling); null for a robot that steps by itself (no scaling).
  Eigen::Vector3d update(const PlanarPose* pose, const BodyControllerGains& gains, double time, bool stopping,
                         ControlMode mode, ControllerOutput& out, bool& stop,
                         const VelocityCap* envelope = nullptr);

  // Eq. P1: the rate lambda in (0, 1] at which the path's time runs at `ref`, so that the twist of
  // a robot on the path facing along it, [|v_d|, 0, turn rate] * lambda, takes at most
  // body_controller.path_envelope_share of the step envelope and of safety.max_velocity.
  double path_rate(const PathSample& ref, const VelocityCap& envelope) const;

 private:
  void place_path(const PlanarPose& pose, double time);

  const ControllerSettings& settings_;
  VelocitySource source_;
  // path follower
  PathSpec path_spec_;
  AnyPath path_;             // placed (no heap)
  double walk_start_ = 0.0;  // path time origin
  // Eq. P1: the path's own time tau, the time it was advanced to, and its rate then
  double path_time_ = 0.0;
  double path_clock_ = 0.0;
  double path_rate_ = 1.0;
  bool path_needs_placing_ = false;
  bool pose_refused_ = false;  // the "no_pose" stop was reported for this gait
  // LCM velocity commands
  Eigen::Vector3d command_ = Eigen::Vector3d::Zero();
  double last_command_time_ = -1e300;
  bool watchdog_tripped_ = false;
};

}  // namespace quadctl
