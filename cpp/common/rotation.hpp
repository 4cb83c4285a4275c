// Rotations shared by every layer (the estimators, the controller's telemetry, the loop's
// metrics, the emulator's sport mode).
#pragma once

#include <Eigen/Geometry>

namespace quadctl {

// Z-Y-X (yaw, pitch, roll) Euler angles of a unit quaternion [rad]; pitch in [-pi/2, pi/2].
void roll_pitch_yaw(const Eigen::Quaterniond& q, double& roll, double& pitch, double& yaw);

}  // namespace quadctl
