// Checks that models/go1/go1.urdf (controller) and models/go1/scene.xml -> go1.xml (MuJoCo 2.2.2
// simulation) describe the same robot: joints, frames, masses, COMs, inertia tensors, limits,
// actuators, collision primitives and forward kinematics of the feet.
//
// The URDF side is read with urdfdom only; its forward kinematics is computed here (chained joint
// origins and axis rotations with Eigen), independent of MuJoCo and of quadctl_core.
// A few figures are also checked against the documented values (docs/model-choices.md §3,
// docs/go1-protocol.md §11) written out below, so a
// consistent-but-wrong edit of both files is caught too.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "app/source_dir.hpp"

namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using ::testing::AssertionFailure;
using ::testing::AssertionResult;
using ::testing::AssertionSuccess;

const std::string kModelDir = std::string(quadctl::source_dir()) + "/models/go1/";

// ---- tolerances --------------------------------------------------------------------------------
constexpr double kTolExact = 1e-12;    // figures parsed from identical decimal text
constexpr double kTolInertia = 1e-12;  // kg m^2, tensor rebuilt from MuJoCo's principal axes
constexpr double kTolFk = 1e-9;        // m, foot / body positions after FK (brief: 1e-9 m)
constexpr double kTolRot = 1e-9;       // rotation-matrix entries after FK

// ---- expected figures (docs/model-choices.md §3, limits docs/go1-protocol.md §11) ------------
const std::array<std::string, 4> kLegs = {"FR", "FL", "RR", "RL"};
const std::array<std::string, 3> kParts = {"hip", "thigh", "calf"};
constexpr double kLower[3] = {-0.863, -0.663, -2.721};
constexpr double kUpper[3] = {0.863, 2.966, -0.888};
constexpr double kEffort[3] = {23.7, 23.7, 35.55};
constexpr double kVelocity[3] = {30.1, 30.1, 20.06};
constexpr double kGearRatio[3] = {6.0, 6.0, 9.0};
constexpr double kRotorInertia = 0.000111842;  // kg m^2 about the spin axis
constexpr double kMassTrunk = 5.561, kMassHip = 0.680, kMassThigh = 1.009, kMassCalf = 0.195862;
constexpr double kTotalMass = kMassTrunk + 4 * (kMassHip + kMassThigh + kMassCalf);  // 13.100448
// Lumped FR leg bodies (docs/model-choices.md §3.2): COM [m] and inertia about the COM [kg m^2]
// as {Ixx, Iyy, Izz, Ixy, Ixz, Iyz}, hip / thigh / calf. The doc gives them to 5-7 digits (COMs to
// 1e-7..1e-8 m, inertias to 1e-9..1e-11 kg m^2), hence the tolerances.
constexpr double kTolFactsCom = 1e-6;      // m
constexpr double kTolFactsInertia = 1e-9;  // kg m^2
const std::array<Vector3d, 3> kFactsComFR = {Vector3d(-0.0049166, 0.00762615, -8.865e-05),
                                             Vector3d(-0.00304722, 0.019315, -0.0305004),
                                             Vector3d(0.00429862, 0.00097668, -0.146197)};
constexpr double kFactsInertiaFR[3][6] = {
    {3.99380e-4, 7.33419e-4, 4.68422e-4, 1.45901e-5, 1.2461e-6, -1.5753e-6},
    {4.598796e-3, 4.689224e-3, 8.17448e-4, -6.1374e-5, -2.27529e-4, -6.10808e-4},
    {1.484484e-3, 1.497635e-3, 3.60683e-5, -6.19e-7, -1.77209e-5, -3.5663e-6}};

std::vector<std::string> JointNamesSdkOrder() {
  std::vector<std::string> names;
  for (const auto& leg : kLegs)
    for (const auto& part : kParts) names.push_back(leg + "_" + part + "_joint");
  return names;
}

// ---- comparison helpers (each call is one counted check) ---------------------------------------
int g_checks = 0;

AssertionResult Near(const std::string& what, double a, double b, double tol) {
  ++g_checks;
  const double diff = std::abs(a - b);
  if (std::isfinite(a) && std::isfinite(b) && diff <= tol) return AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << what << ": " << a << " vs " << b << ", |diff| = " << diff << " > tol " << tol;
  return AssertionFailure() << os.str();
}

AssertionResult NearMat(const std::string& what, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                        double tol) {
  ++g_checks;
  if (a.rows() != b.rows() || a.cols() != b.cols()) return AssertionFailure() << what << ": size mismatch";
  const double diff = (a - b).cwiseAbs().maxCoeff();
  if (a.allFinite() && b.allFinite() && diff <= tol) return AssertionSuccess();
  std::ostringstream os;
  os.precision(17);
  os << what << ": max |diff| = " << diff << " > tol " << tol << "\n A =\n" << a << "\n B =\n" << b;
  return AssertionFailure() << os.str();
}

AssertionResult Same(const std::string& what, bool ok) {
  ++g_checks;
  return ok ? AssertionSuccess() : AssertionFailure() << what;
}

// Collects several results into one (fails with all messages if any failed).
struct Collector {
  bool ok = true;
  std::ostringstream msg;
  void Add(const AssertionResult& r) {
    if (!r) {
      ok = false;
      msg << r.message() << "\n";
    }
  }
  AssertionResult Result() const { return ok ? AssertionSuccess() : AssertionFailure() << msg.str(); }
};

// ---- urdfdom helpers ---------------------------------------------------------------------------
Vector3d V(const urdf::Vector3& v) { return Vector3d(v.x, v.y, v.z); }

Isometry3d PoseToIso(const urdf::Pose& p) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  T.translation() = V(p.position);
  return T;
}

Matrix3d UrdfInertia(const urdf::Inertial& in) {
  Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  return I;
}

bool IsMovingJoint(const urdf::JointConstSharedPtr& j) { return j && j->type != urdf::Joint::FIXED; }

// The moving body a URDF link belongs to (itself, or the first ancestor reached through
// non-fixed joints), and the link's pose in that body's frame.
std::pair<std::string, Isometry3d> MovingBodyOf(const urdf::ModelInterface& model,
                                                const std::string& link_name) {
  Isometry3d T = Isometry3d::Identity();
  urdf::LinkConstSharedPtr link = model.getLink(link_name);
  while (link->parent_joint && link->parent_joint->type == urdf::Joint::FIXED) {
    T = PoseToIso(link->parent_joint->parent_to_joint_origin_transform) * T;
    link = model.getLink(link->parent_joint->parent_link_name);
  }
  return {link->name, T};
}

std::vector<std::string> MovingBodies(const urdf::ModelInterface& model) {
  std::vector<std::string> bodies;
  for (const auto& kv : model.links_)
    if (!kv.second->parent_joint || IsMovingJoint(kv.second->parent_joint)) bodies.push_back(kv.first);
  return bodies;
}

struct Lump {
  double mass = 0;
  Vector3d com = Vector3d::Zero();
  Matrix3d inertia = Matrix3d::Zero();  // about the COM, in the body frame
};

// Lumps every URDF link of a moving body (the body itself + fixed children) by the
// parallel-axis theorem, in the moving body's frame.
Lump UrdfLump(const urdf::ModelInterface& model, const std::string& body) {
  struct Part {
    double m;
    Vector3d c;
    Matrix3d I;
  };
  std::vector<Part> parts;
  for (const auto& kv : model.links_) {
    const auto mb = MovingBodyOf(model, kv.first);
    if (mb.first != body || !kv.second->inertial) continue;
    const urdf::Inertial& in = *kv.second->inertial;
    const Isometry3d T = mb.second * PoseToIso(in.origin);
    parts.push_back({in.mass, T.translation(), T.linear() * UrdfInertia(in) * T.linear().transpose()});
  }
  Lump out;
  for (const auto& p : parts) {
    out.mass += p.m;
    out.com += p.m * p.c;
  }
  if (out.mass > 0) out.com /= out.mass;
  for (const auto& p : parts) {
    const Vector3d d = p.c - out.com;
    out.inertia += p.I + p.m * (d.squaredNorm() * Matrix3d::Identity() - d * d.transpose());
  }
  return out;
}

// Independent URDF forward kinematics: pose of `link_name` in the root-link (trunk) frame.
Isometry3d UrdfFk(const urdf::ModelInterface& model, const std::string& link_name,
                  const std::map<std::string, double>& q) {
  Isometry3d T = Isometry3d::Identity();
  urdf::LinkConstSharedPtr link = model.getLink(link_name);
  while (link->parent_joint) {
    const urdf::JointConstSharedPtr& j = link->parent_joint;
    Isometry3d Tj = PoseToIso(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      Tj.rotate(Eigen::AngleAxisd(q.at(j->name), V(j->axis).normalized()));
    } else if (j->type == urdf::Joint::PRISMATIC) {
      Tj.translate(q.at(j->name) * V(j->axis).normalized());
    }
    T = Tj * T;
    link = model.getLink(j->parent_link_name);
  }
  return T;
}

// ---- MuJoCo helpers ----------------------------------------------------------------------------
Vector3d MjVec(const mjtNum* p) { return Vector3d(p[0], p[1], p[2]); }

Matrix3d MjQuatToMat(const mjtNum* quat) {
  mjtNum mat[9];
  mju_quat2Mat(mat, quat);
  Matrix3d R;
  R << mat[0], mat[1], mat[2], mat[3], mat[4], mat[5], mat[6], mat[7], mat[8];
  return R;
}

Matrix3d MjMat(const mjtNum* mat) {
  Matrix3d R;
  R << mat[0], mat[1], mat[2], mat[3], mat[4], mat[5], mat[6], mat[7], mat[8];
  return R;
}

int MjId(const mjModel* m, mjtObj type, const std::string& name) { return mj_name2id(m, type, name.c_str()); }

std::string MjName(const mjModel* m, mjtObj type, int id) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : "";
}

// Full inertia tensor of a MuJoCo body about its COM, in the body frame: R diag(I) R^T.
Matrix3d MjInertia(const mjModel* m, int body) {
  const Matrix3d R = MjQuatToMat(m->body_iquat + 4 * body);
  const Vector3d d = MjVec(m->body_inertia + 3 * body);
  return R * d.asDiagonal() * R.transpose();
}

// ---- comparisons used by the tests and by the negative checks ----------------------------------
AssertionResult CompareInertials(const urdf::ModelInterface& urdf, const mjModel* m) {
  Collector c;
  for (const std::string& body : MovingBodies(urdf)) {
    const int b = MjId(m, mjOBJ_BODY, body);
    c.Add(Same("MJCF has body " + body, b > 0));
    if (b <= 0) continue;
    const Lump u = UrdfLump(urdf, body);
    c.Add(Near(body + " mass", m->body_mass[b], u.mass, kTolExact * std::max(1.0, u.mass)));
    c.Add(NearMat(body + " COM", MjVec(m->body_ipos + 3 * b), u.com, kTolExact));
    c.Add(NearMat(body + " inertia tensor", MjInertia(m, b), u.inertia, kTolInertia));
  }
  return c.Result();
}

// Feet (site + geom), IMU site and every moving body frame, MuJoCo vs URDF FK, at angles q.
AssertionResult CompareFk(const urdf::ModelInterface& urdf, const mjModel* m, mjData* d,
                          const std::map<std::string, double>& q) {
  mj_resetData(m, d);
  for (int i = 0; i < 3; ++i) d->qpos[i] = 0;
  d->qpos[3] = 1;
  d->qpos[4] = d->qpos[5] = d->qpos[6] = 0;
  for (const auto& kv : q) d->qpos[m->jnt_qposadr[MjId(m, mjOBJ_JOINT, kv.first)]] = kv.second;
  mj_kinematics(m, d);

  Collector c;
  for (const auto& leg : kLegs) {
    const std::string foot = leg + "_foot";
    const Vector3d p = UrdfFk(urdf, foot, q).translation();
    const int s = MjId(m, mjOBJ_SITE, foot), g = MjId(m, mjOBJ_GEOM, foot);
    c.Add(NearMat(foot + " site_xpos", MjVec(d->site_xpos + 3 * s), p, kTolFk));
    c.Add(NearMat(foot + " geom_xpos", MjVec(d->geom_xpos + 3 * g), p, kTolFk));
  }
  const Isometry3d imu = UrdfFk(urdf, "imu_link", q);
  const int s_imu = MjId(m, mjOBJ_SITE, "imu");
  c.Add(NearMat("imu site_xpos", MjVec(d->site_xpos + 3 * s_imu), imu.translation(), kTolFk));
  c.Add(NearMat("imu site_xmat", MjMat(d->site_xmat + 9 * s_imu), imu.linear(), kTolRot));
  for (const std::string& body : MovingBodies(urdf)) {
    const Isometry3d T = UrdfFk(urdf, body, q);
    const int b = MjId(m, mjOBJ_BODY, body);
    c.Add(NearMat(body + " xpos", MjVec(d->xpos + 3 * b), T.translation(), kTolFk));
    c.Add(NearMat(body + " xmat", MjMat(d->xmat + 9 * b), T.linear(), kTolRot));
  }
  return c.Result();
}

// ---- collision shapes --------------------------------------------------------------------------
struct Shape {
  int type;  // mjGEOM_SPHERE / mjGEOM_BOX / mjGEOM_CYLINDER
  Isometry3d pose;
  Vector3d size;  // sphere: r; box: half sizes; cylinder: r, half length
};

std::string ShapeStr(const Shape& s) {
  std::ostringstream os;
  os << "type " << s.type << " at (" << s.pose.translation().transpose() << ") size (" << s.size.transpose()
     << ")";
  return os.str();
}

// Same solid: compares the centre and the shape, not the (non-unique) frame.
bool SameShape(const Shape& a, const Shape& b, double tol) {
  if (a.type != b.type) return false;
  if ((a.pose.translation() - b.pose.translation()).cwiseAbs().maxCoeff() > tol) return false;
  if (a.type == mjGEOM_SPHERE) return std::abs(a.size[0] - b.size[0]) <= tol;
  if (a.type == mjGEOM_CYLINDER) {
    const Vector3d za = a.pose.linear().col(2), zb = b.pose.linear().col(2);
    return std::abs(a.size[0] - b.size[0]) <= tol && std::abs(a.size[1] - b.size[1]) <= tol &&
           std::abs(std::abs(za.dot(zb)) - 1.0) <= tol;
  }
  // box: the 8 corners must coincide as sets
  auto corners = [](const Shape& s) {
    std::vector<Vector3d> v;
    for (int i = 0; i < 8; ++i) {
      const Vector3d sg((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
      v.push_back(s.pose * Vector3d(sg.cwiseProduct(s.size)));
    }
    return v;
  };
  const auto ca = corners(a), cb = corners(b);
  for (const auto& p : ca) {
    bool found = false;
    for (const auto& q : cb) found = found || (p - q).cwiseAbs().maxCoeff() <= tol;
    if (!found) return false;
  }
  return true;
}

std::vector<Shape> UrdfShapes(const urdf::ModelInterface& urdf, const std::string& body) {
  std::vector<Shape> out;
  for (const auto& kv : urdf.links_) {
    const auto mb = MovingBodyOf(urdf, kv.first);
    if (mb.first != body) continue;
    for (const auto& col : kv.second->collision_array) {
      Shape s;
      s.pose = mb.second * PoseToIso(col->origin);
      const urdf::Geometry& g = *col->geometry;
      if (g.type == urdf::Geometry::SPHERE) {
        s.type = mjGEOM_SPHERE;
        s.size = Vector3d(static_cast<const urdf::Sphere&>(g).radius, 0, 0);
      } else if (g.type == urdf::Geometry::BOX) {
        s.type = mjGEOM_BOX;
        s.size = 0.5 * V(static_cast<const urdf::Box&>(g).dim);
      } else if (g.type == urdf::Geometry::CYLINDER) {
        const auto& cy = static_cast<const urdf::Cylinder&>(g);
        s.type = mjGEOM_CYLINDER;
        s.size = Vector3d(cy.radius, 0.5 * cy.length, 0);
      } else {
        s.type = -1;  // meshes are not expected in this model
      }
      out.push_back(s);
    }
  }
  return out;
}

std::vector<Shape> MjShapes(const mjModel* m, int body) {
  std::vector<Shape> out;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body) continue;
    if (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0) continue;  // visual only
    Shape s;
    s.type = m->geom_type[g];
    s.pose = Isometry3d::Identity();
    s.pose.linear() = MjQuatToMat(m->geom_quat + 4 * g);
    s.pose.translation() = MjVec(m->geom_pos + 3 * g);
    s.size = MjVec(m->geom_size + 3 * g);
    if (s.type == mjGEOM_SPHERE) s.size[1] = s.size[2] = 0;
    if (s.type == mjGEOM_CYLINDER) s.size[2] = 0;
    out.push_back(s);
  }
  return out;
}

// ---- loaded models (once per process) ----------------------------------------------------------
struct Models {
  urdf::ModelInterfaceSharedPtr urdf;
  mjModel* m = nullptr;
  std::string mj_error;
};

const Models& Get() {
  static const Models models = [] {
    Models ms;
    ms.urdf = urdf::parseURDFFile(kModelDir + "go1.urdf");
    char err[1024] = "";
    ms.m = mj_loadXML((kModelDir + "scene.xml").c_str(), nullptr, err, sizeof(err));
    ms.mj_error = err;
    return ms;
  }();
  return models;
}

class ModelConsistency : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(Get().urdf) << "urdfdom failed to parse go1.urdf";
    ASSERT_NE(Get().m, nullptr) << "mj_loadXML(scene.xml): " << Get().mj_error;
    urdf_ = Get().urdf.get();
    m_ = Get().m;
  }
  const urdf::ModelInterface* urdf_ = nullptr;
  const mjModel* m_ = nullptr;
};

// ================================================================================================

TEST_F(ModelConsistency, LoadsCleanly) {
  EXPECT_TRUE(
      Same("mj_loadXML(scene.xml) message is empty: '" + Get().mj_error + "'", Get().mj_error.empty()));
  EXPECT_TRUE(Near("mj_version", mj_version(), 222, 0));
  char err[1024] = "";
  mjModel* robot = mj_loadXML((kModelDir + "go1.xml").c_str(), nullptr, err, sizeof(err));
  EXPECT_TRUE(Same(std::string("go1.xml loads on its own: ") + err, robot && err[0] == '\0'));
  if (robot) mj_deleteModel(robot);
  EXPECT_TRUE(Same("URDF root link is trunk", urdf_->getRoot()->name == "trunk"));
  EXPECT_TRUE(Same("URDF robot name go1", urdf_->getName() == "go1"));
}

TEST_F(ModelConsistency, Dimensions) {
  EXPECT_TRUE(Near("nq", m_->nq, 19, 0));
  EXPECT_TRUE(Near("nv", m_->nv, 18, 0));
  EXPECT_TRUE(Near("nu", m_->nu, 12, 0));
  EXPECT_TRUE(Near("njnt", m_->njnt, 13, 0));
  EXPECT_TRUE(Near("nbody (world + 13)", m_->nbody, 14, 0));
  EXPECT_TRUE(Same("joint 0 is the free joint on trunk",
                   m_->jnt_type[0] == mjJNT_FREE && MjName(m_, mjOBJ_BODY, m_->jnt_bodyid[0]) == "trunk"));
  EXPECT_TRUE(Near("URDF moving bodies", MovingBodies(*urdf_).size(), 13, 0));
  int urdf_moving_joints = 0;
  for (const auto& kv : urdf_->joints_) urdf_moving_joints += IsMovingJoint(kv.second) ? 1 : 0;
  EXPECT_TRUE(Near("URDF non-fixed joints", urdf_moving_joints, 12, 0));
}

TEST_F(ModelConsistency, JointsNamesAxesOrderFrames) {
  const auto names = JointNamesSdkOrder();
  for (int i = 0; i < 12; ++i) {
    const std::string& name = names[i];
    SCOPED_TRACE(name);
    const int j = i + 1;  // MuJoCo joint index (0 is the free joint)
    EXPECT_TRUE(Same(
        "MuJoCo joint " + std::to_string(j) + " is " + name + " (got " + MjName(m_, mjOBJ_JOINT, j) + ")",
        MjName(m_, mjOBJ_JOINT, j) == name));
    EXPECT_TRUE(Same("hinge", m_->jnt_type[j] == mjJNT_HINGE));
    EXPECT_TRUE(Near("qposadr", m_->jnt_qposadr[j], 7 + i, 0));
    EXPECT_TRUE(Near("dofadr", m_->jnt_dofadr[j], 6 + i, 0));
    const urdf::JointConstSharedPtr uj = urdf_->getJoint(name);  // by name: maps are alphabetical
    ASSERT_TRUE(uj) << "URDF has no joint " << name;
    EXPECT_TRUE(Same("URDF revolute", uj->type == urdf::Joint::REVOLUTE));
    const int b = m_->jnt_bodyid[j];
    EXPECT_TRUE(Same("child body", MjName(m_, mjOBJ_BODY, b) == uj->child_link_name));
    EXPECT_TRUE(Same("parent body", MjName(m_, mjOBJ_BODY, m_->body_parentid[b]) == uj->parent_link_name));
    // axis (MuJoCo: in the body frame, joint at the body origin; URDF: in the joint = link frame)
    EXPECT_TRUE(NearMat("axis", MjVec(m_->jnt_axis + 3 * j), V(uj->axis).normalized(), kTolExact));
    EXPECT_TRUE(NearMat("jnt_pos", MjVec(m_->jnt_pos + 3 * j), Vector3d::Zero(), kTolExact));
    const Vector3d expected_axis = (i % 3 == 0) ? Vector3d::UnitX() : Vector3d::UnitY();
    EXPECT_TRUE(NearMat("axis (docs)", V(uj->axis), expected_axis, kTolExact));
    // body frame = joint origin
    const Isometry3d T = PoseToIso(uj->parent_to_joint_origin_transform);
    EXPECT_TRUE(NearMat("body_pos", MjVec(m_->body_pos + 3 * b), T.translation(), kTolExact));
    EXPECT_TRUE(NearMat("body_quat", MjQuatToMat(m_->body_quat + 4 * b), T.linear(), kTolExact));
  }
  // Joint origins against docs/model-choices.md §3.1
  for (int l = 0; l < 4; ++l) {
    const double sx = (l < 2) ? 1 : -1, sy = (l % 2 == 1) ? 1 : -1;
    const auto o = [&](const std::string& part) {
      return V(urdf_->getJoint(kLegs[l] + "_" + part)->parent_to_joint_origin_transform.position);
    };
    EXPECT_TRUE(
        NearMat(kLegs[l] + " hip origin", o("hip_joint"), Vector3d(sx * 0.1881, sy * 0.04675, 0), kTolExact));
    EXPECT_TRUE(NearMat(kLegs[l] + " thigh origin", o("thigh_joint"), Vector3d(0, sy * 0.08, 0), kTolExact));
    EXPECT_TRUE(NearMat(kLegs[l] + " calf origin", o("calf_joint"), Vector3d(0, 0, -0.213), kTolExact));
    EXPECT_TRUE(NearMat(kLegs[l] + " foot origin", o("foot_fixed"), Vector3d(0, 0, -0.213), kTolExact));
  }
}

TEST_F(ModelConsistency, LimitsDynamicsArmature) {
  const auto names = JointNamesSdkOrder();
  for (int i = 0; i < 12; ++i) {
    SCOPED_TRACE(names[i]);
    const int k = i % 3, j = i + 1, dof = m_->jnt_dofadr[j];
    const urdf::JointConstSharedPtr uj = urdf_->getJoint(names[i]);
    ASSERT_TRUE(uj && uj->limits && uj->dynamics);
    EXPECT_TRUE(Same("MJCF joint limited", m_->jnt_limited[j] == 1));
    EXPECT_TRUE(Near("lower MJCF vs URDF", m_->jnt_range[2 * j], uj->limits->lower, kTolExact));
    EXPECT_TRUE(Near("upper MJCF vs URDF", m_->jnt_range[2 * j + 1], uj->limits->upper, kTolExact));
    EXPECT_TRUE(Near("lower (docs)", uj->limits->lower, kLower[k], kTolExact));
    EXPECT_TRUE(Near("upper (docs)", uj->limits->upper, kUpper[k], kTolExact));
    EXPECT_TRUE(Near("effort (docs)", uj->limits->effort, kEffort[k], kTolExact));
    EXPECT_TRUE(Near("velocity (docs)", uj->limits->velocity, kVelocity[k], kTolExact));
    EXPECT_TRUE(Near("damping MJCF vs URDF", m_->dof_damping[dof], uj->dynamics->damping, kTolExact));
    EXPECT_TRUE(Near("friction MJCF vs URDF", m_->dof_frictionloss[dof], uj->dynamics->friction, kTolExact));
    // armature = N^2 I_rotor, rounded to 3 significant figures in the MJCF
    EXPECT_TRUE(Near("armature", m_->dof_armature[dof], kGearRatio[k] * kGearRatio[k] * kRotorInertia, 5e-6));
  }
}

TEST_F(ModelConsistency, ActuatorsInJointOrder) {
  const auto names = JointNamesSdkOrder();
  ASSERT_EQ(m_->nu, 12);
  for (int i = 0; i < 12; ++i) {
    SCOPED_TRACE(names[i]);
    const int k = i % 3;
    const std::string act = kLegs[i / 3] + "_" + kParts[k];
    const double effort = urdf_->getJoint(names[i])->limits->effort;
    EXPECT_TRUE(Same("actuator name " + act, MjName(m_, mjOBJ_ACTUATOR, i) == act));
    EXPECT_TRUE(Same("transmission = joint", m_->actuator_trntype[i] == mjTRN_JOINT));
    EXPECT_TRUE(Same("actuator drives joint i+1", m_->actuator_trnid[2 * i] == i + 1));
    EXPECT_TRUE(Same("motor: no dynamics, gain 1, no bias",
                     m_->actuator_dyntype[i] == mjDYN_NONE && m_->actuator_gaintype[i] == mjGAIN_FIXED &&
                         m_->actuator_gainprm[i * mjNGAIN] == 1 && m_->actuator_biastype[i] == mjBIAS_NONE));
    EXPECT_TRUE(NearMat("gear", Eigen::Map<const Eigen::Matrix<mjtNum, 6, 1>>(m_->actuator_gear + 6 * i),
                        (Eigen::Matrix<double, 6, 1>() << 1, 0, 0, 0, 0, 0).finished(), 0));
    EXPECT_TRUE(Same("forcelimited", m_->actuator_forcelimited[i] == 1));
    EXPECT_TRUE(Near("forcerange lo vs -effort", m_->actuator_forcerange[2 * i], -effort, kTolExact));
    EXPECT_TRUE(Near("forcerange hi vs effort", m_->actuator_forcerange[2 * i + 1], effort, kTolExact));
    EXPECT_TRUE(Same("ctrllimited", m_->actuator_ctrllimited[i] == 1));
    EXPECT_TRUE(Near("ctrlrange lo", m_->actuator_ctrlrange[2 * i], -effort, kTolExact));
    EXPECT_TRUE(Near("ctrlrange hi", m_->actuator_ctrlrange[2 * i + 1], effort, kTolExact));
  }
}

TEST_F(ModelConsistency, MassesComsInertiaTensors) {
  EXPECT_TRUE(CompareInertials(*urdf_, m_));
  // every MuJoCo body (except world) is a URDF moving body
  for (int b = 1; b < m_->nbody; ++b) {
    const std::string name = MjName(m_, mjOBJ_BODY, b);
    const auto bodies = MovingBodies(*urdf_);
    EXPECT_TRUE(
        Same("URDF has moving body " + name, std::find(bodies.begin(), bodies.end(), name) != bodies.end()));
  }
  // lumped masses against docs/model-choices.md §3.2; feet and IMU carry no inertial of their own
  EXPECT_TRUE(Near("trunk mass", UrdfLump(*urdf_, "trunk").mass, kMassTrunk, kTolExact));
  for (const auto& leg : kLegs) {
    EXPECT_TRUE(Near(leg + " hip mass", UrdfLump(*urdf_, leg + "_hip").mass, kMassHip, kTolExact));
    EXPECT_TRUE(Near(leg + " thigh mass", UrdfLump(*urdf_, leg + "_thigh").mass, kMassThigh, kTolExact));
    EXPECT_TRUE(Near(leg + " calf mass", UrdfLump(*urdf_, leg + "_calf").mass, kMassCalf, kTolExact));
    EXPECT_TRUE(Same(leg + "_foot has no inertial", !urdf_->getLink(leg + "_foot")->inertial));
  }
  EXPECT_TRUE(Same("imu_link has no inertial", !urdf_->getLink("imu_link")->inertial));
  // total mass
  double urdf_total = 0;
  for (const auto& kv : urdf_->links_)
    if (kv.second->inertial) urdf_total += kv.second->inertial->mass;
  EXPECT_TRUE(Near("total mass URDF vs mj_getTotalmass", mj_getTotalmass(m_), urdf_total, 1e-12));
  EXPECT_TRUE(Near("total mass (documented lumps)", urdf_total, kTotalMass, 1e-12));
  // lumped COMs and inertias of the FR leg against docs/model-choices.md §3.2
  for (int k = 0; k < 3; ++k) {
    const Lump fr = UrdfLump(*urdf_, "FR_" + kParts[k]);
    const double* f = kFactsInertiaFR[k];
    Matrix3d I;
    I << f[0], f[3], f[4], f[3], f[1], f[5], f[4], f[5], f[2];
    EXPECT_TRUE(NearMat("FR " + kParts[k] + " COM (docs)", fr.com, kFactsComFR[k], kTolFactsCom));
    EXPECT_TRUE(NearMat("FR " + kParts[k] + " inertia (docs)", fr.inertia, I, kTolFactsInertia));
  }
  // mirror symmetry of the legs (docs/model-choices.md §3.2, applied to the lumps): leg = S FR with the
  // reflection S = diag(sx, sy, 1), COM -> S c, inertia -> S I S. Hip: mirrored left/right and
  // front/rear; thigh: left/right only; calf: identical on all four legs.
  for (int l = 0; l < 4; ++l) {
    const double sx = (l < 2) ? 1 : -1, sy = (l % 2 == 1) ? -1 : 1;  // relative to FR
    const std::array<Vector3d, 3> S = {Vector3d(sx, sy, 1), Vector3d(1, sy, 1), Vector3d(1, 1, 1)};
    for (int k = 0; k < 3; ++k) {
      const Lump fr = UrdfLump(*urdf_, "FR_" + kParts[k]), leg = UrdfLump(*urdf_, kLegs[l] + "_" + kParts[k]);
      const Matrix3d R = S[k].asDiagonal();
      const std::string what = kLegs[l] + " " + kParts[k] + " = FR mirrored";
      EXPECT_TRUE(Near(what + " (mass)", leg.mass, fr.mass, kTolExact));
      EXPECT_TRUE(NearMat(what + " (COM)", leg.com, R * fr.com, kTolExact));
      EXPECT_TRUE(NearMat(what + " (inertia)", leg.inertia, R * fr.inertia * R, kTolExact));
    }
  }
}

TEST_F(ModelConsistency, CollisionPrimitivesAndSites) {
  for (const std::string& body : MovingBodies(*urdf_)) {
    SCOPED_TRACE(body);
    const int b = MjId(m_, mjOBJ_BODY, body);
    const auto us = UrdfShapes(*urdf_, body);
    const auto ms = MjShapes(m_, b);
    EXPECT_TRUE(Near("number of collision shapes", ms.size(), us.size(), 0));
    std::vector<bool> used(ms.size(), false);
    for (const auto& u : us) {
      bool found = false;
      for (size_t i = 0; i < ms.size() && !found; ++i)
        if (!used[i] && SameShape(u, ms[i], kTolExact)) used[i] = found = true;
      EXPECT_TRUE(Same("MJCF has the URDF shape " + ShapeStr(u), found));
    }
  }
  // feet: radius 0.02, friction and the touch sites
  for (const auto& leg : kLegs) {
    const int g = MjId(m_, mjOBJ_GEOM, leg + "_foot"), s = MjId(m_, mjOBJ_SITE, leg + "_foot");
    ASSERT_GE(g, 0);
    ASSERT_GE(s, 0);
    EXPECT_TRUE(
        Same(leg + " foot geom on calf", MjName(m_, mjOBJ_BODY, m_->geom_bodyid[g]) == leg + "_calf"));
    EXPECT_TRUE(Near(leg + " foot radius", m_->geom_size[3 * g], 0.02, kTolExact));
    EXPECT_TRUE(Near(leg + " foot priority", m_->geom_priority[g], 1, 0));
    EXPECT_TRUE(NearMat(leg + " foot friction", MjVec(m_->geom_friction + 3 * g), Vector3d(0.8, 0.02, 0.01),
                        kTolExact));
    EXPECT_TRUE(Same(leg + " site on calf", m_->site_bodyid[s] == m_->geom_bodyid[g]));
    EXPECT_TRUE(NearMat(leg + " site pos = foot centre", MjVec(m_->site_pos + 3 * s),
                        MjVec(m_->geom_pos + 3 * g), kTolExact));
    EXPECT_TRUE(Same(leg + " site encloses the foot", m_->site_size[3 * s] > m_->geom_size[3 * g]));
    const int t = MjId(m_, mjOBJ_SENSOR, leg + "_touch");
    EXPECT_TRUE(Same(leg + "_touch is a touch sensor on the foot site",
                     t >= 0 && m_->sensor_type[t] == mjSENS_TOUCH && m_->sensor_objid[t] == s));
    // the foot link of the URDF sits at the same place
    const auto mb = MovingBodyOf(*urdf_, leg + "_foot");
    EXPECT_TRUE(Same(leg + "_foot lumped to calf", mb.first == leg + "_calf"));
    EXPECT_TRUE(
        NearMat(leg + " URDF foot frame", mb.second.translation(), MjVec(m_->site_pos + 3 * s), kTolExact));
  }
  // IMU site = URDF imu_link
  const int s = MjId(m_, mjOBJ_SITE, "imu");
  ASSERT_GE(s, 0);
  const auto mb = MovingBodyOf(*urdf_, "imu_link");
  EXPECT_TRUE(
      Same("imu on trunk", mb.first == "trunk" && m_->site_bodyid[s] == MjId(m_, mjOBJ_BODY, "trunk")));
  EXPECT_TRUE(NearMat("imu pos", MjVec(m_->site_pos + 3 * s), mb.second.translation(), kTolExact));
  EXPECT_TRUE(
      NearMat("imu pos (docs)", mb.second.translation(), Vector3d(-0.01592, -0.06659, -0.00617), kTolExact));
  EXPECT_TRUE(NearMat("imu rot", MjQuatToMat(m_->site_quat + 4 * s), mb.second.linear(), kTolExact));
  for (const char* name : {"imu_quat", "imu_gyro", "imu_acc"}) {
    const int id = MjId(m_, mjOBJ_SENSOR, name);
    EXPECT_TRUE(Same(std::string(name) + " on the imu site", id >= 0 && m_->sensor_objid[id] == s));
  }
}

TEST_F(ModelConsistency, ForwardKinematicsRandomPoses) {
  mjData* d = mj_makeData(m_);
  ASSERT_NE(d, nullptr);
  const auto names = JointNamesSdkOrder();
  std::mt19937_64 rng(20240613);
  int failures = 0;
  for (int n = 0; n <= 200; ++n) {  // n = 0: all angles zero; then 200 random sets
    std::map<std::string, double> q;
    for (const auto& name : names) {
      const auto& lim = *urdf_->getJoint(name)->limits;
      q[name] = (n == 0) ? 0.0 : std::uniform_real_distribution<double>(lim.lower, lim.upper)(rng);
    }
    const AssertionResult r = CompareFk(*urdf_, m_, d, q);
    if (!r && ++failures <= 3) ADD_FAILURE() << "pose " << n << ":\n" << r.message();
  }
  EXPECT_EQ(failures, 0);
  // Known pose (docs/model-choices.md §3.4): (0, 0.9, -1.8) puts the foot 0.426 cos(0.9) below the hip, x
  // offset 0.
  std::map<std::string, double> home;
  for (int i = 0; i < 12; ++i) home[names[i]] = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? 0.9 : -1.8);
  EXPECT_TRUE(NearMat("FR foot at home", UrdfFk(*urdf_, "FR_foot", home).translation(),
                      Vector3d(0.1881, -0.12675, -0.426 * std::cos(0.9)), 1e-12));
  // no self-contacts at the home keyframe, feet just clear of the floor
  const int key = MjId(m_, mjOBJ_KEY, "home");
  ASSERT_GE(key, 0);
  mj_resetDataKeyframe(m_, d, key);
  mj_forward(m_, d);
  EXPECT_TRUE(Near("contacts at home keyframe", d->ncon, 0, 0));
  mj_deleteData(d);
}

// The helpers must be able to fail: perturbed values and perturbed models are rejected.
TEST_F(ModelConsistency, NegativeChecksCanFail) {
  const int saved = g_checks;
  EXPECT_FALSE(Near("perturbed scalar", 1.0, 1.0 + 2e-12, kTolExact));
  EXPECT_FALSE(Near("NaN", std::nan(""), std::nan(""), 1.0));
  EXPECT_FALSE(NearMat("perturbed vector", Vector3d(0.1, 0.2, 0.3), Vector3d(0.1, 0.2, 0.3 + 2e-9), kTolFk));
  EXPECT_TRUE(NearMat("unperturbed vector", Vector3d(0.1, 0.2, 0.3), Vector3d(0.1, 0.2, 0.3), kTolFk));

  // MuJoCo model copy with one mass / one inertia axis perturbed
  mjModel* m2 = mj_copyModel(nullptr, m_);
  ASSERT_TRUE(CompareInertials(*urdf_, m2));
  const int calf = MjId(m2, mjOBJ_BODY, "RL_calf");
  m2->body_mass[calf] += 1e-9;
  EXPECT_FALSE(CompareInertials(*urdf_, m2));
  m2->body_mass[calf] = m_->body_mass[calf];
  m2->body_inertia[3 * calf + 1] += 1e-10;
  EXPECT_FALSE(CompareInertials(*urdf_, m2));
  m2->body_inertia[3 * calf + 1] = m_->body_inertia[3 * calf + 1];
  ASSERT_TRUE(CompareInertials(*urdf_, m2));

  // FK: a 1e-8 m shift of one joint origin in a second URDF copy is caught
  mjData* d = mj_makeData(m2);
  urdf::ModelInterfaceSharedPtr u2 = urdf::parseURDFFile(kModelDir + "go1.urdf");
  std::map<std::string, double> q;
  for (const auto& name : JointNamesSdkOrder()) q[name] = 0.1;
  ASSERT_TRUE(CompareFk(*u2, m2, d, q));
  u2->joints_.at("RR_calf_joint")->parent_to_joint_origin_transform.position.z += 1e-8;
  EXPECT_FALSE(CompareFk(*u2, m2, d, q));
  // ... and so is a joint axis sign flip
  u2->joints_.at("RR_calf_joint")->parent_to_joint_origin_transform.position.z -= 1e-8;
  ASSERT_TRUE(CompareFk(*u2, m2, d, q));
  u2->joints_.at("FL_hip_joint")->axis.x = -1;
  EXPECT_FALSE(CompareFk(*u2, m2, d, q));
  mj_deleteData(d);
  mj_deleteModel(m2);
  g_checks = saved;  // negative checks are not counted
}

class CountChecks : public ::testing::Environment {
 public:
  void TearDown() override {
    std::printf("[ model consistency ] %d comparisons made\n", g_checks);
    if (Get().m) mj_deleteModel(Get().m);
  }
};
const auto* const kEnv = ::testing::AddGlobalTestEnvironment(new CountChecks);

}  // namespace
