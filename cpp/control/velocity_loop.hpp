// Ours (config velocity_loop; enabled false = the paper's open-loop chain): the body twist held
// closed-loop in command mode (velocity_source command or --velocity), in the trot (and the static
// walk with static_walk). The paper turns a commanded twist into steps open loop (Eq. 38/40-42,
// Algorithm 1 / Eq. 21, the step curve); on the simulated Go1 the achieved twist differs from the
// command by up to a third per axis and the heading drifts. This loop measures the twist from the
// body estimate (the controller's pose source: ground truth or the estimator's velocity and gyro),
// at the robot frame's point and in the heading frame (where the command is defined, Eq. 44),
// low-passes it (the gaits sway at the step frequency) and adds a PI correction per axis to the
// twist the gait plans, with a heading hold at zero yaw-rate command and a place hold at a zero
// linear command (Eq. V3b). The planned twist stays within the step envelope and
// safety.max_velocity: the correction is shortened to fit (never the command), and the integrator
// does not wind up against that limit. docs/design.md, "The velocity loop" (Eq. V1-V8, V3b).
#pragma once

#include <Eigen/Dense>
#include <limits>

#include "core/body_kinematics.hpp"
#include "core/gait.hpp"
#include "estimation/state_estimator.hpp"

namespace quadctl {

// config "velocity_loop"; the numbers are unset (NaN) until the loader fills them
struct VelocityLoopSettings {
  bool enabled = false;     // false = the paper (open loop)
  bool static_walk = true;  // also in the static walk (else the trot only)
  // also under the path follower (an inner loop inside Eq. 45's pose loop; else command mode only)
  bool path_follower = false;
  double filter_time_constant = std::numeric_limits<double>::quiet_NaN();  // tau_f [s] of Eq. V2
  // per axis [v_x, v_y, omega_z]: k_p [1], k_i [1/s] (Eq. V4, V5), |I| <= integrator_limit
  Eigen::Vector3d kp = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d ki = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d integrator_limit = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double heading_gain = std::numeric_limits<double>::quiet_NaN();  // k_psi [1/s] of Eq. V3
  // k_pos [1/s] of Eq. V3b: velocity commanded per m of position error at a zero linear command
  // (the place held as Eq. V3 holds the heading); 0 = off (the rate loop alone)
  double position_gain = std::numeric_limits<double>::quiet_NaN();
  // [m/s] Eq. V3b takes the place to hold once the filtered speed m_f is at most this
  double position_hold_speed = std::numeric_limits<double>::quiet_NaN();
  // [s] after a reset (gait start or switch) before the integrator runs: the robot accelerates
  // to the command meanwhile, and integrating that lag winds the integrator up
  double settle_time = std::numeric_limits<double>::quiet_NaN();
  // tau_r [s] of Eq. V7: the gait's first-order lag from the twist planned to the twist achieved;
  // the integrator compares the measurement with the reference passed through this lag and the
  // filter, so a change of the command is not taken for a tracking error
  double response_time = std::numeric_limits<double>::quiet_NaN();
};

// The twist [v_x, v_y, omega_z] of the trunk's point `frame_point` (trunk frame), in the heading
// frame (the estimate's yaw only), from the estimate's world linear velocity and trunk angular
// velocity, and the rate of the estimate's yaw (Eq. V1). Not finite when the estimate is not, nor
// at a pitch of 90 deg.
Eigen::Vector3d heading_frame_twist(const BodyEstimate& estimate, const Eigen::Vector3d& frame_point);

// What one update did.
struct VelocityLoopOutput {
  Eigen::Vector3d planned = Eigen::Vector3d::Zero();         // the twist for the gait (Eq. V6)
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();      // planned - reference
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();        // the filtered twist m_f (Eq. V2)
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();        // the reference model's m_r (Eq. V7)
  double heading_error = 0.0;                                // wrap(psi_hold - psi) while holding [rad]
  Eigen::Vector2d position_error = Eigen::Vector2d::Zero();  // Rz(-psi) (p_hold - p) while holding [m]
  double limit_scale = 1.0;                                  // alpha of Eq. V6: 1 = the whole correction fits
  bool measurement_ok = true;  // false: no finite measurement this tick, open loop (the loop reset)
};

class VelocityLoop {
 public:
  // `max_velocity`: safety.max_velocity (|v_x|, |v_y|, |omega_z|). Throws std::invalid_argument
  // for bad geometry or limits (as the step envelope does).
  VelocityLoop(const VelocityLoopSettings& settings, BodyFrame frame, const BodyGeometry& geometry,
               const StepLimits& limits, const Eigen::Vector3d& max_velocity);

  // Forget the integrator, the filter and the held heading (gait start, gait switch, the loop off).
  void reset();

  // One tick. `reference`: the twist asked for, already inside the envelope (VelocityCap::plan);
  // `measured`: heading_frame_twist of this tick's estimate and `yaw` its yaw, `valid` whether the
  // estimate is; `dt` [s]. `freeze`: hold the integrator and scale the correction by
  // `correction_scale` (a gait stopping: the correction fades with the twist). A non-finite
  // measurement or an invalid estimate resets the loop and returns the reference unchanged with
  // measurement_ok false. Never allocates.
  // `position`: the world x-y of the robot frame's point (Eq. V3b); not finite: no place held.
  // `holds` false: neither the heading (Eq. V3) nor the place (Eq. V3b) is held, the rate loop
  // alone (under the path follower, whose pose loop holds both).
  VelocityLoopOutput update(
      const Eigen::Vector3d& reference, const Eigen::Vector3d& measured, double yaw, bool valid, double dt,
      bool freeze = false, double correction_scale = 1.0,
      const Eigen::Vector2d& position = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN()),
      bool holds = true);

  const Eigen::Vector3d& integrator() const { return integrator_; }
  bool holding_heading() const { return holding_; }
  double held_heading() const { return heading_hold_; }
  bool holding_position() const { return holding_position_; }
  const Eigen::Vector2d& held_position() const { return position_hold_; }

 private:
  bool inside(const Eigen::Vector3d& twist) const;

  VelocityLoopSettings settings_;
  BodyFrame frame_;
  BodyGeometry geometry_;
  StepLimits limits_;
  Eigen::Vector3d max_velocity_;
  // state
  bool started_ = false;      // the filter holds a measurement
  double since_reset_ = 0.0;  // [s]
  Eigen::Vector3d filtered_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d integrator_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d response_ = Eigen::Vector3d::Zero();        // the reference through the gait's lag (Eq. V7)
  Eigen::Vector3d expected_ = Eigen::Vector3d::Zero();        // ... and through the filter: m_r (Eq. V7)
  Eigen::Vector3d last_reference_ = Eigen::Vector3d::Zero();  // the previous tick's reference (Eq. V8)
  bool holding_ = false;
  double heading_hold_ = 0.0;
  bool holding_position_ = false;
  Eigen::Vector2d position_hold_ = Eigen::Vector2d::Zero();
};

}  // namespace quadctl
