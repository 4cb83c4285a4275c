// The real Go1 at the high level: Unitree's sport mode walks, quadctl's body controller steers it.
// HighCmd / HighState over UDP (docs/go1-protocol.md §9) behind the HighLevelBackend seam.
//
//   configure()   a non-blocking UDP socket bound to local_port, connected to robot_ip:robot_port
//                 (the sport controller, 192.168.123.161:8082); a non-loopback robot address is
//                 refused when QUADCTL_TEST or CI is set.
//   activate()    idle commands (mode 0: the robot stays as it is) every period until
//                 start_states valid HighStates arrived, at least two of them refreshed (else Error
//                 after start_timeout, saying what to check); the IMU quaternion must be a rotation.
//   read()        drains every queued datagram and keeps the newest valid HighState (CRC checked,
//                 "encrypted" as the SDK); counts CRC errors, short and bad packets. HighState has
//                 no tick: a sample is fresh when its content differs from the last one (the robot
//                 refreshes it at about 50 Hz and repeats it in between). No valid datagram for
//                 link_timeout: HighLevelFault::LinkLost; content unchanged for state_timeout (or
//                 a refresh later than that): HighLevelFault::StaleState, until 10 timely
//                 refreshes in a row.
//   write()       the HighCmd of the command: idle 0, stand up 6, stand 1 (level, default height),
//                 walk 2 with the trot (gaitType 1) and the twist clamped into the sport mode's
//                 ranges, stand down 5, damping 7. While the state is lost or stale a walk is sent
//                 with zero velocity (counted as forced stops), whatever the controller asks.
//   deactivate()  a walking or standing robot gets zero velocity for shutdown_stop seconds, then
//                 the stand for shutdown_stop seconds and until the robot reports standing (at most
//                 4 x shutdown_stop more); a robot standing down or in damping keeps that command
//                 for 2 x shutdown_stop. Then the socket closes.
// Per tick calls never allocate, lock or block.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "backends/go1/go1_udp_link.hpp"
#include "backends/go1/go1_wire.hpp"
#include "robot/high_level_io.hpp"

namespace quadctl {

struct Go1HighBackendOptions {
  std::string robot_ip = "192.168.123.161";  // the sport controller (docs/go1-protocol.md §2)
  int robot_port = 8082;
  int local_port = 8090;
  double control_period = 0.002;                 // [s] the SDK's walking example sends every 2 ms
  double start_timeout = 5.0;                    // [s] for the first valid states
  const std::atomic<bool>* interrupt = nullptr;  // set (a signal): the start-up wait ends at once
  int start_states = 10;      // valid HighStates before the run starts (two of them refreshed)
  double link_timeout = 0.1;  // [s] without a valid datagram -> link_lost
  // [s] without a refreshed HighState (7 refreshes missed at 50 Hz) -> stale; longer than the link
  // timeout, so that a silent robot is reported as link_lost. Fresh again after 10 timely refreshes.
  double state_timeout = 0.15;
  double shutdown_stop = 0.5;  // [s] of zero velocity, then as long of the stand, at the end
};

// What the backend counts besides LinkHealth: the HighState refreshes.
struct Go1HighRefreshStats {
  uint64_t refreshes = 0;      // samples whose content changed
  double first_refresh = 0.0;  // [s] backend time of the first and the last
  double last_refresh = 0.0;
  double max_interval = 0.0;     // [s] the longest time between two refreshes
  uint64_t stale_periods = 0;    // times the state went stale
  uint64_t velocity_clamps = 0;  // twists clamped into the sport mode's ranges
  double rate() const {          // [Hz] mean refresh rate
    return refreshes > 1 && last_refresh > first_refresh ? (refreshes - 1) / (last_refresh - first_refresh)
                                                         : 0.0;
  }
};

class Go1HighBackend : public HighLevelBackend {
 public:
  explicit Go1HighBackend(const Go1HighBackendOptions& options);
  ~Go1HighBackend() override;
  Go1HighBackend(const Go1HighBackend&) = delete;
  Go1HighBackend& operator=(const Go1HighBackend&) = delete;

  const char* name() const override { return "go1-high"; }
  double control_period() const override { return options_.control_period; }
  BackendStatus configure() override;
  BackendStatus activate() override;
  BackendStatus read(HighLevelState& state) override;
  BackendStatus write(const HighLevelCommand& command) override;
  BackendStatus deactivate() override;
  const char* error_message() const override { return error_; }
  bool link_health(LinkHealth& out) const override;

  const Go1HighRefreshStats& refresh_stats() const { return refresh_; }
  const Go1HighBackendOptions& options() const { return options_; }
  // The HighCmd a command becomes (the SDK's InitCmdData, then the fields); `clamped` counts a
  // twist clamped into the sport mode's ranges. Public for the tests.
  static Go1HighCmd high_cmd(const HighLevelCommand& command, bool* clamped = nullptr);

 private:
  int drain(bool* got_valid);  // every queued datagram; -1 on a socket error
  void to_state(HighLevelState& s) const;
  BackendStatus send(const Go1HighCmd& cmd);
  BackendStatus fail(const char* fmt, ...);
  double now() const;  // [s] monotonic

  Go1HighBackendOptions options_;
  LinkHealth stats_;
  Go1UdpLink link_{stats_};
  Go1HighState state_;  // newest valid
  bool have_state_ = false;
  std::array<uint8_t, kHighStateLength> sample_{};  // the content of the last refresh
  double start_time_ = 0.0, last_valid_time_ = 0.0, last_change_time_ = 0.0;
  bool link_lost_ = false, stale_ = false, fresh_ = false;
  static constexpr int kFreshAgainRefreshes = 10;  // timely refreshes in a row that end a stale state
  int timely_refreshes_ = 0;
  SportCommand last_mode_ = SportCommand::Idle;
  Go1HighRefreshStats refresh_;
  std::array<uint8_t, 2048> rx_{};
  std::array<uint8_t, kHighCmdLength> tx_{};
  char error_[320] = "";
};

}  // namespace quadctl
