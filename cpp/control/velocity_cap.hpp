// The one place where a body twist is scaled down to fit the step envelope (core/body_kinematics:
// no leg faster than max step length x max frequency, Algorithm 1 / Eq. 21), whatever its source:
// an LCM velocity command, --velocity, or the path follower's Eq. 44 output.
//
// Ours (the paper lets Algorithm 1 cap each leg's step length on its own, which bends the motion:
// a forward-and-turning twist loses turn rate, not just speed): the whole twist is scaled by one
// factor, so its direction (v_ry / v_rx, omega_r / v_rx) is kept and the fastest leg moves at the
// envelope's speed. The twist actually planned goes to the telemetry (twist_planned, beside
// twist_cmd), and capped ticks are reported as `velocity_capped` warnings: the first verbatim, then
// at most one a second with the count of capped ticks since the previous one (and a last one within
// a second after capping ends). Rate-limited here, in controller time, rather than in the LCM
// bridge: a log replays to the same events, and the count is of controller ticks.
#pragma once

#include <Eigen/Dense>
#include <cstdint>

#include "control/controller_io.hpp"
#include "core/body_kinematics.hpp"

namespace quadctl {

class VelocityCap {
 public:
  static constexpr double kReportInterval = 1.0;  // [s] between velocity_capped events

  // Throws std::invalid_argument for bad geometry or step limits.
  VelocityCap(BodyFrame frame, const BodyGeometry& geometry, const StepLimits& limits);

  double max_leg_speed() const { return max_leg_speed_; }  // [m/s]
  // The per-axis envelope [|v_rx|, |v_ry|, |omega_r|] alone (twist_envelope).
  const Eigen::Vector3d& per_axis() const { return per_axis_; }

  // How many times faster `twist` could be before its fastest leg reaches max_leg_speed():
  // max_leg_speed / fastest leg speed (infinity for a zero twist). Never allocates.
  double headroom(const Eigen::Vector3d& twist) const;

  // The twist to plan this tick: `twist` itself inside the envelope, otherwise twist * s with the
  // s in (0, 1) that puts the fastest leg at max_leg_speed(). Counts a capped tick. Never allocates.
  Eigen::Vector3d plan(const Eigen::Vector3d& twist);
  // Called every tick: a velocity_capped event when capped ticks are unreported and the last event
  // was kReportInterval or more ago (the first capped tick after a quiet second: at once).
  void report(double time, ControlMode mode, ControllerOutput& out);

  uint64_t capped_ticks() const { return capped_ticks_; }  // in total

 private:
  BodyFrame frame_;
  BodyGeometry geometry_;
  StepLimits limits_;
  double max_leg_speed_;
  Eigen::Vector3d per_axis_;
  uint64_t capped_ticks_ = 0;
  uint64_t unreported_ = 0;
  double last_report_ = -1e300;
  // the last capped tick: what was asked, the factor
  Eigen::Vector3d last_twist_ = Eigen::Vector3d::Zero();
  double last_scale_ = 1.0;
};

}  // namespace quadctl
