// The foot references the legs track (x_d, xdot_d, xddot_d of each foot in the trunk frame, the
// inputs of Eq. 48-50), and the minimum-jerk profile every part of the controller blends with.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "core/leg_model.hpp"

namespace quadctl {

struct FootReferences {
  std::array<Vector3, kNumLegs> position, velocity, acceleration;  // x_d, xdot_d, xddot_d
};

// Minimum-jerk profile 0 -> 1 on [0, 1], and its first and second derivatives in a.
inline double smoothstep(double a) {
  a = std::clamp(a, 0.0, 1.0);
  return a * a * a * (10.0 + a * (-15.0 + 6.0 * a));
}
inline double smoothstep_rate(double a) {
  if (a <= 0.0 || a >= 1.0) return 0.0;
  return 30.0 * a * a * (1.0 - a) * (1.0 - a);
}
inline double smoothstep_accel(double a) {
  if (a <= 0.0 || a >= 1.0) return 0.0;
  return 60.0 * a * (1.0 - a) * (1.0 - 2.0 * a);
}

}  // namespace quadctl
