// The LCM side of the controller (docs/design.md §2 and §4). A receive thread decodes and
// validates the command channels (lcm_messages.hpp) and hands the merged CommandState to the
// control thread through a latest-value slot; a publish thread drains rings of telemetry, robot
// states and status events, publishes them and (optionally) writes every message to an LCM log
// file (log_writer.hpp). The control thread's calls (latest_commands, push_*) never allocate,
// lock, block or do I/O. Instance discovery before a run: instances.hpp.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "comm/channels.hpp"
#include "comm/lock_free.hpp"
#include "comm/log_writer.hpp"
#include "control/command_checks.hpp"
#include "control/controller_io.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

struct LcmBridgeOptions {
  std::string url = channels::kDefaultUrl;  // memq:// for in-process tests
  std::string log_path;                     // LCM log file of every message; empty: none
  CommandLimits limits;
  std::size_t telemetry_capacity = 512;  // ring slots (0.5 s at 1 kHz)
  std::size_t robot_state_capacity = 512;
  std::size_t status_capacity = 64;
  // Publish every N-th telemetry / robot state on the network (timing_t and status_t: all).
  // The log gets every one whatever N is.
  int publish_decimation = 1;
  bool log_commands = true;  // also log the command messages received (accepted or not)
  // Slots of the received-command ring (receive thread -> log writer); a full ring drops the
  // command from the log (counted: LcmBridgeStats::unlogged_ring_full, and a status event).
  std::size_t command_log_capacity = 256;
  // Log event timestamps: the message's own utime (controller time; deterministic logs of
  // simulated runs) instead of the wall clock when the publish thread wrote it.
  bool log_message_time = false;
  // Log the wall-clock timing (timing_t, and compute_time / period_error of controller_state_t).
  // Off: those channels still go to the network with their measured values, but the log gets no
  // timing_t and zeros in controller_state_t, so that a simulated run logs the same bytes.
  bool log_timing = true;
  // Stop logging once the file would grow past this many bytes (0: no limit): a last
  // log_size_limit warning goes into the log and out on the network, the run goes on, and the
  // events not written are counted (LcmBridgeStats::log_skipped). Never an error.
  uint64_t log_max_bytes = 0;
  // Log every N-th message of the 1 kHz channels (1: all): controller_state_t, robot_state_t,
  // timing_t, body_estimate_t. Status events, link health and received commands are always logged
  // in full.
  int log_every_controller_state = 1, log_every_robot_state = 1, log_every_timing = 1, log_every_estimate = 1;
  // This controller's instance id (docs/design.md, "Instances"), > 0: written into every message it
  // publishes and logs (the field `instance`); a command whose `target` is neither 0 nor this id is
  // meant for another controller on the URL: ignored and counted (other_instance_commands).
  int64_t instance_id = 1;
};

struct LcmBridgeStats {
  uint64_t received = 0;  // command messages
  uint64_t accepted = 0;
  uint64_t rejected = 0;
  uint64_t dropped_telemetry = 0;  // ring full: the control thread outran the publish thread
  uint64_t dropped_robot_state = 0;
  uint64_t dropped_status = 0;  // control-thread and receive-thread status events
  uint64_t published = 0;       // messages sent
  uint64_t publish_errors = 0;
  uint64_t logged = 0;             // events written to the log file (flushed to it without an error)
  uint64_t suppressed_status = 0;  // identical bad_command events folded into a count
  uint64_t log_errors = 0;  // events lost: a write or flush failed (logging stops at the first failure)
  // Received commands not in the log, by cause (the command itself was still checked and used):
  uint64_t unlogged_oversize = 0;        // over the 2048-byte slot (no legal command is: the largest,
                                         // a 64-waypoint path, is 1093 bytes)
  uint64_t unlogged_ring_full = 0;       // the log writer fell behind a flood
  bool log_size_limited = false;         // log_max_bytes reached: logging stopped
  uint64_t log_skipped = 0;              // events not written after that
  uint64_t log_bytes = 0;                // bytes written to the log
  uint64_t other_instance_commands = 0;  // commands addressed to another instance id (ignored)
};

// An accepted push command (push_command_t, simulation only): the loop hands it to the backend.
struct PushRequest {
  double force[3] = {0.0, 0.0, 0.0};  // [N] world frame, at the trunk's centre of mass
  double duration = 0.0;              // [s]
};

class LcmBridge {
 public:
  // Opens the LCM URL and the log file (throws std::runtime_error naming the one that failed) and
  // subscribes to the command channels. The threads start with start().
  explicit LcmBridge(const LcmBridgeOptions& options = {});
  ~LcmBridge();  // stop()
  LcmBridge(const LcmBridge&) = delete;
  LcmBridge& operator=(const LcmBridge&) = delete;

  void start();
  // Stops receiving, publishes what is still queued, joins both threads, flushes and closes the
  // log. Idempotent.
  void stop();
  bool running() const { return running_.load(); }
  // Why the log is incomplete ("" if it is not): the file and the error of its first failed
  // write or flush. Read after stop().
  const char* log_error() const { return log_ ? log_->error() : ""; }

  // --- control thread: wait-free, no allocation, no locks, no I/O ---
  // Copies the latest accepted commands into `out` (a default CommandState before the first);
  // true if they changed since the previous call.
  bool latest_commands(CommandState& out);
  // The oldest accepted push command not taken yet (false: none). Each is taken once.
  bool next_push(PushRequest& out);
  // Queue for publication; false (and counted) when the ring is full. Call all three from one
  // thread (the control thread): they are published and logged in the order they were pushed.
  // retry = true: the caller tries again until it succeeds (a simulation that waits for the log
  // writer), so a full ring is not counted as a drop.
  // controller_state_t, then body_estimate_t when t.has_estimate, then timing_t
  bool push_telemetry(const Telemetry& t, bool retry = false);
  bool push_robot_state(const RobotState& s, bool retry = false);                // robot_state_t
  bool push_status(const StatusEvent& e, bool retry = false);                    // status_t
  bool push_link_health(double time, const char* backend, const LinkHealth& h);  // link_health_t

  LcmBridgeStats stats() const;
  const LcmBridgeOptions& options() const { return options_; }
  // The LCM instance, for tests and tools sharing it (memq://): publish() and subscribe() only.
  lcm::LCM& lcm() { return *lcm_; }

 private:
  struct RawCommand;
  void receive_loop();
  void publish_loop();
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  bool for_another_instance(int64_t target);  // a command's target: neither 0 nor ours (counted)
  // Decodes `m` and checks it: `why` it is refused, "" if not; false: it is for another instance.
  template <class Msg>
  bool decode_and_check(const lcm::ReceiveBuffer* rbuf, Msg& m, std::string& why);
  // A status event of the bridge's own (allocates: not for the control thread).
  StatusEvent bridge_event(Severity severity, const char* code, const std::string& text) const;
  void reject(const std::string& channel, const std::string& why);
  void report_suppressed(bool all);  // receive thread: the counts of repeated rejections
  void report_unlogged();            // publish thread: commands the log missed, once a second
  void queue_raw(const lcm::ReceiveBuffer* rbuf, int channel_index);
  // Sets msg.instance to options().instance_id, encodes, publishes and logs.
  template <class Msg>
  void send(const char* channel, Msg& msg, bool to_network, bool to_log = true);
  void write_log(const char* channel, const void* data, int size, int64_t timestamp);
  void flush_log();         // publish thread (and stop(), once it has joined)
  void report_log_error();  // the log's first failure: a status event on the network
  void log_size_limit();    // log_max_bytes reached: say so (stderr, network, the log's last event)

  LcmBridgeOptions options_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::unique_ptr<LcmLogWriter> log_;  // null: no log

  // receive thread -> control thread
  LatestValue<CommandState> commands_;
  CommandState merged_;                             // receive thread's copy
  static constexpr std::size_t kPushCapacity = 16;  // a push command still queued when more arrive
  SpscRing<PushRequest> pushes_;
  // control thread -> publish thread
  SpscRing<Telemetry> telemetry_;
  SpscRing<RobotState> robot_states_;
  SpscRing<StatusEvent> status_;
  struct LinkReport {
    double time = 0.0;
    char backend[16] = "";
    LinkHealth health;
  };
  static constexpr std::size_t kLinkCapacity = 16;  // pushed a few times a second
  SpscRing<LinkReport> link_;
  // Which ring each accepted push went to, in push order: the publish thread follows it, so the
  // log's order is the control thread's order whatever the two threads' timing (bit-for-bit logs).
  enum class Pushed : uint8_t { Telemetry, RobotState, Status, Link };
  SpscRing<Pushed> push_order_;
  // receive thread -> publish thread
  SpscRing<StatusEvent> rx_status_;
  std::unique_ptr<SpscRing<RawCommand>> rx_raw_;  // received commands, for the log
  std::unique_ptr<RawCommand> rx_scratch_;

  std::atomic<bool> running_{false};
  std::atomic<bool> stop_receive_{false}, stop_publish_{false};
  std::thread receive_thread_, publish_thread_;

  // Last controller time and mode seen by the publish thread, for the receive thread's events.
  std::atomic<double> last_time_{0.0};
  std::atomic<uint8_t> last_mode_{0};

  std::atomic<uint64_t> received_{0}, accepted_{0}, rejected_{0}, other_instance_{0};
  // Identical rejections (same channel and reason) within kRejectWindow: the first is reported
  // verbatim, the rest counted and reported once when the window ends (receive thread only).
  struct RepeatedRejection {
    std::string text;  // "<channel>: <why>"
    std::chrono::steady_clock::time_point since;
    uint64_t more = 0;
  };
  std::vector<RepeatedRejection> repeated_;
  std::atomic<uint64_t> suppressed_status_{0};
  std::atomic<uint64_t> published_{0}, publish_errors_{0};
  std::atomic<uint64_t> unlogged_oversize_{0}, unlogged_ring_full_{0};
  uint64_t log_controller_count_ = 0, log_robot_count_ = 0, log_timing_count_ = 0, log_estimate_count_ = 0;
  uint64_t unlogged_reported_ = 0;  // publish thread: the total of the last command_log_drop event
  // publish thread
  std::vector<uint8_t> encode_buffer_;
  uint64_t telemetry_count_ = 0, robot_state_count_ = 0, estimate_count_ = 0;
};

}  // namespace quadctl
