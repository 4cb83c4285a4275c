#include "backends/go1/go1_low_backend.hpp"

#include "backends/go1/go1_sensor_model.hpp"
#include "common/clock.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace quadctl {

namespace {

constexpr const char* kJointNames[kNumJoints] = {"FR_hip",   "FR_thigh", "FR_calf",  "FL_hip",
                                                 "FL_thigh", "FL_calf",  "RR_hip",   "RR_thigh",
                                                 "RR_calf",  "RL_hip",   "RL_thigh", "RL_calf"};
// Consecutive states in which a motor we drive in servo mode reports another mode before the
// backend says motor_off (the state may lag the command by a tick or two).
constexpr int kModeMismatchTicks = 10;

}  // namespace

Go1LowBackend::Go1LowBackend(const Go1LowBackendOptions& options) : options_(options) {}

Go1LowBackend::~Go1LowBackend() = default;

double Go1LowBackend::now() const { return monotonic_seconds(); }

BackendStatus Go1LowBackend::fail(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(error_, sizeof(error_), fmt, args);
  va_end(args);
  return BackendStatus::Error;
}

BackendStatus Go1LowBackend::configure() {
  const Go1LowBackendOptions& o = options_;
  if (o.control_period != 0.001 && o.control_period != 0.002)
    return fail("control period %g s: the Go1 low level runs at 1 kHz (0.001) or 500 Hz (0.002)",
                o.control_period);
  if (o.power_level < 1 || o.power_level > 10)
    return fail("power level %d: expected 1..10 (PowerProtect limit 100 W x level)", o.power_level);
  if (o.robot_port < 1 || o.robot_port > 65535 || o.local_port < 1 || o.local_port > 65535)
    return fail("ports must be in 1..65535 (robot %d, local %d)", o.robot_port, o.local_port);
  if (!(o.link_timeout >= 2 * o.control_period && o.link_timeout <= 1.0))
    return fail("link timeout %g s: expected 2 periods to 1 s", o.link_timeout);
  if (!(o.shutdown_damping >= 0.5 && o.shutdown_damping <= 10.0))
    return fail("shutdown damping %g s: expected 0.5 to 10 s", o.shutdown_damping);
  if (!(o.start_timeout > 0 && o.start_timeout <= 60) || o.start_fresh_states < 1)
    return fail("start timeout %g s / fresh states %d out of range", o.start_timeout, o.start_fresh_states);
  if (!(o.damping_kd >= 0 && o.damping_kd <= 10)) return fail("damping Kd %g: expected 0..10", o.damping_kd);
  if (!link_.open(o.robot_ip, o.robot_port, o.local_port)) return fail("%s", link_.error());
  return BackendStatus::Ok;
}

void Go1LowBackend::damping_command(Go1LowCmd& cmd) const {
  for (int j = 0; j < kNumJoints; ++j) {  // docs/go1-protocol.md §10: mode 0x00 is damping
    Go1MotorCmd& m = cmd.motorCmd[j];
    m.mode = kMotorDamping;
    m.q = kPosStopF32;
    m.dq = 0.0f;
    m.Kp = 0.0f;
    m.Kd = static_cast<float>(options_.damping_kd);
    m.tau = 0.0f;
  }
}

BackendStatus Go1LowBackend::send(const Go1LowCmd& cmd) {
  encode_low_cmd(cmd, tx_.data(), &clamps_, options_.encrypted_crc);
  stats_.clamped = clamps_.total();
  if (!link_.send(tx_.data(), tx_.size())) return fail("%s", link_.error());
  return BackendStatus::Ok;
}

int Go1LowBackend::drain(bool* got_new) {
  *got_new = false;
  double arrival = 0.0, newest_arrival = 0.0;
  for (;;) {
    const long n = link_.receive(rx_.data(), rx_.size(), &arrival);
    if (n == 0) break;
    if (n < 0) {
      fail("%s", link_.error());
      return -1;
    }
    Go1LowState s;
    const WireStatus ws = decode_low_state(rx_.data(), static_cast<std::size_t>(n), s);
    if (!count_received(ws, stats_)) continue;
    if (have_state_ && static_cast<int32_t>(s.tick - state_.tick) <= 0) {  // serial order: wraps
      ++stats_.old_states;
      continue;
    }
    if (have_state_) {
      const uint64_t advance = s.tick - state_.tick;
      const uint64_t period_ms = static_cast<uint64_t>(std::llround(options_.control_period * 1e3));
      if (advance > period_ms) ++stats_.tick_gaps;
      stats_.max_tick_gap = std::max(stats_.max_tick_gap, advance);
    } else {
      first_tick_ = s.tick;
    }
    state_ = s;
    have_state_ = true;
    *got_new = true;
    newest_arrival = arrival;
  }
  if (*got_new) link_.note_latency(newest_arrival);
  return 0;
}

BackendStatus Go1LowBackend::activate() {
  if (!link_.is_open()) return fail("activate before configure");
  // Start-up (docs/real-robot.md): zero-torque commands (InitCmdData: servo mode, PosStopF,
  // VelStopF, no gains) until the state is fresh: a run of start_fresh_states valid states with an
  // advancing tick, none more than link_timeout after the one before. A period without a new state
  // does not break the run (a reordered or late reply, a busy host): only a silence the running
  // link would call lost does.
  const Go1LowCmd zero_torque;
  timespec next = monotonic_now();
  const double start = now();
  int fresh = 0;
  double last_new = -1e9;
  while (fresh < options_.start_fresh_states) {
    if (options_.interrupt != nullptr && options_.interrupt->load())
      return fail(
          "start-up interrupted by a signal while waiting for the robot's first states (%d of %d fresh); "
          "only zero-torque commands were sent",
          fresh, options_.start_fresh_states);
    if (now() - start > options_.start_timeout)
      return fail(
          "no fresh state from the robot at %s:%d within %.1f s (%llu datagrams received, %llu valid, "
          "%llu CRC errors, %llu short, %llu bad; %llu commands sent, %llu send errors). Check: the robot "
          "is on and in low-level mode (remote: L2+A, L2+A, L2+B, then L1+L2+START), this PC is on "
          "192.168.123.x on the wired port, and no other program sends to the robot",
          options_.robot_ip.c_str(), options_.robot_port, options_.start_timeout,
          static_cast<unsigned long long>(stats_.datagrams), static_cast<unsigned long long>(stats_.valid),
          static_cast<unsigned long long>(stats_.crc_errors),
          static_cast<unsigned long long>(stats_.short_packets),
          static_cast<unsigned long long>(stats_.bad_packets), static_cast<unsigned long long>(stats_.sent),
          static_cast<unsigned long long>(stats_.send_errors));
    if (send(zero_torque) == BackendStatus::Error) return BackendStatus::Error;
    add_period(next, options_.control_period);
    sleep_until(next);
    bool got_new = false;
    if (drain(&got_new) < 0) return BackendStatus::Error;
    if (got_new) {
      const double t = now();
      fresh = t - last_new > options_.link_timeout ? 1 : fresh + 1;
      last_new = t;
    }
  }
  // Plausible joint angles: within the SDK's limits (+ the PositionProtect margin), and lying on
  // the folded legs when that is how the user says the robot starts.
  const Go1SafetyLimits& lim = safety_.limits();
  for (int j = 0; j < kNumJoints; ++j) {
    const Go1MotorState& m = state_.motorState[j];
    const double q = m.q, margin = options_.position_protect_margin;
    if (!std::isfinite(q) || q < lim.min[j % 3] - margin || q > lim.max[j % 3] + margin)
      return fail("start-up: %s reads %.3f rad, outside its range [%.3f, %.3f] (+ %.3f): a joint offset or "
                  "a wrong robot; not starting",
                  kJointNames[j], q, lim.min[j % 3], lim.max[j % 3], margin);
    if (m.mode == kMotorOverheat)
      return fail("start-up: %s reports overheat (mode 0x08): let the motors cool down", kJointNames[j]);
    if (options_.expect_lying && std::abs(q - options_.lying_joints[j % 3]) > options_.lying_tolerance)
      return fail("start-up: %s reads %.3f rad, but lying on folded legs it would be %.3f +- %.2f: lay the "
                  "robot down, or hang it up and start with --suspended",
                  kJointNames[j], q, options_.lying_joints[j % 3], options_.lying_tolerance);
  }
  for (int leg = 0; leg < kNumLegs; ++leg) foot_floor_[leg] = state_.footForce[leg];
  last_valid_time_ = now();
  link_lost_ = false;
  return BackendStatus::Ok;
}

void Go1LowBackend::to_robot_state(RobotState& s) {
  s.time = static_cast<uint32_t>(state_.tick - first_tick_) * 1e-3;  // the robot's clock [ms]
  s.has_ground_truth = false;
  for (int j = 0; j < kNumJoints; ++j) {
    const Go1MotorState& m = state_.motorState[j];
    s.q[j] = m.q;
    s.dq[j] = m.dq;
    s.tau[j] = m.tauEst;
    s.tau_peak[j] = std::abs(m.tauEst);
  }
  const Go1Imu& imu = state_.imu;
  // The board's float quaternion (w, x, y, z), normalised. One far from unit length (all zero: no
  // IMU data) is no orientation: NaN, which the controller's bad_state check turns into damping.
  s.imu.orientation =
      Eigen::Quaterniond(imu.quaternion[0], imu.quaternion[1], imu.quaternion[2], imu.quaternion[3]);
  const double norm = s.imu.orientation.norm();
  if (norm > 0.5 && norm < 1.5) s.imu.orientation.normalize();
  else s.imu.orientation.coeffs().setConstant(NAN);
  s.imu.gyro = Eigen::Vector3d(imu.gyroscope[0], imu.gyroscope[1], imu.gyroscope[2]);
  s.imu.accelerometer = Eigen::Vector3d(imu.accelerometer[0], imu.accelerometer[1], imu.accelerometer[2]);
  // Foot contact from the raw foot sensor counts: above the leg's lowest reading so far by the
  // threshold (an auto-zero; the estimator's ContactEstimator calibrates per leg and is what the
  // controller uses with the estimator).
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double raw = state_.footForce[leg];
    s.foot_force[leg] = raw;
    s.foot_contact[leg] = raw_foot_contact(raw, foot_floor_[leg], options_.foot_contact_threshold);
  }
}

void Go1LowBackend::check_motors() {
  // Motor faults the robot reports: overheat (mode 0x08) at once; a motor we drive in servo mode
  // that reports another mode for a while (power cut, motor board reset).
  motor_fault_ = RobotFault::None;
  motor_fault_joint_ = -1;
  int overheated = -1, off = -1;
  for (int j = 0; j < kNumJoints; ++j) {
    const uint8_t mode = state_.motorState[j].mode;
    if (mode == kMotorOverheat && overheated < 0) overheated = j;
    if (commanded_servo_ && mode != kMotorServo && off < 0) off = j;
  }
  mode_mismatch_ticks_ = off >= 0 ? mode_mismatch_ticks_ + 1 : 0;
  if (overheated >= 0) {
    motor_fault_ = RobotFault::MotorOverheat;
    motor_fault_joint_ = overheated;
  } else if (mode_mismatch_ticks_ > kModeMismatchTicks) {
    motor_fault_ = RobotFault::MotorOff;
    motor_fault_joint_ = off;
  }
}

BackendStatus Go1LowBackend::read(RobotState& state) {
  bool got_new = false;
  if (drain(&got_new) < 0) return BackendStatus::Error;
  const double t = now();
  if (got_new) {
    last_valid_time_ = t;
    link_lost_ = false;  // the link is back; the controller stays in damping until a resume
    check_motors();
  }
  // Stale or not, `state` is the newest valid state (the seam's contract: also on the first
  // tick after start-up, which may find nothing new yet).
  to_robot_state(state);
  state.fault = motor_fault_;
  state.fault_joint = motor_fault_joint_;
  if (!got_new) {
    ++stats_.stale_ticks;
    if (!link_lost_ && t - last_valid_time_ > options_.link_timeout) {
      link_lost_ = true;
      ++stats_.link_lost;
    }
  }
  state.fresh = got_new;
  stats_.last_state_age = t - last_valid_time_;
  if (link_lost_) {
    state.fault = RobotFault::LinkLost;
    state.fault_joint = -1;
  } else if (state.fault == RobotFault::None && pending_fault_ != RobotFault::None) {
    state.fault = pending_fault_;
    state.fault_joint = pending_fault_joint_;
  }
  return got_new ? BackendStatus::Ok : BackendStatus::Timeout;
}

BackendStatus Go1LowBackend::write(const MotorCommands& commands) {
  const bool damping = commands.damping || link_lost_;
  if (damping) {
    damping_command(cmd_);
    if (!commands.damping) ++stats_.damping_forced;
  } else {
    const Go1SafetyLimits& lim = safety_.limits();
    for (int j = 0; j < kNumJoints; ++j) {
      const MotorCommand& c = commands.joint[j];
      Go1MotorCmd& m = cmd_.motorCmd[j];
      m.mode = kMotorServo;
      m.q = static_cast<float>(c.q);
      m.dq = static_cast<float>(c.dq);
      m.tau = static_cast<float>(c.tau);
      m.Kp = static_cast<float>(c.kp);
      m.Kd = static_cast<float>(c.kd);
      // The SDK's PositionLimit, per joint and only on a position target: PosStopF stays the
      // sentinel (the SDK's call would turn it into a limit angle).
      if (m.q != kPosStopF32)
        m.q = static_cast<float>(std::clamp<double>(m.q, lim.min[j % 3], lim.max[j % 3]));
    }
  }
  commanded_servo_ = !damping;
  // The SDK's PositionProtect and PowerProtect on the measured state, every command.
  pending_fault_ = RobotFault::None;
  pending_fault_joint_ = -1;
  if (have_state_) {
    int joint = -1;
    // The SDK's PositionProtect narrows the range by its limit argument (measured against the SDK,
    // docs/go1-protocol.md): with its default 0.087 a lying Go1 (calf near -2.70) trips at once,
    // which is why the SDK examples leave it commented out. Called with -margin it trips past
    // the limits + margin, the documented intent.
    const int position = safety_.position_protect(cmd_, state_, -options_.position_protect_margin, &joint);
    const int power = safety_.power_protect(cmd_, state_, options_.power_level);
    if (position < 0) {
      pending_fault_ = RobotFault::PositionProtect;
      pending_fault_joint_ = joint;
      ++stats_.position_trips;
    } else if (power < 0) {
      pending_fault_ = RobotFault::PowerProtect;
      ++stats_.power_trips;
    }
    if (position < 0 || power < 0) {
      damping_command(cmd_);
      commanded_servo_ = false;
    }
  }
  return send(cmd_);
}

BackendStatus Go1LowBackend::deactivate() {
  if (!link_.is_open()) return BackendStatus::Ok;
  // Damping for shutdown_damping seconds, then stop (the SDK examples just stop sending).
  Go1LowCmd cmd;
  damping_command(cmd);
  timespec next = monotonic_now();
  const long periods =
      static_cast<long>(std::ceil(options_.shutdown_damping / options_.control_period - 1e-9));
  BackendStatus status = BackendStatus::Ok;
  for (long i = 0; i < periods; ++i) {
    if (send(cmd) == BackendStatus::Error) status = BackendStatus::Error;
    ++stats_.damping_forced;
    add_period(next, options_.control_period);
    sleep_until(next);
    bool got_new = false;
    drain(&got_new);
  }
  commanded_servo_ = false;
  return status;
}

bool Go1LowBackend::link_health(LinkHealth& out) const {
  out = stats_;
  return true;
}

}  // namespace quadctl
