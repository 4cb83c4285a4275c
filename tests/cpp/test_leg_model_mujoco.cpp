// The leg model (built from go1.urdf with urdfdom) against MuJoCo 2.2.2's own computation on a
// fixed-base version of the MJCF legs: mass matrix, bias forces C(q,q')q' + g(q), foot Jacobian
// and foot position, at random joint angles and velocities for all four legs.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "app/config.hpp"
#include "app/model_file.hpp"
#include "app/source_dir.hpp"
#include "core/leg_model.hpp"

using namespace quadctl;

namespace {

const std::string kRepo = quadctl::source_dir();

// go1.xml with the free joint (and keyframes) removed: the trunk is welded to the world.
mjModel* load_fixed_base_mjcf() {
  std::ifstream in(kRepo + "/models/go1/go1.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  const std::string free = "<freejoint/>";
  const auto pos = xml.find(free);
  if (pos == std::string::npos) return nullptr;
  xml.erase(pos, free.size());
  // Keyframes hold a floating-base qpos; drop them too.
  const auto k0 = xml.find("<keyframe>"), k1 = xml.find("</keyframe>");
  if (k0 != std::string::npos && k1 != std::string::npos)
    xml.erase(k0, k1 + std::string("</keyframe>").size() - k0);
  const std::string path = ::testing::TempDir() + "go1_fixed_base.xml";
  std::ofstream(path) << xml;
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  if (!m) std::fprintf(stderr, "MuJoCo: %s\n", err);
  return m;
}

// Per element: |a - b| <= kAtol + kRtol |b| (numpy's allclose rule). tolerance_ratio returns the
// largest |a - b| / (kAtol + kRtol |b|); the comparison passes when it is <= 1.
constexpr double kRtol = 1e-9, kAtol = 1e-12;
double tolerance_ratio(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return ((a - b).cwiseAbs().array() / (kAtol + kRtol * b.cwiseAbs().array())).maxCoeff();
}

}  // namespace

TEST(LegModelVsMuJoCo, MassMatrixBiasJacobianFoot) {
  mjModel* m = load_fixed_base_mjcf();
  ASSERT_NE(m, nullptr);
  ASSERT_EQ(m->nq, 12);
  ASSERT_EQ(m->nv, 12);
  mjData* d = mj_makeData(m);
  // The controller's model exactly as a run builds it: the config's URDF and rotor armature.
  const QuadctlConfig config = load_config(kRepo + "/models/go1/quadctl.yaml");
  QuadrupedModel model = load_quadruped_model(config.urdf_path);
  set_armature(model, config.rotor_armature);
  model.gravity = Vector3(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);

  const int trunk = mj_name2id(m, mjOBJ_BODY, "trunk");
  ASSERT_GE(trunk, 0);
  std::mt19937 rng(7);
  std::vector<mjtNum> M(m->nv * m->nv), jacp(3 * m->nv);
  double worst_M = 0, worst_bias = 0, worst_J = 0, worst_foot = 0;
  int checks = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    LegModel& lm = model.legs[leg];
    int dof[3];
    for (int j = 0; j < 3; ++j) {
      const int jid = mj_name2id(m, mjOBJ_JOINT, lm.joint_names[j].c_str());
      ASSERT_GE(jid, 0) << lm.joint_names[j];
      dof[j] = m->jnt_dofadr[jid];
      ASSERT_EQ(m->jnt_qposadr[jid], dof[j]);
      // MuJoCo's M includes the joint armature: the config's rotor armature must be the same.
      EXPECT_DOUBLE_EQ(m->dof_armature[dof[j]], lm.armature[j]) << lm.joint_names[j];
    }
    const int site = mj_name2id(m, mjOBJ_SITE, (lm.name + "_foot").c_str());
    ASSERT_GE(site, 0);
    for (int trial = 0; trial < 100; ++trial) {
      LegVector q, qd;
      for (int j = 0; j < 3; ++j) {
        std::uniform_real_distribution<double> uq(lm.limits[j].lower, lm.limits[j].upper);
        std::normal_distribution<double> uv(0.0, 5.0);
        q[j] = uq(rng);
        qd[j] = uv(rng);
      }
      mj_resetData(m, d);
      for (int j = 0; j < 3; ++j) {
        d->qpos[dof[j]] = q[j];
        d->qvel[dof[j]] = qd[j];
      }
      mj_forward(m, d);
      mj_fullM(m, M.data(), d->qM);
      mj_jacSite(m, d, jacp.data(), nullptr, site);

      LegWorkspace ws;
      leg_compute_all(lm, model.gravity, q, qd, ws);

      // Trunk pose in the world (the MJCF may place the trunk above the floor).
      Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * trunk);
      const Eigen::Vector3d trunk_pos(d->xpos[3 * trunk], d->xpos[3 * trunk + 1], d->xpos[3 * trunk + 2]);
      const Eigen::Vector3d site_pos(d->site_xpos[3 * site], d->site_xpos[3 * site + 1],
                                     d->site_xpos[3 * site + 2]);
      const Eigen::Vector3d foot_mj = R.transpose() * (site_pos - trunk_pos);
      Eigen::Matrix3d M_mj, J_mj;
      Eigen::Vector3d bias_mj;
      for (int a = 0; a < 3; ++a) {
        bias_mj[a] = d->qfrc_bias[dof[a]];
        for (int b = 0; b < 3; ++b) {
          M_mj(a, b) = M[dof[a] * m->nv + dof[b]];
          J_mj(a, b) = jacp[a * m->nv + dof[b]];
        }
      }
      J_mj = R.transpose() * J_mj;
      worst_M = std::max(worst_M, tolerance_ratio(ws.M, M_mj));
      worst_bias = std::max(worst_bias, tolerance_ratio(ws.nonlinear, bias_mj));
      worst_J = std::max(worst_J, tolerance_ratio(ws.J, J_mj));
      worst_foot = std::max(worst_foot, tolerance_ratio(ws.foot, foot_mj));
      ++checks;
      // The legs are independent: no coupling terms between this leg's dofs and the others'.
      for (int a = 0; a < 3; ++a)
        for (int other = 0; other < m->nv; ++other) {
          if (other != dof[0] && other != dof[1] && other != dof[2]) {
            ASSERT_EQ(M[dof[a] * m->nv + other], 0.0);
          }
        }
    }
  }
  std::printf("[ leg model vs MuJoCo ] %d poses: worst |ours - MuJoCo| / (%g + %g |MuJoCo|) per "
              "element: M %.2e, C q' + g %.2e, J %.2e, foot %.2e (pass <= 1)\n",
              checks, kAtol, kRtol, worst_M, worst_bias, worst_J, worst_foot);
  EXPECT_LE(worst_M, 1.0);
  EXPECT_LE(worst_bias, 1.0);
  EXPECT_LE(worst_J, 1.0);
  EXPECT_LE(worst_foot, 1.0);
  mj_deleteData(d);
  mj_deleteModel(m);
}

TEST(LegModelVsMuJoCo, ComparisonDetectsAWrongModel) {
  // The same comparison must fail for a model that is slightly wrong (a heavier calf).
  mjModel* m = load_fixed_base_mjcf();
  ASSERT_NE(m, nullptr);
  mjData* d = mj_makeData(m);
  QuadrupedModel model = load_quadruped_model(kRepo + "/models/go1/go1.urdf");
  LegModel lm = model.legs[FR];
  lm.link[Calf].mass *= 1.001;
  const LegVector q(0.1, 0.9, -1.7);
  for (int j = 0; j < 3; ++j) d->qpos[j] = q[j];
  mj_forward(m, d);
  LegWorkspace ws;
  leg_gravity(lm, Vector3(0, 0, -9.81), q, ws);
  Eigen::Vector3d g_mj(d->qfrc_bias[0], d->qfrc_bias[1], d->qfrc_bias[2]);
  EXPECT_GT(tolerance_ratio(ws.gravity, g_mj), 1.0);  // the comparison above rejects it
  mj_deleteData(d);
  mj_deleteModel(m);
}
