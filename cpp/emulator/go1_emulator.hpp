// The Go1's low-level motor board, emulated (docs/go1-emulator.md): it takes the 614-byte LowCmd
// datagrams a client sends (quadctl go1-low, Unitree's SDK), applies them to the Go1 in MuJoCo
// (MujocoBackend) as the motor boards would, and answers with the 807-byte LowState. Faults of a
// real link and robot (lost, late, reordered or corrupted replies, silence, an overheated motor,
// a power cut, no foot sensors, IMU bias, encoder offsets) are injected on demand, seeded.
//
// No sockets here: the caller (emulator/emulator_server.cpp) owns the socket and the clock and calls,
// per datagram, receive(); per control period, step(); then reply() and pop_outgoing() for the
// datagrams to send now. Tests drive the same calls with bytes from encode_low_cmd().
//
// receive / step / reply / pop_outgoing never allocate, lock or do I/O: everything is sized at
// construction. Record events (commands, bad packets, faults, states sent) go into a
// single-producer ring that a non-real-time thread drains (events()).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "backends/go1/go1_wire.hpp"
#include "backends/mujoco/mujoco_backend.hpp"
#include "comm/lock_free.hpp"

namespace quadctl {

// Foot force sensor model: raw counts = offset[leg] + gain * normal force [N], saturated to int16
// (docs/model-choices.md §4).
struct FootForceSensor {
  std::array<double, kNumLegs> offset = {18.0, 24.0, 12.0, 21.0};  // [counts] FR, FL, RR, RL unloaded
  double gain = 10.0;                                              // [counts / N]
};

struct Go1EmulatorFaults {
  uint64_t seed = 1;
  double loss = 0.0;              // probability that a reply is dropped
  double burst_loss_time = -1.0;  // [s] < 0: off; from the first reply at or after it ...
  int burst_loss_count = 0;       // ... this many consecutive replies are dropped
  double reorder = 0.0;           // probability that a reply is swapped with the next one
  int delay_ticks = 0;            // replies go out this many ticks (steps) late (0..kMaxDelayTicks)
  double corrupt = 0.0;           // probability that one byte of a reply's CRC-covered range flips
  double silence_after = -1.0;    // [s] < 0: off; no replies from then on
  struct Overheat {
    int joint = 0;
    double time = 0.0;  // [s]
  };
  std::vector<Overheat> overheat;    // from `time`, motor `joint` reports 0x08 and applies no torque
  double power_cut_time = -1.0;      // [s] < 0: off; every motor limp, reports 0x00
  bool no_foot_sensors = false;      // footForce all 0 (a Go1 Air)
  std::array<double, 3> imu_bias{};  // [rad/s] added to the gyroscope
  std::array<double, kNumJoints> joint_offset{};  // [rad] added to the measured q
};

struct Go1EmulatorOptions {
  MujocoBackendOptions backend;  // quantize_wire is forced off: the wire decode quantises
  Go1EmulatorFaults faults;
  // [s] <= 0: hold the last command forever (what the real boards do is undocumented,
  // docs/go1-protocol.md §16); > 0: damping on every motor once no valid command came for this long.
  double command_timeout = 0.0;
  FootForceSensor foot_sensor;
  std::size_t record_capacity = 0;  // events ring; 0: no record
  bool record_states = false;       // also one event per LowState sent
  // true: when the ring is full, wait for the reader (lockstep: the record is an oracle, complete);
  // false: drop the event and count it (realtime).
  bool record_blocking = false;
};

enum class EmulatorFault : uint8_t {
  Loss = 0,
  BurstLoss,
  Reorder,
  Delay,
  Corrupt,
  Silence,
  Overheat,
  PowerCut,
  NoFootSensors,
  ImuBias,
  JointOffset,
  CommandTimeout,  // not a fault option: no command for command_timeout
  CommandResumed,  // a command came again after a timeout
};
const char* emulator_fault_name(EmulatorFault f);

// One record entry. Commands and states carry their wire bytes; the reader decodes them.
struct EmulatorEvent {
  enum class Kind : uint8_t { Command, BadPacket, Fault, State };
  Kind kind = Kind::Command;
  double time = 0.0;                   // emulated [s]
  uint32_t tick = 0;                   // emulated [ms]
  WireStatus reason = WireStatus::Ok;  // BadPacket
  EmulatorFault fault = EmulatorFault::Loss;
  int joint = -1;              // Overheat
  bool corrupted = false;      // State: the bytes sent had a byte flipped (`bytes` is the original)
  uint32_t delayed_ticks = 0;  // State: how late it went out
  bool reordered = false;      // State: it went out after its successor
  uint32_t length = 0;         // datagram length (bytes holds at most kLowStateLength of it)
  std::array<uint8_t, kLowStateLength> bytes{};
};

struct Go1EmulatorStats {
  uint64_t datagrams = 0;                 // every datagram given to receive()
  uint64_t commands_received = 0;         // valid LowCmds
  uint64_t commands_applied = 0;          // valid LowCmds a step applied (realtime: the newest of a tick)
  std::array<uint64_t, 5> bad_packets{};  // by WireStatus (index 0 unused)
  uint64_t unknown_mode = 0;              // motor commands (0..11) with a mode other than 0x0A / 0x00
  uint64_t backend_rejected = 0;          // commands MujocoBackend refused (non-finite, negative gain)
  uint64_t steps = 0;
  uint64_t replies_built = 0;
  uint64_t replies_out = 0;  // released by pop_outgoing()
  uint64_t dropped_loss = 0, dropped_burst = 0, dropped_silence = 0;
  uint64_t corrupted = 0, delayed = 0, reordered = 0;
  uint64_t timeouts = 0;  // times the command timeout switched to damping
  uint64_t record_dropped = 0;
  uint64_t bad_total() const { return bad_packets[1] + bad_packets[2] + bad_packets[3] + bad_packets[4]; }
};

class Go1Emulator {
 public:
  static constexpr int kMaxDelayTicks = 1000;
  static constexpr std::size_t kReplyLength = kLowStateLength;
  // Robot identity in LowState.SN (docs/go1-protocol.md §3.2): byte 0 robot type, byte 1 model.
  static constexpr uint8_t kRobotTypeGo1 = 4, kModelEdu = 3;

  // Loads the scene (MujocoBackend: throws std::runtime_error on a bad scene); throws
  // std::invalid_argument on a bad option (probability outside [0, 1], joint outside 0..11, ...).
  explicit Go1Emulator(const Go1EmulatorOptions& options);
  Go1Emulator(const Go1Emulator&) = delete;
  Go1Emulator& operator=(const Go1Emulator&) = delete;

  // One received datagram: checked and decoded (docs/go1-protocol.md §8); a valid one becomes
  // the pending command (the newest wins), a bad one is counted and recorded, never applied.
  WireStatus receive(const uint8_t* data, std::size_t length);
  // One control period (1 ms): faults that start now, the pending command (if any) applied to
  // motors 0..11, the physics stepped. Error when the simulation diverged.
  BackendStatus step();
  // The LowState of the current state through the reply faults (loss, burst, silence, corrupt,
  // delay, reorder); pop_outgoing() then gives the datagrams due now, oldest first.
  void reply();
  // The next datagram to send now (kLowStateLength bytes into `out`); false when none is due.
  bool pop_outgoing(uint8_t* out);

  // The LowState of the current state as reply() would build it (before any reply fault).
  void current_low_state(Go1LowState& s) const;
  // The motor commands the last step() gave the backend.
  const MotorCommands& applied_commands() const { return applied_; }
  // The state the backend read after the last step (ground truth included).
  const RobotState& robot_state() const { return state_; }

  double time() const { return time_; }              // emulated [s]
  uint32_t tick() const { return tick_; }            // emulated [ms]
  bool has_command() const { return has_command_; }  // a valid command came
  const Go1EmulatorStats& stats() const { return stats_; }
  const Go1EmulatorOptions& options() const { return options_; }
  MujocoBackend& backend() { return *backend_; }
  // The record (null without record_capacity): pop from one other thread (or the same one).
  SpscRing<EmulatorEvent>* events() { return events_.get(); }

 private:
  struct Slot {  // a reply in the delay line
    std::array<uint8_t, kLowStateLength> sent{}, original{};
    uint64_t due = 0, built = 0;
    bool corrupted = false, reorder = false;
  };
  uint64_t next_random();
  double uniform();
  void record(EmulatorEvent& e);
  void record_fault(EmulatorFault f, int joint = -1);
  void emit(const Slot& s, bool reordered);
  void update_thermal_and_battery();
  bool overheated(int joint) const;
  bool power_cut() const;

  Go1EmulatorOptions options_;
  std::unique_ptr<MujocoBackend> backend_;
  std::unique_ptr<SpscRing<EmulatorEvent>> events_;
  EmulatorEvent scratch_event_;
  Go1EmulatorStats stats_;
  uint64_t rng_ = 0;

  double time_ = 0.0;
  uint32_t tick_ = 0;
  uint64_t steps_ = 0;

  Go1LowCmd cmd_{};      // the command the motors hold
  Go1LowCmd pending_{};  // the newest valid command since the last step
  bool has_pending_ = false, has_command_ = false;
  double last_command_time_ = 0.0;
  bool timed_out_ = false;
  MotorCommands applied_{};
  std::array<uint8_t, kNumJoints> reported_mode_{};
  RobotState state_{};
  std::array<double, kNumJoints> dq_prev_{}, ddq_{};
  std::array<double, kNumJoints> motor_temperature_{};
  double battery_used_ah_ = 0.0, battery_current_ = 0.0;

  // fault start flags
  bool started_static_ = false, burst_started_ = false, silence_started_ = false, power_cut_started_ = false;
  std::vector<uint8_t> overheat_started_;
  int burst_left_ = 0;

  // delay line (a ring of delay_ticks + 1 slots) and the outbox
  std::vector<Slot> line_;
  uint64_t line_head_ = 0, line_tail_ = 0;
  Slot held_;
  bool has_held_ = false;
  std::array<Slot, 3> outbox_;
  std::array<uint8_t, 3> outbox_reordered_{};
  int outbox_n_ = 0, outbox_i_ = 0;
};

}  // namespace quadctl
