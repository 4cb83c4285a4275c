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

// A fault the robot backend detected itself (the Go1 backend: its link and the SDK-style safety
// layer it runs on every command). The controller's safety monitor turns any of them into Damping
// with the fault's name as the status reason; the backend sends damping on its own as well.
enum class RobotFault : uint8_t {
  None = 0,
  LinkLost,         // no valid state from the robot for longer than the link timeout
  PowerProtect,     // the SDK's PowerProtect: measured power over the limit for > 5 ticks
  PositionProtect,  // the SDK's PositionProtect: a measured angle past its limit + margin
  MotorOverheat,    // a motor reports mode 0x08
  MotorOff,         // motors in servo mode report another mode (power cut, motor board reset)
};
const char* robot_fault_name(RobotFault f);  // "link_lost", "power_protect", ...

struct RobotState {
  double time = 0.0;  // backend time [s]
  // false: read() got nothing new this tick (lost packets on the robot) and the fields hold the
  // last state received. The controller counts such ticks (safety.max_stale_ticks -> Damping).
  bool fresh = true;
  RobotFault fault = RobotFault::None;  // set by the backend while the fault lasts
  int fault_joint = -1;                 // the joint concerned (overheat, position protect), or -1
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

// The health of a robot backend's link (the Go1 over UDP), for the summary, the LCM link-health
// message (QUADCTL_LINK) and the monitor: what a user needs when packets go missing.
struct LinkHealth {
  uint64_t sent = 0, send_errors = 0;
  uint64_t datagrams = 0;                                       // received, valid or not
  uint64_t valid = 0;                                           // valid states
  uint64_t crc_errors = 0, short_packets = 0, bad_packets = 0;  // bad_packets: wrong head or level
  uint64_t old_states = 0;      // valid but not newer than the state already read (reordered)
  uint64_t stale_ticks = 0;     // read() found no new state
  uint64_t tick_gaps = 0;       // states read whose robot tick advanced by more than one period
  uint64_t max_tick_gap = 0;    // the largest advance [robot ticks, ms]
  uint64_t link_lost = 0;       // times the link was declared lost
  uint64_t damping_forced = 0;  // commands the backend itself turned into damping
  uint64_t power_trips = 0, position_trips = 0;  // safety layer trips (PowerProtect, PositionProtect)
  uint64_t clamped = 0;                          // command fields clamped into the wire's range
  double latency_sum = 0.0;  // [s] a command sent -> the next state's arrival (kernel time)
  double latency_max = 0.0;
  uint64_t latency_n = 0;
  double last_state_age = 0.0;  // [s] since the last valid state, at the last read
  double mean_latency() const { return latency_n ? latency_sum / latency_n : 0.0; }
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
  // A backend with a link to a robot fills `out` and returns true (the loop calls it from the
  // control thread, a few times a second: no allocation, no I/O); a simulation returns false.
  virtual bool link_health(LinkHealth& out) const {
    (void)out;
    return false;
  }
  // A force on the trunk's centre of mass in the world frame [N] for `duration` [s] from now (a
  // disturbance for robustness tests; docs/terrain-and-pushes.md). A simulation applies it and
  // returns true; a robot cannot push itself and returns false (nothing reaches the motors).
  // Called from the control thread: no allocation.
  virtual bool push_trunk(const double force[3], double duration) {
    (void)force;
    (void)duration;
    return false;
  }
};

}  // namespace quadctl
