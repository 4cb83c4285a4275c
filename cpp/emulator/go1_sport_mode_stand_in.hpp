// A stand-in for the Go1's HIGH level (Unitree's sport mode on UDP port 8082), emulated
// (docs/go1-emulator.md, "The high level"): it takes the 129-byte HighCmd a client sends, walks
// the Go1 in MuJoCo (MujocoBackend) with quadctl's OWN locomotion controller (QuadrupedController,
// velocity commands, the estimator's pose) and answers with the 1087-byte HighState ("encrypted"
// CRC). It is a stand-in, NOT Unitree's gait: the HighCmd mode picks a mode of our controller
// (the table in docs/go1-emulator.md), velocity walking becomes our trot at the commanded twist
// within our controller's limits, and euler / bodyHeight / footRaiseHeight are not applied.
//
// The backend's sensors are the Go1 sensor model by default (backends/go1/go1_sensor_model.hpp), so
// the estimator behind HighState.position drifts as a real robot's odometry does.
//
// Same shape as Go1Emulator: no sockets, no clock; the caller (emulator/emulator_server.cpp) calls, per
// datagram, receive(); per control period (1 ms), step(); then reply() and pop_outgoing() for the
// datagrams to send now. Those four calls never allocate, lock or do I/O.
#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "backends/go1/go1_wire.hpp"
#include "backends/mujoco/mujoco_backend.hpp"
#include "control/quadruped_controller.hpp"
#include "emulator/go1_emulator.hpp"

namespace quadctl {

struct Go1SportModeFaults {
  uint64_t seed = 1;
  double loss = 0.0;              // probability that a reply is dropped
  double burst_loss_time = -1.0;  // [s] < 0: off; from the first reply at or after it ...
  int burst_loss_count = 0;       // ... this many consecutive replies are dropped
  int delay_ticks = 0;            // replies go out this many steps late (0..kMaxDelayTicks)
  double corrupt = 0.0;           // probability that one byte of a reply's CRC-covered range flips
  double silence_after = -1.0;    // [s] < 0: off; no replies from then on
};

struct Go1SportModeOptions {
  // The scene, pose, and the sensors (the app sets the Go1 sensor model unless --ideal-sensors).
  MujocoBackendOptions backend;
  // The run config's controller settings and model; velocity_source is forced to Command and
  // pose_source to Estimator (HighState.position is odometry). The model must outlive the stand-in.
  ControllerSettings controller;
  std::shared_ptr<const QuadrupedModel> model;
  Go1SportModeFaults faults;
  double state_rate = 50.0;     // [Hz] HighState content refreshed every 1/state_rate emulated s (0, 1000]
  FootForceSensor foot_sensor;  // raw counts with ideal sensors (the Go1 sensor model has its own)
};

struct Go1SportModeStats {
  uint64_t datagrams = 0;                 // every datagram given to receive()
  uint64_t commands = 0;                  // valid HighCmds
  std::array<uint64_t, 5> bad_packets{};  // by WireStatus (index 0 unused)
  uint64_t ignored_modes = 0;             // valid HighCmds with mode 3, 4, 9 and above (held the previous)
  uint64_t nonfinite_velocity = 0;  // valid HighCmds whose velocity / yawSpeed was not finite (sent as 0)
  uint64_t mode_requests = 0;       // ModeRequests given to the controller
  uint64_t controller_events = 0;   // status events the controller reported
  uint64_t steps = 0;
  uint64_t state_refreshes = 0;  // HighState content rebuilt (state_rate)
  uint64_t replies_built = 0;
  uint64_t replies_out = 0;  // released by pop_outgoing()
  uint64_t dropped_loss = 0, dropped_burst = 0, dropped_silence = 0;
  uint64_t corrupted = 0, delayed = 0;
  uint64_t bad_total() const { return bad_packets[1] + bad_packets[2] + bad_packets[3] + bad_packets[4]; }
};

class Go1SportModeStandIn {
 public:
  static constexpr int kMaxDelayTicks = 1000;
  static constexpr std::size_t kReplyLength = kHighStateLength;

  // Loads the scene (throws std::runtime_error on a bad scene); builds the controller (throws
  // std::invalid_argument for bad settings) and checks the options (std::invalid_argument).
  explicit Go1SportModeStandIn(const Go1SportModeOptions& options);
  Go1SportModeStandIn(const Go1SportModeStandIn&) = delete;
  Go1SportModeStandIn& operator=(const Go1SportModeStandIn&) = delete;

  // One received datagram: decode_high_cmd; a valid one becomes the latest HighCmd (the newest
  // wins), a bad one is counted and never applied.
  WireStatus receive(const uint8_t* data, std::size_t length);
  // One control period (1 ms): the latest HighCmd to the controller (a ModeRequest only when the
  // controller would act on it; a velocity command per HighCmd), the controller step on the state
  // read, the physics stepped, the state read, and the HighState content refreshed when due.
  BackendStatus step();
  // The current HighState bytes through the reply faults; pop_outgoing() gives those due now.
  void reply();
  bool pop_outgoing(uint8_t* out);  // kHighStateLength bytes into `out`; false when none is due

  // The HighState content of the last refresh.
  const Go1HighState& current_high_state() const { return high_; }
  // The state the backend read after the last step (ground truth in base_*; the measured fields
  // through the sensor model).
  const RobotState& robot_state() const { return state_; }
  const QuadrupedController& controller() const { return *controller_; }
  // The Go1HighMode the stand-in reports now.
  uint8_t reported_mode() const;

  double time() const { return time_; }    // emulated [s]
  uint32_t tick() const { return tick_; }  // emulated [ms]
  bool has_command() const { return has_command_; }
  const Go1SportModeStats& stats() const { return stats_; }
  const Go1SportModeOptions& options() const { return options_; }
  MujocoBackend& backend() { return *backend_; }

 private:
  // What the latest HighCmd asks of the controller.
  enum class Want : uint8_t { Lie, Stand, Trot, LieDown, Damping };
  struct Slot {
    std::array<uint8_t, kHighStateLength> sent{};
    uint64_t due = 0;
  };
  uint64_t next_random();
  double uniform();
  void apply_command();
  ModeRequest request_for(Want want) const;
  void refresh_state();

  Go1SportModeOptions options_;
  std::unique_ptr<MujocoBackend> backend_;
  std::unique_ptr<QuadrupedController> controller_;
  Go1SportModeStats stats_;
  uint64_t rng_ = 0;

  double time_ = 0.0;
  uint32_t tick_ = 0;
  uint64_t steps_ = 0;
  uint64_t refresh_index_ = 0;  // floor(time * state_rate) of the last refresh

  Go1HighCmd latest_{};  // the newest valid HighCmd
  bool has_command_ = false, fresh_command_ = false;
  double last_command_time_ = 0.0;
  Want want_ = Want::Lie;
  uint8_t stand_mode_ = 0;  // Go1HighMode reported while standing (0 or 1, as commanded)
  uint8_t gait_type_ = 0;   // the commanded gaitType while walking
  CommandState command_{};
  ControllerOutput out_{};
  RobotState state_{};

  Go1HighState high_{};
  std::array<uint8_t, kHighStateLength> bytes_{};  // high_ encoded

  // the delay line: a ring of delay_ticks + 1 replies; pop_outgoing() releases those due
  std::unique_ptr<Slot[]> line_;
  std::size_t line_size_ = 1;
  uint64_t line_head_ = 0, line_tail_ = 0;
  bool silence_started_ = false, burst_started_ = false;
  int burst_left_ = 0;
};

}  // namespace quadctl
