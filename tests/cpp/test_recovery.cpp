// The recovery features (control/recovery.*, ours): Eq. R1 turns the foot references against the
// trunk's tilt, Eq. R2 moves a swing foot's landing point by the velocity error and holds it
// through the stance, Eq. R3 raises the step height by a clearance, ramped; each off (or enabled:
// false) leaves the references and the step height as the gait planned them.
#include <gtest/gtest.h>

#include <cmath>

#include "control/recovery.hpp"

using namespace quadctl;

namespace {

RecoverySettings settings() {
  RecoverySettings s;
  s.enabled = true;
  s.attitude_hold = true;
  s.attitude_gain = 1.0;
  s.attitude_limit = 0.2;
  s.step_placement = true;
  s.placement_gain = 0.1;
  s.placement_limit = 0.05;
  s.placement_decided_at = 1.0;  // Eq. R2 alone; Eq. R2a has its own test
  s.swing_clearance = 0.04;
  return s;
}

FootReferences stance() {  // FR, FL, RR, RL at the nominal stance (trunk frame)
  FootReferences r;
  const double x[4] = {0.19, 0.19, -0.19, -0.19}, y[4] = {-0.13, 0.13, -0.13, 0.13};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    r.position[leg] = Vector3(x[leg], y[leg], -0.3);
    r.velocity[leg] = Vector3(0.1, 0.0, 0.0);
    r.acceleration[leg].setZero();
  }
  return r;
}

const std::array<double, kNumLegs> kAllStance = {0.5, 0.5, 0.5, 0.5};
const std::array<double, kNumLegs> kFullSupport = {1.0, 1.0, 1.0, 1.0};
const Eigen::Vector2d kNoError = Eigen::Vector2d::Zero();
constexpr double kOccupancy = 0.8;

}  // namespace

TEST(Recovery, OffLeavesTheReferencesAsPlanned) {
  RecoverySettings s = settings();
  s.enabled = false;
  Recovery r(s);
  FootReferences ref = stance();
  r.apply(0.3, -0.2, Eigen::Vector2d(0.2, 0.1), {0.0, 0.5, 0.5, 0.0}, kOccupancy, 1.0, true, kFullSupport, ref);
  const FootReferences planned = stance();
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(ref.position[leg], planned.position[leg]);

  s.enabled = true;
  s.attitude_hold = false;
  s.step_placement = false;
  Recovery none(s);
  none.apply(0.3, -0.2, Eigen::Vector2d(0.2, 0.1), {0.0, 0.5, 0.5, 0.0}, kOccupancy, 1.0, true, kFullSupport, ref);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(ref.position[leg], planned.position[leg]);
}

// Eq. R1: nose up (pitch < 0) shortens the front legs and lengthens the rear ones; left side up
// (roll > 0) shortens the left legs. Each leg's length to the trunk origin is kept (a rotation).
TEST(Recovery, AttitudeHoldTurnsTheFeetAgainstTheTilt) {
  RecoverySettings s = settings();
  s.step_placement = false;
  Recovery r(s);
  FootReferences ref = stance();
  r.apply(0.0, -0.1, kNoError, kAllStance, kOccupancy, 1.0, true, kFullSupport, ref);
  const FootReferences p = stance();
  EXPECT_GT(ref.position[FR].z(), p.position[FR].z() + 0.015);  // 0.19 sin 0.1 = 0.019
  EXPECT_GT(ref.position[FL].z(), p.position[FL].z() + 0.015);
  EXPECT_LT(ref.position[RR].z(), p.position[RR].z() - 0.015);
  EXPECT_LT(ref.position[RL].z(), p.position[RL].z() - 0.015);
  for (int leg = 0; leg < kNumLegs; ++leg)
    EXPECT_NEAR(ref.position[leg].norm(), p.position[leg].norm(), 1e-12);
  EXPECT_NEAR(r.attitude_correction().y(), -0.1, 1e-15);

  ref = stance();
  r.apply(0.1, 0.0, kNoError, kAllStance, kOccupancy, 1.0, true, kFullSupport, ref);
  EXPECT_GT(ref.position[FL].z(), p.position[FL].z() + 0.01);  // 0.13 sin 0.1 = 0.013
  EXPECT_GT(ref.position[RL].z(), p.position[RL].z() + 0.01);
  EXPECT_LT(ref.position[FR].z(), p.position[FR].z() - 0.01);
  EXPECT_LT(ref.position[RR].z(), p.position[RR].z() - 0.01);
  // the velocity turned with the position
  EXPECT_NEAR(ref.velocity[FR].norm(), 0.1, 1e-12);

  // clamped at attitude_limit, scaled by the gait's blend
  ref = stance();
  r.apply(0.5, -0.5, kNoError, kAllStance, kOccupancy, 0.5, true, kFullSupport, ref);
  EXPECT_NEAR(r.attitude_correction().x(), 0.1, 1e-15);
  EXPECT_NEAR(r.attitude_correction().y(), -0.1, 1e-15);
}

// Eq. R2: a swing foot lands k_r (v - v_planned) further (clamped), blended in over the swing;
// the stance keeps the offset it touched down with, whatever the error does meanwhile.
TEST(Recovery, StepPlacementMovesTheLandingPointAndHoldsIt) {
  RecoverySettings s = settings();
  s.attitude_hold = false;
  Recovery r(s);
  const Eigen::Vector2d error(0.2, -0.1);  // too fast and drifting right
  // FR and RL swing (lift-off at s = 0.9, touchdown at s = 0.1), FL and RR in stance.
  auto at = [&](double s_swing, const Eigen::Vector2d& e) {
    FootReferences ref = stance();
    r.apply(0.0, 0.0, e, {s_swing, 0.5, 0.5, s_swing}, kOccupancy, 1.0, true, kFullSupport, ref);
    return ref;
  };
  FootReferences ref = at(0.9, error);  // lift-off: nothing yet
  EXPECT_NEAR(ref.position[FR].x(), 0.19, 1e-9);
  ref = at(0.0, error);  // mid-swing: half of it (minimum-jerk)
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + 0.5 * 0.02, 1e-9);
  EXPECT_NEAR(ref.position[FR].y(), -0.13 - 0.5 * 0.01, 1e-9);
  ref = at(0.0999, error);  // just before touchdown: all of it
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + 0.02, 1e-6);
  EXPECT_NEAR(ref.position[RL].y(), 0.13 - 0.01, 1e-6);
  // the stance legs never moved
  EXPECT_NEAR(ref.position[FL].x(), 0.19, 1e-12);
  EXPECT_NEAR(ref.position[RR].y(), -0.13, 1e-12);
  // in stance the offset is held, whatever the error is now
  ref = at(0.3, Eigen::Vector2d(-0.3, 0.3));
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + 0.02, 1e-6);
  EXPECT_NEAR(ref.position[FR].y(), -0.13 - 0.01, 1e-6);
  // clamped at placement_limit; no valid error: the offsets held
  ref = at(0.0999, Eigen::Vector2d(2.0, -2.0));
  ref = at(0.0999, Eigen::Vector2d(2.0, -2.0));
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + 0.05, 1e-6);
  EXPECT_NEAR(ref.position[FR].y(), -0.13 - 0.05, 1e-6);
  ref = at(0.0999, Eigen::Vector2d::Constant(NAN));
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + 0.05, 1e-6);
  EXPECT_TRUE(ref.position[FR].allFinite());
  r.reset();
  ref = at(0.5, error);
  EXPECT_NEAR(ref.position[FR].x(), 0.19, 1e-12);
}

// Eq. R2a: stepping in place, from the swing's progress placement_decided_at on, the landing point
// stays as decided: an error that comes later (in the last fifth of the swing by default) does not
// move it, the rest of the swing still carries the foot all the way there; the next swing decides
// again. Walking (a linear command), or at 1, the landing point follows the error until touchdown
// (Eq. R2 alone).
TEST(Recovery, StepPlacementIsDecidedBeforeTouchdown) {
  RecoverySettings s = settings();
  s.attitude_hold = false;
  s.placement_decided_at = 0.8;
  Recovery r(s);
  // FR and RL swing from s = 0.9 (lift-off) to 0.1 (touchdown): progress (s - 0.9) mod 1 / 0.2
  bool in_place = true;
  auto at = [&](Recovery& rec, double s_swing, const Eigen::Vector2d& e) {
    FootReferences ref = stance();
    rec.apply(0.0, 0.0, e, {s_swing, 0.5, 0.5, s_swing}, kOccupancy, 1.0, in_place, kFullSupport, ref);
    return ref;
  };
  at(r, 0.9, Eigen::Vector2d(0.2, 0.0));
  FootReferences ref = at(r, 0.05, Eigen::Vector2d(0.2, 0.0));  // progress 0.75: still deciding
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + smoothstep(0.75) * 0.02, 1e-9);
  // progress 0.85 and on: a new error (the other way) does not move the landing point ...
  ref = at(r, 0.07, Eigen::Vector2d(-0.3, 0.3));
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + smoothstep(0.85) * 0.02, 1e-9);
  EXPECT_NEAR(ref.position[FR].y(), -0.13, 1e-9);
  ref = at(r, 0.0999, Eigen::Vector2d(-0.3, 0.3));  // ... and the foot lands where it was decided
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + 0.02, 1e-6);
  EXPECT_NEAR(ref.position[RL].y(), 0.13, 1e-6);
  ref = at(r, 0.3, Eigen::Vector2d(-0.3, 0.3));  // held through the stance
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + 0.02, 1e-6);
  // the next swing decides anew: it starts from the held offset towards the new error
  at(r, 0.9, Eigen::Vector2d(-0.3, 0.3));
  ref = at(r, 0.0, Eigen::Vector2d(-0.3, 0.3));
  EXPECT_NEAR(ref.position[FR].x(), 0.19 + 0.02 + 0.5 * (-0.03 - 0.02), 1e-9);
  EXPECT_NEAR(ref.position[FR].y(), -0.13 + 0.5 * 0.03, 1e-9);
  // walking (a linear command), or 1: the late error moves the landing point until touchdown
  in_place = false;
  Recovery walking(s);
  at(walking, 0.9, Eigen::Vector2d(0.2, 0.0));
  at(walking, 0.05, Eigen::Vector2d(0.2, 0.0));
  ref = at(walking, 0.0999, Eigen::Vector2d(-0.3, 0.3));
  EXPECT_NEAR(ref.position[FR].x(), 0.19 - 0.03, 1e-6);
  in_place = true;
  s.placement_decided_at = 1.0;
  Recovery late(s);
  at(late, 0.9, Eigen::Vector2d(0.2, 0.0));
  at(late, 0.05, Eigen::Vector2d(0.2, 0.0));
  ref = at(late, 0.0999, Eigen::Vector2d(-0.3, 0.3));
  EXPECT_NEAR(ref.position[FR].x(), 0.19 - 0.03, 1e-6);
  EXPECT_NEAR(ref.position[FR].y(), -0.13 + 0.03, 1e-6);
}

// Eq. R3: h + the clearance while active, reached at swing_clearance / ramp_time per second and
// left the same way; off (or enabled: false) the step height is h itself.
TEST(Recovery, SwingClearanceRampsInAndOut) {
  RecoverySettings s = settings();
  Recovery r(s);
  EXPECT_NEAR(r.step_height(0.06, true, 0.1, 0.5), 0.06 + 0.008, 1e-15);
  for (int i = 0; i < 10; ++i) r.step_height(0.06, true, 0.1, 0.5);
  EXPECT_NEAR(r.step_height(0.06, true, 0.1, 0.5), 0.10, 1e-15);
  r.reset();  // a gait start keeps it (it ramps, never jumps)
  EXPECT_NEAR(r.clearance(), 0.04, 1e-15);
  EXPECT_NEAR(r.step_height(0.06, false, 0.1, 0.5), 0.06 + 0.032, 1e-15);
  for (int i = 0; i < 10; ++i) r.step_height(0.06, false, 0.1, 0.5);
  EXPECT_EQ(r.step_height(0.06, false, 0.1, 0.5), 0.06);  // bit for bit h
  s.enabled = false;
  Recovery off(s);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(off.step_height(0.06, true, 0.1, 0.5), 0.06);
  s.enabled = true;
  s.swing_clearance = 0.0;
  Recovery none(s);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(none.step_height(0.06, true, 0.1, 0.5), 0.06);
}
