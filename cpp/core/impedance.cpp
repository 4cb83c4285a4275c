#include "core/impedance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quadctl {

ImpedanceMode impedance_mode_from_name(const std::string& name) {
  if (name == "joint_pd") return ImpedanceMode::JointPd;
  if (name == "task_torque") return ImpedanceMode::TaskTorque;
  throw std::invalid_argument("unknown impedance mode '" + name + "' (expected 'joint_pd' or 'task_torque')");
}

const char* impedance_mode_name(ImpedanceMode m) {
  return m == ImpedanceMode::TaskTorque ? "task_torque" : "joint_pd";
}

void validate(const ImpedanceSettings& s) {
  auto spd = [](const Eigen::Matrix3d& A) {
    if (!A.allFinite() || !A.isApprox(A.transpose(), 1e-12)) return false;
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(A).eigenvalues().minCoeff() >= 0.0;
  };
  if (!spd(s.K))
    throw std::invalid_argument("impedance: stiffness K_xd must be symmetric positive semi-definite");
  if (!spd(s.B))
    throw std::invalid_argument("impedance: damping B_xd must be symmetric positive semi-definite");
  validate(s.inverse);
}

void impedance_control(const LegModel& leg, const Vector3& gravity, const ImpedanceSettings& s,
                       const LegVector& q, const LegVector& qd, const Vector3& x_d, const Vector3& xd_d,
                       const Vector3& xdd_d, LegWorkspace& ws, ImpedanceOutput& out) {
  impedance_control(leg, gravity, s, q, qd, x_d, xd_d, xdd_d, Vector3::Zero(), ws, out);
}

void stance_foot_forces(const std::array<double, kNumLegs>& w, const std::array<double, kNumLegs>& c,
                        double mass, const Vector3& gravity, std::array<Vector3, kNumLegs>& force) {
  // ours: share of the weight on each planned support foot, confirmed by contact
  double sum = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) sum += std::max(0.0, w[leg]);
  // Normalised by at least one full support foot: while the planned support adds up to less than
  // one foot (a duty factor below 0.5, or a foot ramping in alone) the total tapers with it instead
  // of a ramping foot taking the whole weight at once.
  sum = std::max(sum, 1.0);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double share = std::max(0.0, w[leg]) * std::clamp(c[leg], 0.0, 1.0) / sum;
    force[leg] = share * mass * gravity;
  }
}

void impedance_control(const LegModel& leg, const Vector3& gravity, const ImpedanceSettings& s,
                       const LegVector& q, const LegVector& qd, const Vector3& x_d, const Vector3& xd_d,
                       const Vector3& xdd_d, const Vector3& foot_force, LegWorkspace& ws,
                       ImpedanceOutput& out) {
  out = ImpedanceOutput{};
  if (!q.allFinite() || !qd.allFinite() || !x_d.allFinite() || !xd_d.allFinite() || !xdd_d.allFinite() ||
      !foot_force.allFinite()) {
    out.ok = false;
    out.ik = IkStatus::NotFinite;
    return;  // all-zero command: the caller's safety layer switches to damping
  }
  leg_compute_all(leg, gravity, q, qd, ws);  // x, J, J'q', M, Cq' + g
  const Eigen::Matrix3d& J = ws.J;
  Eigen::Matrix3d J_inv;
  out.sigma_min = damped_inverse(J, s.inverse, J_inv);

  out.foot = ws.foot;
  out.foot_velocity.noalias() = J * qd;
  out.error = x_d - out.foot;
  out.error_velocity = xd_d - out.foot_velocity;

  // Eq. 48: tau_ff = M J^-1 (x''_d - J'q') + C q' + g
  if (s.feed_forward) out.tau_ff.noalias() = ws.M * (J_inv * (xdd_d - ws.Jdot_qdot)) + ws.nonlinear;
  // Eq. 49: tau_fb = J^T (K (x_d - x) + B (x'_d - x'))
  out.tau_fb.noalias() = J.transpose() * (s.K * out.error + s.B * out.error_velocity);
  // Ours: the feed-forward foot force (stance force), J^T f; zero = the paper.
  out.tau_stance.noalias() = J.transpose() * foot_force;
  // Eq. 50: K_theta = J^T K J, B_theta = J^T B J
  out.K_theta.noalias() = J.transpose() * s.K * J;
  out.B_theta.noalias() = J.transpose() * s.B * J;

  LegMotorCommand& cmd = out.command;
  if (s.mode == ImpedanceMode::TaskTorque) {
    cmd.tau_ff = out.tau_ff + out.tau_fb + out.tau_stance;  // Eq. 9, sent as pure torque (+ ours)
    cmd.q_des = q;
    cmd.qd_des.setZero();
    cmd.kp.setZero();
    cmd.kd.setZero();
  } else {
    const IkResult ik = leg_inverse_kinematics(leg, x_d);  // Eq. 50: q_d from IK of x_d
    out.ik = ik.status;
    if (ik.status != IkStatus::Ok) {
      out.ok = false;
      out.tau_stance.setZero();  // not applied to the damping command
      leg_gravity(leg, gravity, q, ws);
      cmd.tau_ff = ws.gravity;
      cmd.q_des = q;
      cmd.qd_des.setZero();
      cmd.kp.setZero();
      cmd.kd = out.B_theta.diagonal();
    } else {
      cmd.tau_ff = out.tau_ff + out.tau_stance;  // Eq. 50 tau_ff (+ ours: J^T f, zero = paper)
      cmd.q_des = ik.q;
      cmd.qd_des.noalias() = J_inv * xd_d;  // Eq. 50: q'_d = J^-1 x'_d
      cmd.kp = out.K_theta.diagonal();      // Eq. 50: diag(J^T K J) (paper, Sec. 2.7)
      cmd.kd = out.B_theta.diagonal();      // Eq. 50: diag(J^T B J)
      if (s.joint_coupling_feed_forward) {
        // Ours: the off-diagonal part of Eq. 50 at this tick's state, sent as torque.
        Eigen::Matrix3d K_off = out.K_theta, B_off = out.B_theta;
        K_off.diagonal().setZero();
        B_off.diagonal().setZero();
        cmd.tau_ff.noalias() += K_off * (cmd.q_des - q) + B_off * (cmd.qd_des - qd);
      }
    }
  }
  // Clamp to the effort limits and report it; also the torque the motor law will produce now.
  for (int j = 0; j < kJointsPerLeg; ++j) {
    const double lim = leg.limits[j].effort;
    if (std::abs(cmd.tau_ff[j]) > lim) {
      cmd.tau_ff[j] = std::clamp(cmd.tau_ff[j], -lim, lim);
      out.clamped[j] = true;
    }
    const double tau =
        cmd.tau_ff[j] + cmd.kp[j] * (cmd.q_des[j] - q[j]) + cmd.kd[j] * (cmd.qd_des[j] - qd[j]);
    if (std::abs(tau) > lim) out.clamped[j] = true;
    out.tau_expected[j] = std::clamp(tau, -lim, lim);
  }
}

}  // namespace quadctl
