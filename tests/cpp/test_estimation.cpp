// The estimation seam (cpp/estimation/state_estimator.hpp): the ground-truth estimator, and the
// controller reading its pose only through the BodyEstimate (no pose, no path following).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include "app/source_dir.hpp"
#include "backends/mujoco/mujoco_backend.hpp"
#include "controller_rig.hpp"
#include "estimation/leg_inertial_odometry.hpp"
#include "estimation/state_estimator.hpp"

using namespace quadctl;

TEST(GroundTruthEstimator, CopiesTheSimulatorsTrunkState) {
  RobotState s;
  s.has_ground_truth = true;
  s.base_position = Eigen::Vector3d(1.0, -2.0, 0.28);
  s.base_orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) *
                                          Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()) *
                                          Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitX()));
  s.base_linear_velocity = Eigen::Vector3d(0.2, 0.1, 0.0);
  s.base_angular_velocity = Eigen::Vector3d(0.0, 0.0, 0.3);
  auto est = make_state_estimator(PoseSource::GroundTruth, test::model(), EstimatorSettings{});
  ASSERT_EQ(est->source(), PoseSource::GroundTruth);
  BodyEstimate e;
  est->update(s, LegContacts{}, 0.001, e);
  ASSERT_TRUE(e.valid);
  EXPECT_EQ(e.position, s.base_position);
  EXPECT_EQ(e.linear_velocity, s.base_linear_velocity);
  EXPECT_EQ(e.angular_velocity, s.base_angular_velocity);
  EXPECT_NEAR(e.yaw, 0.7, 1e-12);  // Z-Y-X angles of the rotation built above
  EXPECT_NEAR(e.pitch, 0.1, 1e-12);
  EXPECT_NEAR(e.roll, -0.05, 1e-12);
  EXPECT_DOUBLE_EQ(e.height(), 0.28);
  EXPECT_EQ(e.planar().x, 1.0);
  EXPECT_TRUE(e.covariance.isZero());
}

TEST(GroundTruthEstimator, InvalidWithoutGroundTruthOrWithANonFiniteOne) {
  GroundTruthEstimator est;
  BodyEstimate e;
  RobotState s;  // a real robot's state: no ground truth
  est.update(s, LegContacts{}, 0.001, e);
  EXPECT_FALSE(e.valid);
  s.has_ground_truth = true;
  est.update(s, LegContacts{}, 0.001, e);
  EXPECT_TRUE(e.valid);
  s.base_linear_velocity.y() = NAN;
  est.update(s, LegContacts{}, 0.001, e);
  EXPECT_FALSE(e.valid);
}

TEST(EstimationSeam, PathFollowerRefusesWithoutAPoseInsteadOfCommandingZero) {
  // The path follower on a state without ground truth (as on the robot, with pose_source
  // ground_truth): a no_pose warning, the gait stops to Stand; with the pose it follows the path.
  for (const bool with_pose : {true, false}) {
    test::Rig r(ControlMode::Stand, [&](test::Rig& rig) {
      rig.settings.modes.velocity_source = VelocitySource::Path;  // the configured lemniscate
      rig.state.has_ground_truth = with_pose;
    });
    ASSERT_EQ(r.c->mode(), ControlMode::Stand);
    r.request(ModeRequest::Trot);
    std::string codes;
    double max_twist = 0.0;
    for (int k = 0; k < 3000; ++k) {
      r.tick();
      for (int i = 0; i < r.out.num_events; ++i) codes += std::string(r.out.events[i].code) + " ";
      max_twist = std::max(max_twist, r.out.telemetry.twist_cmd.norm());
    }
    if (with_pose) {
      EXPECT_EQ(codes.find("no_pose"), std::string::npos) << codes;
      EXPECT_EQ(r.c->mode(), ControlMode::Trot);
      EXPECT_GT(max_twist, 0.05);
      EXPECT_TRUE(r.c->estimate().valid);
    } else {
      EXPECT_NE(codes.find("no_pose"), std::string::npos) << codes;
      EXPECT_EQ(r.c->mode(), ControlMode::Stand);  // stopped, not trotting on the spot
      EXPECT_EQ(max_twist, 0.0);
      EXPECT_FALSE(r.c->estimate().valid);
      EXPECT_EQ(r.out.telemetry.x, 0.0);  // no pose reported either
    }
  }
}

// With controller.pose_source = estimator nothing in the controller reads the ground truth: in a
// MuJoCo run (stand-up, stand, trot on the configured lemniscate), a second controller given the
// same robot states with the ground truth NaN (has_ground_truth still set) commands the motors
// bit for bit the same. The telemetry's ground-truth fields may differ; the commands must not.
TEST(EstimationSeam, TheEstimatorReadsNoGroundTruth) {
  const std::string repo = quadctl::source_dir();
  const QuadctlConfig config =
      load_config(repo + "/models/go1/quadctl.yaml", {"controller.pose_source=estimator", "gait.type=trot"});
  const QuadrupedModel& model = *config.model;
  ControllerSettings settings = controller_settings(config);
  settings.auto_walk = true;  // as quadctl sim: stand up, then trot
  ASSERT_EQ(settings.modes.velocity_source, VelocitySource::Path);
  QuadrupedController real(model, settings), blind(model, settings);

  MujocoBackendOptions bo;
  bo.scene_path = config.mjcf_path;
  MujocoBackend backend(bo);
  ASSERT_EQ(backend.configure(), BackendStatus::Ok) << backend.error_message();
  ASSERT_EQ(backend.activate(), BackendStatus::Ok);
  RobotState s, no_truth;
  CommandState cmd;
  auto a = std::make_unique<ControllerOutput>(), b = std::make_unique<ControllerOutput>();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  long trot_ticks = 0, valid_ticks = 0, differing = 0;
  double max_twist = 0.0, walked = 0.0;
  Eigen::Vector3d start = Eigen::Vector3d::Constant(nan);
  constexpr long kTicks = 10000;  // 10 s
  for (long tick = 0; tick < kTicks; ++tick) {
    ASSERT_NE(backend.read(s), BackendStatus::Error);
    ASSERT_TRUE(s.has_ground_truth);
    no_truth = s;
    no_truth.base_position.setConstant(nan);
    no_truth.base_orientation.coeffs().setConstant(nan);
    no_truth.base_linear_velocity.setConstant(nan);
    no_truth.base_angular_velocity.setConstant(nan);
    const double t = tick * backend.control_period();
    real.step(s, cmd, t, *a);
    blind.step(no_truth, cmd, t, *b);
    ASSERT_EQ(a->commands.damping, b->commands.damping) << "tick " << tick;
    for (int j = 0; j < kNumJoints; ++j) {
      const MotorCommand &x = a->commands.joint[j], &y = b->commands.joint[j];
      if (std::memcmp(&x, &y, sizeof x) != 0 && differing++ < 5)
        ADD_FAILURE() << "tick " << tick << " joint " << j << ": q " << x.q << " vs " << y.q << ", tau "
                      << x.tau << " vs " << y.tau;
    }
    ASSERT_EQ(a->telemetry.mode, b->telemetry.mode) << "tick " << tick;
    ASSERT_TRUE(a->telemetry.has_estimate && b->telemetry.has_estimate);
    EXPECT_EQ(b->telemetry.estimate.position, a->telemetry.estimate.position);
    ASSERT_NE(backend.write(a->commands), BackendStatus::Error);
    ASSERT_NE(backend.wait_next_tick(), BackendStatus::Error);
    if (a->telemetry.mode == ControlMode::Trot) {
      if (!start.allFinite()) start = s.base_position;
      ++trot_ticks;
      walked = (s.base_position - start).head<2>().norm();
    }
    valid_ticks += a->telemetry.estimate.valid ? 1 : 0;
    max_twist = std::max(max_twist, a->telemetry.twist_cmd.norm());
  }
  backend.deactivate();
  EXPECT_EQ(differing, 0);
  // It did walk on the estimate: trotting for seconds, the path follower commanding, the trunk
  // moved, the estimate valid throughout.
  EXPECT_GT(trot_ticks, 4000);
  EXPECT_GT(max_twist, 0.05);
  EXPECT_GT(walked, 0.3);
  EXPECT_EQ(valid_ticks, kTicks);
  EXPECT_TRUE(std::isnan(b->telemetry.estimate.position_error.x()));  // the telemetry did see the NaN

  // The same blindness with pose_source = ground_truth is refused at once (the test can fail).
  ControllerSettings gt = controller_settings(load_config(repo + "/models/go1/quadctl.yaml"));
  gt.auto_walk = true;
  QuadrupedController truth_reader(model, gt);
  truth_reader.step(no_truth, cmd, 0.0, *b);
  EXPECT_EQ(truth_reader.mode(), ControlMode::Damping);
}
