#include "common/rotation.hpp"

#include <algorithm>
#include <cmath>

namespace quadctl {

void roll_pitch_yaw(const Eigen::Quaterniond& q, double& roll, double& pitch, double& yaw) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
  yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

}  // namespace quadctl
