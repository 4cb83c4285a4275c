// The stance feet as a compass (ours, issue 29): two feet on the ground do not turn with the
// trunk, so while both stay down the world heading of the line between them is constant. Seen
// through our attitude R (our integrated yaw), it turns by exactly the yaw error our gyro
// integration accrues meanwhile: dH = integral of (b_z - b_z_est) dt, the gyro z bias left over.
// Each stance interval of a pair of feet is one measurement of the bias (dH / T) and of the
// yaw error accrued (dH); a scalar Kalman filter on the bias and a weighted yaw correction use it.
// Its noise: heading_noise, and turn_noise of the trunk's turn over the interval (turning, feet
// scrub: in MuJoCo the pair reads the turn about 1.5 % short, which on a lemniscate's lobes would
// look like a bias of 1.5 % of the turn rate).
//
// One diagonal pair at a time (FR-RL or FL-RR, the wider when the compass is idle), so that pairs
// overlapping in time do not correct the same yaw twice (the other pairs made the walk worse). Feet "in
// stance" have a contact probability >= kContact; the foot centres are taken less their rolling since the
// interval started (a stance foot's centre moves at omega_calf x r as the ball rolls).
//
// Fixed size, no allocation, nothing throws.
#pragma once

#include <Eigen/Dense>
#include <array>

#include "core/leg_model.hpp"

namespace quadctl {

struct StanceCompassSettings {
  double gyro_noise = 0.0;      // [rad/s per sqrt(Hz)] white noise of the gyro (yaw random walk)
  double gyro_bias_walk = 0.0;  // [rad/s^2 per sqrt(Hz)] the bias's random walk
  double heading_noise = 0.0;   // [rad] one stance interval's heading error (slip, kinematics)
  double turn_noise = 0.0;      // [1] its part proportional to the trunk's turn meanwhile (feet scrub)
};

struct CompassCorrection {
  bool valid = false;           // an interval ended this tick and was used
  double bias = 0.0;            // [rad/s] add to the z bias
  double yaw = 0.0;             // [rad] add to the yaw
  double heading_change = 0.0;  // [rad] dH, the interval's measured yaw error
  double duration = 0.0;        // [s] T
};

class StanceCompass {
 public:
  static constexpr double kContact = 0.95;      // contact probability of a foot in stance
  static constexpr double kMinDuration = 0.1;   // [s] shorter intervals are dropped
  static constexpr double kMinBaseline = 0.15;  // [m] closer pairs are not used
  // The interval's ends are trimmed (a foot lands and lifts with a slip): it starts once both feet
  // have been down kTrim ticks and ends with the heading of kTrim ticks before one lifts.
  static constexpr int kTrim = 30;

  explicit StanceCompass(const StanceCompassSettings& s) : s_(s) {}
  void reset();
  // The bias estimate's variance [(rad/s)^2]: set from the still-time average, grown by the walk.
  void set_bias_variance(double v) { bias_var_ = v; }
  double bias_variance() const { return bias_var_; }
  // One tick. foot_rel: foot centre minus trunk origin in the world frame through our attitude;
  // rolling: each foot centre's own world velocity from its ball rolling; c: contact probabilities;
  // yaw: ours (unwrapped), for the turn of an interval.
  CompassCorrection update(const std::array<Eigen::Vector3d, kNumLegs>& foot_rel,
                           const std::array<Eigen::Vector3d, kNumLegs>& rolling,
                           const std::array<double, kNumLegs>& c, double yaw, double dt);
  bool running() const { return pair_[0] >= 0; }
  int intervals() const { return intervals_; }  // used so far

 private:
  double heading(const std::array<Eigen::Vector3d, kNumLegs>& foot_rel) const;

  StanceCompassSettings s_;
  double bias_var_ = 0.0;
  int pair_[2] = {-1, -1};
  double start_heading_ = 0.0;
  double start_yaw_ = 0.0;

  double elapsed_ = 0.0;
  std::array<Eigen::Vector3d, kNumLegs> rolled_{};  // each foot's rolling since the start
  std::array<int, kNumLegs> down_ticks_{};          // each foot's ticks in stance so far
  std::array<double, kTrim + 1> history_{};         // the last headings (a ring)
  std::array<double, kTrim + 1> history_time_{};    // and their elapsed times
  std::array<double, kTrim + 1> history_yaw_{};     // and our yaw
  int ticks_ = 0;                                   // of the interval
  int intervals_ = 0;
};

}  // namespace quadctl
