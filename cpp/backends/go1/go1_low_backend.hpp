// The real Go1 at the low level: LowCmd / LowState over UDP (docs/go1-protocol.md), behind the
// RobotBackend seam, so the same controller, loop, LCM commands and tools run on the robot.
//
//   configure()   opens a non-blocking UDP socket bound to local_port and connected to the robot
//                 (robot_ip:robot_port); refuses a non-loopback robot address when QUADCTL_TEST
//                 or CI is set (these machines never talk to a robot).
//   activate()    start-up (docs/real-robot.md): zero-torque commands every period until
//                 a run of start_fresh_states valid states with an advancing tick arrived, none
//                 more than link_timeout after the one before (a tick without one is no break)
//                 (else Error after start_timeout, saying what to check); then the joint angles
//                 must be plausible (within the SDK limits + margin, and near the lying pose when
//                 expect_lying). Nothing moves: the controller starts in passive.
//   read()        drains every queued datagram, keeps the newest valid LowState (largest tick),
//                 counts CRC errors, short and bad packets, the robot's tick gaps; no new state:
//                 Timeout (stale). No valid state for link_timeout: RobotFault::LinkLost.
//   write()       the 12 motor commands (slots 12..19 as the SDK's InitCmdData leaves them),
//                 through the SDK-equivalent safety layer (go1_safety.hpp): PositionProtect and
//                 PowerProtect on the measured state every tick, PositionLimit on finite q
//                 targets; damping on any trip (RobotFault told to the controller next read).
//                 While the link is lost, damping whatever the controller asks.
//   deactivate()  damping commands for shutdown_damping seconds (>= 0.5 s), then returns: the
//                 motors are left in damping, never with a last motion command.
// Per tick calls never allocate, lock or block (send and receive are non-blocking).
#pragma once

#include <time.h>
#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "backends/go1/go1_safety.hpp"
#include "backends/go1/go1_udp_link.hpp"
#include "backends/go1/go1_wire.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

struct Go1LowBackendOptions {
  std::string robot_ip = "192.168.123.10";  // the Go1's low-level board (docs/go1-protocol.md §1)
  int robot_port = 8007;
  int local_port = 8090;                         // the SDK examples' local port
  double control_period = 0.001;                 // [s] 0.001 (1 kHz, supported on the Go1) or 0.002 (500 Hz)
  double start_timeout = 5.0;                    // [s] for the first fresh states
  const std::atomic<bool>* interrupt = nullptr;  // set (a signal): the start-up wait ends at once
  int start_fresh_states = 50;  // valid states with an advancing tick, gaps < link_timeout, to start
  // [s] without a valid state -> link_lost. Shorter than the controller's safety.max_stale_ticks
  // periods (20 ms), so that a silent robot is reported as link_lost, not stale_state.
  double link_timeout = 0.015;
  int power_level = 6;  // PowerProtect factor 1..10: limit 100 W x level (docs/real-robot.md)
  double position_protect_margin = 0.087;  // [rad] the SDK's default
  double shutdown_damping = 0.5;           // [s] of damping sent by deactivate()
  bool expect_lying = true;                // start-up check: the robot lies on its folded legs
  std::array<double, 3> lying_joints{};    // hip, thigh, calf of the lying pose [rad]
  double lying_tolerance = 0.35;           // [rad] per joint around lying_joints
  double damping_kd = 3.0;                 // Kd sent with damping mode (0x00) [N m s/rad]
  double foot_contact_threshold = 40.0;    // [raw counts above the leg's lowest reading]
  bool encrypted_crc = false;              // send the "encrypted" LowCmd CRC (non-EDU firmware)
};

class Go1LowBackend : public RobotBackend {
 public:
  explicit Go1LowBackend(const Go1LowBackendOptions& options);
  ~Go1LowBackend() override;
  Go1LowBackend(const Go1LowBackend&) = delete;
  Go1LowBackend& operator=(const Go1LowBackend&) = delete;

  const char* name() const override { return "go1-low"; }
  double control_period() const override { return options_.control_period; }
  BackendStatus configure() override;
  BackendStatus activate() override;
  BackendStatus read(RobotState& state) override;
  BackendStatus write(const MotorCommands& commands) override;
  BackendStatus wait_next_tick() override { return BackendStatus::Ok; }
  BackendStatus deactivate() override;
  const char* error_message() const override { return error_; }

  bool link_health(LinkHealth& out) const override;
  const LinkHealth& link_stats() const { return stats_; }
  const WireClamps& clamps() const { return clamps_; }
  const Go1LowBackendOptions& options() const { return options_; }

 private:
  int drain(bool* got_new);  // reads every queued datagram; -1 on a socket error
  void to_robot_state(RobotState& s);
  void check_motors();  // on each new state: overheat, motors off
  BackendStatus send(const Go1LowCmd& cmd);
  void damping_command(Go1LowCmd& cmd) const;
  BackendStatus fail(const char* fmt, ...);
  double now() const;

  Go1LowBackendOptions options_;
  LinkHealth stats_;
  Go1UdpLink link_{stats_};
  Go1Safety safety_;
  Go1LowState state_;  // newest valid state
  Go1LowCmd cmd_;      // the command being built (slots 12..19 stay as InitCmdData left them)
  bool have_state_ = false;
  uint32_t first_tick_ = 0;
  double last_valid_time_ = 0.0;
  bool link_lost_ = false;
  RobotFault pending_fault_ = RobotFault::None;  // from the last write's safety layer
  int pending_fault_joint_ = -1;
  int mode_mismatch_ticks_ = 0;
  RobotFault motor_fault_ = RobotFault::None;
  int motor_fault_joint_ = -1;
  bool commanded_servo_ = false;
  std::array<double, kNumLegs> foot_floor_{};  // lowest footForce reading per leg
  WireClamps clamps_;
  std::array<uint8_t, 2048> rx_{};
  std::array<uint8_t, kLowCmdLength> tx_{};
  char error_[256] = "";
};

}  // namespace quadctl
