// LegInertialOdometry on synthetic inputs where the answer is known: a robot standing still with a
// biased gyro, each validity reason, the contact thresholds, and no allocation per update. (The
// closed-loop figures against MuJoCo's ground truth are in test_estimator_accuracy.cpp.)
#include <gtest/gtest.h>

#include <cmath>

#include "app/allocation_counter.hpp"
#include "controller_rig.hpp"
#include "estimation/leg_inertial_odometry.hpp"

using namespace quadctl;

namespace {

const EstimatorSettings& settings() { return test::config().controller.estimator; }

// The robot standing still at its nominal stance (feet 0.30 m below the trunk), level, heading
// `yaw`; the gyro reads `bias`; foot force 300 counts loaded.
RobotState standing_state(const Eigen::Vector3d& bias = Eigen::Vector3d::Zero(), double yaw = 0.0) {
  RobotState s;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const IkResult ik =
        leg_inverse_kinematics(test::model().legs[leg], nominal_foot_position(test::model().legs[leg], 0.30));
    EXPECT_EQ(ik.status, IkStatus::Ok);
    for (int j = 0; j < kJointsPerLeg; ++j) s.q[3 * leg + j] = ik.q[j];
    s.foot_force[leg] = 300.0;
  }
  s.imu.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  s.imu.gyro = bias;
  s.imu.accelerometer = Eigen::Vector3d(0.0, 0.0, 9.81);  // specific force of a body at rest
  return s;
}

LegContacts standing_contacts() {
  LegContacts c;
  c.standing = true;
  c.planned_weight.fill(1.0);
  return c;
}

}  // namespace

TEST(LegInertialOdometry, StandingStillFindsTheGyroBiasAndHoldsThePose) {
  LegInertialOdometry est(test::model(), settings());
  const Eigen::Vector3d bias(0.01, -0.02, 0.005);
  const RobotState s = standing_state(bias, 0.4);
  const LegContacts c = standing_contacts();
  BodyEstimate e;
  for (int k = 0; k < 5000; ++k) est.update(s, c, k == 0 ? 0.0 : 0.001, e);
  ASSERT_TRUE(e.valid) << estimate_status_name(e.status);
  EXPECT_NEAR((e.gyro_bias - bias).norm(), 0.0, 1e-12);
  EXPECT_NEAR(est.still_time(), 4.999, 1e-9);
  // The first tick integrates the raw gyro (the bias not yet known): yaw moves by at most that.
  EXPECT_NEAR(e.yaw, 0.4, 1e-4);
  EXPECT_NEAR(e.position.x(), 0.0, 1e-6);
  EXPECT_NEAR(e.position.y(), 0.0, 1e-6);
  EXPECT_NEAR(e.position.z(), 0.30 + settings().foot_radius, 1e-6);  // feet 0.30 below, on z = 0
  EXPECT_LT(e.linear_velocity.norm(), 1e-6);
  EXPECT_NEAR((e.angular_velocity).norm(), 0.0, 1e-12);
  for (double p : e.contact_probability) EXPECT_GT(p, 0.9);
}

// Issue 29 (estimator.yaw_from_legs): the gyro's z bias moves after the still time (0.005 ->
// 0.008 rad/s) while the robot "walks" in place, its diagonal pairs taking turns in stance every
// 0.4 s (the other pair unloaded, planned in swing). The feet do not turn, so the stance compass
// holds the yaw and finds the new bias; without it the yaw drifts at the bias left (0.06 rad in 20 s).
TEST(LegInertialOdometry, StanceFeetHoldTheYawWhenTheGyroBiasMoves) {
  for (bool from_legs : {false, true}) {
    EstimatorSettings st = settings();
    st.yaw_from_legs = from_legs;
    st.gyro_bias_walk = 1e-3;  // a gyro whose bias may well move this much (the Go1's: 2e-5)
    LegInertialOdometry est(test::model(), st);
    RobotState s = standing_state(Eigen::Vector3d(0.0, 0.0, 0.005), 0.4);
    LegContacts c = standing_contacts();
    BodyEstimate e;
    long k = 0;
    for (; k < 5000; ++k) est.update(s, c, k == 0 ? 0.0 : 0.001, e);  // still: the bias 0.005
    s.imu.gyro.z() = 0.008;
    c.standing = false;
    for (int n = 0; n < 20000; ++n, ++k) {
      const bool a = (n / 400) % 2 == 0;  // FR + RL down, else FL + RR
      for (int leg = 0; leg < kNumLegs; ++leg) {
        const bool down = (leg == FR || leg == RL) == a;
        c.planned_weight[leg] = down ? 1.0 : 0.0;
        s.foot_force[leg] = down ? 300.0 : 0.0;
      }
      est.update(s, c, 0.001, e);
    }
    ASSERT_TRUE(e.valid) << estimate_status_name(e.status);
    if (from_legs) {
      EXPECT_GT(est.compass().intervals(), 40);
      EXPECT_NEAR(e.yaw, 0.4, 0.005);
      EXPECT_NEAR(e.gyro_bias.z(), 0.008, 0.0005);
    } else {
      EXPECT_NEAR(e.yaw, 0.4 + 0.003 * 20.0, 0.005);  // the bias left, integrated
      EXPECT_NEAR(e.gyro_bias.z(), 0.005, 1e-9);
    }
  }
}

TEST(LegInertialOdometry, EachReasonForAnInvalidEstimate) {
  const RobotState still = standing_state();
  const LegContacts c = standing_contacts();
  BodyEstimate e;
  {  // a NaN reading: bad_input, and the state is left as it was
    LegInertialOdometry est(test::model(), settings());
    est.update(still, c, 0.0, e);
    RobotState bad = still;
    bad.imu.gyro.x() = NAN;
    est.update(bad, c, 0.001, e);
    EXPECT_FALSE(e.valid);
    EXPECT_EQ(e.status, EstimateStatus::BadInput);
    est.update(still, c, 0.001, e);
    EXPECT_TRUE(e.valid);
  }
  {  // every joint spinning the feet backwards at speed while the plan says stance: the stance
     // feet say the trunk moves at several m/s
    LegInertialOdometry est(test::model(), settings());
    est.update(still, c, 0.0, e);
    RobotState fast = still;
    LegContacts walking = c;
    walking.standing = false;
    for (int leg = 0; leg < kNumLegs; ++leg) fast.dq[3 * leg + 1] = 20.0;  // thigh
    for (int k = 0; k < 200; ++k) est.update(fast, walking, 0.001, e);
    EXPECT_FALSE(e.valid);
    EXPECT_TRUE(e.status == EstimateStatus::ImplausibleVelocity ||
                e.status == EstimateStatus::InconsistentKinematics)
        << estimate_status_name(e.status);
    // still again: the velocity is known to be zero and the estimate valid again
    for (int k = 0; k < 10; ++k) est.update(still, c, 0.001, e);
    EXPECT_TRUE(e.valid) << estimate_status_name(e.status);
    EXPECT_LT(e.linear_velocity.norm(), 0.05);
  }
  {  // the front legs say forward, the rear legs backward: inconsistent_kinematics within ~1 s
    LegInertialOdometry est(test::model(), settings());
    est.update(still, c, 0.0, e);
    RobotState torn = still;
    LegContacts walking = c;
    walking.standing = false;
    torn.dq[3 * FR + 1] = torn.dq[3 * FL + 1] = 1.5;
    torn.dq[3 * RR + 1] = torn.dq[3 * RL + 1] = -1.5;
    int k = 0;
    for (; k < 3000 && e.status != EstimateStatus::InconsistentKinematics; ++k)
      est.update(torn, walking, 0.001, e);
    EXPECT_EQ(e.status, EstimateStatus::InconsistentKinematics);
    EXPECT_GT(k, 900);  // the NIS must stay high for 1 s
    EXPECT_FALSE(e.valid);
  }
  {  // no foot trusted (each cue says swing) with a swing noise that makes them worthless:
     // the velocity's uncertainty grows past its limit -> no_contact
    EstimatorSettings loose = settings();
    loose.swing_noise_scale = 1e9;
    LegInertialOdometry est(test::model(), loose);
    LegContacts air;
    air.planned_weight.fill(0.0);
    RobotState lifted = still;
    lifted.foot_force.fill(0.0);
    int k = 0;
    for (; k < 10000 && e.status != EstimateStatus::NoContact; ++k)
      est.update(lifted, air, k ? 0.001 : 0.0, e);
    EXPECT_EQ(e.status, EstimateStatus::NoContact);
    EXPECT_FALSE(e.valid);
  }
}

TEST(ContactEstimator, ThresholdsCalibrateFromStandingAndTheFirstSwing) {
  ContactEstimator ce;
  LegContacts stand = standing_contacts();
  std::array<double, kNumLegs> force{300.0, 320.0, 280.0, 310.0}, height{}, speed{}, p{};
  for (int k = 0; k < 2000; ++k) {
    std::array<double, kNumLegs> f = force;
    for (int leg = 0; leg < kNumLegs; ++leg) f[leg] += (k % 2 ? 1.0 : -1.0);  // +-1 count of noise
    ce.update(f, stand, height, speed, 0.001, p);
  }
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_FALSE(ce.calibrated(leg)) << "no unloaded level yet";
  // one swing per leg reads its offset (20 counts)
  LegContacts swing;
  swing.planned_weight.fill(0.0);
  const std::array<double, kNumLegs> air{20.0, 20.0, 20.0, 20.0}, high{0.05, 0.05, 0.05, 0.05},
      moving{0.5, 0.5, 0.5, 0.5};
  ce.update(air, swing, high, moving, 0.001, p);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    ASSERT_TRUE(ce.calibrated(leg));
    EXPECT_NEAR(ce.threshold(leg), 20.0 + settings().contact.force_threshold_fraction * (force[leg] - 20.0),
                1.0);
    EXPECT_LT(p[leg], 0.01);  // every cue says swing
  }
  // the force alone against the plan: a foot loaded in its planned swing, on the ground
  ce.update(force, swing, height, speed, 0.001, p);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_GT(p[leg], 0.9);
}

TEST(LegInertialOdometry, UpdateDoesNotAllocate) {
  LegInertialOdometry est(test::model(), settings());
  const RobotState s = standing_state(Eigen::Vector3d(0.001, 0, 0));
  const LegContacts c = standing_contacts();
  BodyEstimate e;
  est.update(s, c, 0.0, e);
  const long before = thread_allocations();
  for (int k = 0; k < 1000; ++k) est.update(s, c, 0.001, e);
  EXPECT_EQ(thread_allocations() - before, 0);
}

// Issue 29 (estimator.contact_edge_trust): at rest on four loaded feet, one leg in its planned
// touchdown ramp (support weight 0.8) reports its foot sliding back under the trunk at 0.1 m/s
// (a skidding foot: the body would seem to move forward). Trusted as any stance leg, it drags the
// velocity estimate; with the edge trust its word counts 1 + 100 x 0.2 times less (measured:
// 6.0 mm/s -> 0.3 mm/s). The contact probability is the same: only the trust changes.
TEST(LegInertialOdometry, ALegInItsTouchdownRampIsTrustedLess) {
  double drift[2] = {0.0, 0.0}, contact[2] = {0.0, 0.0};
  for (int on = 0; on < 2; ++on) {
    EstimatorSettings st = settings();
    st.contact_edge_trust = on ? 100.0 : 0.0;
    LegInertialOdometry est(test::model(), st);
    RobotState s = standing_state();
    LegContacts c = standing_contacts();
    BodyEstimate e;
    long k = 0;
    for (; k < 3000; ++k) est.update(s, c, k == 0 ? 0.0 : 0.001, e);
    c.standing = false;
    c.planned_weight[FR] = 0.8;
    LegWorkspace ws;
    const LegVector q(s.q[0], s.q[1], s.q[2]);
    leg_jacobian(test::model().legs[FR], q, ws);
    const LegVector dq = ws.J.inverse() * Eigen::Vector3d(-0.1, 0.0, 0.0);  // the foot moves back
    for (int j = 0; j < 3; ++j) s.dq[j] = dq[j];
    for (int n = 0; n < 50; ++n, ++k) est.update(s, c, 0.001, e);  // 50 ms: a touchdown ramp
    ASSERT_TRUE(e.valid) << estimate_status_name(e.status);
    drift[on] = e.linear_velocity.x();
    contact[on] = e.contact_probability[FR];
  }
  EXPECT_EQ(contact[0], contact[1]);
  EXPECT_GT(drift[0], 0.003) << "the skidding leg, trusted, moves the estimate";
  EXPECT_LT(std::abs(drift[1]), 0.2 * drift[0]) << "in its ramp it counts less";
}
