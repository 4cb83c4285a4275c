// The estimator against MuJoCo's ground truth, closed loop (the controller walks on the estimate,
// the Go1 sensor model on: noise, biases, drifting attitude, raw foot counts, one tick of
// latency). Each run lies 2 s, stands up, stands 3 s, then walks 30 s (or stands 60 s). The
// figures are printed ([estimator] lines; docs/estimation.md's table comes from them) and bounded
// by the goals of docs/estimation.md: drift <= 1 % of the distance on the lemniscate, RMS velocity
// error <= 0.03 m/s, path error <= 6 cm.
//
// CI bounds the figures on the fewest runs that catch a regression (EstimatorAccuracy.*: standing,
// the lemniscate in both gaits, the trot without foot sensors; 4 runs). The whole table
// (12 runs, each still bounded) is EstimatorTable.*, disabled in ctest:
//     build/test_estimator_accuracy --gtest_also_run_disabled_tests | grep '\[estimator\]'

#include <gtest/gtest.h>

#include "estimator_runs.hpp"

using namespace quadctl;
using test::EstimatorRun;
using test::run_estimator;

namespace {
EstimatorRun lemniscate(const char* name, GaitType gait) {
  EstimatorRun r;
  r.name = name;
  r.gait = gait;
  r.source = VelocitySource::Path;
  return r;
}
}  // namespace

TEST(EstimatorAccuracy, Standing60s) {
  EstimatorRun r;
  r.name = "stand 60 s";
  r.walk = false;
  r.duration = 60.0;
  const auto f = run_estimator(r);
  EXPECT_LT(f.final_drift, 0.01);
  for (double b : f.mean_velocity_error) EXPECT_LT(std::abs(b), 0.001);
  EXPECT_LT(std::abs(f.final_yaw_error), 0.2 * M_PI / 180);
  EXPECT_EQ(f.invalid_time, 0.0);
}

TEST(EstimatorTable, DISABLED_StraightTrotAndWalk) {
  for (GaitType g : {GaitType::Trot, GaitType::StaticWalk}) {
    EstimatorRun r;
    r.name = g == GaitType::Trot ? "trot 0.2 m/s 30 s" : "walk 0.2 m/s 30 s";
    r.gait = g;
    const auto f = run_estimator(r);
    EXPECT_FALSE(f.fell);
    EXPECT_GT(f.distance, 5.5);
    EXPECT_LT(f.rms_velocity_error, 0.03);
    EXPECT_LT(f.drift_percent, 2.0);
    EXPECT_EQ(f.invalid_time, 0.0);
  }
}

// Issue 29's straight run, the trot at 0.2 m/s for 60 s, and the walk beside it: the ablation of
// the three estimator switches (estimator.yaw_from_legs, estimator.rolling_foot_position,
// estimator.contact_edge_trust), each off in turn, with the others at their defaults, and the
// rolling foot on (docs/estimation.md, "Issue 29"). The heading's drift (the gyro-z bias left
// after the stand) and the along-track scale show here.
TEST(EstimatorTable, DISABLED_Straight60sAblation) {
  struct Variant {
    const char* name;
    bool yaw, rolling, edge;
  };
  const Variant variants[] = {{"defaults", true, false, true},
                              {"yaw_from_legs off", false, false, true},
                              {"contact_edge_trust 0", true, false, false},
                              {"rolling_foot_position on", true, true, true},
                              {"all off", false, false, false}};
  for (bool walk : {false, true})
    for (const Variant& v : variants) {
      EstimatorRun r;
      char name[80];
      std::snprintf(name, sizeof name, "%s 60 s, %s", walk ? "walk" : "trot", v.name);
      r.name = name;
      r.gait = walk ? GaitType::StaticWalk : GaitType::Trot;
      r.duration = 60.0;
      r.configure = [=](QuadctlConfig& c) {
        c.controller.estimator.yaw_from_legs = v.yaw;
        c.controller.estimator.rolling_foot_position = v.rolling;
        if (!v.edge) c.controller.estimator.contact_edge_trust = 0.0;
      };
      const auto f = run_estimator(r);
      EXPECT_FALSE(f.fell);
      EXPECT_GT(f.distance, 11.0);
      EXPECT_LT(f.drift_percent, 2.0);
      if (v.yaw) EXPECT_LT(std::abs(f.final_yaw_error), 0.6 * M_PI / 180);  // off: 0.57 deg
      EXPECT_EQ(f.invalid_time, 0.0);
    }
}

// Issue 29's goal with the defaults, in CI: the trot at 0.2 m/s for 60 s on the go1 sensor model
// drifts at most 1 % of the distance (1.21 % before the stance compass and the edge trust).
TEST(EstimatorAccuracy, Straight60sTrotWithinOnePercent) {
  EstimatorRun r;
  r.name = "trot 60 s, defaults (CI)";
  r.gait = GaitType::Trot;
  r.duration = 60.0;
  const auto f = run_estimator(r);
  EXPECT_FALSE(f.fell);
  EXPECT_GT(f.distance, 11.0);
  EXPECT_LT(f.drift_percent, 1.0);
  EXPECT_LT(std::abs(f.final_yaw_error), 0.3 * M_PI / 180);
  EXPECT_EQ(f.invalid_time, 0.0);
}

TEST(EstimatorAccuracy, LemniscateBothGaits) {
  for (GaitType g : {GaitType::Trot, GaitType::StaticWalk}) {
    const auto f = run_estimator(lemniscate(g == GaitType::Trot ? "lemniscate trot" : "lemniscate walk", g));
    EXPECT_FALSE(f.fell);
    EXPECT_GT(f.distance, 5.8);  // the trot 6.2 m (the path's time slowed into the envelope, Eq. P1)
    EXPECT_LT(f.drift_percent, 1.0);
    EXPECT_LT(f.rms_velocity_error, 0.03);
    EXPECT_LT(f.path_rms_error, 0.06);
    EXPECT_LT(f.max_yaw_error, 1.0 * M_PI / 180);
    EXPECT_EQ(f.invalid_time, 0.0);
  }
}

namespace {
// Worse ground or worse sensors: how much worse, and never diverging.
void expect_degraded_but_sound(const EstimatorRun& r, double path_bound) {
  const auto f = run_estimator(r);
  EXPECT_FALSE(f.fell) << r.name;
  EXPECT_EQ(f.invalid_time, 0.0) << r.name;
  EXPECT_LT(f.drift_percent, 3.0) << r.name;
  EXPECT_LT(f.rms_velocity_error, 0.1) << r.name;
  EXPECT_LT(f.path_rms_error, path_bound) << r.name;
}
}  // namespace

// The degraded path CI keeps: no foot force sensors, the contacts from the plan and the feet's
// kinematics alone.
TEST(EstimatorAccuracy, LemniscateTrotWithoutFootSensors) {
  EstimatorRun r = lemniscate("lemniscate trot no feet", GaitType::Trot);
  r.foot_sensors = false;
  expect_degraded_but_sound(r, 0.06);
}

// Worse ground and worse sensors: how much worse, and never diverging. On the slippery floor the
// controller's own path error grows too (the feet slide): the estimator's is compared with the
// same run on ground truth.
TEST(EstimatorTable, DISABLED_LemniscateSlipperyAndWithoutFootSensors) {
  for (GaitType g : {GaitType::Trot, GaitType::StaticWalk}) {
    const bool trot = g == GaitType::Trot;
    EstimatorRun truth = lemniscate(trot ? "lemniscate trot mu 0.4 GT" : "lemniscate walk mu 0.4 GT", g);
    truth.foot_friction = 0.4;
    truth.configure = [](QuadctlConfig& c) { c.controller.modes.pose_source = PoseSource::GroundTruth; };
    const double truth_path = run_estimator(truth).path_rms_error;
    EstimatorRun slip = lemniscate(trot ? "lemniscate trot mu 0.4" : "lemniscate walk mu 0.4", g);
    slip.foot_friction = 0.4;
    EstimatorRun air = lemniscate(trot ? "lemniscate trot no feet" : "lemniscate walk no feet", g);
    air.foot_sensors = false;
    // (with the inner loop the truth's path is tight, 5.3 cm on the slippery walk; the estimate's
    // slip shows beside it: 9.6 cm, 2026-12-24)
    expect_degraded_but_sound(slip, std::max(0.06, truth_path + 0.05));
    if (!trot) expect_degraded_but_sound(air, std::max(0.06, truth_path + 0.03));  // trot: above
  }
}

// The same lemniscate on ideal sensors: what the sensor model costs.
TEST(EstimatorTable, DISABLED_LemniscateIdealSensors) {
  EstimatorRun r = lemniscate("lemniscate trot ideal", GaitType::Trot);
  r.go1_sensors = false;
  const auto f = run_estimator(r);
  EXPECT_LT(f.drift_percent, 1.0);
  EXPECT_LT(f.path_rms_error, 0.06);
}
