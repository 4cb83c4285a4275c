#include "control/velocity_loop.hpp"

#include <algorithm>
#include <cmath>

#include "core/body_controller.hpp"

namespace quadctl {

Eigen::Vector3d heading_frame_twist(const BodyEstimate& e, const Eigen::Vector3d& r) {
  // Eq. V1: v_r = Rz(psi)^T (v + R (omega x r)), omega_z,world = (R omega)_z: the robot frame's
  // point moves with the trunk origin plus the rotation about it; the heading frame drops roll
  // and pitch, as the planar model of Eq. 33/44 does.
  const Eigen::Vector3d v_point = e.linear_velocity + e.orientation * e.angular_velocity.cross(r);
  const double c = std::cos(e.yaw), s = std::sin(e.yaw);
  const Eigen::Vector3d w_world = e.orientation * e.angular_velocity;
  return {c * v_point.x() + s * v_point.y(), -s * v_point.x() + c * v_point.y(), w_world.z()};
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
  holding_ = false;
  heading_hold_ = 0.0;
}

bool VelocityLoop::inside(const Eigen::Vector3d& t) const {
  for (int i = 0; i < 3; ++i)
    if (std::abs(t[i]) > max_velocity_[i]) return false;
  return envelope_scale(frame_, geometry_, limits_, t) >= 1.0;
}

VelocityLoopOutput VelocityLoop::update(const Eigen::Vector3d& reference, const Eigen::Vector3d& measured,
                                        double yaw, bool valid, double dt, bool freeze,
                                        double correction_scale) {
  VelocityLoopOutput out;
  out.planned = reference;
  if (!valid || !measured.allFinite() || !std::isfinite(yaw) || !reference.allFinite() ||
      !std::isfinite(dt)) {
    reset();  // open loop until the estimate is back; the caller reports it
    out.measurement_ok = false;
    return out;
  }
  // Eq. V2: first-order low-pass, m_f += dt / (tau_f + dt) (m - m_f), started at the first sample.
  if (!started_) {
    filtered_ = measured;
    started_ = true;
  } else {
    const double tau = settings_.filter_time_constant;
    filtered_ += (tau + dt > 0.0 ? dt / (tau + dt) : 1.0) * (measured - filtered_);
  }
  out.measured = filtered_;

  // Eq. V3: the heading hold. At a zero yaw-rate command the heading of the first such tick is
  // held: omega_ref = k_psi wrap(psi_hold - psi), so drift is removed, not just the rate.
  Eigen::Vector3d ref = reference;
  if (reference[2] == 0.0) {
    if (!holding_) {
      holding_ = true;
      heading_hold_ = yaw;
    }
    out.heading_error = wrap_angle(heading_hold_ - yaw);
    ref[2] += settings_.heading_gain * out.heading_error;
  } else {
    holding_ = false;
  }
  const Eigen::Vector3d error = ref - filtered_;  // e = u_ref - m_f

  // Eq. V5: c = k_p e + I, then Eq. V6: the largest alpha in [0, 1] with u_ref + alpha c inside the
  // step envelope and safety.max_velocity (a convex set holding u_ref: bisection).
  Eigen::Vector3d correction = settings_.kp.cwiseProduct(error) + integrator_;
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
