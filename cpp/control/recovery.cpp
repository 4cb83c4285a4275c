#include "control/recovery.hpp"

#include <algorithm>
#include <cmath>

namespace quadctl {

void Recovery::reset() {
  attitude_.setZero();
  filtered_.setZero();
  filter_started_ = false;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    offset_[leg].setZero();
    held_[leg].setZero();
    in_swing_[leg] = false;
  }
}

double Recovery::step_height(double h, bool active, double dt, double ramp_time) {
  const double target = settings_.enabled && active ? settings_.swing_clearance : 0.0;
  const double step = settings_.swing_clearance / ramp_time * dt;  // Eq. R3, rate-limited
  clearance_ =
      clearance_ < target ? std::min(target, clearance_ + step) : std::max(target, clearance_ - step);
  return clearance_ > 0.0 ? h + clearance_ : h;
}

void Recovery::apply(double roll, double pitch, const Eigen::Vector2d& velocity_error,
                     const std::array<double, kNumLegs>& phase, double occupancy, double blend, double dt,
                     FootReferences& ref) {
  if (!settings_.enabled) return;
  // Eq. R2 (Raibert): the landing point moves by k_r (v - v_planned), clamped per axis; a swing
  // blends from the offset held since its last touchdown to the new one (minimum-jerk in the
  // swing's progress), the stance keeps the offset it touched down with.
  if (settings_.step_placement) {
    const double lift_off = 0.5 * (1.0 + occupancy);  // phase 0 = mid-swing (Eq. 20's window)
    const bool have_error = velocity_error.allFinite() && std::isfinite(dt);
    // Eq. R2a: e_f += dt / (tau_p + dt) (e - e_f), started at the first sample after a reset. The
    // trunk's velocity jumps at every touchdown (the contact's impulse); unfiltered, the landing
    // point followed those jumps, and trotting in place with the measurement of the simulator's
    // ground truth their feedback grew into a sideways rocking at the step frequency that threw
    // the robot over after 39 s (docs/terrain-and-pushes.md, "Standing still").
    if (have_error) {
      const double tau = settings_.placement_filter_time;
      if (!filter_started_ || !(tau > 0.0)) filtered_ = velocity_error;
      else filtered_ += dt / (tau + dt) * (velocity_error - filtered_);
      filter_started_ = true;
    }
    Eigen::Vector2d target = Eigen::Vector2d::Zero();
    if (have_error)
      for (int i = 0; i < 2; ++i)
        target[i] = std::clamp(settings_.placement_gain * filtered_[i], -settings_.placement_limit,
                               settings_.placement_limit);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      double progress = phase[leg] - lift_off;
      progress = (progress - std::floor(progress)) / (1.0 - occupancy);
      const bool swing = progress < 1.0;
      if (!swing && in_swing_[leg]) held_[leg] = offset_[leg];  // touchdown: keep it
      in_swing_[leg] = swing;
      if (swing && have_error) offset_[leg] = held_[leg] + smoothstep(progress) * (target - held_[leg]);
      else if (!swing) offset_[leg] = held_[leg];
      const Eigen::Vector2d o = blend * offset_[leg];
      ref.position[leg].x() += o.x();
      ref.position[leg].y() += o.y();
    }
  }
  // Eq. R1: the references turned about the trunk origin by R = Ry(c_pitch) Rx(c_roll),
  // c = clamp(k_a [roll, pitch]): a trunk pitched nose-up gets shorter front legs and longer rear
  // ones, a trunk rolled left-up shorter left legs; the legs' springs push it back towards level.
  if (settings_.attitude_hold) {
    const double lim = settings_.attitude_limit;
    attitude_.x() = blend * std::clamp(settings_.attitude_gain * roll, -lim, lim);
    attitude_.y() = blend * std::clamp(settings_.attitude_gain * pitch, -lim, lim);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(attitude_.y(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(attitude_.x(), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    for (int leg = 0; leg < kNumLegs; ++leg) {
      ref.position[leg] = R * ref.position[leg];
      ref.velocity[leg] = R * ref.velocity[leg];
      ref.acceleration[leg] = R * ref.acceleration[leg];
    }
  }
}

}  // namespace quadctl
