#include "estimation/state_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadctl {

const char* pose_source_name(PoseSource p) {
  switch (p) {
    case PoseSource::GroundTruth: return "ground_truth";
  }
  return "?";
}

PoseSource pose_source_from_name(const std::string& name) {
  if (name == "ground_truth") return PoseSource::GroundTruth;
  throw std::invalid_argument("unknown pose source '" + name + "' (only ground_truth exists so far)");
}

void roll_pitch_yaw(const Eigen::Quaterniond& q, double& roll, double& pitch, double& yaw) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
  yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

void GroundTruthEstimator::update(const RobotState& s, const LegContacts&, double, BodyEstimate& out) {
  out.valid = s.has_ground_truth && s.base_position.allFinite() && s.base_orientation.coeffs().allFinite() &&
              s.base_linear_velocity.allFinite() && s.base_angular_velocity.allFinite();
  if (!out.valid) return;
  out.position = s.base_position;
  out.orientation = s.base_orientation;
  roll_pitch_yaw(s.base_orientation, out.roll, out.pitch, out.yaw);
  out.linear_velocity = s.base_linear_velocity;
  out.angular_velocity = s.base_angular_velocity;
  out.covariance.setZero();
}

std::unique_ptr<StateEstimator> make_state_estimator(PoseSource source) {
  switch (source) {
    case PoseSource::GroundTruth: return std::make_unique<GroundTruthEstimator>();
  }
  throw std::invalid_argument("make_state_estimator: unknown pose source");
}

}  // namespace quadctl
