// The MuJoCo backend: the Go1 motor law against hand computations on a tiny inline model with the
// Go1's names (sentinels, damping mode, torque limits, wire quantisation, the law at every
// sub-step) and load errors. On the real Go1 scene: test_mujoco_backend_go1.cpp; the rig both
// share: mujoco_rig.hpp.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "backends/mujoco/mujoco_backend.hpp"
#include "mujoco_rig.hpp"

using namespace quadctl;
using namespace quadctl::test;

namespace {

struct TinyFixture : ::testing::Test {
  MujocoBackendOptions options() const {
    MujocoBackendOptions o;
    o.scene_path = write_temp("tiny_go1.xml", tiny_mjcf());
    o.control_period =
        0.0005;  // one sub-step per tick: the torque read back is the law at the state read before
    return o;
  }
  // Sets the test state, writes `c`, runs one tick; returns the torque applied.
  std::array<double, kNumJoints> applied(MujocoBackend& b, const MotorCommands& c) {
    set_joints(b, test_q(), test_dq());
    RobotState s0, s1;
    EXPECT_EQ(b.read(s0), BackendStatus::Ok);
    for (int i = 0; i < kNumJoints; ++i) {
      EXPECT_DOUBLE_EQ(s0.q[i], test_q()[i]);
      EXPECT_DOUBLE_EQ(s0.dq[i], test_dq()[i]);
    }
    EXPECT_EQ(b.write(c), BackendStatus::Ok);
    EXPECT_EQ(b.wait_next_tick(), BackendStatus::Ok);
    EXPECT_EQ(b.read(s1), BackendStatus::Ok);
    return s1.tau;
  }
};

MotorCommands all_joints(const MotorCommand& c) {
  MotorCommands cmds;
  cmds.joint.fill(c);
  return cmds;
}

}  // namespace

// --- the motor law on the tiny model -----------------------------------------------------------

TEST_F(TinyFixture, ReadsTorqueLimitsFromTheModel) {
  MujocoBackend b(options());
  EXPECT_EQ(b.substeps(), 1);
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_DOUBLE_EQ(b.torque_max()[i], kTinyLimit[i % 3]) << sdk_name(i);
    EXPECT_DOUBLE_EQ(b.torque_min()[i], -kTinyLimit[i % 3]) << sdk_name(i);
  }
}

TEST_F(TinyFixture, KpAlone) {
  MujocoBackend b(options());
  MotorCommands c;
  for (int i = 0; i < kNumJoints; ++i) c.joint[i] = {0.3 - 0.05 * i, 0.0, 1.0 + 0.1 * i, 0.0, 0.0};
  const auto tau = applied(b, c);
  for (int i = 0; i < kNumJoints; ++i) {
    const double expected = (1.0 + 0.1 * i) * ((0.3 - 0.05 * i) - test_q()[i]);
    ASSERT_LT(std::fabs(expected), kTinyLimit[i % 3]);
    EXPECT_NEAR(tau[i], expected, 1e-12) << sdk_name(i);
  }
}

TEST_F(TinyFixture, KdAlone) {
  MujocoBackend b(options());
  MotorCommands c;
  for (int i = 0; i < kNumJoints; ++i) c.joint[i] = {kPosStopF, 1.0 - 0.2 * i, 0.0, 0.5 + 0.05 * i, 0.0};
  const auto tau = applied(b, c);
  for (int i = 0; i < kNumJoints; ++i)
    EXPECT_NEAR(tau[i], (0.5 + 0.05 * i) * ((1.0 - 0.2 * i) - test_dq()[i]), 1e-12) << sdk_name(i);
}

TEST_F(TinyFixture, FeedForwardAlone) {
  MujocoBackend b(options());
  MotorCommands c;
  for (int i = 0; i < kNumJoints; ++i) c.joint[i] = {kPosStopF, kVelStopF, 0.0, 0.0, -2.0 + 0.37 * i};
  const auto tau = applied(b, c);
  for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau[i], -2.0 + 0.37 * i, 1e-12) << sdk_name(i);
}

TEST_F(TinyFixture, FullLaw) {
  MujocoBackend b(options());
  MotorCommands c;
  for (int i = 0; i < kNumJoints; ++i) c.joint[i] = {0.1 * i - 0.5, 0.3, 2.0, 0.4, 0.2 - 0.03 * i};
  const auto tau = applied(b, c);
  for (int i = 0; i < kNumJoints; ++i)
    EXPECT_NEAR(tau[i], go1_law(c.joint[i], test_q()[i], test_dq()[i], kTinyLimit[i % 3]), 1e-12)
        << sdk_name(i);
}

TEST_F(TinyFixture, PosStopFSwitchesThePositionTermOff) {
  MujocoBackend b(options());
  // Kp = 50 would give 50 * 2.146e9 Nm (saturated) if the sentinel were read as a target.
  const auto tau = applied(b, all_joints({kPosStopF, kVelStopF, 50.0, 0.0, 0.3}));
  for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau[i], 0.3, 1e-12) << sdk_name(i);
  // ... while the velocity term stays on.
  const auto tau2 = applied(b, all_joints({kPosStopF, 0.5, 50.0, 2.0, 0.0}));
  for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau2[i], 2.0 * (0.5 - test_dq()[i]), 1e-12) << sdk_name(i);
}

TEST_F(TinyFixture, VelStopFSwitchesTheVelocityTermOff) {
  MujocoBackend b(options());
  const auto tau = applied(b, all_joints({kPosStopF, kVelStopF, 0.0, 3.0, 0.2}));
  for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau[i], 0.2, 1e-12) << sdk_name(i);
  // ... while the position term stays on.
  const auto tau2 = applied(b, all_joints({0.1, kVelStopF, 2.0, 3.0, 0.0}));
  for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau2[i], 2.0 * (0.1 - test_q()[i]), 1e-12) << sdk_name(i);
}

TEST_F(TinyFixture, DampingMode) {
  MujocoBackendOptions o = options();
  o.damping_kd = 4.0;
  MujocoBackend b(o);
  MotorCommands c = all_joints({1.0, 2.0, 100.0, 7.0, 3.0});  // ignored in damping mode
  c.damping = true;
  const auto tau = applied(b, c);
  EXPECT_TRUE(b.damping_active());
  EXPECT_FALSE(b.command_rejected());
  for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau[i], -4.0 * test_dq()[i], 1e-12) << sdk_name(i);
}

TEST_F(TinyFixture, LifecycleEndsInDamping) {
  MujocoBackend b(options());
  EXPECT_EQ(b.configure(), BackendStatus::Ok);
  EXPECT_EQ(b.activate(), BackendStatus::Ok);
  ASSERT_EQ(b.write(all_joints({1.0, 2.0, 100.0, 7.0, 3.0})), BackendStatus::Ok);
  EXPECT_FALSE(b.damping_active());
  EXPECT_EQ(b.deactivate(), BackendStatus::Ok);  // the safe stop: every motor in damping mode
  EXPECT_TRUE(b.damping_active());
  EXPECT_STREQ(b.error_message(), "");
}

TEST_F(TinyFixture, ClampsAtTheActuatorForceRange) {
  MujocoBackend b(options());
  MotorCommands c;
  for (int i = 0; i < kNumJoints; ++i) c.joint[i] = {(i % 2) ? 5.0 : -5.0, 0.0, 1000.0, 0.0, 0.0};
  const auto tau = applied(b, c);
  for (int i = 0; i < kNumJoints; ++i)
    EXPECT_DOUBLE_EQ(tau[i], (i % 2 ? 1.0 : -1.0) * kTinyLimit[i % 3]) << sdk_name(i);
  // Feed-forward alone beyond the limit is clamped too.
  const auto tau2 = applied(b, all_joints({kPosStopF, kVelStopF, 0.0, 0.0, 100.0}));
  for (int i = 0; i < kNumJoints; ++i) EXPECT_DOUBLE_EQ(tau2[i], kTinyLimit[i % 3]) << sdk_name(i);
}

TEST_F(TinyFixture, WireQuantisationTruncatesTowardZero) {
  MujocoBackendOptions o = options();
  MujocoBackend exact(o);
  o.quantize_wire = true;
  MujocoBackend wire(o);
  // Kd 0.3 -> 0.25 (1/16), with dq_des - dq = 1 for every joint.
  MotorCommands kd;
  for (int i = 0; i < kNumJoints; ++i) kd.joint[i] = {kPosStopF, test_dq()[i] + 1.0, 0.0, 0.3, 0.0};
  const auto tw = applied(wire, kd), te = applied(exact, kd);
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_NEAR(tw[i], 0.25, 1e-6) << sdk_name(i);  // dq_des goes through float32
    EXPECT_NEAR(te[i], 0.3, 1e-12) << sdk_name(i);
  }
  // tau 0.65 -> 166/256 = 0.6484375 and -0.65 -> -0.6484375 (toward zero, not -167/256).
  MotorCommands ff;
  for (int i = 0; i < kNumJoints; ++i) ff.joint[i] = {kPosStopF, kVelStopF, 0.0, 0.0, (i % 2) ? -0.65 : 0.65};
  const auto fw = applied(wire, ff);
  for (int i = 0; i < kNumJoints; ++i)
    EXPECT_DOUBLE_EQ(fw[i], (i % 2 ? -1.0 : 1.0) * 0.6484375) << sdk_name(i);
  // Kp 10.01 -> trunc(320.32) / 32 = 10, Kd 0.6 -> 0.5625, with the velocity term on too.
  MotorCommands pd;
  for (int i = 0; i < kNumJoints; ++i) pd.joint[i] = {0.25, 0.5, 10.01, 0.6, 0.0};
  const auto pw = applied(wire, pd);
  for (int i = 0; i < kNumJoints; ++i) {
    const double q_des = static_cast<float>(0.25), dq_des = static_cast<float>(0.5);
    const double expected = 10.0 * (q_des - test_q()[i]) + 0.5625 * (dq_des - test_dq()[i]);
    EXPECT_NEAR(pw[i], std::max(-kTinyLimit[i % 3], std::min(kTinyLimit[i % 3], expected)), 1e-12)
        << sdk_name(i);
  }
}

TEST_F(TinyFixture, RejectsNonFiniteCommandsIntoDamping) {
  MujocoBackendOptions o = options();
  o.damping_kd = 3.0;
  MujocoBackend b(o);
  const MotorCommand good{0.1, 0.0, 2.0, 0.1, 0.0};
  const double bad_values[] = {std::nan(""), INFINITY, -INFINITY};
  for (int field = 0; field < 5; ++field) {
    for (double v : bad_values) {
      MotorCommands c = all_joints(good);
      double* f[5] = {&c.joint[7].q, &c.joint[7].dq, &c.joint[7].kp, &c.joint[7].kd, &c.joint[7].tau};
      *f[field] = v;
      const auto tau = applied(b, c);
      EXPECT_TRUE(b.command_rejected()) << "field " << field;
      EXPECT_TRUE(b.damping_active());
      for (int i = 0; i < kNumJoints; ++i) EXPECT_NEAR(tau[i], -3.0 * test_dq()[i], 1e-12) << sdk_name(i);
    }
  }
  EXPECT_EQ(b.rejected_commands(), 15u);
  // A negative gain is rejected as well.
  MotorCommands neg = all_joints(good);
  neg.joint[0].kd = -1.0;
  applied(b, neg);
  EXPECT_TRUE(b.command_rejected());
  // The next valid command is applied again.
  const auto tau = applied(b, all_joints(good));
  EXPECT_FALSE(b.command_rejected());
  EXPECT_FALSE(b.damping_active());
  for (int i = 0; i < kNumJoints; ++i)
    EXPECT_NEAR(tau[i], go1_law(good, test_q()[i], test_dq()[i], kTinyLimit[i % 3]), 1e-12);
}

// The law runs at every physics sub-step from the held command: against a hand-written loop of
// mj_step applying the same law before every step, and unlike holding the torque of the tick.
TEST(MujocoBackendLaw, AppliedAtEverySubStep) {
  const std::string path = write_temp("tiny_go1_g.xml", tiny_mjcf({0, 1, 2, 3}, {}, -9.81));
  MujocoBackendOptions o;
  o.scene_path = path;
  o.control_period = 0.002;  // 4 sub-steps of 0.5 ms
  MujocoBackend b(o);
  ASSERT_EQ(b.substeps(), 4);
  set_joints(b, test_q(), test_dq());

  char err[500] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  ASSERT_NE(m, nullptr) << err;
  mjData* per_step = mj_makeData(m);
  mjData* per_tick = mj_makeData(m);
  for (mjData* d : {per_step, per_tick}) {
    for (int k = 0; k < m->nq; ++k) d->qpos[k] = b.data()->qpos[k];
    for (int k = 0; k < m->nv; ++k) d->qvel[k] = b.data()->qvel[k];
    mj_forward(m, d);
  }
  std::array<int, kNumJoints> qa{}, da{}, act{};
  for (int i = 0; i < kNumJoints; ++i) {
    qa[i] = qadr(m, sdk_name(i, "_joint"));
    da[i] = dadr(m, sdk_name(i, "_joint"));
    act[i] = mj_name2id(m, mjOBJ_ACTUATOR, sdk_name(i).c_str());
  }
  MotorCommands c;
  for (int i = 0; i < kNumJoints; ++i) c.joint[i] = {0.2 * std::sin(i), 0.0, 40.0, 0.8, 0.1};
  for (int tick = 0; tick < 200; ++tick) {
    ASSERT_EQ(b.write(c), BackendStatus::Ok);
    ASSERT_EQ(b.wait_next_tick(), BackendStatus::Ok);
    for (int i = 0; i < kNumJoints; ++i)  // zero-order hold of the tick's torque
      per_tick->ctrl[act[i]] =
          go1_law(c.joint[i], per_tick->qpos[qa[i]], per_tick->qvel[da[i]], kTinyLimit[i % 3]);
    for (int s = 0; s < 4; ++s) {
      for (int i = 0; i < kNumJoints; ++i)
        per_step->ctrl[act[i]] =
            go1_law(c.joint[i], per_step->qpos[qa[i]], per_step->qvel[da[i]], kTinyLimit[i % 3]);
      mj_step(m, per_step);
      mj_step(m, per_tick);
    }
  }
  RobotState s;
  ASSERT_EQ(b.read(s), BackendStatus::Ok);
  EXPECT_NEAR(s.time, 200 * 0.002, 1e-12);
  double err_step = 0, err_tick = 0;
  for (int i = 0; i < kNumJoints; ++i) {
    err_step = std::max(
        err_step, std::fabs(s.q[i] - per_step->qpos[qa[i]]) + std::fabs(s.dq[i] - per_step->qvel[da[i]]));
    err_tick = std::max(
        err_tick, std::fabs(s.q[i] - per_tick->qpos[qa[i]]) + std::fabs(s.dq[i] - per_tick->qvel[da[i]]));
  }
  EXPECT_LT(err_step, 1e-9) << "backend differs from the law applied before every mj_step";
  EXPECT_GT(err_tick, 1e-4) << "the test cannot tell per-step from per-tick torque";
  mj_deleteData(per_step);
  mj_deleteData(per_tick);
  mj_deleteModel(m);
}

// --- construction errors -----------------------------------------------------------------------

namespace {
std::string construction_error(const MujocoBackendOptions& o) {
  try {
    MujocoBackend b(o);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(MujocoBackendErrors, TimestepMustDivideTheControlPeriod) {
  MujocoBackendOptions o;
  o.scene_path = kScene;
  o.physics_timestep = 0.0003;
  const std::string e = construction_error(o);
  EXPECT_NE(e.find("does not divide the control period"), std::string::npos) << e;
  EXPECT_NE(e.find("0.0003"), std::string::npos) << e;
  o.physics_timestep = 0.0004;  // 2.5 steps
  EXPECT_NE(construction_error(o).find("does not divide"), std::string::npos);
  o.physics_timestep = 0.002;  // longer than the period
  EXPECT_NE(construction_error(o).find("in [1e-05, the control period]"), std::string::npos);
  o.physics_timestep = 1e-7;  // divides, but 10^4 sub-steps a tick (issue 13 item 10)
  EXPECT_NE(construction_error(o).find("in [1e-05, the control period]"), std::string::npos);
  o.physics_timestep = 0.00025;
  MujocoBackend b(o);
  EXPECT_EQ(b.substeps(), 4);
  EXPECT_DOUBLE_EQ(b.timestep(), 0.00025);
}

TEST(MujocoBackendErrors, MissingSceneFile) {
  MujocoBackendOptions o;
  o.scene_path = "/nonexistent/quadctl/scene.xml";
  const std::string e = construction_error(o);
  EXPECT_NE(e.find("/nonexistent/quadctl/scene.xml"), std::string::npos) << e;
  EXPECT_NE(e.find("could not load"), std::string::npos) << e;
  // MuJoCo's own message is quoted after ours.
  char err[1000] = "";
  EXPECT_EQ(mj_loadXML(o.scene_path.c_str(), nullptr, err, sizeof(err)), nullptr);
  std::string mujoco_error = err;
  while (!mujoco_error.empty() && std::isspace(static_cast<unsigned char>(mujoco_error.back())))
    mujoco_error.pop_back();
  ASSERT_FALSE(mujoco_error.empty());
  EXPECT_NE(e.find(mujoco_error), std::string::npos) << e << " / MuJoCo: " << mujoco_error;
  o.scene_path = "";
  EXPECT_NE(construction_error(o).find("empty"), std::string::npos);
}

TEST(MujocoBackendErrors, BadSceneFile) {
  MujocoBackendOptions o;
  o.scene_path = write_temp(
      "bad_scene.xml",
      "<mujoco><worldbody><body name=\"trunk\"><joint type=\"bogus\"/></body></worldbody></mujoco>");
  const std::string e = construction_error(o);
  EXPECT_NE(e.find(o.scene_path), std::string::npos) << e;
  EXPECT_NE(e.find("bogus"), std::string::npos) << e;  // MuJoCo names the bad value
}

TEST(MujocoBackendErrors, MissingOrWrongParts) {
  MujocoBackendOptions o;
  std::string xml = tiny_mjcf();
  // A joint under another name (its actuator follows, so MuJoCo compiles the model).
  std::string renamed = xml;
  for (size_t p; (p = renamed.find("RR_calf_joint")) != std::string::npos;)
    renamed.replace(p, 13, "RR_knee_joint");
  o.scene_path = write_temp("tiny_renamed.xml", renamed);
  std::string e = construction_error(o);
  EXPECT_NE(e.find("joint 'RR_calf_joint' not found"), std::string::npos) << e;
  EXPECT_NE(e.find("tiny_renamed.xml"), std::string::npos) << e;
  // Actuators out of the SDK order.
  std::vector<int> order;
  for (int i = 0; i < kNumJoints; ++i) order.push_back(i);
  std::swap(order[3], order[4]);
  o.scene_path = write_temp("tiny_order.xml", tiny_mjcf({0, 1, 2, 3}, order));
  e = construction_error(o);
  EXPECT_NE(e.find("joint order"), std::string::npos) << e;
  // A missing sensor.
  std::string nosensor = xml;
  nosensor.erase(nosensor.find("<gyro"),
                 nosensor.find("/>", nosensor.find("<gyro")) + 2 - nosensor.find("<gyro"));
  o.scene_path = write_temp("tiny_nogyro.xml", nosensor);
  e = construction_error(o);
  EXPECT_NE(e.find("sensor 'imu_gyro' not found"), std::string::npos) << e;
  // A 13th actuator.
  std::string extra = xml;
  extra.insert(extra.find("</actuator>"), "<motor name=\"extra\" joint=\"FR_hip_joint\"/>\n");
  o.scene_path = write_temp("tiny_extra.xml", extra);
  e = construction_error(o);
  EXPECT_NE(e.find("13 actuators"), std::string::npos) << e;
  // The standing pose needs the home keyframe.
  o.scene_path = write_temp("tiny_ok.xml", xml);
  o.initial_pose = InitialPose::Standing;
  e = construction_error(o);
  EXPECT_NE(e.find("keyframe 'home'"), std::string::npos) << e;
}

// --- the real Go1 scene ------------------------------------------------------------------------
