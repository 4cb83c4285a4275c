#include "estimation/stance_compass.hpp"

#include <cmath>

#include "core/body_controller.hpp"  // wrap_angle

namespace quadctl {

void StanceCompass::reset() {
  pair_[0] = pair_[1] = -1;
  elapsed_ = 0.0;
  ticks_ = 0;
  down_ticks_.fill(0);
  intervals_ = 0;
}

// World heading of the line from foot j to foot i, each less its rolling since the start.
double StanceCompass::heading(const std::array<Eigen::Vector3d, kNumLegs>& foot_rel) const {
  const Eigen::Vector3d d =
      (foot_rel[pair_[0]] - rolled_[pair_[0]]) - (foot_rel[pair_[1]] - rolled_[pair_[1]]);
  return std::atan2(d.y(), d.x());
}

CompassCorrection StanceCompass::update(const std::array<Eigen::Vector3d, kNumLegs>& foot_rel,
                                        const std::array<Eigen::Vector3d, kNumLegs>& rolling,
                                        const std::array<double, kNumLegs>& c, double yaw, double dt) {
  CompassCorrection out;
  bias_var_ += s_.gyro_bias_walk * s_.gyro_bias_walk * dt;
  for (int leg = 0; leg < kNumLegs; ++leg) down_ticks_[leg] = c[leg] >= kContact ? down_ticks_[leg] + 1 : 0;
  if (running()) {
    if (down_ticks_[pair_[0]] > 0 && down_ticks_[pair_[1]] > 0) {
      elapsed_ += dt;
      ++ticks_;
      for (int leg = 0; leg < kNumLegs; ++leg) rolled_[leg] += rolling[leg] * dt;
      history_[ticks_ % (kTrim + 1)] = heading(foot_rel);
      history_time_[ticks_ % (kTrim + 1)] = elapsed_;
      history_yaw_[ticks_ % (kTrim + 1)] = yaw;
      return out;
    }
    // The interval ends: its end is the heading kTrim ticks before the last one both were down.
    const int end = ticks_ - kTrim;
    pair_[0] = pair_[1] = -1;
    const double T = end > 0 ? history_time_[end % (kTrim + 1)] : 0.0;
    if (T >= kMinDuration) {
      const double dH = wrap_angle(history_[end % (kTrim + 1)] - start_heading_);
      const double turn = s_.turn_noise * (history_yaw_[end % (kTrim + 1)] - start_yaw_);
      const double r_h = s_.heading_noise * s_.heading_noise + turn * turn;
      // dH = (b - b_est) T + yaw noise over T + heading noise: the bias measurement dH / T.
      const double r_b = (r_h + s_.gyro_noise * s_.gyro_noise * T) / (T * T);
      const double k = bias_var_ / (bias_var_ + r_b);
      out.bias = k * dH / T;
      bias_var_ *= 1.0 - k;
      // The yaw error accrued over the interval, as the gyro's (noise and bias uncertainty over T)
      // against the compass's (heading noise): the weighted share of it is taken back.
      const double gyro_var = s_.gyro_noise * s_.gyro_noise * T + bias_var_ * T * T;
      out.yaw = -dH * gyro_var / (gyro_var + r_h);
      out.heading_change = dH;
      out.duration = T;
      out.valid = true;
      ++intervals_;
    }
  }
  // Idle: start on the wider diagonal pair in stance.
  constexpr int kDiagonals[2][2] = {{FR, RL}, {FL, RR}};
  double widest = kMinBaseline;
  for (const auto& [i, j] : kDiagonals) {
    if (down_ticks_[i] < kTrim || down_ticks_[j] < kTrim) continue;
    const double b = (foot_rel[i] - foot_rel[j]).head<2>().norm();
    if (b > widest) {
      widest = b;
      pair_[0] = i;
      pair_[1] = j;
    }
  }
  if (running()) {
    for (auto& r : rolled_) r.setZero();
    elapsed_ = 0.0;
    ticks_ = 0;
    start_heading_ = heading(foot_rel) + out.yaw;  // the yaw taken back this tick turns R from the next
    history_[0] = start_heading_;
    history_time_[0] = 0.0;
    start_yaw_ = yaw + out.yaw;
  }
  return out;
}

}  // namespace quadctl
