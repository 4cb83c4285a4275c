#include "emulator/go1_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

#include "common/range.hpp"

namespace quadctl {

namespace {

// Plausible figures where the Go1 publishes none (docs/go1-emulator.md, "What it models").
constexpr double kAmbientTemperature = 30.0;   // [deg C] motors at rest
constexpr double kThermalGain = 0.3;           // [deg C / (N m)^2] steady rise over ambient
constexpr double kThermalTime = 120.0;         // [s] winding-to-sensor time constant
constexpr double kOverheatTemperature = 90.0;  // [deg C] reported by an overheated motor (at least)
constexpr int8_t kImuTemperature = 38;         // [deg C]
constexpr double kBatteryCapacity = 6.0;       // [A h]
constexpr double kInitialSoc = 90.0;           // [%]
constexpr int kBatteryCells = 6;               // 6S Li-ion (21.6 V nominal, 25.2 V full)
constexpr double kIdlePower = 50.0;            // [W] the computers and boards
constexpr double kCopperLoss = 0.4;            // [W / (N m)^2] per motor

// The CRC-covered range of a LowState (docs/go1-protocol.md §4.2): bytes 0..799.
constexpr std::size_t kLowStateCrcCovered = (kLowStateLength / 4 - 1) * 4;

MotorCommand damping_command(double kd) {
  // docs/go1-protocol.md §10.3: damping as MujocoBackend's (Kp 0, dq 0, Kd damping_kd, tau 0)
  MotorCommand c;
  c.q = 0.0;
  c.dq = 0.0;
  c.kp = 0.0;
  c.kd = kd;
  c.tau = 0.0;
  return c;
}

}  // namespace

const char* emulator_fault_name(EmulatorFault f) {
  switch (f) {
    case EmulatorFault::Loss: return "loss";
    case EmulatorFault::BurstLoss: return "burst_loss";
    case EmulatorFault::Reorder: return "reorder";
    case EmulatorFault::Delay: return "delay";
    case EmulatorFault::Corrupt: return "corrupt";
    case EmulatorFault::Silence: return "silence";
    case EmulatorFault::Overheat: return "overheat";
    case EmulatorFault::PowerCut: return "power_cut";
    case EmulatorFault::NoFootSensors: return "no_foot_sensors";
    case EmulatorFault::ImuBias: return "imu_bias";
    case EmulatorFault::JointOffset: return "joint_offset";
    case EmulatorFault::CommandTimeout: return "command_timeout";
    case EmulatorFault::CommandResumed: return "command_resumed";
  }
  return "?";
}

Go1Emulator::Go1Emulator(const Go1EmulatorOptions& options) : options_(options) {
  const Go1EmulatorFaults& f = options_.faults;
  const std::string who = "Go1Emulator: ";
  check_range(f.loss, closed(0.0, 1.0), who + "loss (a probability)");
  check_range(f.reorder, closed(0.0, 1.0), who + "reorder (a probability)");
  check_range(f.corrupt, closed(0.0, 1.0), who + "corrupt (a probability)");
  check_range(f.delay_ticks, closed(0, kMaxDelayTicks), who + "delay [ticks]");
  check_range(f.burst_loss_count, at_least(0), who + "burst loss count");
  for (double t : {f.burst_loss_time, f.silence_after, f.power_cut_time})
    check_range(t, Range{}, who + "fault time");
  for (const auto& o : f.overheat) {
    check_range(o.joint, closed(0, kNumJoints - 1), who + "overheat joint");
    check_range(o.time, at_least(0.0), who + "overheat time");
  }
  check_range(f.imu_bias, Range{}, who + "imu bias");
  check_range(f.joint_offset, Range{}, who + "joint offset");
  check_range(options_.command_timeout, Range{}, who + "command timeout");
  if (options_.backend.control_period != 0.001)
    throw std::invalid_argument(who + "the control period must be 1 ms (the Go1's tick)");
  check_range(options_.foot_sensor.offset, Range{}, who + "foot sensor offset");
  check_range(options_.foot_sensor.gain, Range{}, who + "foot sensor gain");

  options_.backend.quantize_wire = false;  // decode_low_cmd already gives the values as received
  backend_ = std::make_unique<MujocoBackend>(options_.backend);
  if (options_.record_capacity > 0)
    events_ = std::make_unique<SpscRing<EmulatorEvent>>(options_.record_capacity);
  rng_ = f.seed;
  overheat_started_.assign(f.overheat.size(), 0);
  line_.resize(static_cast<std::size_t>(f.delay_ticks) + 1);
  reported_mode_.fill(kMotorDamping);
  motor_temperature_.fill(kAmbientTemperature);
  applied_.damping = false;
  for (MotorCommand& c : applied_.joint) c = damping_command(options_.backend.damping_kd);
  backend_->read(state_);
  for (int i = 0; i < kNumJoints; ++i) dq_prev_[i] = state_.dq[i];
}

// splitmix64: the same sequence on every platform (std::*_distribution is not).
uint64_t Go1Emulator::next_random() {
  uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Go1Emulator::uniform() { return static_cast<double>(next_random() >> 11) * 0x1.0p-53; }

void Go1Emulator::record(EmulatorEvent& e) {
  if (!events_) return;
  e.time = time_;
  e.tick = tick_;
  if (events_->try_push(e)) return;
  if (options_.record_blocking) {
    while (!events_->try_push(e)) std::this_thread::yield();
    return;
  }
  ++stats_.record_dropped;
}

void Go1Emulator::record_fault(EmulatorFault f, int joint) {
  if (!events_) return;
  EmulatorEvent& e = scratch_event_;
  e.kind = EmulatorEvent::Kind::Fault;
  e.fault = f;
  e.joint = joint;
  e.length = 0;
  record(e);
}

WireStatus Go1Emulator::receive(const uint8_t* data, std::size_t length) {
  ++stats_.datagrams;
  Go1LowCmd c;
  const WireStatus st = decode_low_cmd(data, length, c);  // docs/go1-protocol.md §8
  EmulatorEvent& e = scratch_event_;
  const std::size_t kept = std::min(length, kLowStateLength);
  if (st != WireStatus::Ok) {
    ++stats_.bad_packets[std::min<std::size_t>(static_cast<std::size_t>(st), stats_.bad_packets.size() - 1)];
    if (events_) {
      e.kind = EmulatorEvent::Kind::BadPacket;
      e.reason = st;
      e.length = static_cast<uint32_t>(length);
      if (data && kept) std::copy(data, data + kept, e.bytes.begin());
      record(e);
    }
    return st;
  }
  ++stats_.commands_received;
  for (int i = 0; i < kNumJoints; ++i) {
    const uint8_t m = c.motorCmd[i].mode;
    if (m != kMotorServo && m != kMotorDamping) ++stats_.unknown_mode;
  }
  pending_ = c;
  has_pending_ = true;
  if (events_) {
    e.kind = EmulatorEvent::Kind::Command;
    e.reason = WireStatus::Ok;
    e.length = static_cast<uint32_t>(length);
    std::copy(data, data + std::min(length, kLowCmdLength), e.bytes.begin());
    record(e);
  }
  return st;
}

bool Go1Emulator::overheated(int joint) const {
  const auto& list = options_.faults.overheat;
  for (std::size_t k = 0; k < list.size(); ++k)
    if (list[k].joint == joint && overheat_started_[k]) return true;
  return false;
}

bool Go1Emulator::power_cut() const { return power_cut_started_; }

BackendStatus Go1Emulator::step() {
  const Go1EmulatorFaults& f = options_.faults;
  // ---- faults that start now (emulated time of the period's start) ----
  if (!started_static_) {
    started_static_ = true;
    if (f.loss > 0.0) record_fault(EmulatorFault::Loss);
    if (f.reorder > 0.0) record_fault(EmulatorFault::Reorder);
    if (f.delay_ticks > 0) record_fault(EmulatorFault::Delay);
    if (f.corrupt > 0.0) record_fault(EmulatorFault::Corrupt);
    if (f.no_foot_sensors) record_fault(EmulatorFault::NoFootSensors);
    if (f.imu_bias[0] != 0.0 || f.imu_bias[1] != 0.0 || f.imu_bias[2] != 0.0)
      record_fault(EmulatorFault::ImuBias);
    for (int j = 0; j < kNumJoints; ++j)
      if (f.joint_offset[j] != 0.0) record_fault(EmulatorFault::JointOffset, j);
  }
  if (!power_cut_started_ && f.power_cut_time >= 0.0 && time_ >= f.power_cut_time) {
    power_cut_started_ = true;
    record_fault(EmulatorFault::PowerCut);
  }
  for (std::size_t k = 0; k < f.overheat.size(); ++k) {
    if (!overheat_started_[k] && time_ >= f.overheat[k].time) {
      overheat_started_[k] = 1;
      record_fault(EmulatorFault::Overheat, f.overheat[k].joint);
    }
  }
  // ---- the command the boards hold ----
  const bool fresh = has_pending_;
  if (has_pending_) {
    cmd_ = pending_;
    has_pending_ = false;
    has_command_ = true;
    last_command_time_ = time_;
    ++stats_.commands_applied;
    if (timed_out_) {
      timed_out_ = false;
      record_fault(EmulatorFault::CommandResumed);
    }
  }
  if (options_.command_timeout > 0.0 && has_command_ && !timed_out_ &&
      time_ - last_command_time_ >= options_.command_timeout - 1e-9) {
    timed_out_ = true;
    ++stats_.timeouts;
    record_fault(EmulatorFault::CommandTimeout);
  }
  // ---- motors 0..11 (docs/go1-protocol.md §10) ----
  const double kd_damping = options_.backend.damping_kd;
  for (int i = 0; i < kNumJoints; ++i) {
    MotorCommand& c = applied_.joint[i];
    if (power_cut() || overheated(i)) {  // no torque at all: q, dq at the stop sentinels, no gains
      c = MotorCommand{};
      reported_mode_[i] = power_cut() ? kMotorDamping : kMotorOverheat;
    } else if (!has_command_ || timed_out_) {
      c = damping_command(kd_damping);
      reported_mode_[i] = kMotorDamping;
    } else {
      const Go1MotorCmd& m = cmd_.motorCmd[i];
      if (m.mode == kMotorServo) {  // the wire values as decoded; sentinels resolved by the backend
        c.q = m.q;
        c.dq = m.dq;
        c.tau = m.tau;
        c.kp = m.Kp;
        c.kd = m.Kd;
        reported_mode_[i] = kMotorServo;
      } else {  // 0x00, and any unknown mode (counted in receive())
        c = damping_command(kd_damping);
        reported_mode_[i] = kMotorDamping;
      }
    }
  }
  backend_->write(applied_);
  if (backend_->command_rejected()) {
    if (fresh) ++stats_.backend_rejected;
    reported_mode_.fill(kMotorDamping);  // the backend damps every motor
    for (int i = 0; i < kNumJoints; ++i)
      if (power_cut() || overheated(i)) reported_mode_[i] = power_cut() ? kMotorDamping : kMotorOverheat;
  }
  const BackendStatus st = backend_->wait_next_tick();
  ++steps_;
  ++stats_.steps;
  tick_ = static_cast<uint32_t>(steps_);  // 1 ms per step
  time_ = static_cast<double>(steps_) * options_.backend.control_period;
  backend_->read(state_);
  const double dt = options_.backend.control_period;
  for (int i = 0; i < kNumJoints; ++i) {
    ddq_[i] = (state_.dq[i] - dq_prev_[i]) / dt;
    dq_prev_[i] = state_.dq[i];
  }
  update_thermal_and_battery();
  return st;
}

void Go1Emulator::update_thermal_and_battery() {
  const double dt = options_.backend.control_period;
  double power = kIdlePower;
  for (int i = 0; i < kNumJoints; ++i) {
    const double tau = state_.tau[i];
    double& t = motor_temperature_[i];
    t += dt / kThermalTime * (kAmbientTemperature + kThermalGain * tau * tau - t);
    power += std::abs(tau * state_.dq[i]) + kCopperLoss * tau * tau;
  }
  const double soc = std::max(0.0, kInitialSoc - battery_used_ah_ / kBatteryCapacity * 100.0);
  const double volts = kBatteryCells * (3.5 + 0.7 * soc / 100.0);
  battery_current_ = power / volts;  // [A], discharging
  battery_used_ah_ += battery_current_ * dt / 3600.0;
}

void Go1Emulator::current_low_state(Go1LowState& s) const {
  const Go1EmulatorFaults& f = options_.faults;
  s = Go1LowState{};
  // docs/go1-protocol.md §3.2: SN byte 0 robot type (4 = Go1), byte 1 model (3 = EDU)
  s.SN[0] = static_cast<uint32_t>(kRobotTypeGo1) | (static_cast<uint32_t>(kModelEdu) << 8) | (0x1Du << 16);
  s.SN[1] = 0x0000A127u;
  s.version[0] = 0x00030806u;  // SDK v3.8.6 era firmware (not checked by any client)
  s.version[1] = 0;
  s.bandWidth = 0;
  // ---- IMU (docs/go1-protocol.md §7) ----
  const Eigen::Quaterniond& q = state_.imu.orientation;
  s.imu.quaternion = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
                      static_cast<float>(q.z())};
  for (int k = 0; k < 3; ++k) {
    s.imu.gyroscope[k] = static_cast<float>(state_.imu.gyro[k] + f.imu_bias[k]);
    s.imu.accelerometer[k] = static_cast<float>(state_.imu.accelerometer[k]);
  }
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  s.imu.rpy[0] = static_cast<float>(std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y)));
  s.imu.rpy[1] = static_cast<float>(std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0)));
  s.imu.rpy[2] = static_cast<float>(std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)));
  s.imu.temperature = kImuTemperature;
  // ---- motors 0..11; slots 12..19 unused on the Go1 (zero) ----
  for (int i = 0; i < kWireMotors; ++i) {
    Go1MotorState& m = s.motorState[i];
    if (i >= kNumJoints) {
      m = Go1MotorState{};
      m.mode = 0;
      continue;
    }
    m.mode = reported_mode_[i];
    m.q = static_cast<float>(state_.q[i] + f.joint_offset[i]);
    m.dq = static_cast<float>(state_.dq[i]);
    m.ddq = static_cast<float>(std::trunc(ddq_[i]));
    m.tauEst = static_cast<float>(state_.tau[i]);  // applied torque; the wire keeps 1/256 N m
    double temp = motor_temperature_[i];
    if (reported_mode_[i] == kMotorOverheat) temp = std::max(temp, kOverheatTemperature);
    m.temperature = static_cast<int8_t>(std::lround(std::clamp(temp, -128.0, 127.0)));
  }
  // ---- battery ----
  const double soc = std::max(0.0, kInitialSoc - battery_used_ah_ / kBatteryCapacity * 100.0);
  s.bms.version_h = 1;
  s.bms.version_l = 2;
  s.bms.bms_status = 1;  // discharge
  s.bms.SOC = static_cast<uint8_t>(std::lround(soc));
  s.bms.current = static_cast<int32_t>(std::lround(-battery_current_ * 1000.0));  // [mA], < 0 discharging
  s.bms.cycle = 37;
  s.bms.BQ_NTC = {31, 30};
  s.bms.MCU_NTC = {33, 32};
  const double cell_mv = (3.5 + 0.7 * soc / 100.0) * 1000.0;
  const uint16_t cell = static_cast<uint16_t>(std::lround(cell_mv / 32.0) * 32);  // the wire's 32 mV steps
  for (int k = 0; k < kBatteryCells; ++k) s.bms.cell_vol[k] = cell;
  // ---- foot force sensors (docs/model-choices.md §4) ----
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (f.no_foot_sensors) {
      s.footForce[leg] = 0;
      continue;
    }
    const double counts =
        options_.foot_sensor.offset[leg] + options_.foot_sensor.gain * state_.foot_force[leg];
    s.footForce[leg] = static_cast<int16_t>(std::lround(std::clamp(counts, -32768.0, 32767.0)));
  }
  s.tick = tick_;
}

void Go1Emulator::reply() {
  const Go1EmulatorFaults& f = options_.faults;
  ++stats_.replies_built;
  // Always the same draws per reply, whichever faults are on: the sequence depends only on the seed.
  const double r_loss = uniform(), r_corrupt = uniform(), r_reorder = uniform();
  const std::size_t flip_at = static_cast<std::size_t>(next_random() % kLowStateCrcCovered);
  const uint8_t flip_mask = static_cast<uint8_t>(1 + next_random() % 255);

  bool dropped = false;
  if (f.silence_after >= 0.0 && time_ >= f.silence_after) {
    if (!silence_started_) {
      silence_started_ = true;
      record_fault(EmulatorFault::Silence);
    }
    ++stats_.dropped_silence;
    dropped = true;
  }
  if (!dropped && f.burst_loss_time >= 0.0 && !burst_started_ && time_ >= f.burst_loss_time) {
    burst_started_ = true;
    burst_left_ = f.burst_loss_count;
    record_fault(EmulatorFault::BurstLoss);
  }
  if (!dropped && burst_left_ > 0) {
    --burst_left_;
    ++stats_.dropped_burst;
    dropped = true;
  }
  if (!dropped && r_loss < f.loss) {
    ++stats_.dropped_loss;
    dropped = true;
  }
  if (!dropped) {
    Slot& s = line_[line_tail_ % line_.size()];
    Go1LowState low;
    current_low_state(low);
    encode_low_state(low, s.original.data());
    s.sent = s.original;
    s.corrupted = r_corrupt < f.corrupt;
    if (s.corrupted) {  // one byte of the CRC-covered range: always caught by a CRC-32
      s.sent[flip_at] ^= flip_mask;
      ++stats_.corrupted;
    }
    s.reorder = r_reorder < f.reorder;
    s.built = steps_;
    s.due = steps_ + static_cast<uint64_t>(f.delay_ticks);
    if (f.delay_ticks > 0) ++stats_.delayed;
    ++line_tail_;
  }
  // ---- release what is due now ----
  outbox_n_ = 0;
  outbox_i_ = 0;
  while (line_head_ < line_tail_ && line_[line_head_ % line_.size()].due <= steps_) {
    const Slot& d = line_[line_head_ % line_.size()];
    ++line_head_;
    if (d.reorder && !has_held_) {  // it waits for its successor
      held_ = d;
      has_held_ = true;
      continue;
    }
    emit(d, false);
    if (has_held_) {
      emit(held_, true);
      has_held_ = false;
      ++stats_.reordered;
    }
  }
}

void Go1Emulator::emit(const Slot& s, bool reordered) {
  if (outbox_n_ >= static_cast<int>(outbox_.size())) return;  // cannot happen: <= 2 per reply
  outbox_[outbox_n_] = s;
  outbox_reordered_[outbox_n_] = reordered;
  ++outbox_n_;
}

bool Go1Emulator::pop_outgoing(uint8_t* out) {
  if (outbox_i_ >= outbox_n_) return false;
  const Slot& s = outbox_[outbox_i_];
  const bool reordered = outbox_reordered_[outbox_i_];
  ++outbox_i_;
  std::copy(s.sent.begin(), s.sent.end(), out);
  ++stats_.replies_out;
  if (events_ && options_.record_states) {
    EmulatorEvent& e = scratch_event_;
    e.kind = EmulatorEvent::Kind::State;
    e.corrupted = s.corrupted;
    e.delayed_ticks = static_cast<uint32_t>(steps_ - s.built);
    e.reordered = reordered;
    e.length = static_cast<uint32_t>(kLowStateLength);
    e.bytes = s.original;
    record(e);
  }
  return true;
}

}  // namespace quadctl
