// Leg model of the Go1 built from the URDF (urdfdom + Eigen): per leg, a constant 3-link chain
// (hip about x, thigh about y, calf about y) fixed to the trunk, and free functions that compute
// the foot position, the foot Jacobian J, J'q', and the joint-space dynamics of Eq. 1: M(q) by
// the composite rigid body algorithm, C(q,q')q' and g(q) by recursive Newton-Euler; plus the
// analytic inverse kinematics.
//
// Style after Pinocchio: a constant model built once (QuadrupedModel) and a mutable workspace
// (LegWorkspace) passed to small free functions. Nothing allocates after the model is built.
// All vectors are in the trunk frame (x forward, y left, z up); joint order hip, thigh, calf.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>

#include "core/gait.hpp"

namespace quadctl {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

constexpr int kJointsPerLeg = 3;
constexpr int kNumJoints = kNumLegs * kJointsPerLeg;
enum LegJoint : int { Hip = 0, Thigh = 1, Calf = 2 };
const char* joint_suffix(int joint);  // "hip", "thigh", "calf"

struct JointLimits {
  double lower = 0.0, upper = 0.0;  // [rad]
  double velocity = 0.0;            // [rad/s]
  double effort = 0.0;              // [N m]
};

// One moving body of the chain with everything rigidly attached to it (fixed URDF children
// lumped by the parallel-axis theorem), expressed in the body's own frame.
struct LinkInertia {
  double mass = 0.0;
  Vector3 com = Vector3::Zero();
  Matrix3 inertia = Matrix3::Zero();  // about the COM, body-frame axes
};

struct LegModel {
  std::string name;                                    // "FR", ...
  std::array<std::string, kJointsPerLeg> joint_names;  // "FR_hip_joint", ...
  // Joint frame j relative to its parent (trunk for the hip): origin and rotation, then the
  // joint rotates about `axis` (unit, in its own frame).
  std::array<Vector3, kJointsPerLeg> origin;
  std::array<Matrix3, kJointsPerLeg> origin_rotation;
  std::array<Vector3, kJointsPerLeg> axis;
  std::array<LinkInertia, kJointsPerLeg> link;
  std::array<JointLimits, kJointsPerLeg> limits;
  std::array<double, kJointsPerLeg> damping{};   // URDF <dynamics damping>
  std::array<double, kJointsPerLeg> friction{};  // URDF <dynamics friction>
  std::array<double, kJointsPerLeg> armature{};  // rotor inertia added to M's diagonal (0 = off)
  Vector3 foot = Vector3::Zero();                // foot centre in the calf frame
  // Analytic IK constants, checked against the chain when the model is built:
  double hip_offset = 0.0;  // signed y offset hip joint -> thigh joint (right legs < 0)
  double thigh_length = 0.0;
  double calf_length = 0.0;
};

struct QuadrupedModel {
  std::string source;  // path of the URDF it was built from
  std::array<LegModel, kNumLegs> legs;
  LinkInertia trunk;  // trunk and its fixed children
  double total_mass = 0.0;
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);
};

// Builds the model from the text of a URDF (`source_name`: the file it came from, for the
// messages; reading the file is the app's, app/model_file.hpp: the core does no I/O). Joints and
// links are looked up by name ("<LEG>_<hip|thigh|calf>_joint", foot link "<LEG>_foot"), never by
// urdfdom's (alphabetical) map order. Throws std::runtime_error naming the source and the
// joint/link when the text does not parse, lacks a joint, has the wrong joint type or chain, has a zero axis,
// when a moving link (hip, thigh, calf) lacks an <inertial> or has a non-positive mass or an inertia that is
// not positive definite, when any link's inertia breaks the triangle inequality of its principal moments (I1
// + I2 >= I3, ...), or when a leg does not have the hip-x / thigh-y / calf-y layout that the analytic inverse
// kinematics assumes.
QuadrupedModel load_quadruped_model_from_string(const std::string& urdf_xml,
                                                const std::string& source_name = "<string>");

// Sets the rotor armature [kg m^2] per joint (hip, thigh, calf) on all legs (0 = no armature).
void set_armature(QuadrupedModel& model, const std::array<double, kJointsPerLeg>& armature);

// Mutable per-leg workspace: the results of the last computations.
struct LegWorkspace {
  // Joint frames in the trunk frame (after the joint rotation).
  std::array<Matrix3, kJointsPerLeg> R;
  std::array<Vector3, kJointsPerLeg> p;  // joint origins
  std::array<Vector3, kJointsPerLeg> z;  // joint axes
  Vector3 foot = Vector3::Zero();        // foot position
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  Vector3 Jdot_qdot = Vector3::Zero();
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Vector3 nonlinear = Vector3::Zero();  // C(q,q')q' + g(q)
  Vector3 gravity = Vector3::Zero();    // g(q)
};

using LegVector = Eigen::Vector3d;  // one leg's joint vector (hip, thigh, calf)

// Foot position (trunk frame) and the joint frames; everything below calls this first.
void leg_forward_kinematics(const LegModel& leg, const LegVector& q, LegWorkspace& ws);
// Linear foot Jacobian J (dx_foot = J dq), in the trunk frame.
void leg_jacobian(const LegModel& leg, const LegVector& q, LegWorkspace& ws);
// J'(q, q') q': the foot acceleration at zero joint acceleration.
void leg_jdot_qdot(const LegModel& leg, const LegVector& q, const LegVector& qd, LegWorkspace& ws);
// Joint-space inertia M(q) by the composite rigid body algorithm (plus the armature diagonal).
void leg_mass_matrix(const LegModel& leg, const LegVector& q, LegWorkspace& ws);
// C(q,q')q' + g(q) (RNEA at zero joint acceleration), with the trunk fixed.
void leg_nonlinear_effects(const LegModel& leg, const Vector3& gravity, const LegVector& q,
                           const LegVector& qd, LegWorkspace& ws);
// g(q) alone.
void leg_gravity(const LegModel& leg, const Vector3& gravity, const LegVector& q, LegWorkspace& ws);
// Inverse dynamics tau = M q'' + C q' + g (RNEA), the cross-check of M and C q' + g.
LegVector leg_inverse_dynamics(const LegModel& leg, const Vector3& gravity, const LegVector& q,
                               const LegVector& qd, const LegVector& qdd);
// Everything the impedance law needs in one pass: FK, J, J'q', M, Cq'+g.
void leg_compute_all(const LegModel& leg, const Vector3& gravity, const LegVector& q, const LegVector& qd,
                     LegWorkspace& ws);

// Analytic inverse kinematics of the foot position (trunk frame): the knee-backward branch
// (calf angle < 0, as on the Go1) with the foot below the thigh joint in the leg plane. A foot
// above the thigh joint (a large thigh angle, the leg folded up) is reached by the other hip
// branch only: IK returns OutsideJointLimits (hip) or a different hip angle for it.
// Does not throw and does not allocate.
enum class IkStatus { Ok, Unreachable, OutsideJointLimits, NotFinite };
const char* ik_status_text(IkStatus s);
struct IkResult {
  IkStatus status = IkStatus::Ok;
  LegVector q = LegVector::Zero();
  int limit_joint = -1;  // for OutsideJointLimits: which joint (0 hip, 1 thigh, 2 calf)
};
IkResult leg_inverse_kinematics(const LegModel& leg, const Vector3& foot);

// Damped inverse of the foot Jacobian: J^-1 when its smallest singular value is >= epsilon;
// below that, the damped least-squares inverse J^T (J J^T + lambda^2 I)^-1 with
// lambda^2 = (1 - (sigma_min/epsilon)^2) lambda_max^2. It is continuous at sigma_min = epsilon
// (lambda = 0 there), never produces NaN, and stays bounded:
//   |J^+|_2 <= 1/epsilon                                        if lambda_max >= epsilon/sqrt(2),
//   |J^+|_2 <= 1/(2 lambda_max sqrt(1 - lambda_max^2/epsilon^2))  otherwise.
// The first is |J^-1| at sigma_min = epsilon, reached as sigma_min -> epsilon from below (50 with
// the defaults); 1/(2 lambda_max) holds only at sigma_min = 0 (straight knee).
// Derivation: docs/paper-notes.md item 22.
// Returns sigma_min. Throws std::invalid_argument for a non-finite J (does not allocate
// otherwise).
struct DampedInverseSettings {
  double epsilon = 0.02;     // [m/rad]
  double lambda_max = 0.02;  // [m/rad]
};
void validate(const DampedInverseSettings& s);  // throws std::invalid_argument
double damped_inverse(const Eigen::Matrix3d& J, const DampedInverseSettings& s, Eigen::Matrix3d& J_inverse);

// Nominal foot position: straight below the thigh joint at q_hip = 0, at height -base_height
// below the trunk frame (z). Used as P3 of the step curve and for L and C of the body model.
Vector3 nominal_foot_position(const LegModel& leg, double base_height);

}  // namespace quadctl
