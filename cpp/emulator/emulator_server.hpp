// The emulator on UDP: its socket and the two clocks that serve Go1Emulator (the low level) or
// Go1SportModeStandIn (the high level) to a client, and what they measure (docs/go1-emulator.md).
//   lockstep: one valid command in, `steps_per_command` control periods (1 ms) of physics, one
//             reply to its sender; time moves only with commands (deterministic, for CI)
//   realtime: its own 1 kHz clock; each tick takes every queued datagram (the emulator keeps the
//             newest valid command), steps and replies to the last sender
// Each step's ground truth goes to the TruthPublisher when there is one.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

namespace quadctl {

class TruthPublisher;

struct ServeOptions {
  bool realtime = false;      // false: lockstep
  int steps_per_command = 1;  // lockstep: control periods of physics per command
  double duration = 0.0;      // emulated seconds to serve; 0: until the stop flag
};

struct ServeStats {
  uint64_t replies_sent = 0, send_errors = 0, recv_errors = 0;
  double wall_time = 0.0;  // [s] the whole serve
  // Monotonic time of the first valid command and of the last step: commands per wall second.
  bool started = false;
  double first_command = 0.0, last_step = 0.0;
  double active_time() const { return started ? last_step - first_command : 0.0; }
  // realtime: its ticks and how far each woke from its period
  uint64_t ticks = 0, missed_ticks = 0;
  double worst_period_error = 0.0, sum_period_error = 0.0;
  uint64_t period_samples = 0;
  double mean_period_error() const { return period_samples ? sum_period_error / period_samples : 0.0; }
};

// Loopback only (127.0.0.0/8), unless `allow_network` outside tests and CI (QUADCTL_TEST, CI):
// "" when `ip` may be bound, else why not (in the words of --bind-ip and --allow-network).
std::string bind_address_problem(const std::string& ip, bool allow_network);
// A UDP socket bound to `ip` (IPv4) and `port`; throws std::runtime_error.
int open_udp_socket(const std::string& ip, int port);

// Serves `emu` on the bound socket `fd` until `stop` is set, the duration is reached or a step
// fails (its message on stderr). Emulator: Go1Emulator or Go1SportModeStandIn.
template <class Emulator>
void serve(int fd, Emulator& emu, const ServeOptions& o, TruthPublisher* truth, const std::atomic<bool>& stop,
           ServeStats& stats);

}  // namespace quadctl
