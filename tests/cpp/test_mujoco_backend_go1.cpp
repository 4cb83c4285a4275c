// The MuJoCo backend on the real Go1 scene (models/go1/scene.xml): timing, the state mapping by
// joint name, IMU and ground-truth frames, the suspended, lying and standing poses, damping,
// divergence, the Go1 sensor model, and no allocation in the per-tick calls. The motor law on a
// tiny model and load errors: test_mujoco_backend.cpp.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>
#include "app/allocation_counter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include "backends/mujoco/mujoco_backend.hpp"
#include "mujoco_rig.hpp"

using namespace quadctl;
using namespace quadctl::test;

namespace {
MujocoBackendOptions go1_options(InitialPose pose = InitialPose::Lying, bool suspended = false) {
  MujocoBackendOptions o;
  o.scene_path = kScene;
  o.initial_pose = pose;
  o.suspended = suspended;
  return o;
}

std::array<double, kNumJoints> home_joints(const mjModel* m) {
  const int key = mj_name2id(m, mjOBJ_KEY, "home");
  std::array<double, kNumJoints> q{};
  for (int i = 0; i < kNumJoints; ++i) q[i] = m->key_qpos[key * m->nq + qadr(m, sdk_name(i, "_joint"))];
  return q;
}

// Stance PD of unitree_guide's Gazebo model (docs/model-choices.md §3.5): Kp 180 / 180 / 300, Kd 8 / 8 / 15.
MotorCommands stand_pd(const std::array<double, kNumJoints>& q_des) {
  const double kp[3] = {180.0, 180.0, 300.0}, kd[3] = {8.0, 8.0, 15.0};
  MotorCommands c;
  for (int i = 0; i < kNumJoints; ++i) c.joint[i] = {q_des[i], 0.0, kp[i % 3], kd[i % 3], 0.0};
  return c;
}
}  // namespace

TEST(MujocoBackendGo1, Timing) {
  MujocoBackend b(go1_options());
  EXPECT_EQ(b.substeps(), 2);
  EXPECT_DOUBLE_EQ(b.timestep(), 0.0005);
  EXPECT_DOUBLE_EQ(b.control_period(), 0.001);
  RobotState s;
  for (int k = 0; k < 250; ++k) ASSERT_EQ(b.wait_next_tick(), BackendStatus::Ok);
  b.read(s);
  EXPECT_NEAR(s.time, 0.25, 1e-9);
  b.reset(InitialPose::Lying);
  b.read(s);
  EXPECT_EQ(s.time, 0.0);
}

TEST(MujocoBackendGo1, StateMappingByJointName) {
  MujocoBackend b(go1_options());
  std::array<double, kNumJoints> q{}, dq{};
  for (int i = 0; i < kNumJoints; ++i) {
    q[i] = 0.01 * (i + 1) + (i % 3 == 1 ? 0.8 : (i % 3 == 2 ? -1.6 : 0.0));
    dq[i] = 0.1 * (i + 1) - 0.65;
  }
  set_joints(b, q, dq);
  RobotState s;
  ASSERT_EQ(b.read(s), BackendStatus::Ok);
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_DOUBLE_EQ(s.q[i], q[i]) << sdk_name(i);
    EXPECT_DOUBLE_EQ(s.dq[i], dq[i]) << sdk_name(i);
  }
}

// The same, on a model whose legs are declared RL, RR, FL, FR: qpos order != SDK order.
TEST(MujocoBackendGo1, StateMappingWithLegsDeclaredInAnotherOrder) {
  MujocoBackendOptions o;
  o.scene_path = write_temp("tiny_shuffled.xml", tiny_mjcf({3, 2, 1, 0}));
  MujocoBackend b(o);
  ASSERT_NE(qadr(b.model(), "FR_hip_joint"), 7);  // the shuffle took effect
  set_joints(b, test_q(), test_dq());
  RobotState s;
  ASSERT_EQ(b.read(s), BackendStatus::Ok);
  for (int i = 0; i < kNumJoints; ++i) {
    EXPECT_DOUBLE_EQ(s.q[i], test_q()[i]) << sdk_name(i);
    EXPECT_DOUBLE_EQ(s.dq[i], test_dq()[i]) << sdk_name(i);
  }
  // Torques go to the right motors too: tau_ff = i on joint i.
  MotorCommands c;
  for (int i = 0; i < kNumJoints; ++i) c.joint[i] = {kPosStopF, kVelStopF, 0.0, 0.0, 0.1 * i};
  b.write(c);
  b.wait_next_tick();
  for (int i = 0; i < kNumJoints; ++i)
    EXPECT_DOUBLE_EQ(b.data()->ctrl[mj_name2id(b.model(), mjOBJ_ACTUATOR, sdk_name(i).c_str())], 0.1 * i);
}

TEST(MujocoBackendGo1, ImuAndGroundTruthFrames) {
  MujocoBackend b(go1_options());
  const mjModel* m = b.model();
  mjData* d = b.data();
  const int site = mj_name2id(m, mjOBJ_SITE, "imu");
  ASSERT_GE(site, 0);
  ASSERT_EQ(m->site_quat[4 * site], 1.0);  // the IMU site is not rotated against the trunk
  const Eigen::Quaterniond rot(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 3).normalized()));
  const Eigen::Vector3d pos(0.3, -0.2, 0.8), v_world(0.4, -0.1, 0.25), w_body(0.5, -0.3, 0.9);
  for (int k = 0; k < 3; ++k) {
    d->qpos[k] = pos[k];
    d->qvel[k] = v_world[k];
    d->qvel[3 + k] = w_body[k];
  }
  d->qpos[3] = rot.w();
  d->qpos[4] = rot.x();
  d->qpos[5] = rot.y();
  d->qpos[6] = rot.z();
  mj_forward(m, d);
  RobotState s;
  ASSERT_EQ(b.read(s), BackendStatus::Ok);
  EXPECT_TRUE(s.has_ground_truth);
  EXPECT_LT((s.imu.orientation.coeffs() - rot.coeffs()).norm(), 1e-12);
  EXPECT_LT((s.base_orientation.coeffs() - rot.coeffs()).norm(), 1e-12);
  EXPECT_LT((s.imu.gyro - w_body).norm(), 1e-12);  // body frame
  EXPECT_LT((s.base_angular_velocity - w_body).norm(), 1e-12);
  EXPECT_LT((s.base_position - pos).norm(), 1e-12);
  EXPECT_LT((s.base_linear_velocity - v_world).norm(), 1e-12);
  // The model's own world-frame trunk sensors agree.
  const int lv = mj_name2id(m, mjOBJ_SENSOR, "trunk_linvel"), tp = mj_name2id(m, mjOBJ_SENSOR, "trunk_pos");
  ASSERT_GE(lv, 0);
  ASSERT_GE(tp, 0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.base_linear_velocity[k], d->sensordata[m->sensor_adr[lv] + k], 1e-12);
    EXPECT_NEAR(s.base_position[k], d->sensordata[m->sensor_adr[tp] + k], 1e-12);
  }
}

TEST(MujocoBackendGo1, SuspendedTrunkStaysStillWhileTheLegsMove) {
  MujocoBackend b(go1_options(InitialPose::Standing, true));
  const auto home = home_joints(b.model());
  RobotState s;
  double thigh_min = 1e9, thigh_max = -1e9, worst_track = 0;
  for (int tick = 0; tick < 1000; ++tick) {
    const double t = tick * 1e-3;
    std::array<double, kNumJoints> q_des = home;
    for (int i = 0; i < kNumJoints; ++i)
      q_des[i] += (i % 3 == 0 ? 0.2 : 0.4) * std::sin(2 * M_PI * 1.0 * t + i);
    ASSERT_EQ(b.write(stand_pd(q_des)), BackendStatus::Ok);
    ASSERT_EQ(b.wait_next_tick(), BackendStatus::Ok);
    ASSERT_EQ(b.read(s), BackendStatus::Ok);
    EXPECT_EQ(s.base_position, Eigen::Vector3d(0, 0, 0.6));
    EXPECT_EQ(s.base_orientation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
    EXPECT_EQ(s.base_linear_velocity, Eigen::Vector3d::Zero());
    thigh_min = std::min(thigh_min, s.q[1]);
    thigh_max = std::max(thigh_max, s.q[1]);
    if (tick > 200)
      for (int i = 0; i < kNumJoints; ++i) worst_track = std::max(worst_track, std::fabs(s.q[i] - q_des[i]));
    for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_FALSE(s.foot_contact[leg]);
  }
  EXPECT_GT(thigh_max - thigh_min, 0.6) << "the legs did not move";
  EXPECT_LT(worst_track, 0.15);
  // A hung-up IMU feels gravity and no rotation.
  EXPECT_LT((s.imu.accelerometer - Eigen::Vector3d(0, 0, 9.81)).norm(), 1e-4);
  EXPECT_LT(s.imu.gyro.norm(), 1e-12);
}

// Suspended legs move as on a fixed base: against go1.xml with the free joint removed, driven by a
// hand-written loop of the same law. (Without the weight cancellation the legs would float in
// free fall within each step; with the trunk's own mass it would rock under them.)
TEST(MujocoBackendGo1, SuspendedLegsMoveAsOnAFixedBase) {
  std::ifstream in(kRepo + "/models/go1/go1.xml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  xml.erase(xml.find("<freejoint/>"), std::string("<freejoint/>").size());
  xml.erase(xml.find("<keyframe>"),
            xml.find("</keyframe>") + std::string("</keyframe>").size() - xml.find("<keyframe>"));
  const std::string path = write_temp("go1_fixed_base.xml", xml);
  char err[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  ASSERT_NE(m, nullptr) << err;
  mjData* d = mj_makeData(m);

  MujocoBackend b(go1_options(InitialPose::Standing, true));
  const auto home = home_joints(b.model());
  std::array<int, kNumJoints> qa{}, da{};
  for (int i = 0; i < kNumJoints; ++i) {
    qa[i] = qadr(m, sdk_name(i, "_joint"));
    da[i] = dadr(m, sdk_name(i, "_joint"));
    d->qpos[qa[i]] = home[i];
  }
  mj_forward(m, d);
  RobotState s;
  double worst = 0, moved = 0;
  for (int tick = 0; tick < 500; ++tick) {
    std::array<double, kNumJoints> q_des = home;
    for (int i = 0; i < kNumJoints; ++i) q_des[i] += 0.4 * std::sin(2 * M_PI * 1.5 * tick * 1e-3 + i);
    MotorCommands c = stand_pd(q_des);
    for (int i = 0; i < kNumJoints; ++i) {  // soft: gravity shows in the motion
      c.joint[i].kp *= 0.1;
      c.joint[i].kd *= 0.2;
    }
    b.write(c);
    ASSERT_EQ(b.wait_next_tick(), BackendStatus::Ok);
    for (int sub = 0; sub < 2; ++sub) {
      for (int i = 0; i < kNumJoints; ++i)
        d->ctrl[i] = go1_law(c.joint[i], d->qpos[qa[i]], d->qvel[da[i]], m->actuator_forcerange[2 * i + 1]);
      mj_step(m, d);
    }
    b.read(s);
    for (int i = 0; i < kNumJoints; ++i) {
      worst = std::max(worst, std::fabs(s.q[i] - d->qpos[qa[i]]));
      moved = std::max(moved, std::fabs(s.q[i] - home[i]));
    }
  }
  EXPECT_GT(moved, 0.2);
  // Measured 7e-6 rad (frictionloss is a soft constraint scaled by each dof's inverse inertia at
  // qpos0, which differs a little between the floating and the fixed model). Without the weight
  // cancellation the difference is 0.038 rad, with the trunk's own mass 0.024 rad.
  EXPECT_LT(worst, 1e-4);
  mj_deleteData(d);
  mj_deleteModel(m);
}

TEST(MujocoBackendGo1, LyingPoseIsAtRest) {
  MujocoBackend b(go1_options(InitialPose::Lying));
  EXPECT_NEAR(b.lying_height(), 0.1047, 5e-4);
  RobotState s0, s;
  ASSERT_EQ(b.read(s0), BackendStatus::Ok);
  EXPECT_EQ(s0.base_position.z(), b.lying_height());
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(s0.q[i], kLyingJoints[i % 3]);
  double worst_q = 0, worst_p = 0;
  for (int tick = 0; tick < 1000; ++tick) {  // zero torque: the reset command
    ASSERT_EQ(b.wait_next_tick(), BackendStatus::Ok);
    ASSERT_EQ(b.read(s), BackendStatus::Ok);
    for (int i = 0; i < kNumJoints; ++i) worst_q = std::max(worst_q, std::fabs(s.q[i] - s0.q[i]));
    worst_p = std::max(worst_p, (s.base_position - s0.base_position).norm());
  }
  EXPECT_LT(worst_p, 2e-3) << "trunk moved";
  EXPECT_LT(worst_q, 0.01) << "joints moved";
  EXPECT_LT(s.base_orientation.angularDistance(Eigen::Quaterniond::Identity()), 0.01);
  EXPECT_LT(s.base_linear_velocity.norm(), 5e-3);
  for (double t : s.tau) EXPECT_EQ(t, 0.0);
  EXPECT_GT(b.data()->ncon, 0);  // resting on the floor, not floating
}

TEST(MujocoBackendGo1, StandingPdHoldsTheHomePose) {
  MujocoBackend b(go1_options(InitialPose::Standing));
  const auto home = home_joints(b.model());
  const double total_mass = mj_getTotalmass(b.model());
  RobotState s;
  double worst_q = 0, worst_z = 0;
  for (int tick = 0; tick < 2000; ++tick) {
    ASSERT_EQ(b.write(stand_pd(home)), BackendStatus::Ok);
    ASSERT_EQ(b.wait_next_tick(), BackendStatus::Ok);
    ASSERT_EQ(b.read(s), BackendStatus::Ok);
    for (int i = 0; i < kNumJoints; ++i) worst_q = std::max(worst_q, std::fabs(s.q[i] - home[i]));
    worst_z = std::max(worst_z, std::fabs(s.base_position.z() - 0.285));
  }
  EXPECT_LT(worst_q, 0.05);
  EXPECT_LT(worst_z, 0.015);
  EXPECT_LT(s.base_orientation.angularDistance(Eigen::Quaterniond::Identity()), 0.02);
  EXPECT_LT(s.base_linear_velocity.norm(), 1e-3);
  double force = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_TRUE(s.foot_contact[leg]) << leg_name(leg);
    force += s.foot_force[leg];
  }
  EXPECT_NEAR(force, total_mass * 9.81, 0.03 * total_mass * 9.81) << "feet carry the weight";
  const Eigen::Vector3d g_body = s.imu.orientation.conjugate() * Eigen::Vector3d(0, 0, 9.81);
  EXPECT_LT((s.imu.accelerometer - g_body).norm(), 0.05);
  for (int i = 0; i < kNumJoints; ++i) EXPECT_LE(std::fabs(s.tau[i]), b.torque_max()[i]);
}

// Damping mode at the 0.5 ms step: leg speeds decay without step-to-step sign flips (the
// explicit-Euler ringing of a too-high Kd), which a too-high Kd does show.
TEST(MujocoBackendGo1, DampingModeDecaysWithoutRinging) {
  auto run = [](double kd, int& flips, double& final_speed) {
    MujocoBackendOptions o = go1_options(InitialPose::Standing, true);
    o.control_period = 0.0005;  // read every physics step
    o.damping_kd = kd;
    MujocoBackend b(o);
    std::array<double, kNumJoints> q{}, dq{};
    RobotState s;
    b.read(s);
    for (int i = 0; i < kNumJoints; ++i) {
      q[i] = s.q[i];
      dq[i] = (i % 2 ? 3.0 : -3.0);
    }
    set_joints(b, q, dq);
    MotorCommands c;
    c.damping = true;
    b.write(c);
    std::array<double, kNumJoints> prev = dq;
    flips = 0;
    for (int k = 0; k < 400; ++k) {  // 0.2 s
      if (b.wait_next_tick() != BackendStatus::Ok) {
        flips = 1 << 20;
        return;
      }
      b.read(s);
      for (int i = 0; i < kNumJoints; ++i) {
        if (std::fabs(prev[i]) > 0.05 && s.dq[i] * prev[i] < 0) ++flips;
        prev[i] = s.dq[i];
      }
    }
    final_speed = 0;
    for (double v : s.dq) final_speed = std::max(final_speed, std::fabs(v));
  };
  int flips = 0;
  double speed = 0;
  run(MujocoBackendOptions{}.damping_kd, flips, speed);
  EXPECT_EQ(flips, 0);
  EXPECT_LT(speed, 0.3);
  run(60.0, flips, speed);  // dt Kd max eig(M^-1) ~ 4.6: the check sees it
  EXPECT_GT(flips, 0);
}

namespace {
// Catches MuJoCo's warning text for the duration of a test (and keeps it off stdout and out of
// MUJOCO_LOG.TXT in the working directory).
std::string g_mujoco_warnings;
struct CaptureMujocoWarnings {
  void (*previous)(const char*) = mju_user_warning;
  CaptureMujocoWarnings() {
    g_mujoco_warnings.clear();
    mju_user_warning = [](const char* msg) { g_mujoco_warnings += msg; };
  }
  ~CaptureMujocoWarnings() { mju_user_warning = previous; }
};
}  // namespace

TEST(MujocoBackendGo1, DivergenceIsAnError) {
  CaptureMujocoWarnings capture;
  MujocoBackend b(go1_options(InitialPose::Standing));
  ASSERT_EQ(b.wait_next_tick(), BackendStatus::Ok);
  b.data()->qvel[dadr(b.model(), "FL_calf_joint")] = std::nan("");
  EXPECT_EQ(b.wait_next_tick(), BackendStatus::Error);
  EXPECT_TRUE(b.diverged());
  EXPECT_NE(std::string(b.error_message()).find("diverged"), std::string::npos) << b.error_message();
  EXPECT_NE(std::string(b.error_message()).find("qvel"), std::string::npos) << b.error_message();
  RobotState s;
  EXPECT_EQ(b.read(s), BackendStatus::Error);
  EXPECT_EQ(b.write(MotorCommands{}), BackendStatus::Error);
  EXPECT_EQ(b.wait_next_tick(), BackendStatus::Error);  // latched
  b.reset(InitialPose::Standing);
  EXPECT_FALSE(b.diverged());
  EXPECT_STREQ(b.error_message(), "");
  EXPECT_EQ(b.wait_next_tick(), BackendStatus::Ok);
  // An exploding acceleration (MuJoCo's bad-qacc warning) too.
  b.data()->qfrc_applied[dadr(b.model(), "FR_thigh_joint")] = INFINITY;
  EXPECT_EQ(b.wait_next_tick(), BackendStatus::Error);
  EXPECT_NE(std::string(b.error_message()).find("qacc"), std::string::npos) << b.error_message();
  EXPECT_NE(g_mujoco_warnings.find("QACC"), std::string::npos) << g_mujoco_warnings;
}

TEST(MujocoBackendNoAllocation, CounterSeesAllocations) {
  const long before = thread_allocations();
  std::vector<double>* v = new std::vector<double>(100);
  delete v;
  EXPECT_GE(thread_allocations() - before, 1);
  // C allocations inside a library are seen too: MuJoCo's mj_makeData allocates with malloc.
  MujocoBackend b(go1_options(InitialPose::Standing));
  const long before_c = thread_allocations();
  mjData* d = mj_makeData(b.model());
  EXPECT_GE(thread_allocations() - before_c, 1);
  mj_deleteData(d);
}

TEST(MujocoBackendNoAllocation, ReadWriteTickDoNotAllocate) {
  MujocoBackendOptions o = go1_options(InitialPose::Standing);
  o.quantize_wire = true;                  // the quantising path too
  o.sensors.model = SensorModelKind::Go1;  // and the simulated Go1 sensors
  MujocoBackend b(o);
  const MotorCommands stand = stand_pd(home_joints(b.model()));
  MotorCommands damping, bad = stand;
  damping.damping = true;
  bad.joint[4].kd = std::nan("");
  RobotState s;
  double sink = 0;
  const long before = thread_allocations();
  for (int tick = 0; tick < 1000; ++tick) {
    const MotorCommands& c = (tick % 100 == 50) ? bad : (tick % 100 == 99 ? damping : stand);
    if (b.write(c) != BackendStatus::Ok || b.wait_next_tick() != BackendStatus::Ok ||
        b.read(s) != BackendStatus::Ok)
      break;
    sink += s.q[2] + s.foot_force[0];
  }
  const long allocations = thread_allocations() - before;
  EXPECT_EQ(allocations, 0) << "read/write/wait_next_tick allocated " << allocations << " times";
  EXPECT_NEAR(s.time, 1.0, 1e-9);
  EXPECT_TRUE(std::isfinite(sink));
}

// sensors.model go1 (backends/go1/go1_sensor_model.hpp): the same commands give the same physics as an
// ideal backend (ground truth and torques bit for bit), and the measured fields differ from the
// truth by what the sensor figures allow; reset() reseeds.
TEST(MujocoBackendGo1, Go1SensorsMeasureTheSamePhysics) {
  MujocoBackendOptions ideal_o = go1_options(InitialPose::Standing);
  MujocoBackendOptions go1_o = ideal_o;
  go1_o.sensors.model = SensorModelKind::Go1;
  go1_o.sensors.seed = 11;
  MujocoBackend ideal(ideal_o), real(go1_o);
  const auto home = home_joints(ideal.model());
  const SensorSettings& ss = go1_o.sensors;
  RobotState a, b, prev_a;
  double worst_q = 0, worst_gyro = 0, worst_acc = 0, worst_tilt = 0, worst_counts = 0;
  std::vector<RobotState> first_run;
  for (int tick = 0; tick < 1500; ++tick) {
    const MotorCommands c = stand_pd(home);
    ASSERT_EQ(ideal.write(c), BackendStatus::Ok);
    ASSERT_EQ(real.write(c), BackendStatus::Ok);
    ASSERT_EQ(ideal.wait_next_tick(), BackendStatus::Ok);
    ASSERT_EQ(real.wait_next_tick(), BackendStatus::Ok);
    prev_a = a;
    ASSERT_EQ(ideal.read(a), BackendStatus::Ok);
    ASSERT_EQ(real.read(b), BackendStatus::Ok);
    first_run.push_back(b);
    // Ground truth and torques: bit for bit (the sensors do not touch the physics).
    ASSERT_EQ(a.time, b.time);
    ASSERT_TRUE(b.has_ground_truth);
    ASSERT_EQ(a.base_position, b.base_position) << tick;
    ASSERT_EQ(a.base_orientation.coeffs(), b.base_orientation.coeffs());
    ASSERT_EQ(a.base_linear_velocity, b.base_linear_velocity);
    ASSERT_EQ(a.base_angular_velocity, b.base_angular_velocity);
    ASSERT_EQ(a.tau, b.tau);
    if (tick == 0) continue;
    // Measured: one tick late (latency 1), quantised, noisy, biased, in counts.
    for (int j = 0; j < kNumJoints; ++j) {
      const double res = ss.joint_encoder_resolution[j % 3];
      EXPECT_LE(std::abs(b.q[j] - prev_a.q[j]), res / 2 + 1e-12) << tick << " " << j;
      EXPECT_NEAR(std::fmod(std::abs(b.q[j]) / res + 0.5, 1.0), 0.5, 1e-6);  // a whole number of steps
      worst_q = std::max(worst_q, std::abs(b.q[j] - a.q[j]));
    }
    worst_gyro = std::max(worst_gyro, (b.imu.gyro - prev_a.imu.gyro).norm());
    worst_acc = std::max(worst_acc, (b.imu.accelerometer - prev_a.imu.accelerometer).norm());
    worst_tilt = std::max(worst_tilt, b.imu.orientation.angularDistance(prev_a.imu.orientation));
    for (int leg = 0; leg < kNumLegs; ++leg)
      worst_counts = std::max(
          worst_counts, std::abs(b.foot_force[leg] - (ss.foot_force_offset[leg] +
                                                      ss.foot_force_gain[leg] * prev_a.foot_force[leg])));
  }
  EXPECT_GT(worst_q, 0.0);
  EXPECT_LT(worst_q, 0.01);
  // gyro: bias (sigma 3.5e-3 per axis) + white 7.6e-3 per axis; accel: 0.05 + 0.057 per axis.
  EXPECT_GT(worst_gyro, 0.005);
  EXPECT_LT(worst_gyro, 0.08);
  EXPECT_GT(worst_acc, 0.05);
  EXPECT_LT(worst_acc, 0.6);
  EXPECT_GT(worst_tilt, 1e-5);
  EXPECT_LT(worst_tilt, 0.05);    // 0.5 deg sigma per axis, yaw ~1e-4 rad/s
  EXPECT_LT(worst_counts, 15.0);  // noise sigma 2 counts, drift 0.5 counts/sqrt(s) over 1.5 s
  double load = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) load += b.foot_force[leg];
  EXPECT_GT(load, 1000.0) << "the feet carry ~128 N at 10 counts/N";
  // reset() reseeds: the same run gives the same readings.
  real.reset(InitialPose::Standing);
  for (int tick = 0; tick < 50; ++tick) {
    ASSERT_EQ(real.write(stand_pd(home)), BackendStatus::Ok);
    ASSERT_EQ(real.wait_next_tick(), BackendStatus::Ok);
    ASSERT_EQ(real.read(b), BackendStatus::Ok);
    ASSERT_EQ(b.imu.gyro, first_run[tick].imu.gyro) << tick;
    ASSERT_EQ(b.q, first_run[tick].q);
    ASSERT_EQ(b.foot_force, first_run[tick].foot_force);
  }
}

TEST(MujocoBackendGo1, BadSensorOptionIsRefused) {
  MujocoBackendOptions o = go1_options();
  o.sensors.latency_ticks = 99;
  try {
    MujocoBackend b(o);
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("sensors.latency_ticks"), std::string::npos) << e.what();
  }
}
