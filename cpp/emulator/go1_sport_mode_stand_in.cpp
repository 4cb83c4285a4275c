#include "emulator/go1_sport_mode_stand_in.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/range.hpp"
#include "control/mode_machine.hpp"
#include "core/leg_model.hpp"

namespace quadctl {

namespace {

// Plausible figures where the stand-in models nothing (docs/go1-emulator.md, "The high level").
constexpr int8_t kImuTemperature = 38;      // [deg C]
constexpr int8_t kMotorTemperature = 30;    // [deg C] no thermal model at the high level
constexpr uint8_t kBatterySoc = 90;         // [%] no battery model at the high level
constexpr uint16_t kCellMillivolts = 4128;  // 3.5 + 0.7 * 0.9 V in the wire's 32 mV steps

// The CRC-covered range of a HighState (docs/go1-protocol.md §7): bytes 0..1079.
constexpr std::size_t kHighStateCrcCovered = (kHighStateLength / 4 - 1) * 4;

ControllerSettings stand_in_settings(ControllerSettings s) {
  s.modes.velocity_source = VelocitySource::Command;  // HighCmd velocity / yawSpeed
  s.modes.pose_source = PoseSource::Estimator;        // HighState.position is odometry
  // The sport mode's velocity is the trunk's: the stand-in's body kinematics take the twist at the
  // body centre (Eq. 39/40, the feet's centroid: the trunk origin of the symmetric Go1 stance).
  s.body_frame = BodyFrame::BodyCentre;
  s.auto_stand = false;
  s.auto_walk = false;
  return s;
}

float finite_or_zero(float v, bool& bad) {
  if (std::isfinite(v)) return v;
  bad = true;
  return 0.0f;
}

}  // namespace

Go1SportModeStandIn::Go1SportModeStandIn(const Go1SportModeOptions& options) : options_(options) {
  const Go1SportModeFaults& f = options_.faults;
  const std::string who = "Go1SportModeStandIn: ";
  if (options_.model == nullptr) throw std::invalid_argument(who + "no robot model");
  check_range(f.loss, closed(0.0, 1.0), who + "loss (a probability)");
  check_range(f.corrupt, closed(0.0, 1.0), who + "corrupt (a probability)");
  check_range(f.delay_ticks, closed(0, kMaxDelayTicks), who + "delay [ticks]");
  check_range(f.burst_loss_count, at_least(0), who + "burst loss count");
  for (double t : {f.burst_loss_time, f.silence_after}) check_range(t, Range{}, who + "fault time");
  check_range(options_.state_rate, open_closed(0.0, 1000.0), who + "state rate [Hz]");
  if (options_.backend.control_period != 0.001)
    throw std::invalid_argument(who + "the control period must be 1 ms (the Go1's tick)");
  check_range(options_.foot_sensor.offset, Range{}, who + "foot sensor offset");
  check_range(options_.foot_sensor.gain, Range{}, who + "foot sensor gain");

  options_.controller = stand_in_settings(options_.controller);
  backend_ = std::make_unique<MujocoBackend>(options_.backend);
  controller_ = std::make_unique<QuadrupedController>(*options_.model, options_.controller);
  rng_ = f.seed;
  line_size_ = static_cast<std::size_t>(f.delay_ticks) + 1;
  line_ = std::make_unique<Slot[]>(line_size_);
  backend_->read(state_);
  refresh_state();  // the content before the first step
}

// splitmix64, as Go1Emulator: the same sequence on every platform.
uint64_t Go1SportModeStandIn::next_random() {
  uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Go1SportModeStandIn::uniform() { return static_cast<double>(next_random() >> 11) * 0x1.0p-53; }

WireStatus Go1SportModeStandIn::receive(const uint8_t* data, std::size_t length) {
  ++stats_.datagrams;
  Go1HighCmd c;
  const WireStatus st = decode_high_cmd(data, length, c);  // docs/go1-protocol.md §9
  if (st != WireStatus::Ok) {
    ++stats_.bad_packets[std::min<std::size_t>(static_cast<std::size_t>(st), stats_.bad_packets.size() - 1)];
    return st;
  }
  ++stats_.commands;
  latest_ = c;
  fresh_command_ = true;
  return st;
}

// The latest HighCmd, once, into what it wants (the mode table of docs/go1-emulator.md) and, for
// velocity walking, a velocity command; then, every step, the ModeRequest that gets the controller
// there, only when the controller would act on it.
void Go1SportModeStandIn::apply_command() {
  if (fresh_command_) {
    fresh_command_ = false;
    const bool first = !has_command_;
    has_command_ = true;
    last_command_time_ = time_;
    const Go1HighCmd& c = latest_;
    bool held = false;
    switch (c.mode) {
      case static_cast<uint8_t>(Go1HighMode::Idle):
      case static_cast<uint8_t>(Go1HighMode::ForceStand):
      case static_cast<uint8_t>(Go1HighMode::StandUp):
      case static_cast<uint8_t>(Go1HighMode::RecoveryStand):
        want_ = Want::Stand;
        stand_mode_ = c.mode == static_cast<uint8_t>(Go1HighMode::ForceStand) ? 1 : 0;
        break;
      case static_cast<uint8_t>(Go1HighMode::VelocityWalk):
        if (c.gaitType == static_cast<uint8_t>(Go1Gait::Idle)) {
          want_ = Want::Stand;
          stand_mode_ = 0;
        } else if (c.gaitType <= static_cast<uint8_t>(Go1Gait::TrotObstacle)) {
          want_ = Want::Trot;
          gait_type_ = c.gaitType;
        } else {
          held = true;  // no such gait
        }
        break;
      case static_cast<uint8_t>(Go1HighMode::StandDown): want_ = Want::LieDown; break;
      case static_cast<uint8_t>(Go1HighMode::Damping): want_ = Want::Damping; break;
      default: held = true;  // 3, 4 (reserved), 9 and above: not emulated
    }
    if (held) {
      ++stats_.ignored_modes;
      if (first) want_ = Want::Stand;  // a Go1 in sport mode stands after power-on
    }
    if (!held && want_ == Want::Trot) {
      bool bad = false;
      command_.velocity =
          Eigen::Vector3d(finite_or_zero(c.velocity[0], bad), finite_or_zero(c.velocity[1], bad),
                          finite_or_zero(c.yawSpeed, bad));
      if (bad) ++stats_.nonfinite_velocity;
      ++command_.velocity_seq;  // the controller clamps to safety.max_velocity
    }
  }
  if (!has_command_) return;  // lying, motors off, until the first HighCmd
  const ModeRequest r = request_for(want_);
  if (r == ModeRequest::None) return;
  ++command_.mode_seq;
  command_.mode = r;
  ++stats_.mode_requests;
}

ModeRequest Go1SportModeStandIn::request_for(Want want) const {
  const ControlMode mode = controller_->mode();
  const LocomotionPhase phase = controller_->locomotion_phase();
  ModeRequest r = ModeRequest::None;
  if (want == Want::Damping) {
    r = ModeRequest::EStop;
  } else if (mode == ControlMode::Damping) {
    r = want == Want::Lie ? ModeRequest::None : ModeRequest::Resume;  // then the mode's request
  } else {
    switch (want) {
      case Want::Stand: r = ModeRequest::Stand; break;
      case Want::LieDown: r = ModeRequest::LieDown; break;
      case Want::Trot:
        // No velocity command for the controller's command_timeout: its watchdog stops the gait,
        // and the stale command does not start it again.
        if (time_ - last_command_time_ > options_.controller.safety.command_timeout) break;
        if (mode == ControlMode::Passive || mode == ControlMode::LieDown) r = ModeRequest::Stand;  // up first
        else if (mode == ControlMode::Stand || is_gait_mode(mode)) r = ModeRequest::Trot;
        break;  // StandUp: on the way
      default: break;
    }
  }
  if (r == ModeRequest::None) return r;
  // Only a request the controller acts on: no "ignored" status events, no repeats of a stop or a
  // keep that is already under way.
  const ModeTransition t = next_mode(mode, r, phase);
  switch (t.action) {
    case ModeAction::None:
    case ModeAction::Ignore: return ModeRequest::None;
    case ModeAction::KeepGait: return phase == LocomotionPhase::Stepping ? ModeRequest::None : r;
    case ModeAction::StopGait: return phase == t.phase ? ModeRequest::None : r;
    default: return r;
  }
}

BackendStatus Go1SportModeStandIn::step() {
  apply_command();
  controller_->step(state_, command_, time_, out_);
  stats_.controller_events += static_cast<uint64_t>(out_.num_events);
  backend_->write(out_.commands);
  const BackendStatus st = backend_->wait_next_tick();
  ++steps_;
  ++stats_.steps;
  tick_ = static_cast<uint32_t>(steps_);
  time_ = static_cast<double>(steps_) * options_.backend.control_period;
  backend_->read(state_);
  // Fresh content every 1 / state_rate s of emulated time; the same bytes in between.
  const uint64_t index =
      static_cast<uint64_t>(std::floor(static_cast<double>(steps_) * options_.state_rate / 1000.0 + 1e-9));
  if (index != refresh_index_) {
    refresh_index_ = index;
    refresh_state();
  }
  return st;
}

uint8_t Go1SportModeStandIn::reported_mode() const {
  switch (controller_->mode()) {
    case ControlMode::Passive: return static_cast<uint8_t>(Go1HighMode::StandDown);  // lying
    case ControlMode::StandUp: return static_cast<uint8_t>(Go1HighMode::StandUp);
    case ControlMode::Stand: return stand_mode_;  // 0 or 1, as commanded
    case ControlMode::Walk:
    case ControlMode::Trot: return static_cast<uint8_t>(Go1HighMode::VelocityWalk);
    case ControlMode::LieDown: return static_cast<uint8_t>(Go1HighMode::StandDown);
    case ControlMode::Damping: return static_cast<uint8_t>(Go1HighMode::Damping);
  }
  return 0;
}

void Go1SportModeStandIn::refresh_state() {
  ++stats_.state_refreshes;
  Go1HighState& h = high_;
  h = Go1HighState{};
  h.SN[0] = static_cast<uint32_t>(Go1Emulator::kRobotTypeGo1) |
            (static_cast<uint32_t>(Go1Emulator::kModelEdu) << 8) | (0x1Du << 16);
  h.SN[1] = 0x0000A127u;
  h.version[0] = 0x00030806u;
  // ---- IMU: the backend's (the Go1 sensor model's unless ideal) ----
  const ImuState& imu = state_.imu;
  const Eigen::Quaterniond& q = imu.orientation;
  h.imu.quaternion = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
                      static_cast<float>(q.z())};
  for (int k = 0; k < 3; ++k) {
    h.imu.gyroscope[k] = static_cast<float>(imu.gyro[k]);
    h.imu.accelerometer[k] = static_cast<float>(imu.accelerometer[k]);
  }
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  roll_pitch_yaw(q, roll, pitch, yaw);
  h.imu.rpy = {static_cast<float>(roll), static_cast<float>(pitch), static_cast<float>(yaw)};
  h.imu.temperature = kImuTemperature;
  // ---- motors 0..11 ----
  const ControlMode mode = controller_->mode();
  const bool motors_off = mode == ControlMode::Damping || mode == ControlMode::Passive;
  for (int i = 0; i < kWireMotors; ++i) {
    Go1MotorState& m = h.motorState[i];
    if (i >= kNumJoints) {
      m = Go1MotorState{};
      m.mode = 0;
      continue;
    }
    m.mode = motors_off ? kMotorDamping : kMotorServo;
    m.q = static_cast<float>(state_.q[i]);
    m.dq = static_cast<float>(state_.dq[i]);
    m.tauEst = static_cast<float>(state_.tau[i]);
    m.temperature = kMotorTemperature;
  }
  h.bms.version_h = 1;
  h.bms.version_l = 2;
  h.bms.bms_status = 1;
  h.bms.SOC = kBatterySoc;
  h.bms.cycle = 37;
  for (int k = 0; k < 6; ++k) h.bms.cell_vol[k] = kCellMillivolts;
  // ---- foot force: raw counts (the sensor model's, or the low level's FootForceSensor) ----
  const bool raw = options_.backend.sensors.model == SensorModelKind::Go1;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double counts =
        raw ? state_.foot_force[leg]
            : options_.foot_sensor.offset[leg] + options_.foot_sensor.gain * state_.foot_force[leg];
    h.footForce[leg] = static_cast<int16_t>(std::lround(std::clamp(counts, -32768.0, 32767.0)));
  }
  // ---- the sport mode's own fields ----
  h.mode = reported_mode();
  h.gaitType = is_gait_mode(mode) ? gait_type_ : 0;
  h.footRaiseHeight = static_cast<float>(controller_->runtime().step_height);
  const BodyEstimate& e = controller_->estimate();
  for (int k = 0; k < 3; ++k) h.position[k] = static_cast<float>(e.position[k]);  // odometry: drifts
  h.bodyHeight = static_cast<float>(e.position.z());
  const double c = std::cos(e.yaw), s = std::sin(e.yaw);  // world -> the body's yaw frame
  const Eigen::Vector3d& v = e.linear_velocity;
  h.velocity[0] = static_cast<float>(c * v.x() + s * v.y());
  h.velocity[1] = static_cast<float>(-s * v.x() + c * v.y());
  h.velocity[2] = static_cast<float>(e.angular_velocity.z());
  h.yawSpeed = h.velocity[2];
  const QuadrupedModel& model = *options_.model;
  LegWorkspace ws;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegVector ql(state_.q[3 * leg], state_.q[3 * leg + 1], state_.q[3 * leg + 2]);
    const LegVector dql(state_.dq[3 * leg], state_.dq[3 * leg + 1], state_.dq[3 * leg + 2]);
    leg_jacobian(model.legs[leg], ql, ws);  // forward kinematics first
    const Eigen::Vector3d foot_velocity = ws.J * dql;
    for (int k = 0; k < 3; ++k) {
      h.footPosition2Body[leg][k] = static_cast<float>(ws.foot[k]);
      h.footSpeed2Body[leg][k] = static_cast<float>(foot_velocity[k]);
    }
  }
  encode_high_state(h, bytes_.data());
}

void Go1SportModeStandIn::reply() {
  const Go1SportModeFaults& f = options_.faults;
  ++stats_.replies_built;
  // Always the same draws per reply, whichever faults are on: the sequence depends only on the seed.
  const double r_loss = uniform(), r_corrupt = uniform();
  const std::size_t flip_at = static_cast<std::size_t>(next_random() % kHighStateCrcCovered);
  const uint8_t flip_mask = static_cast<uint8_t>(1 + next_random() % 255);
  if (f.silence_after >= 0.0 && time_ >= f.silence_after) {
    silence_started_ = true;
    ++stats_.dropped_silence;
    return;
  }
  if (f.burst_loss_time >= 0.0 && !burst_started_ && time_ >= f.burst_loss_time) {
    burst_started_ = true;
    burst_left_ = f.burst_loss_count;
  }
  if (burst_left_ > 0) {
    --burst_left_;
    ++stats_.dropped_burst;
    return;
  }
  if (r_loss < f.loss) {
    ++stats_.dropped_loss;
    return;
  }
  if (line_tail_ - line_head_ >= line_size_) ++line_head_;  // replies never popped: the oldest goes
  Slot& s = line_[line_tail_ % line_size_];
  s.sent = bytes_;
  if (r_corrupt < f.corrupt) {  // one byte of the CRC-covered range: always caught by a CRC-32
    s.sent[flip_at] ^= flip_mask;
    ++stats_.corrupted;
  }
  s.due = steps_ + static_cast<uint64_t>(f.delay_ticks);
  if (f.delay_ticks > 0) ++stats_.delayed;
  ++line_tail_;
}

bool Go1SportModeStandIn::pop_outgoing(uint8_t* out) {
  if (line_head_ >= line_tail_) return false;
  const Slot& s = line_[line_head_ % line_size_];
  if (s.due > steps_) return false;
  ++line_head_;
  std::copy(s.sent.begin(), s.sent.end(), out);
  ++stats_.replies_out;
  return true;
}

}  // namespace quadctl
