// The state-estimation seam: the controller reads the body's pose and velocity only from a
// BodyEstimate, never from the robot state's ground truth. Which estimator runs is the config's
// controller.pose_source: the simulator's ground truth (GroundTruthEstimator, below) or the IMU +
// leg-kinematics filter a robot needs (LegInertialOdometry, estimation/leg_inertial_odometry.hpp).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>

#include "common/rotation.hpp"  // roll_pitch_yaw, used with every estimate
#include "core/body_controller.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

enum class PoseSource : uint8_t {
  GroundTruth = 0,  // the simulator's trunk pose and velocity (valid only where the backend has them)
  Estimator = 1,    // LegInertialOdometry: IMU + leg kinematics + contact, no ground truth
};
const char* pose_source_name(PoseSource p);                 // "ground_truth", "estimator"
PoseSource pose_source_from_name(const std::string& name);  // throws std::invalid_argument

// Why an estimate is (not) valid.
enum class EstimateStatus : uint8_t {
  Ok = 0,
  NoGroundTruth,           // ground truth asked for, the backend has none (or a non-finite one)
  BadInput,                // a non-finite joint, IMU or foot-force reading, or a bad quaternion
  NoContact,               // velocity uncertainty over its limit: no foot on the ground long enough
  InconsistentKinematics,  // the legs' velocity measurements disagree with the filter for too long
  ImplausibleVelocity,     // speed over estimator.max_speed
};
const char* estimate_status_name(EstimateStatus s);  // "ok", "no_ground_truth", ...

struct BodyEstimate {
  bool valid = false;  // false: nothing below may be used (e.g. ground truth on a real robot)
  EstimateStatus status = EstimateStatus::NoGroundTruth;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // trunk origin, world [m]; z = height
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // trunk -> world
  double roll = 0.0, pitch = 0.0, yaw = 0.0;                        // of `orientation` (Z-Y-X) [rad]
  Eigen::Vector3d linear_velocity = Eigen::Vector3d::Zero();        // trunk origin, world frame [m/s]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();       // trunk frame [rad/s]
  // Of [position, linear velocity] (world) [m^2, m^2/s^2]; zero for ground truth.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  // The estimator's view of the feet and the gyro (zero / the measured contact for ground truth).
  std::array<double, kNumLegs> contact_probability{};
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();  // [rad/s] subtracted from the gyro
  // The foot force threshold per leg (ContactEstimator::threshold, the foot_force's unit): NaN
  // until calibrated, and always for ground truth.
  std::array<double, kNumLegs> force_threshold = nan_per_leg();

  static std::array<double, kNumLegs> nan_per_leg() {
    std::array<double, kNumLegs> a;
    a.fill(std::numeric_limits<double>::quiet_NaN());
    return a;
  }

  PlanarPose planar() const { return {position.x(), position.y(), yaw}; }  // of the trunk origin
  double height() const { return position.z(); }
};

// What the controller knows about the feet besides the robot state (whose foot_contact is the
// backend's own flag): the gait's plan, and what the mode says about the robot.
struct LegContacts {
  // The planned support weight in [0, 1]: 1 in support, 0 in swing, ramped over
  // impedance.stance_force_ramp around touchdown and lift-off (the gait's own trust window).
  std::array<double, kNumLegs> planned_weight{};
  bool standing = false;    // mode Stand: four feet on the ground, the trunk held still
  bool motors_off = false;  // mode Passive: the robot lies (or hangs) with its motors off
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

}  // namespace quadctl
