// The controller's safety checks before the step, at their edges (issue 17, items 1 and 4),
// through QuadrupedController::step and its public outputs only (mode(), the status events, the
// damping flag, the telemetry):
//   - the fall check: |roll| or |pitch| of the IMU's orientation beyond safety.max_tilt ->
//     Damping, code "fall"; each axis alone, both signs, just below and just past the threshold,
//     in every mode that drives the legs (stand-up, stand, walk, trot, lie-down), never in passive;
//   - the measured joint-limit check: a joint angle more than safety.joint_limit_margin past its
//     URDF limit -> Damping, code "joint_limit"; every joint of every leg, lower and upper limit,
//     just inside and just past the margin, in every mode that drives the legs, never in passive.
// The robot is the kinematic fake of test_controller.cpp (each joint goes where it was commanded).
// One tick carries the disturbance (a tilt, a joint pushed past its limit); the other checks of the
// step (sane state, reachable references, finite commands within the limits) stay quiet, so the
// fault seen is the one under test.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "app/config.hpp"
#include "control/quadruped_controller.hpp"
#include "controller_rig.hpp"

using namespace quadctl;
using quadctl::test::kDt;
using quadctl::test::model;
using quadctl::test::Rig;

namespace {

// Past/inside the edge by this much: far above the rounding of the checks' arithmetic (1e-15),
// far below any margin a change to the check would add.
constexpr double kEps = 1e-6;

Eigen::Quaterniond tilt(int axis, double angle) {  // body -> world, about the trunk's x (roll) or y (pitch)
  return Eigen::Quaterniond(
      Eigen::AngleAxisd(angle, axis == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()));
}
const char* kAxis[2] = {"roll", "pitch"};

class LoadedMode : public ::testing::TestWithParam<ControlMode> {};

std::string param_name(const ::testing::TestParamInfo<ControlMode>& info) {
  return control_mode_name(info.param);
}

}  // namespace

// Item 1: roll alone or pitch alone, to one side: max_tilt - eps is no fall, max_tilt + eps is.
// (A helper: an ASSERT ends this case only, the others still run and report.)
namespace {
void check_fall_edge(ControlMode mode, int axis, double sign) {
  SCOPED_TRACE(std::string(control_mode_name(mode)) + ", " + kAxis[axis] + (sign > 0 ? " +" : " -"));
  Rig r(mode);
  ASSERT_EQ(r.c->mode(), mode);
  const double max_tilt = r.settings.safety.max_tilt;
  ASSERT_GT(max_tilt, 0.1);

  r.state.imu.orientation = tilt(axis, sign * (max_tilt - kEps));
  r.tick();
  // the controller read the tilt about the axis meant, the other axis level
  EXPECT_NEAR(axis == 0 ? r.out.telemetry.roll : r.out.telemetry.pitch, sign * (max_tilt - kEps), 1e-12);
  EXPECT_NEAR(axis == 0 ? r.out.telemetry.pitch : r.out.telemetry.roll, 0.0, 1e-12);
  EXPECT_EQ(r.c->mode(), mode) << "just below max_tilt is no fall";
  EXPECT_EQ(r.codes(Severity::Fault), "");
  EXPECT_FALSE(r.out.commands.damping);

  r.state.imu.orientation = tilt(axis, sign * (max_tilt + kEps));
  r.tick();
  EXPECT_EQ(r.c->mode(), ControlMode::Damping) << "just past max_tilt is a fall";
  EXPECT_EQ(r.codes(Severity::Fault), "fall ");
  const StatusEvent* e = r.event("fall");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->mode, ControlMode::Damping);
  EXPECT_TRUE(r.out.commands.damping);
}
}  // namespace

TEST_P(LoadedMode, FallTripsJustPastMaxTiltOnEitherSideOfRollAndPitch) {
  for (int axis = 0; axis < 2; ++axis)
    for (double sign : {+1.0, -1.0}) check_fall_edge(GetParam(), axis, sign);
}

// Item 4: joint j, one limit (side -1 lower, +1 upper): a measured angle margin - eps past the
// limit is no fault, margin + eps past it is a joint_limit fault naming that joint.
namespace {
void check_joint_limit_edge(ControlMode mode, int j, double side) {
  const int leg = j / kJointsPerLeg, kind = j % kJointsPerLeg;
  const JointLimits& lim = model().legs[leg].limits[kind];
  const std::string joint = model().legs[leg].joint_names[kind];
  SCOPED_TRACE(std::string(control_mode_name(mode)) + ", " + joint + (side < 0 ? " lower" : " upper"));
  Rig r(mode);
  ASSERT_EQ(r.c->mode(), mode);
  const double margin = r.settings.safety.joint_limit_margin;
  ASSERT_GT(margin, 10 * kEps);
  const double limit = side < 0 ? lim.lower : lim.upper;
  const double held = r.state.q[j];  // where the fake robot holds it (within its limits)
  ASSERT_TRUE(held > lim.lower && held < lim.upper) << held;

  r.state.q[j] = limit + side * (margin - kEps);
  r.tick();
  EXPECT_EQ(r.c->mode(), mode) << "just inside the margin is no fault";
  EXPECT_EQ(r.codes(Severity::Fault), "");
  EXPECT_FALSE(r.out.commands.damping);
  EXPECT_EQ(r.out.telemetry.q[j], limit + side * (margin - kEps));  // the angle the check saw

  r.state.q[j] = limit + side * (margin + kEps);
  r.tick();
  EXPECT_EQ(r.c->mode(), ControlMode::Damping) << "just past the margin is a fault";
  EXPECT_EQ(r.codes(Severity::Fault), "joint_limit ");
  const StatusEvent* e = r.event("joint_limit");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->mode, ControlMode::Damping);
  EXPECT_NE(std::string(e->text).find(": " + joint + " at "), std::string::npos)
      << e->text;  // names the joint
  EXPECT_TRUE(r.out.commands.damping);
}
}  // namespace

// every joint (hip, thigh, calf) of every leg (FR, FL, RR, RL), both limits
TEST_P(LoadedMode, JointLimitTripsJustPastTheMarginOnEveryJointAndBothLimits) {
  for (int j = 0; j < kNumJoints; ++j)
    for (double side : {-1.0, +1.0}) check_joint_limit_edge(GetParam(), j, side);
}

// A measured joint speed beyond the URDF velocity limit: its own fault, joint_speed (it was
// reported as unsafe_command before), just past the limit and not at it, either sign.
namespace {
void check_joint_speed_edge(ControlMode mode, int j, double sign) {
  const int leg = j / kJointsPerLeg, kind = j % kJointsPerLeg;
  const double limit = model().legs[leg].limits[kind].velocity;
  const std::string joint = model().legs[leg].joint_names[kind];
  SCOPED_TRACE(std::string(control_mode_name(mode)) + ", " + joint + (sign < 0 ? " -" : " +"));
  Rig r(mode);
  ASSERT_EQ(r.c->mode(), mode);
  r.state.dq[j] = sign * limit;  // at the limit: no fault
  r.tick();
  EXPECT_EQ(r.c->mode(), mode);
  EXPECT_EQ(r.codes(Severity::Fault), "");
  r.state.dq[j] = sign * (limit + kEps);
  r.tick();
  EXPECT_EQ(r.c->mode(), ControlMode::Damping);
  EXPECT_EQ(r.codes(Severity::Fault), "joint_speed ");
  const StatusEvent* e = r.event("joint_speed");
  ASSERT_NE(e, nullptr);
  EXPECT_NE(std::string(e->text).find(": " + joint + " turning at "), std::string::npos) << e->text;
  EXPECT_TRUE(r.out.commands.damping);
}
}  // namespace

TEST_P(LoadedMode, MeasuredJointSpeedPastItsLimitIsAJointSpeedFault) {
  for (int j = 0; j < kNumJoints; ++j)
    for (double sign : {-1.0, +1.0}) check_joint_speed_edge(GetParam(), j, sign);
}

INSTANTIATE_TEST_SUITE_P(ControllerSafety, LoadedMode,
                         ::testing::Values(ControlMode::StandUp, ControlMode::Stand, ControlMode::Walk,
                                           ControlMode::Trot, ControlMode::LieDown),
                         param_name);

// Passive (motors off, the robot lying or carried): neither check applies, however far.
TEST(ControllerSafety, PassiveHasNoFallAndNoJointLimitFault) {
  Rig r(ControlMode::Passive);
  ASSERT_EQ(r.c->mode(), ControlMode::Passive);
  const double max_tilt = r.settings.safety.max_tilt, margin = r.settings.safety.joint_limit_margin;
  for (int axis = 0; axis < 2; ++axis)
    for (double angle : {max_tilt + kEps, -(max_tilt + kEps), 1.5, -1.5}) {
      r.state.imu.orientation = tilt(axis, angle);
      r.tick();
      EXPECT_EQ(r.c->mode(), ControlMode::Passive) << kAxis[axis] << " " << angle;
      EXPECT_EQ(r.codes(Severity::Fault), "") << kAxis[axis] << " " << angle;
    }
  r.state.imu.orientation = Eigen::Quaterniond::Identity();
  const std::vector<double> lying(r.state.q.begin(), r.state.q.end());
  for (int j = 0; j < kNumJoints; ++j) {
    const JointLimits& lim = model().legs[j / kJointsPerLeg].limits[j % kJointsPerLeg];
    for (double q : {lim.lower - margin - kEps, lim.upper + margin + kEps, lim.lower - 3 * margin,
                     lim.upper + 3 * margin}) {
      r.state.q[j] = q;
      r.tick();
      EXPECT_EQ(r.c->mode(), ControlMode::Passive) << model().legs[j / 3].joint_names[j % 3] << " at " << q;
      EXPECT_EQ(r.codes(Severity::Fault), "") << model().legs[j / 3].joint_names[j % 3] << " at " << q;
    }
    r.state.q[j] = lying[j];  // passive: the fake robot does not move it back
  }
}

// A fault the robot backend reports (the Go1 backend's link watchdog and SDK-style safety layer):
// Damping with the fault's name as the code, from every mode including passive; a resume while
// the fault lasts ends in Damping again; once it has cleared, a resume is accepted.
TEST(ControllerSafety, RobotFaultGoesToDampingWithItsNameUntilClearedAndResumed) {
  for (RobotFault fault : {RobotFault::LinkLost, RobotFault::PowerProtect, RobotFault::PositionProtect,
                           RobotFault::MotorOverheat, RobotFault::MotorOff}) {
    for (ControlMode mode : {ControlMode::Passive, ControlMode::Stand, ControlMode::Trot}) {
      SCOPED_TRACE(std::string(robot_fault_name(fault)) + " in " + control_mode_name(mode));
      Rig r(mode);
      ASSERT_EQ(r.c->mode(), mode);
      r.state.fault = fault;
      r.state.fault_joint = fault == RobotFault::MotorOverheat ? 4 : -1;
      r.tick();
      EXPECT_EQ(r.c->mode(), ControlMode::Damping);
      EXPECT_EQ(r.codes(Severity::Fault), std::string(robot_fault_name(fault)) + " ");
      EXPECT_TRUE(r.out.commands.damping);
      const StatusEvent* e = r.event(robot_fault_name(fault));
      ASSERT_NE(e, nullptr);
      if (fault == RobotFault::MotorOverheat) {
        EXPECT_NE(std::string(e->text).find("FL_thigh"), std::string::npos) << e->text;
      }
      r.request(ModeRequest::Resume);  // the fault is still there
      r.tick();
      r.tick();
      EXPECT_EQ(r.c->mode(), ControlMode::Damping);
      EXPECT_TRUE(r.out.commands.damping);
      r.state.fault = RobotFault::None;  // cleared: still damping until a resume
      r.state.fault_joint = -1;
      r.run(0.1);
      EXPECT_EQ(r.c->mode(), ControlMode::Damping);
      r.request(ModeRequest::Resume);
      r.tick();
      EXPECT_NE(r.c->mode(), ControlMode::Damping);
    }
  }
}
