#include "core/leg_model.hpp"

#include <console_bridge/console.h>

#include <urdf_parser/urdf_parser.h>

#include <cctype>
#include <cmath>
#include <stdexcept>

namespace quadctl {

const char* joint_suffix(int joint) {
  static const char* names[kJointsPerLeg] = {"hip", "thigh", "calf"};
  return (joint >= 0 && joint < kJointsPerLeg) ? names[joint] : "?";
}

const char* ik_status_text(IkStatus s) {
  switch (s) {
    case IkStatus::Ok: return "ok";
    case IkStatus::Unreachable: return "foot target out of the leg's reach";
    case IkStatus::OutsideJointLimits: return "foot target needs a joint angle outside its limits";
    case IkStatus::NotFinite: return "foot target is not finite";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Building the model from the URDF

namespace {

[[noreturn]] void model_error(const std::string& source, const std::string& what) {
  throw std::runtime_error("robot model '" + source + "': " + what);
}

Vector3 to_eigen(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }
Matrix3 to_eigen(const urdf::Rotation& r) {
  return Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
}

// Adds body b (expressed in the same frame as a) to a: combined mass, COM and inertia about the
// combined COM (parallel-axis theorem).
void add_inertia(LinkInertia& a, const LinkInertia& b) {
  const double m = a.mass + b.mass;
  if (m <= 0.0) return;
  const Vector3 c = (a.mass * a.com + b.mass * b.com) / m;
  auto shifted = [&c](const LinkInertia& x) {
    const Vector3 d = x.com - c;
    return Matrix3(x.inertia + x.mass * (d.squaredNorm() * Matrix3::Identity() - d * d.transpose()));
  };
  a.inertia = shifted(a) + shifted(b);
  a.com = c;
  a.mass = m;
}

// A physical inertia tensor: finite, and each principal moment at most the sum of the other two
// (the triangle inequality, which also makes them >= 0); all > 0 when `positive` (a moving link).
// urdfdom leaves the tensor at zero when an <inertia> value does not parse (it only logs that).
void check_inertia(const Matrix3& I, const std::string& link, const std::string& source, bool positive) {
  if (!I.allFinite()) model_error(source, "link '" + link + "' has a non-finite inertia");
  const Vector3 e = Eigen::SelfAdjointEigenSolver<Matrix3>(I, Eigen::EigenvaluesOnly).eigenvalues();
  const double tol = 1e-9 * e.cwiseAbs().sum();  // rounding of the principal moments
  if (e[0] + e[1] < e[2] - tol) {
    std::ostringstream msg;
    msg << "link '" << link << "' has a non-physical inertia: principal moments " << e[0] << ", " << e[1]
        << ", " << e[2] << " (each must be >= 0 and <= the sum of the other two)";
    model_error(source, msg.str());
  }
  if (positive && !(e[0] > 0.0))
    model_error(source, "link '" + link +
                            "' moves and needs a positive definite inertia (is an "
                            "<inertia> value missing or not a number?)");
}

// The link's own inertial plus, recursively, every child attached by a fixed joint, in the
// link's frame. A moving link (a joint's child) must have its own <inertial> with a positive mass
// and a positive definite inertia.
LinkInertia lumped_inertia(const urdf::ModelInterface& model, const urdf::Link& link,
                           const std::string& source, bool moving = false) {
  LinkInertia out;
  if (moving && !link.inertial)
    model_error(source, "link '" + link.name +
                            "' moves and needs an <inertial> (it is missing or "
                            "does not parse)");
  if (link.inertial) {
    const urdf::Inertial& in = *link.inertial;
    if (!(in.mass >= 0.0) || !std::isfinite(in.mass))
      model_error(source, "link '" + link.name + "' has an invalid mass");
    if (moving && !(in.mass > 0.0)) model_error(source, "link '" + link.name + "' must have a positive mass");
    const Matrix3 Rin = to_eigen(in.origin.rotation);
    Matrix3 I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    out.mass = in.mass;
    out.com = to_eigen(in.origin.position);
    check_inertia(I, link.name, source, moving);
    out.inertia = Rin * I * Rin.transpose();
  }
  for (const auto& joint : link.child_joints) {
    if (joint->type != urdf::Joint::FIXED) continue;
    const auto child = model.getLink(joint->child_link_name);
    if (!child) model_error(source, "joint '" + joint->name + "' names a missing child link");
    LinkInertia c = lumped_inertia(model, *child, source);
    const Matrix3 R = to_eigen(joint->parent_to_joint_origin_transform.rotation);
    const Vector3 p = to_eigen(joint->parent_to_joint_origin_transform.position);
    c.com = p + R * c.com;
    c.inertia = R * c.inertia * R.transpose();
    add_inertia(out, c);
  }
  return out;
}

bool near(const Vector3& a, const Vector3& b) { return (a - b).norm() < 1e-9; }

LegModel load_leg(const urdf::ModelInterface& model, const std::string& leg_name, const std::string& source) {
  LegModel leg;
  leg.name = leg_name;
  std::string parent = "trunk";
  for (int j = 0; j < kJointsPerLeg; ++j) {
    const std::string jname = leg_name + "_" + joint_suffix(j) + "_joint";
    leg.joint_names[j] = jname;
    const auto joint = model.getJoint(jname);
    if (!joint) model_error(source, "joint '" + jname + "' not found");
    if (joint->type != urdf::Joint::REVOLUTE)
      model_error(source, "joint '" + jname + "' must be revolute (with limits)");
    if (joint->parent_link_name != parent)
      model_error(source, "joint '" + jname + "' has parent link '" + joint->parent_link_name +
                              "', expected '" + parent + "'");
    const Vector3 axis = to_eigen(joint->axis);
    if (!(axis.norm() > 1e-12)) model_error(source, "joint '" + jname + "' has a zero axis");
    leg.axis[j] = axis.normalized();
    leg.origin[j] = to_eigen(joint->parent_to_joint_origin_transform.position);
    leg.origin_rotation[j] = to_eigen(joint->parent_to_joint_origin_transform.rotation);
    if (!joint->limits) model_error(source, "joint '" + jname + "' has no <limit>");
    leg.limits[j] = {joint->limits->lower, joint->limits->upper, joint->limits->velocity,
                     joint->limits->effort};
    if (!(leg.limits[j].lower < leg.limits[j].upper) || !(leg.limits[j].effort > 0.0) ||
        !(leg.limits[j].velocity > 0.0))
      model_error(source, "joint '" + jname +
                              "' needs lower < upper and positive effort and "
                              "velocity limits");
    if (joint->dynamics) {
      leg.damping[j] = joint->dynamics->damping;
      leg.friction[j] = joint->dynamics->friction;
    }
    const auto link = model.getLink(joint->child_link_name);
    if (!link) model_error(source, "joint '" + jname + "' names a missing child link");
    leg.link[j] = lumped_inertia(model, *link, source, true);
    parent = link->name;
  }
  const std::string foot_link = leg_name + "_foot";
  const auto foot = model.getLink(foot_link);
  if (!foot || !foot->parent_joint || foot->parent_joint->type != urdf::Joint::FIXED ||
      foot->parent_joint->parent_link_name != parent)
    model_error(source, "link '" + foot_link + "' must be fixed to '" + parent + "'");
  leg.foot = to_eigen(foot->parent_joint->parent_to_joint_origin_transform.position);

  // The analytic IK assumes the Go1 layout; check it instead of silently mis-solving.
  for (int j = 0; j < kJointsPerLeg; ++j)
    if (!leg.origin_rotation[j].isIdentity(1e-12))
      model_error(source, "joint '" + leg.joint_names[j] + "' origin must have rpy = 0");
  const bool layout =
      near(leg.axis[0], Vector3::UnitX()) && near(leg.axis[1], Vector3::UnitY()) &&
      near(leg.axis[2], Vector3::UnitY()) && near(leg.origin[1], Vector3(0, leg.origin[1].y(), 0)) &&
      near(leg.origin[2], Vector3(0, 0, leg.origin[2].z())) && near(leg.foot, Vector3(0, 0, leg.foot.z())) &&
      leg.origin[2].z() < 0 && leg.foot.z() < 0;
  if (!layout)
    model_error(source, "leg " + leg_name +
                            " must have hip axis x, thigh and calf axes y, the thigh joint offset "
                            "along y, and the calf joint and foot straight below along -z");
  leg.hip_offset = leg.origin[1].y();
  leg.thigh_length = -leg.origin[2].z();
  leg.calf_length = -leg.foot.z();
  return leg;
}

}  // namespace

namespace {
// urdfdom reports through console_bridge, which prints multi-line errors to the console before our
// own message: keep the first of them instead, for that message.
class KeepFirstMessage : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN && first.empty()) first = text;
  }
  std::string first;
};

urdf::ModelInterfaceSharedPtr parse_urdf_quietly(const std::string& xml, std::string& why) {
  KeepFirstMessage keep;
  console_bridge::useOutputHandler(&keep);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  console_bridge::restorePreviousOutputHandler();
  why = keep.first;
  while (!why.empty() && std::isspace(static_cast<unsigned char>(why.back()))) why.pop_back();
  return model;
}
}  // namespace

QuadrupedModel load_quadruped_model_from_string(const std::string& xml, const std::string& source) {
  std::string why;
  const urdf::ModelInterfaceSharedPtr model = parse_urdf_quietly(xml, why);
  if (!model)
    model_error(source, "is not a valid URDF (urdfdom: " +
                            (why.empty() ? std::string("could not parse it") : why) + ")");
  const auto trunk = model->getLink("trunk");
  if (!trunk) model_error(source, "link 'trunk' not found");
  QuadrupedModel out;
  out.source = source;
  out.trunk = lumped_inertia(*model, *trunk, source);
  out.total_mass = out.trunk.mass;
  for (int l = 0; l < kNumLegs; ++l) {
    out.legs[l] = load_leg(*model, leg_name(l), source);
    for (const auto& link : out.legs[l].link) out.total_mass += link.mass;
  }
  return out;
}

void set_armature(QuadrupedModel& model, const std::array<double, kJointsPerLeg>& armature) {
  for (double a : armature)
    if (!std::isfinite(a) || a < 0.0) throw std::invalid_argument("rotor armature must be finite and >= 0");
  for (auto& leg : model.legs) leg.armature = armature;
}

// ---------------------------------------------------------------------------------------------
// Kinematics and dynamics

void leg_forward_kinematics(const LegModel& leg, const LegVector& q, LegWorkspace& ws) {
  Matrix3 R_parent = Matrix3::Identity();
  Vector3 p_parent = Vector3::Zero();
  for (int j = 0; j < kJointsPerLeg; ++j) {
    const Matrix3 R0 = R_parent * leg.origin_rotation[j];
    ws.p[j] = p_parent + R_parent * leg.origin[j];
    ws.z[j] = R0 * leg.axis[j];
    ws.R[j] = R0 * Eigen::AngleAxisd(q[j], leg.axis[j]).toRotationMatrix();
    R_parent = ws.R[j];
    p_parent = ws.p[j];
  }
  ws.foot = ws.p[2] + ws.R[2] * leg.foot;
}

void leg_jacobian(const LegModel& leg, const LegVector& q, LegWorkspace& ws) {
  leg_forward_kinematics(leg, q, ws);
  for (int j = 0; j < kJointsPerLeg; ++j) ws.J.col(j) = ws.z[j].cross(ws.foot - ws.p[j]);
}

namespace {

// Forward pass of the recursive Newton-Euler algorithm (all in the trunk frame, frames from the
// workspace): angular velocity/acceleration of each body and linear acceleration of each joint
// origin, starting from the trunk at rest with linear acceleration a0.
struct RneaForward {
  std::array<Vector3, kJointsPerLeg> w, dw, a;
};
void rnea_forward(const LegWorkspace& ws, const Vector3& a0, const LegVector& qd, const LegVector& qdd,
                  RneaForward& f) {
  Vector3 w_prev = Vector3::Zero(), dw_prev = Vector3::Zero(), a_prev = a0, p_prev = Vector3::Zero();
  for (int j = 0; j < kJointsPerLeg; ++j) {
    const Vector3 r = ws.p[j] - p_prev;
    f.a[j] = a_prev + dw_prev.cross(r) + w_prev.cross(w_prev.cross(r));
    f.w[j] = w_prev + ws.z[j] * qd[j];
    f.dw[j] = dw_prev + ws.z[j] * qdd[j] + w_prev.cross(ws.z[j] * qd[j]);
    w_prev = f.w[j];
    dw_prev = f.dw[j];
    a_prev = f.a[j];
    p_prev = ws.p[j];
  }
}

// Full RNEA with the frames already in ws; returns the joint torques (without armature).
LegVector rnea(const LegModel& leg, const LegWorkspace& ws, const Vector3& gravity, const LegVector& qd,
               const LegVector& qdd) {
  RneaForward f;
  rnea_forward(ws, -gravity, qd, qdd, f);  // gravity as an upward acceleration of the trunk
  LegVector tau;
  Vector3 f_next = Vector3::Zero(), n_next = Vector3::Zero(), p_next = Vector3::Zero();
  for (int j = kJointsPerLeg - 1; j >= 0; --j) {
    const LinkInertia& b = leg.link[j];
    const Vector3 rc = ws.R[j] * b.com;  // COM relative to the joint origin
    const Matrix3 I = ws.R[j] * b.inertia * ws.R[j].transpose();
    const Vector3 a_c = f.a[j] + f.dw[j].cross(rc) + f.w[j].cross(f.w[j].cross(rc));
    const Vector3 F = b.mass * a_c;                            // Newton
    const Vector3 N = I * f.dw[j] + f.w[j].cross(I * f.w[j]);  // Euler
    Vector3 n = N + rc.cross(F);
    if (j < kJointsPerLeg - 1) n += n_next + (p_next - ws.p[j]).cross(f_next);
    f_next = F + (j < kJointsPerLeg - 1 ? f_next : Vector3::Zero());
    n_next = n;
    p_next = ws.p[j];
    tau[j] = ws.z[j].dot(n);
  }
  return tau;
}

}  // namespace

void leg_jdot_qdot(const LegModel& leg, const LegVector& q, const LegVector& qd, LegWorkspace& ws) {
  leg_forward_kinematics(leg, q, ws);
  RneaForward f;
  rnea_forward(ws, Vector3::Zero(), qd, LegVector::Zero(), f);
  const Vector3 r = ws.foot - ws.p[2];
  ws.Jdot_qdot = f.a[2] + f.dw[2].cross(r) + f.w[2].cross(f.w[2].cross(r));
}

void leg_mass_matrix(const LegModel& leg, const LegVector& q, LegWorkspace& ws) {
  leg_forward_kinematics(leg, q, ws);
  // M(q) of Eq. 1 by the Composite Rigid Body Algorithm. The spatial inertia of body b in the
  // trunk frame about the trunk origin is (m, h = m c, I_O = I_c + m [c]x [c]x^T); in one frame
  // spatial inertias add, so the composite of bodies i..2 is summed from the tip. Joint i's
  // motion subspace is S_i = (z_i, p_i x z_i) (angular; linear velocity of the origin), and the
  // spatial force the composite needs for a unit q''_i is f_i = I^c_i S_i; M_ji = S_j^T f_i, j <= i.
  double m = 0.0;
  Vector3 h = Vector3::Zero();
  Matrix3 I_O = Matrix3::Zero();
  for (int i = kJointsPerLeg - 1; i >= 0; --i) {
    const LinkInertia& body = leg.link[i];
    const Vector3 c = ws.p[i] + ws.R[i] * body.com;
    m += body.mass;
    h += body.mass * c;
    I_O += ws.R[i] * body.inertia * ws.R[i].transpose() +
           body.mass * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
    const Vector3 v = ws.p[i].cross(ws.z[i]);
    const Vector3 n = I_O * ws.z[i] + h.cross(v);  // moment about the trunk origin
    const Vector3 f = m * v - h.cross(ws.z[i]);    // force
    for (int j = 0; j <= i; ++j) ws.M(j, i) = ws.M(i, j) = ws.z[j].dot(n) + ws.p[j].cross(ws.z[j]).dot(f);
  }
  for (int j = 0; j < kJointsPerLeg; ++j) ws.M(j, j) += leg.armature[j];
}

void leg_nonlinear_effects(const LegModel& leg, const Vector3& gravity, const LegVector& q,
                           const LegVector& qd, LegWorkspace& ws) {
  leg_forward_kinematics(leg, q, ws);
  ws.nonlinear = rnea(leg, ws, gravity, qd, LegVector::Zero());  // C(q,q')q' + g(q)
}

void leg_gravity(const LegModel& leg, const Vector3& gravity, const LegVector& q, LegWorkspace& ws) {
  leg_forward_kinematics(leg, q, ws);
  ws.gravity = rnea(leg, ws, gravity, LegVector::Zero(), LegVector::Zero());  // g(q)
}

LegVector leg_inverse_dynamics(const LegModel& leg, const Vector3& gravity, const LegVector& q,
                               const LegVector& qd, const LegVector& qdd) {
  LegWorkspace ws;
  leg_forward_kinematics(leg, q, ws);
  LegVector tau = rnea(leg, ws, gravity, qd, qdd);
  for (int j = 0; j < kJointsPerLeg; ++j) tau[j] += leg.armature[j] * qdd[j];
  return tau;
}

void leg_compute_all(const LegModel& leg, const Vector3& gravity, const LegVector& q, const LegVector& qd,
                     LegWorkspace& ws) {
  leg_mass_matrix(leg, q, ws);  // includes FK
  for (int j = 0; j < kJointsPerLeg; ++j) ws.J.col(j) = ws.z[j].cross(ws.foot - ws.p[j]);
  RneaForward f;
  rnea_forward(ws, Vector3::Zero(), qd, LegVector::Zero(), f);
  const Vector3 r = ws.foot - ws.p[2];
  ws.Jdot_qdot = f.a[2] + f.dw[2].cross(r) + f.w[2].cross(f.w[2].cross(r));
  ws.nonlinear = rnea(leg, ws, gravity, qd, LegVector::Zero());
}

// ---------------------------------------------------------------------------------------------
// Inverse kinematics, damped inverse, nominal stance

IkResult leg_inverse_kinematics(const LegModel& leg, const Vector3& foot) {
  IkResult r;
  if (!foot.allFinite()) {
    r.status = IkStatus::NotFinite;
    return r;
  }
  const Vector3 p = foot - leg.origin[0];  // relative to the hip joint
  const double w = leg.hip_offset, l1 = leg.thigh_length, l2 = leg.calf_length;
  // Hip: in the hip's y-z plane the foot is at (w, z_leg) rotated by q_hip about x.
  const double yz2 = p.y() * p.y() + p.z() * p.z();
  const double z2 = yz2 - w * w;
  if (z2 < 0.0) {
    r.status = IkStatus::Unreachable;
    return r;
  }
  const double z_leg = -std::sqrt(z2);  // foot below the thigh joint
  r.q[0] = std::atan2(p.z(), p.y()) - std::atan2(z_leg, w);
  r.q[0] = std::remainder(r.q[0], 2.0 * M_PI);
  // Thigh and knee: planar two-link in the leg plane, x = -l1 s1 - l2 s12, z = -l1 c1 - l2 c12.
  const double x = p.x();
  const double rr = x * x + z_leg * z_leg;
  const double c2 = (rr - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (c2 > 1.0 + 1e-12 || c2 < -1.0 - 1e-12) {
    r.status = IkStatus::Unreachable;
    return r;
  }
  r.q[2] = -std::acos(std::min(1.0, std::max(-1.0, c2)));  // knee backward: calf angle < 0
  r.q[1] = std::atan2(-x, -z_leg) - std::atan2(l2 * std::sin(r.q[2]), l1 + l2 * std::cos(r.q[2]));
  for (int j = 0; j < kJointsPerLeg; ++j) {
    if (r.q[j] < leg.limits[j].lower - 1e-9 || r.q[j] > leg.limits[j].upper + 1e-9) {
      r.status = IkStatus::OutsideJointLimits;
      r.limit_joint = j;
      return r;
    }
  }
  return r;
}

void validate(const DampedInverseSettings& s) {
  if (!(s.epsilon > 0.0) || !(s.lambda_max > 0.0) || !std::isfinite(s.epsilon) ||
      !std::isfinite(s.lambda_max))
    throw std::invalid_argument("damped inverse: epsilon and lambda_max must be finite and > 0");
}

double damped_inverse(const Eigen::Matrix3d& J, const DampedInverseSettings& s, Eigen::Matrix3d& Jinv) {
  if (!J.allFinite()) throw std::invalid_argument("damped inverse: J must be finite");
  // sigma_min^2 is the smallest eigenvalue of J^T J (closed-form 3x3 solver: cheap); the SVD is
  // only needed near the singularity.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(J.transpose() * J, Eigen::EigenvaluesOnly);
  const double sigma_min_fast = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  if (sigma_min_fast >= 2.0 * s.epsilon) {  // margin for the rounding of the direct solver
    Jinv = J.inverse();
    return sigma_min_fast;
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector3 sigma = svd.singularValues();
  const double sigma_min = sigma[2];
  if (sigma_min >= s.epsilon) {
    Jinv = J.inverse();
    return sigma_min;
  }
  const double ratio = sigma_min / s.epsilon;
  const double lambda2 = (1.0 - ratio * ratio) * s.lambda_max * s.lambda_max;
  Vector3 d;
  for (int i = 0; i < 3; ++i) d[i] = sigma[i] / (sigma[i] * sigma[i] + lambda2);
  Jinv.noalias() = svd.matrixV() * d.asDiagonal() * svd.matrixU().transpose();
  return sigma_min;
}

Vector3 nominal_foot_position(const LegModel& leg, double base_height) {
  return {leg.origin[0].x(), leg.origin[0].y() + leg.hip_offset, -base_height};
}

}  // namespace quadctl
