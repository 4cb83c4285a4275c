// Leg impedance control (Pedro et al. 2024, Sec. 2.1 and 2.7): the inverse-dynamics feed-forward
// of Eq. 48 (with the paper's M_xd = J^-T M J^-1), the task-space feedback of Eq. 49, and the
// joint-space form of Eq. 50 that the Go1 motors take (tau_ff, q_d, q'_d, Kp, Kd per joint).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>

#include "core/leg_model.hpp"

namespace quadctl {

enum class ImpedanceMode {
  JointPd,     // Eq. 50 (paper): q_d from IK, q'_d = J^-1 x'_d, Kp = diag(J^T K J), Kd = diag(J^T B J)
  TaskTorque,  // tau = tau_ff + tau_fb (Eq. 9 with Eq. 48, 49) sent as pure torque, Kp = Kd = 0
};
ImpedanceMode impedance_mode_from_name(const std::string& name);  // "joint_pd" | "task_torque"
const char* impedance_mode_name(ImpedanceMode mode);

struct ImpedanceSettings {
  ImpedanceMode mode = ImpedanceMode::JointPd;
  Eigen::Matrix3d K = 1000.0 * Eigen::Matrix3d::Identity();  // K_xd [N/m] (paper: 1000 I)
  Eigen::Matrix3d B = 44.0 * Eigen::Matrix3d::Identity();    // B_xd [N s/m] (paper: 44 I)
  bool feed_forward = true;                                  // include tau_ff of Eq. 48
  // Ours (false = the paper): JointPd adds the off-diagonal part of Eq. 50 that the motors'
  // single gains cannot take, (K_theta - diag K_theta)(q_d - q) + (B_theta - diag B_theta)
  // (q'_d - q'), evaluated at this tick's state, to tau_ff; the motor law then reproduces
  // tau_ff + tau_fb (Eq. 48 + 49) at the tick to first order in the foot error.
  bool joint_coupling_feed_forward = false;
  DampedInverseSettings inverse;  // J^-1 near the straight knee
};
void validate(const ImpedanceSettings& s);  // throws std::invalid_argument

// What one Go1 motor takes: tau = tau_ff + Kp (q_d - q) + Kd (q'_d - q').
struct LegMotorCommand {
  LegVector tau_ff = LegVector::Zero();
  LegVector q_des = LegVector::Zero();
  LegVector qd_des = LegVector::Zero();
  LegVector kp = LegVector::Zero();
  LegVector kd = LegVector::Zero();
};

struct ImpedanceOutput {
  LegMotorCommand command;
  LegVector tau_ff = LegVector::Zero();      // Eq. 48 before clamping
  LegVector tau_fb = LegVector::Zero();      // Eq. 49 (task-space feedback torque, for reporting)
  LegVector tau_stance = LegVector::Zero();  // ours: J^T f of the foot force feed-forward (0 = paper)
  Eigen::Matrix3d K_theta = Eigen::Matrix3d::Zero();  // Eq. 50: J^T K_xd J (kp is its diagonal)
  Eigen::Matrix3d B_theta = Eigen::Matrix3d::Zero();  // Eq. 50: J^T B_xd J (kd is its diagonal)
  LegVector tau_expected = LegVector::Zero();         // motor law at the current state, after clamping
  std::array<bool, kJointsPerLeg> clamped{};          // a torque hit the effort limit
  Vector3 foot = Vector3::Zero();                     // x
  Vector3 foot_velocity = Vector3::Zero();            // x' = J q'
  Vector3 error = Vector3::Zero();                    // x_d - x
  Vector3 error_velocity = Vector3::Zero();           // x'_d - x'
  double sigma_min = 0.0;                             // smallest singular value of J
  IkStatus ik = IkStatus::Ok;                         // JointPd only
  // false: the target cannot be commanded. The caller's safety layer then switches the motors
  // to damping. The command returned with it:
  //  - IK failed (JointPd): a damping command, q_d = q, q'_d = 0, Kp = 0, Kd = diag(J^T B_xd J),
  //    tau_ff = g(q) (clamped to the effort limits);
  //  - non-finite q, q', x_d, x'_d or x''_d (ik = NotFinite): nothing is computed from the
  //    input; the command and every other field are zero (tau_ff = 0, Kp = Kd = 0).
  bool ok = true;
};

// One leg's impedance law at joint state (q, q') for the foot reference (x_d, x'_d, x''_d) in the
// trunk frame. Does not allocate or throw.
void impedance_control(const LegModel& leg, const Vector3& gravity, const ImpedanceSettings& s,
                       const LegVector& q, const LegVector& qd, const Vector3& x_d, const Vector3& xd_d,
                       const Vector3& xdd_d, LegWorkspace& ws, ImpedanceOutput& out);
// The same with a feed-forward foot force (ours): `foot_force` [N], trunk frame, is the force the
// leg is to exert on its foot (the foot pushes the ground with it) on top of Eq. 48-49; it adds
// tau_stance = J^T foot_force to the torque sent (tau_ff in joint_pd, tau_ff + tau_fb in
// task_torque; clamped at the effort limits with the rest). Zero is the paper's law. Not applied to
// the damping command of a failed IK; a non-finite force is treated as non-finite input.
void impedance_control(const LegModel& leg, const Vector3& gravity, const ImpedanceSettings& s,
                       const LegVector& q, const LegVector& qd, const Vector3& x_d, const Vector3& xd_d,
                       const Vector3& xdd_d, const Vector3& foot_force, LegWorkspace& ws,
                       ImpedanceOutput& out);

// Ours (impedance.stance_force_feed_forward): the foot forces that carry the robot's weight, in the
// trunk frame: f_i = w_i c_i / sum_j w_j * mass * gravity (gravity: the trunk-frame gravity vector,
// i.e. "down" from the IMU; the foot pushes down on the ground, so f_i points along gravity).
// w_i in [0, 1]: the planned support weight of leg i (stance_weight); c_i in [0, 1]: how far its
// load is confirmed (measured contact, faded). The shares are normalised by the planned support
// only, so with every c_i = 1 the forces sum to mass * gravity, and a foot without contact (e.g. a
// suspended robot) gets none. The divisor is max(sum_j w_j, 1): less planned support than one
// foot carries proportionally less, so the force never jumps (e.g. a trot with beta_t < 0.5).
// Does not allocate or throw.
void stance_foot_forces(const std::array<double, kNumLegs>& support_weight,
                        const std::array<double, kNumLegs>& contact_weight, double mass,
                        const Vector3& gravity, std::array<Vector3, kNumLegs>& force);

}  // namespace quadctl
