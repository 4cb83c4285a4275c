// The state-estimation seam: the controller reads the body's pose and velocity only from a
// BodyEstimate, never from the robot state's ground truth. Which estimator runs is the config's
// controller.pose_source. Ground truth (simulation only) is one estimator behind this interface;
// the IMU + leg-kinematics filter a robot needs plugs in beside it.
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "control/robot_io.hpp"
#include "core/body_controller.hpp"

namespace quadctl {

enum class PoseSource : uint8_t {
  GroundTruth = 0,  // the simulator's trunk pose and velocity (valid only where the backend has them)
};
const char* pose_source_name(PoseSource p);
PoseSource pose_source_from_name(const std::string& name);  // throws std::invalid_argument

struct BodyEstimate {
  bool valid = false;  // false: nothing below may be used (e.g. ground truth on a real robot)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // trunk origin, world [m]; z = height
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // trunk -> world
  double roll = 0.0, pitch = 0.0, yaw = 0.0;                        // of `orientation` (Z-Y-X) [rad]
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();        // trunk origin, world frame [m/s]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // trunk frame [rad/s]
  // Of [position, linear velocity] (world) [m^2, m^2/s^2]; zero for ground truth.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();

  PlanarPose planar() const { return {position.x(), position.y(), yaw}; }  // of the trunk origin
  double height() const { return position.z(); }
};

// Which feet are on the ground: planned by the gait (support phase, or every foot while standing)
// and measured (the backend's foot contact).
struct LegContacts {
  std::array<bool, kNumLegs> planned{};
  std::array<bool, kNumLegs> measured{};
};

class StateEstimator {
 public:
  virtual ~StateEstimator() = default;
  virtual PoseSource source() const = 0;
  // One tick: the estimate after `state` (dt [s] since the previous update, 0 on the first).
  // Never allocates, locks or throws.
  virtual void update(const RobotState& state, const LegContacts& contacts, double dt, BodyEstimate& out) = 0;
};

// The simulator's ground truth as the estimate: valid when the state has it and it is finite.
class GroundTruthEstimator final : public StateEstimator {
 public:
  PoseSource source() const override { return PoseSource::GroundTruth; }
  void update(const RobotState& state, const LegContacts& contacts, double dt, BodyEstimate& out) override;
};

// The estimator a pose source names (allocates: call at start-up).
std::unique_ptr<StateEstimator> make_state_estimator(PoseSource source);

// Roll, pitch, yaw (Z-Y-X Euler angles) of a body -> world rotation.
void roll_pitch_yaw(const Eigen::Quaterniond& q, double& roll, double& pitch, double& yaw);

}  // namespace quadctl
