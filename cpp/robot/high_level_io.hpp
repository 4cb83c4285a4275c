// What crosses the seam between a robot that walks by itself (the Go1's sport mode, reached over
// Unitree's high-level interface) and quadctl's body-control stage (Eq. 43-47): the robot's own
// odometry in, a mode and a body twist out. The legs, the gait and the motors are the robot's:
// nothing here commands a joint. Plain, fixed-size data.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>

#include "robot/robot_io.hpp"

namespace quadctl {

// What the body-control stage asks of the robot's own locomotion.
enum class SportCommand : uint8_t {
  Idle = 0,       // leave the robot as it is (its default stand)
  StandUp = 1,    // rise from the ground
  Stand = 2,      // stand still, level
  Walk = 3,       // walk at `twist` with the robot's own trot
  StandDown = 4,  // lower the body to the ground and hold it there
  Damping = 5,    // every motor in damping: the robot sinks down (e-stop, fault)
};
const char* sport_command_name(SportCommand c);  // "idle", "stand_up", ...

struct HighLevelCommand {
  SportCommand mode = SportCommand::Idle;
  Eigen::Vector3d twist = Eigen::Vector3d::Zero();  // [v_x, v_y, omega_z], trunk frame (Walk only)
};

// Why a high-level robot's state cannot be trusted (set by the backend while it lasts).
enum class HighLevelFault : uint8_t {
  None = 0,
  LinkLost,    // no valid state datagram for longer than the link timeout
  StaleState,  // datagrams arrive, but their content has not changed for longer than the timeout
};
const char* high_level_fault_name(HighLevelFault f);  // "none", "link_lost", "stale_state"

// The robot's state as its high-level interface reports it: its odometry (which drifts) and IMU,
// and, for the telemetry, its joints and feet.
struct HighLevelState {
  double time = 0.0;  // backend time [s] since activate()
  // A new sample this tick: the content changed since the last one (the Go1's HighState is
  // refreshed at only about 50 Hz; between refreshes the same content is sent again).
  bool fresh = false;
  double state_age = 0.0;  // [s] since the content last changed
  HighLevelFault fault = HighLevelFault::None;
  uint8_t robot_mode = 0;                              // the robot's own mode (Go1HighMode)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // odometry: trunk in the odometry frame [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // [v_x, v_y] trunk frame [m/s], omega_z [rad/s]
  double body_height = 0.0;                            // [m]
  ImuState imu;                                        // orientation: trunk -> odometry frame
  std::array<double, kNumJoints> q{}, dq{}, tau{};     // measured, SDK order
  std::array<double, kNumLegs> foot_force{};           // raw sensor counts
};

// A robot that walks by itself, driven at the body level (ros2_control style: read / write, each
// returning a status, kept apart from the controller's update). The lifecycle is RobotBackend's:
// configure (open, nothing moves), activate (the first valid states), read / write once per tick
// from the control thread (no allocation, no lock, no blocking), deactivate (a safe stop).
class HighLevelBackend {
 public:
  virtual ~HighLevelBackend() = default;
  virtual const char* name() const = 0;
  virtual double control_period() const = 0;  // [s]
  virtual BackendStatus configure() = 0;
  virtual BackendStatus activate() = 0;
  // Timeout: nothing valid arrived this tick; `state` holds the last one.
  virtual BackendStatus read(HighLevelState& state) = 0;
  virtual BackendStatus write(const HighLevelCommand& command) = 0;
  // Zero velocity, then the stand, before the link closes.
  virtual BackendStatus deactivate() = 0;
  virtual const char* error_message() const = 0;
  virtual bool link_health(LinkHealth& out) const = 0;
};

}  // namespace quadctl
