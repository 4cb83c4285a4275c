#include "estimation/state_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadctl {

const char* pose_source_name(PoseSource p) {
  switch (p) {
    case PoseSource::GroundTruth: return "ground_truth";
    case PoseSource::Estimator: return "estimator";
  }
  return "?";
}

const char* estimate_status_name(EstimateStatus s) {
  switch (s) {
    case EstimateStatus::Ok: return "ok";
    case EstimateStatus::NoGroundTruth: return "no_ground_truth";
    case EstimateStatus::BadInput: return "bad_input";
    case EstimateStatus::NoContact: return "no_contact";
    case EstimateStatus::InconsistentKinematics: return "inconsistent_kinematics";
    case EstimateStatus::ImplausibleVelocity: return "implausible_velocity";
  }
  return "?";
}

PoseSource pose_source_from_name(const std::string& name) {
  if (name == "ground_truth") return PoseSource::GroundTruth;
  if (name == "estimator") return PoseSource::Estimator;
  throw std::invalid_argument("unknown pose source '" + name + "' (expected ground_truth or estimator)");
}

void GroundTruthEstimator::update(const RobotState& s, const LegContacts&, double, BodyEstimate& out) {
  out.valid = s.has_ground_truth && s.base_position.allFinite() && s.base_orientation.coeffs().allFinite() &&
              s.base_linear_velocity.allFinite() && s.base_angular_velocity.allFinite();
  out.status = out.valid ? EstimateStatus::Ok : EstimateStatus::NoGroundTruth;
  if (!out.valid) return;
  out.position = s.base_position;
  out.orientation = s.base_orientation;
  roll_pitch_yaw(s.base_orientation, out.roll, out.pitch, out.yaw);
  out.linear_velocity = s.base_linear_velocity;
  out.angular_velocity = s.base_angular_velocity;
  out.covariance.setZero();
  for (int leg = 0; leg < kNumLegs; ++leg) out.contact_probability[leg] = s.foot_contact[leg] ? 1.0 : 0.0;
  out.gyro_bias.setZero();
  out.force_threshold = BodyEstimate::nan_per_leg();
}

}  // namespace quadctl
