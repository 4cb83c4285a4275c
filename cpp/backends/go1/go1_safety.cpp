#include "backends/go1/go1_safety.hpp"

#include <algorithm>
#include <cmath>

namespace quadctl {

namespace {

constexpr int kLegMotors = 12;  // motors 0..11: FR, FL, RR, RL x hip, thigh, calf

// The SDK's range of motor i: hips of the right legs (FR = 0, RR = 2) mirrored.
inline void joint_range(const Go1SafetyLimits& limits, int i, double& lo, double& hi) {
  const int leg = i / 3, joint = i % 3;
  lo = limits.min[joint];
  hi = limits.max[joint];
  if (joint == 0 && (leg == 0 || leg == 2)) {
    lo = -limits.max[0];
    hi = -limits.min[0];
  }
}

// The SDK's damping: mode 0x00 on motors 0..11, nothing else changed (measured against the SDK).
inline void set_damping(Go1LowCmd& cmd) {
  for (int i = 0; i < kLegMotors; ++i) cmd.motorCmd[i].mode = kMotorDamping;
}

}  // namespace

Go1Safety::Go1Safety(const Go1SafetyLimits& limits) : limits_(limits) {}

// docs/go1-protocol.md §12.1
void Go1Safety::position_limit(Go1LowCmd& cmd) const {
  for (int i = 0; i < kLegMotors; ++i) {
    double lo, hi;
    joint_range(limits_, i, lo, hi);
    float& q = cmd.motorCmd[i].q;
    const double qd = q;  // compared in double; a NaN passes through unchanged
    if (qd > hi) {
      q = static_cast<float>(hi);
    } else if (qd < lo) {
      q = static_cast<float>(lo);
    }
  }
}

// docs/go1-protocol.md §12.1
int Go1Safety::power_protect(Go1LowCmd& cmd, const Go1LowState& state, int factor) {
  const int f = std::clamp(factor, 1, 10);
  const double limit = kWattLimit * f / 10.0;
  double power = 0.0;
  for (int i = 0; i < kLegMotors; ++i) {
    const float p = state.motorState[i].tauEst * state.motorState[i].dq;  // float product
    power += std::fabs(p);                                                // double sum
  }
  last_power_ = power;
  if (power > limit) {
    power_counter_ = std::min(power_counter_ + 1, kPowerCounterMax);
  } else {
    power_counter_ = std::max(power_counter_ - 1, 0);
  }
  if (power_counter_ > kPowerCounterTrip) {
    set_damping(cmd);
    return -1;
  }
  return 1;
}

// docs/go1-protocol.md §12.1
int Go1Safety::position_protect(Go1LowCmd& cmd, const Go1LowState& state, double limit, int* joint) const {
  int first = -1;
  for (int i = 0; i < kLegMotors && first < 0; ++i) {
    double lo, hi;
    joint_range(limits_, i, lo, hi);
    const double q = state.motorState[i].q;
    if (q > hi - limit || q < lo + limit) first = i;
  }
  if (joint != nullptr) *joint = first;
  if (first < 0) return 1;
  set_damping(cmd);
  return -1;
}

}  // namespace quadctl
