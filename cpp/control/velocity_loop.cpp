#include "control/velocity_loop.hpp"

#include <algorithm>
#include <cmath>

#include "core/body_controller.hpp"

namespace quadctl {

namespace {

// A world x-y vector in the heading frame: Rz(yaw)^T v.
Eigen::Vector2d in_heading_frame(double yaw, const Eigen::Vector2d& v) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y()};
}

}  // namespace

Eigen::Vector3d heading_frame_twist(const BodyEstimate& e, const Eigen::Vector3d& r) {
  // Eq. V1: v_r = Rz(psi)^T (v + R (omega x r)): the robot frame's point moves with the trunk
  // origin plus the rotation about it; the heading frame drops roll and pitch, as the planar model
  // of Eq. 33/44 does. The yaw rate is psi' of the Z-Y-X angles, (sin(phi) w_y + cos(phi) w_z) /
  // cos(theta) (trunk-frame w): the derivative of the heading itself. The world frame's (R w)_z is
  // not: under a coning sway of roll and pitch its mean is not zero while the heading stays (the
  // static walk sideways: +0.022 rad/s, which the heading hold balanced with a 4 deg offset).
  const Eigen::Vector3d v_point = e.linear_velocity + e.orientation * e.angular_velocity.cross(r);
  const double cos_pitch = std::cos(e.pitch);
  const double yaw_rate =
      std::abs(cos_pitch) > 1e-6
          ? (std::sin(e.roll) * e.angular_velocity.y() + std::cos(e.roll) * e.angular_velocity.z()) /
                cos_pitch
          : std::nan("");  // pitched 90 deg: the heading is undefined
  const Eigen::Vector2d v = in_heading_frame(e.yaw, v_point.head<2>());
  return {v.x(), v.y(), yaw_rate};
}

VelocityLoop::VelocityLoop(const VelocityLoopSettings& settings, BodyFrame frame,
                           const BodyGeometry& geometry, const StepLimits& limits,
                           const Eigen::Vector3d& max_velocity)
    : settings_(settings), frame_(frame), geometry_(geometry), limits_(limits), max_velocity_(max_velocity) {
  validate(limits_);
}

void VelocityLoop::reset() {
  started_ = false;
  since_reset_ = 0.0;
  filtered_.setZero();
  integrator_.setZero();
  response_.setZero();
  expected_.setZero();
  last_reference_.setZero();
  holding_ = false;
  heading_hold_ = 0.0;
  holding_position_ = false;
  position_hold_.setZero();
}

bool VelocityLoop::inside(const Eigen::Vector3d& t) const {
  for (int i = 0; i < 3; ++i)
    if (std::abs(t[i]) > max_velocity_[i]) return false;
  return envelope_scale(frame_, geometry_, limits_, t) >= 1.0;
}

VelocityLoopOutput VelocityLoop::update(const Eigen::Vector3d& reference, const Eigen::Vector3d& measured,
                                        double yaw, bool valid, double dt, bool freeze,
                                        double correction_scale, const Eigen::Vector2d& position,
                                        bool holds) {
  VelocityLoopOutput out;
  out.planned = reference;
  if (!valid || !measured.allFinite() || !std::isfinite(yaw) || !reference.allFinite() ||
      !std::isfinite(dt)) {
    reset();  // open loop until the estimate is back; the caller reports it
    out.measurement_ok = false;
    return out;
  }
  // Eq. V2: first-order low-pass, m_f += dt / (tau_f + dt) (m - m_f), started at the first sample.
  const double tau_f = settings_.filter_time_constant, tau_r = settings_.response_time;
  const double filter_gain = tau_f + dt > 0.0 ? dt / (tau_f + dt) : 1.0;
  const bool first = !started_;
  if (first) {
    filtered_ = measured;
    response_ = measured;  // the reference model starts where the robot is (Eq. V7)
    expected_ = measured;
    last_reference_ = reference;
    started_ = true;
  } else {
    filtered_ += filter_gain * (measured - filtered_);
  }
  out.measured = filtered_;

  // Eq. V8: the correction is mostly a gain error of the gait (it grows with the twist), so when
  // an axis's command shrinks the integrator shrinks with it, I_i *= u_i / u_i,prev, and a command
  // through zero or to zero empties it: a robot told to stop stops, instead of walking backwards
  // on what it learnt at speed. A growing command leaves it (the integrator learns the rest).
  if (!freeze && !first) {
    for (int i = 0; i < 3; ++i) {
      const double prev = last_reference_[i], now = reference[i];
      if (prev == 0.0 || std::abs(now) >= std::abs(prev)) continue;
      integrator_[i] *= now * prev > 0.0 ? now / prev : 0.0;
    }
  }
  last_reference_ = reference;

  // Eq. V3: the heading hold. At a zero yaw-rate command the heading of the first such tick is
  // held: omega_ref = k_psi wrap(psi_hold - psi), so drift is removed, not just the rate.
  double heading_rate = 0.0;
  if (reference[2] == 0.0 && holds) {
    if (!holding_) {
      holding_ = true;
      heading_hold_ = yaw;
    }
    out.heading_error = wrap_angle(heading_hold_ - yaw);
    heading_rate = settings_.heading_gain * out.heading_error;
  } else {
    holding_ = false;
  }
  // Eq. V3b: the place hold. At a zero linear command, once the robot has come to rest (the
  // filtered speed m_f at most position_hold_speed), the position of the robot frame's point is
  // held: v_hold = k_pos Rz(psi)^T (p_hold - p), so what the gait drifts while the loop settles is
  // walked back, not only the drift rate stopped. Until then the place moves with the robot: a
  // robot told to stop stops where it comes to rest, it does not walk back to where it was told,
  // nor while its gait stops.
  Eigen::Vector2d position_rate = Eigen::Vector2d::Zero();
  if (reference[0] == 0.0 && reference[1] == 0.0 && settings_.position_gain > 0.0 && position.allFinite() &&
      !freeze && holds) {
    if (!holding_position_ || filtered_.head<2>().norm() > settings_.position_hold_speed)
      position_hold_ = position;
    holding_position_ = true;
    out.position_error = in_heading_frame(yaw, position_hold_ - position);
    position_rate = settings_.position_gain * out.position_error;
  } else {
    holding_position_ = false;
  }
  // Eq. V7: the reference model, the command through the gait's lag tau_r and the same filter,
  // m_r: what m_f would be if the gait did exactly what it is asked for. e = m_r + [0, 0, omega_ref]
  // - m_f: at a steady command it is u + [0, 0, omega_ref] - m_f; after a change of the command,
  // only the part the lag does not explain. The heading hold's omega_ref is feedback, not a command:
  // it bypasses the model (through it, 0.8 s more lag in the heading loop: an overshoot of 80 %).
  response_ += (tau_r + dt > 0.0 ? dt / (tau_r + dt) : 1.0) * (reference - response_);
  expected_ += filter_gain * (response_ - expected_);
  out.expected = expected_;
  Eigen::Vector3d error = expected_ - filtered_;  // e = m_r - m_f
  error[2] += heading_rate;
  error.head<2>() += position_rate;

  // Eq. V5: c = k_p e + I (+ the place hold's v_hold, Eq. V3b: at once, also while the loop
  // settles; through e the integrator then makes the robot walk back at that speed), then Eq. V6:
  // the largest alpha in [0, 1] with u_ref + alpha c inside the step envelope and
  // safety.max_velocity (a convex set holding u_ref: bisection).
  Eigen::Vector3d correction = settings_.kp.cwiseProduct(error) + integrator_;
  correction.head<2>() += position_rate;
  correction *= correction_scale;
  double alpha = 1.0;
  if (!inside(reference + correction)) {
    double lo = 0.0, hi = 1.0;
    if (!inside(reference)) hi = 0.0;  // cannot happen after VelocityCap; plan the reference then
    for (int k = 0; k < 30 && hi > 0.0; ++k) {
      const double mid = 0.5 * (lo + hi);
      (inside(reference + mid * correction) ? lo : hi) = mid;
    }
    alpha = lo;
  }
  out.limit_scale = alpha;
  out.correction = alpha * correction;
  out.planned = reference + out.correction;
  // Eq. V4: I += k_i e dt, |I| <= I_max. Not while frozen, nor for settle_time after a reset. While the
  // correction is limited (alpha < 1), an axis whose error pushes the planned twist further out (its fastest
  // leg faster, or past safety.max_velocity) keeps only what was applied (back-calculation, I *= alpha) and
  // does not integrate: no wind-up. The other axes go on (at the envelope, a robot too fast can
  // still be slowed down while the heading hold pushes outwards).
  since_reset_ += dt;
  if (!freeze && since_reset_ >= settings_.settle_time) {
    const double fastest = alpha < 1.0 ? fastest_leg_speed(frame_, geometry_, out.planned) : 0.0;
    for (int i = 0; i < 3; ++i) {
      if (alpha < 1.0) {
        Eigen::Vector3d probe = out.planned;
        probe[i] += error[i] > 0.0 ? 1e-6 : -1e-6;
        const bool pushing =
            fastest_leg_speed(frame_, geometry_, probe) > fastest || std::abs(probe[i]) > max_velocity_[i];
        if (pushing) {
          integrator_[i] *= alpha;
          // the reference model follows the robot while the loop cannot act on the axis: else it
          // would remember a twist never reached, and integrate that once the command comes back in
          response_[i] = expected_[i] = filtered_[i];
          continue;
        }
      }
      integrator_[i] = std::clamp(integrator_[i] + settings_.ki[i] * error[i] * dt,
                                  -settings_.integrator_limit[i], settings_.integrator_limit[i]);
    }
  }
  return out;
}

}  // namespace quadctl
