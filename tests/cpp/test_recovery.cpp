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
  r.apply(0.3, -0.2, Eigen::Vector2d(0.2, 0.1), {0.0, 0.5, 0.5, 0.0}, kOccupancy, 1.0, true, kFullSupport,
          ref);
  const FootReferences planned = stance();
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(ref.position[leg], planned.position[leg]);

  s.enabled = true;
  s.attitude_hold = false;
  s.step_placement = false;
  Recovery none(s);
  none.apply(0.3, -0.2, Eigen::Vector2d(0.2, 0.1), {0.0, 0.5, 0.5, 0.0}, kOccupancy, 1.0, true, kFullSupport,
             ref);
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

// Eq. R1a: a swing foot (support weight 0) gets only the height part of Eq. R1's turn, its
// landing point (x, y) stays as planned; a stance foot (weight 1) the whole turn, as Eq. R1 alone;
// a foot in its touchdown ramp (weight 1/2) half the horizontal part.
TEST(Recovery, AttitudeHoldTurnsOnlyTheHeightOfASwingFoot) {
  RecoverySettings s = settings();
  s.step_placement = false;
  Recovery turned(s);
  s.attitude_swing_height_only = true;
  Recovery r(s);
  const std::array<double, kNumLegs> support = {0.0, 1.0, 0.5, 0.0};
  FootReferences whole = stance(), ref = stance();
  turned.apply(0.15, -0.1, kNoError, kAllStance, kOccupancy, 1.0, true, kFullSupport, whole);
  r.apply(0.15, -0.1, kNoError, kAllStance, kOccupancy, 1.0, true, support, ref);
  const FootReferences p = stance();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_NEAR(ref.position[leg].z(), whole.position[leg].z(), 1e-15) << leg;
    EXPECT_NEAR(ref.velocity[leg].z(), whole.velocity[leg].z(), 1e-15) << leg;
    const Eigen::Vector2d planned = p.position[leg].head<2>(), full = whole.position[leg].head<2>();
    EXPECT_NEAR((ref.position[leg].head<2>() - (planned + support[leg] * (full - planned))).norm(), 0.0,
                1e-15)
        << leg;
  }
  // the turn does move a foot sideways (0.3 sin 0.15 = 4.5 cm): what R1a leaves out
  EXPECT_GT(std::abs(whole.position[FR].y() - p.position[FR].y()), 0.04);
  EXPECT_EQ(ref.position[FR].head<2>(), p.position[FR].head<2>());
  EXPECT_EQ(ref.position[FL], whole.position[FL]);
}

namespace {

RecoverySettings terrain_settings() {
  RecoverySettings s = settings();
  s.attitude_hold = s.step_placement = false;
  s.terrain_following = true;
  s.terrain_time_constant = 0.05;
  s.terrain_search_depth = 0.03;
  s.terrain_limit = 0.06;
  return s;
}

// Feet measured at the nominal stance with the given world heights under a level trunk at 0.3 m.
struct Ground {
  std::array<Vector3, kNumLegs> feet;
  TerrainInputs in;
  explicit Ground(const std::array<double, kNumLegs>& z) {
    const FootReferences p = stance();
    for (int leg = 0; leg < kNumLegs; ++leg)
      feet[leg] = Vector3(p.position[leg].x(), p.position[leg].y(), z[leg] - 0.3);
    in.valid = true;
    in.position = Eigen::Vector3d(0.0, 0.0, 0.3);
    in.feet = &feet;
    in.contact = {true, true, true, true};
  }
};

}  // namespace

// Eq. R4: the front feet on a 7 cm step, the rear ones on the floor: each reference height is
// moved by its ground minus the mean of the four (+-3.5 cm), the trunk rides level above the mean.
// A foot that stands higher later is followed with tau_g; off, the references are as planned.
TEST(Recovery, TerrainFollowingMovesEachStanceHeightByItsGround) {
  RecoverySettings s = terrain_settings();
  Recovery r(s);
  Ground g({0.07, 0.07, 0.0, 0.0});
  FootReferences ref = stance();
  r.follow_terrain(g.in, kAllStance, kOccupancy, 1.0, kFullSupport, 1e-3, ref);
  const FootReferences p = stance();
  EXPECT_NEAR(ref.position[FR].z(), p.position[FR].z() + 0.035, 1e-12);
  EXPECT_NEAR(ref.position[FL].z(), p.position[FL].z() + 0.035, 1e-12);
  EXPECT_NEAR(ref.position[RR].z(), p.position[RR].z() - 0.035, 1e-12);
  EXPECT_NEAR(ref.position[RL].z(), p.position[RL].z() - 0.035, 1e-12);
  EXPECT_EQ(ref.position[FR].head<2>(), p.position[FR].head<2>());
  // the gait's fade scales it
  ref = stance();
  r.follow_terrain(g.in, kAllStance, kOccupancy, 0.5, kFullSupport, 1e-3, ref);
  EXPECT_NEAR(ref.position[RR].z(), p.position[RR].z() - 0.0175, 1e-12);
  // RR now stands on the step too: after one tau_g 63 % of it, after ten all of it
  g.feet[RR].z() += 0.07;
  for (int tick = 0; tick < 50; ++tick)
    r.follow_terrain(g.in, kAllStance, kOccupancy, 1.0, kFullSupport, 1e-3, ref = stance());
  EXPECT_NEAR(r.ground()[RR], 0.07 * (1.0 - std::exp(-1.0)), 2e-3);
  for (int tick = 0; tick < 450; ++tick)
    r.follow_terrain(g.in, kAllStance, kOccupancy, 1.0, kFullSupport, 1e-3, ref = stance());
  EXPECT_NEAR(r.ground()[RR], 0.07, 1e-4);
  EXPECT_NEAR(ref.position[RR].z(), p.position[RR].z() + 0.07 - 0.0525, 1e-4);
  // the height change is clamped at terrain_limit (RR's ground far above the others)
  Recovery high(s);
  Ground tall({0.0, 0.0, 0.4, 0.0});
  high.follow_terrain(tall.in, kAllStance, kOccupancy, 1.0, kFullSupport, 1e-3, ref = stance());
  EXPECT_NEAR(ref.position[RR].z(), p.position[RR].z() + 0.06, 1e-12);
  EXPECT_NEAR(ref.position[FR].z(), p.position[FR].z() - 0.06, 1e-12);
  // an invalid pose: what was learnt is held
  g.in.valid = false;
  g.feet[RR].z() -= 0.5;
  r.follow_terrain(g.in, kAllStance, kOccupancy, 1.0, kFullSupport, 1e-3, ref = stance());
  EXPECT_NEAR(r.ground()[RR], 0.07, 1e-4);

  s.terrain_following = false;
  Recovery off(s);
  ref = stance();
  off.follow_terrain(g.in, kAllStance, kOccupancy, 1.0, kFullSupport, 1e-3, ref);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(ref.position[leg], p.position[leg]);
}

// Eq. R4a: a swing foot that meets the ground on its way down (contact in the swing's second half)
// is held no lower than where it met it, and that ground is learnt; contact while it rises (a
// scuff at lift-off) or held since then is not a touchdown. Eq. R4b: a foot in its stance without contact (a
// step down) reaches down, d_s below where it is.
TEST(Recovery, TerrainFollowingMeetsTheGroundEarlyAndReachesDownForIt) {
  RecoverySettings s = terrain_settings();
  Recovery r(s);
  Ground g({0.0, 0.0, 0.0, 0.0});
  FootReferences ref = stance();
  r.follow_terrain(g.in, kAllStance, kOccupancy, 1.0, kFullSupport, 1e-3,
                   ref);  // learns the floor under all four
  // FR and RL swing (lift-off at s = 0.9, touchdown at s = 0.1); FR rising at s = 0.95 and
  // descending at s = 0.05 meets a 7 cm step: its foot 7 cm above the floor, the curve lower.
  g.feet[FR].z() = 0.07 - 0.3;
  const std::array<double, kNumLegs> rising = {0.95, 0.5, 0.5, 0.95}, descending = {0.05, 0.5, 0.5, 0.05};
  auto curve = [] {
    FootReferences c = stance();
    c.position[FR].z() = -0.3 + 0.02;  // 2 cm above the floor: inside the step
    c.velocity[FR].z() = -0.4;
    return c;
  };
  r.follow_terrain(g.in, rising, kOccupancy, 1.0, kFullSupport, 1e-3, ref = curve());
  EXPECT_NEAR(ref.position[FR].z(), -0.28, 1e-12);  // rising: not a touchdown
  // a contact held since lift-off (a flag stuck on) is not one either
  r.follow_terrain(g.in, descending, kOccupancy, 1.0, kFullSupport, 1e-3, ref = curve());
  EXPECT_NEAR(ref.position[FR].z(), -0.28, 1e-12);
  g.in.contact[FR] = false;  // in the air, then contact made on the way down
  r.follow_terrain(g.in, descending, kOccupancy, 1.0, kFullSupport, 1e-3, ref = curve());
  g.in.contact[FR] = true;
  r.follow_terrain(g.in, descending, kOccupancy, 1.0, kFullSupport, 1e-3, ref = curve());
  EXPECT_NEAR(ref.position[FR].z(), 0.07 - 0.3, 1e-12);  // held where it met the step
  EXPECT_EQ(ref.velocity[FR].z(), 0.0);
  EXPECT_NEAR(r.ground()[FR], 0.07 / 50.0, 1e-12);  // and learning it (dt / tau_g)
  for (int tick = 0; tick < 500; ++tick)
    r.follow_terrain(g.in, descending, kOccupancy, 1.0, kFullSupport, 1e-3, ref = curve());
  EXPECT_NEAR(r.ground()[FR], 0.07, 1e-4);

  // A foot without contact on a learnt floor, for `ticks` at `phases`: what it looks for.
  auto without_contact = [&](int leg, const std::array<double, kNumLegs>& phases, int ticks) {
    Recovery rec(s);
    Ground floor({0.0, 0.0, 0.0, 0.0});
    rec.follow_terrain(floor.in, kAllStance, kOccupancy, 1.0, kFullSupport, 1e-3, ref = stance());
    floor.in.contact[leg] = false;
    for (int tick = 0; tick < ticks; ++tick)
      rec.follow_terrain(floor.in, phases, kOccupancy, 1.0, kFullSupport, 1e-3, ref = stance());
    return rec.ground()[leg];
  };
  // RR in its stance: the ground it looks for moves below the foot, d_s at most
  EXPECT_NEAR(without_contact(RR, kAllStance, 500), -0.03, 1e-4);
  EXPECT_LT(ref.position[RR].z(), stance().position[RR].z() - 0.02);
  // FR in its swing: nothing is looked for
  EXPECT_EQ(without_contact(FR, descending, 100), 0.0);
}
