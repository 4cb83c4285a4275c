// What crosses the seam between a backend (MuJoCo, the Go1 over UDP) and the controller: the
// robot state read each tick and the 12 motor commands written back. Plain data, fixed size.
// Joint index = 3 * leg + joint, legs FR, FL, RR, RL, joints hip, thigh, calf (Go1 SDK order).
#pragma once

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>

#include "core/leg_model.hpp"

namespace quadctl {

// Go1 SDK sentinels: q = PosStopF switches the motor's position term off, dq = VelStopF its
// velocity term (docs/go1-protocol.md §10.2).
constexpr double kPosStopF = 2.146e9;
constexpr double kVelStopF = 16000.0;

// One motor in servo mode (0x0A): tau = tau_ff + kp (q - q_meas) + kd (dq - dq_meas).
struct MotorCommand {
  double q = kPosStopF;
  double dq = kVelStopF;
  double kp = 0.0;
  double kd = 0.0;
  double tau = 0.0;
};

struct MotorCommands {
  std::array<MotorCommand, kNumJoints> joint{};
  // true: every motor in damping mode (0x00): kp = 0, dq = 0, kd = damping_kd, tau = 0. The
  // per-joint fields are then ignored.
  bool damping = false;
};

struct ImuState {
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> world
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();                   // body frame [rad/s]
  Eigen::Vector3d accelerometer = Eigen::Vector3d::Zero();          // body frame, specific force [m/s^2]
};

struct RobotState {
  double time = 0.0;  // backend time [s]
  // false: read() got nothing new this tick (lost packets on the robot) and the fields hold the
  // last state received. The controller counts such ticks (safety.max_stale_ticks -> Damping).
  bool fresh = true;
  std::array<double, kNumJoints> q{};
  std::array<double, kNumJoints> dq{};
  std::array<double, kNumJoints> tau{};  // torque the motor applied (sim) or estimated (robot)
  // Largest |torque| applied since the previous read (sim: over the tick's physics sub-steps;
  // robot: |tau|): what peak-torque statistics take, so no sub-step's peak is missed.
  std::array<double, kNumJoints> tau_peak{};
  ImuState imu;
  std::array<bool, kNumLegs> foot_contact{};
  std::array<double, kNumLegs> foot_force{};  // normal contact force [N] (sim; robot: footForce)
  // Ground truth, when the backend has it (simulation).
  bool has_ground_truth = false;
  Eigen::Vector3d base_position = Eigen::Vector3d::Zero();               // trunk origin, world
  Eigen::Quaterniond base_orientation = Eigen::Quaterniond::Identity();  // trunk -> world
  Eigen::Vector3d base_linear_velocity = Eigen::Vector3d::Zero();        // world frame
  Eigen::Vector3d base_angular_velocity = Eigen::Vector3d::Zero();       // trunk frame
};

enum class BackendStatus : uint8_t {
  Ok = 0,
  Timeout,  // no fresh state this tick (lost packets on the robot): the state read is stale
  Error,    // unrecoverable (simulation diverged, socket error): the loop stops
};
const char* backend_status_name(BackendStatus s);

// A robot the controller runs on (ros2_control style: read / write, each returning a status,
// kept apart from the controller's update). The loop (app/control_loop.hpp) is written against
// this interface only.
//
// Lifecycle, in this order:
//   configure()   open the connection / load the model; nothing moves. Error: start-up fails.
//   activate()    the motors may move from now on (the first write() follows).
//   read / write / wait_next_tick, once per tick, from the control thread only: none may
//                 allocate, lock or block longer than one tick.
//   deactivate()  safe stop: every motor in damping mode, then the connection may close.
// error_message() says why the last call returned Error ("" when none did).
class RobotBackend {
 public:
  virtual ~RobotBackend() = default;
  virtual const char* name() const = 0;       // "mujoco", "go1-low", ...
  virtual double control_period() const = 0;  // [s], 0.001
  virtual BackendStatus configure() = 0;
  virtual BackendStatus activate() = 0;
  // Timeout: nothing fresh arrived; `state` then holds the last state with fresh = false.
  virtual BackendStatus read(RobotState& state) = 0;
  virtual BackendStatus write(const MotorCommands& commands) = 0;
  // Simulation: advance the physics by one control period (the motor law is applied at every
  // physics sub-step from the last written commands). Robot: nothing (the loop paces itself).
  virtual BackendStatus wait_next_tick() = 0;
  virtual BackendStatus deactivate() = 0;
  virtual const char* error_message() const = 0;
};

}  // namespace quadctl
