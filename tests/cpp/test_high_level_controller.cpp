// The body-control stage alone (go1-high): its modes and what each asks of the robot, the stop on
// a stale or lost state, the path follower closed around a robot that does exactly the twist it
// is given (the sport mode's ideal), the HighCmd a command becomes, and no allocation per tick.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "app/allocation_counter.hpp"
#include "app/config.hpp"
#include "app/source_dir.hpp"
#include "backends/go1/go1_high_backend.hpp"
#include "control/high_level_controller.hpp"
#include "control/quadruped_controller.hpp"

using namespace quadctl;

namespace {

constexpr double kDt = 0.002;  // go1-high's default 500 Hz

const QuadctlConfig& config() {
  static const QuadctlConfig c = load_config(std::string(quadctl::source_dir()) + "/models/go1/quadctl.yaml");
  return c;
}

// A robot that walks by itself and does exactly the twist it is told (and reports its modes as
// the Go1's sport mode does): the controller's world, integrated on the planar kinematics.
struct IdealSportRobot {
  HighLevelState s;
  double yaw = 0.0;
  IdealSportRobot() {
    s.imu.orientation = Eigen::Quaterniond::Identity();
    s.robot_mode = 0;
    s.position = Eigen::Vector3d(0.3, -0.2, 0.28);
  }
  void apply(const HighLevelCommand& c, double dt) {
    s.time += dt;
    s.fresh = true;
    switch (c.mode) {
      case SportCommand::Idle: s.robot_mode = 0; break;
      case SportCommand::StandUp: s.robot_mode = 6; break;
      case SportCommand::Stand: s.robot_mode = 1; break;
      case SportCommand::StandDown: s.robot_mode = 5; break;
      case SportCommand::Damping: s.robot_mode = 7; break;
      case SportCommand::Walk: s.robot_mode = 2; break;
    }
    const Eigen::Vector3d v = c.mode == SportCommand::Walk ? c.twist : Eigen::Vector3d::Zero();
    const Eigen::Matrix2d R = Eigen::Rotation2Dd(yaw).toRotationMatrix();
    s.position.head<2>() += R * v.head<2>() * dt;
    yaw += v[2] * dt;
    s.velocity = v;
    s.imu.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    s.imu.gyro = Eigen::Vector3d(0, 0, v[2]);
  }
};

struct HighRig {
  ControllerSettings settings = controller_settings(config());
  HighLevelSettings high;
  std::unique_ptr<HighLevelController> c;
  IdealSportRobot robot;
  CommandState command;
  ControllerOutput out;
  HighLevelCommand cmd;
  double t = 0.0;
  int events_seen = 0;
  std::string codes;  // every status code so far, space separated

  explicit HighRig(VelocitySource source = VelocitySource::Constant) {
    settings.modes.velocity_source = source;
    settings.constant_velocity = Eigen::Vector3d(0.2, 0.05, 0.1);
    c = std::make_unique<HighLevelController>(settings, high, robot_frame_point(*config().model, settings));
  }
  long step_allocations = 0;  // heap allocations inside the controller's steps
  void tick() {
    const long before = thread_allocations();
    c->step(robot.s, command, t, cmd, out);
    step_allocations += thread_allocations() - before;
    for (int i = 0; i < out.num_events; ++i) codes += std::string(out.events[i].code) + " ";
    robot.apply(cmd, kDt);
    t += kDt;
  }
  void run(double seconds) {
    for (long n = std::lround(seconds / kDt); n > 0; --n) tick();
  }
  void request(ModeRequest r) {
    ++command.mode_seq;
    command.mode = r;
  }
};

}  // namespace

TEST(HighLevelController, ModesAskTheRobotForTheMatchingSportCommand) {
  HighRig rig;
  rig.run(0.1);
  EXPECT_EQ(rig.c->mode(), ControlMode::Passive);
  EXPECT_EQ(rig.cmd.mode, SportCommand::Idle);  // the robot is left as it is
  rig.request(ModeRequest::Stand);
  rig.run(0.5);
  EXPECT_EQ(rig.c->mode(), ControlMode::StandUp);
  EXPECT_EQ(rig.cmd.mode, SportCommand::StandUp);
  rig.run(rig.high.stand_up_time);  // then the stand, once the robot reports standing
  EXPECT_EQ(rig.c->mode(), ControlMode::Stand);
  EXPECT_EQ(rig.cmd.mode, SportCommand::Stand);
  rig.request(ModeRequest::Walk);  // walk or trot: the robot's own trot
  rig.run(1.0);
  EXPECT_EQ(rig.c->mode(), ControlMode::Trot);
  EXPECT_EQ(rig.cmd.mode, SportCommand::Walk);
  EXPECT_TRUE(rig.out.telemetry.twist_cmd.isApprox(rig.settings.constant_velocity));
  EXPECT_DOUBLE_EQ(rig.cmd.twist[2], rig.settings.constant_velocity[2]);
  const Eigen::Vector3d before = rig.robot.s.position;
  rig.run(1.0);
  EXPECT_NEAR((rig.robot.s.position - before).head<2>().norm(), std::hypot(0.2, 0.05), 0.01);
  rig.request(ModeRequest::Stand);  // stop: zero velocity for stop_time, then the stand
  rig.run(0.5 * rig.high.stop_time);
  EXPECT_EQ(rig.c->mode(), ControlMode::Trot);
  EXPECT_TRUE(rig.c->stopping());
  EXPECT_EQ(rig.cmd.mode, SportCommand::Walk);
  EXPECT_TRUE(rig.cmd.twist.isZero());
  rig.run(0.5 * rig.high.stop_time + 0.01);
  EXPECT_EQ(rig.c->mode(), ControlMode::Stand);
  EXPECT_EQ(rig.cmd.mode, SportCommand::Stand);
  rig.request(ModeRequest::LieDown);
  rig.run(0.5);
  EXPECT_EQ(rig.cmd.mode, SportCommand::StandDown);
  rig.run(rig.high.stand_down_time);
  EXPECT_EQ(rig.c->mode(), ControlMode::Passive);
  EXPECT_EQ(rig.cmd.mode, SportCommand::StandDown);  // lying: held down, not idle
  rig.request(ModeRequest::EStop);
  rig.run(0.1);
  EXPECT_EQ(rig.c->mode(), ControlMode::Damping);
  EXPECT_EQ(rig.cmd.mode, SportCommand::Damping);
  rig.request(ModeRequest::Resume);
  rig.run(0.1);
  EXPECT_EQ(rig.c->mode(), ControlMode::Passive);
  EXPECT_EQ(rig.cmd.mode, SportCommand::StandDown);
}

TEST(HighLevelController, AStaleStateStopsTheWalkThenStands) {
  for (const HighLevelFault fault : {HighLevelFault::StaleState, HighLevelFault::LinkLost}) {
    HighRig rig;
    rig.request(ModeRequest::Stand);
    rig.run(rig.high.stand_up_time + 0.1);
    rig.request(ModeRequest::Trot);
    rig.run(1.0);
    ASSERT_EQ(rig.c->mode(), ControlMode::Trot);
    rig.robot.s.fault = fault;
    rig.robot.s.state_age = 0.15;
    rig.tick();
    EXPECT_NE(rig.codes.find(high_level_fault_name(fault)), std::string::npos) << rig.codes;
    EXPECT_EQ(rig.cmd.mode, SportCommand::Walk);
    EXPECT_TRUE(rig.cmd.twist.isZero()) << "the stop is immediate";
    EXPECT_FALSE(rig.c->estimate().valid);
    rig.run(rig.high.stop_time + 0.01);
    EXPECT_EQ(rig.c->mode(), ControlMode::Stand);
    EXPECT_EQ(rig.cmd.mode, SportCommand::Stand);
    rig.request(ModeRequest::Trot);  // no walk on a state that cannot be trusted
    rig.run(0.1);
    EXPECT_EQ(rig.c->mode(), ControlMode::Stand);
    rig.robot.s.fault = HighLevelFault::None;
    rig.run(0.1);
    EXPECT_NE(rig.codes.find("state "), std::string::npos) << rig.codes;
    EXPECT_EQ(rig.c->mode(), ControlMode::Stand) << "fresh again, the robot stays standing";
    rig.request(ModeRequest::Trot);
    rig.run(0.1);
    EXPECT_EQ(rig.c->mode(), ControlMode::Trot);
  }
}

TEST(HighLevelController, ATwistAtTheLimitsIsNoFaultWhateverTheTrunkDoes) {
  // (0, -v_y max, omega max): the robot frame's twist is at the limits; the trunk's lateral speed is
  // |v_y| + omega r_x, beyond safety.max_velocity's v_y: no fault (the limits are the robot frame's).
  HighRig rig;
  const Eigen::Vector3d& lim = rig.settings.safety.max_velocity;
  rig.settings.constant_velocity = Eigen::Vector3d(0.0, -lim[1], lim[2]);
  rig.c = std::make_unique<HighLevelController>(rig.settings, rig.high,
                                                robot_frame_point(*config().model, rig.settings));
  rig.request(ModeRequest::Stand);
  rig.run(rig.high.stand_up_time + 0.1);
  rig.request(ModeRequest::Trot);
  rig.run(2.0);
  EXPECT_EQ(rig.c->mode(), ControlMode::Trot) << rig.codes;
  EXPECT_GT(std::abs(rig.cmd.twist[1]), lim[1] + 0.1) << rig.cmd.twist.transpose();
  EXPECT_EQ(rig.codes.find("unsafe_command"), std::string::npos) << rig.codes;
}

TEST(HighLevelController, PathFollowerTracksTheLemniscateOnAnIdealSportMode) {
  // The configured path (the paper's lemniscate, 2 m at 15 deg/s) through Eq. 43-47 on a robot that
  // does the commanded twist: what is left is the body controller's own error.
  HighRig rig(VelocitySource::Path);
  rig.request(ModeRequest::Stand);
  rig.run(rig.high.stand_up_time + 0.1);
  rig.request(ModeRequest::Trot);
  double sq = 0.0, worst = 0.0;
  long n = 0;
  const double loop = 2 * M_PI / rig.settings.path.p1;  // one loop [s]
  for (long k = 0; k < std::lround(loop / kDt); ++k) {
    rig.tick();
    const Telemetry& tel = rig.out.telemetry;
    ASSERT_EQ(tel.mode, ControlMode::Trot) << rig.codes;
    if (rig.t > 5.0) {
      const double e = (tel.ref_position - Eigen::Vector2d(tel.x, tel.y)).norm();
      sq += e * e;
      worst = std::max(worst, e);
      ++n;
    }
  }
  const double rms = std::sqrt(sq / n);
  std::printf("[high level] ideal sport mode, lemniscate %.1f s: RMS path error %.4f m, max %.4f m\n", loop,
              rms, worst);
  EXPECT_LT(rms, 0.005);
  EXPECT_LT(worst, 0.01);
}

TEST(HighLevelController, NonFiniteOdometryIsNoPose) {
  HighRig rig(VelocitySource::Path);
  rig.request(ModeRequest::Stand);
  rig.run(rig.high.stand_up_time + 0.1);
  rig.request(ModeRequest::Trot);
  rig.run(0.5);
  rig.robot.s.position.x() = NAN;
  rig.tick();
  EXPECT_FALSE(rig.c->estimate().valid);
  EXPECT_EQ(rig.c->estimate().status, EstimateStatus::BadInput);
  EXPECT_TRUE(rig.cmd.twist.allFinite());
  rig.robot.s.position.x() = NAN;  // the ideal robot integrates NaN on: it stays unknown
  rig.run(2.0);
  EXPECT_EQ(rig.c->mode(), ControlMode::Stand) << rig.codes;  // the path follower stops without a pose
  EXPECT_NE(rig.codes.find("no_pose"), std::string::npos) << rig.codes;
}

TEST(HighLevelController, StepDoesNotAllocate) {
  HighRig rig(VelocitySource::Path);
  rig.request(ModeRequest::Stand);
  rig.run(rig.high.stand_up_time + 0.1);
  rig.request(ModeRequest::Trot);
  rig.run(0.1);
  rig.step_allocations = 0;
  rig.run(5.0);
  EXPECT_EQ(rig.step_allocations, 0) << "walking";
  rig.robot.s.fault = HighLevelFault::StaleState;  // an event, the stop, the stand
  rig.run(2.0);
  rig.robot.s.fault = HighLevelFault::None;
  rig.request(ModeRequest::EStop);
  rig.run(0.1);
  EXPECT_EQ(rig.step_allocations, 0) << "faults, stops, mode changes";
  EXPECT_GE(rig.codes.size(), 20u) << rig.codes;
}

TEST(Go1HighBackend, CommandsBecomeTheSportModesHighCmd) {
  struct Case {
    SportCommand mode;
    Go1HighMode wire;
  };
  for (const Case& k :
       {Case{SportCommand::Idle, Go1HighMode::Idle}, Case{SportCommand::StandUp, Go1HighMode::StandUp},
        Case{SportCommand::Stand, Go1HighMode::ForceStand},
        Case{SportCommand::StandDown, Go1HighMode::StandDown},
        Case{SportCommand::Damping, Go1HighMode::Damping}}) {
    HighLevelCommand c;
    c.mode = k.mode;
    c.twist = Eigen::Vector3d(0.3, 0.1, 0.2);  // ignored outside the walk
    const Go1HighCmd h = Go1HighBackend::high_cmd(c);
    EXPECT_EQ(h.mode, static_cast<uint8_t>(k.wire)) << sport_command_name(k.mode);
    EXPECT_EQ(h.velocity[0], 0.0f);
    EXPECT_EQ(h.yawSpeed, 0.0f);
    EXPECT_EQ(h.levelFlag, kHighLevel);
  }
  HighLevelCommand walk;
  walk.mode = SportCommand::Walk;
  walk.twist = Eigen::Vector3d(0.25, -0.1, 0.5);
  bool clamped = true;
  Go1HighCmd h = Go1HighBackend::high_cmd(walk, &clamped);
  EXPECT_FALSE(clamped);
  EXPECT_EQ(h.mode, 2);
  EXPECT_EQ(h.gaitType, 1);  // trot
  EXPECT_EQ(h.velocity[0], 0.25f);
  EXPECT_EQ(h.velocity[1], -0.1f);
  EXPECT_EQ(h.yawSpeed, 0.5f);
  walk.twist = Eigen::Vector3d(2.0, -3.0, NAN);  // beyond the sport mode's trot ranges
  h = Go1HighBackend::high_cmd(walk, &clamped);
  EXPECT_TRUE(clamped);
  EXPECT_EQ(h.velocity[0], Go1HighRanges::kVxMax);
  EXPECT_EQ(h.velocity[1], -Go1HighRanges::kVyMax);
  EXPECT_EQ(h.yawSpeed, 0.0f);
  // On the wire: decoded back by the robot's side of the codec.
  uint8_t bytes[kHighCmdLength];
  ASSERT_EQ(encode_high_cmd(h, bytes), kHighCmdLength);
  Go1HighCmd back;
  ASSERT_EQ(decode_high_cmd(bytes, sizeof(bytes), back), WireStatus::Ok);
  EXPECT_EQ(back.mode, 2);
  EXPECT_EQ(back.velocity[0], Go1HighRanges::kVxMax);
}
