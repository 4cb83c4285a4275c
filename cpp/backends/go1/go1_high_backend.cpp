#include "backends/go1/go1_high_backend.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include "common/clock.hpp"

namespace quadctl {

namespace {

float clamped(double v, float lo, float hi, bool& clamped_any) {
  const float f = std::isnan(v) ? 0.0f : static_cast<float>(std::clamp(v, double(lo), double(hi)));
  if (std::isnan(v) || f != static_cast<float>(v)) clamped_any = true;
  return f;
}

// Bytes 22 .. 1079 of a HighState: everything the robot fills (the header and CRC excluded).
constexpr std::size_t kContentBegin = 22, kContentEnd = 1080;

}  // namespace

Go1HighBackend::Go1HighBackend(const Go1HighBackendOptions& options) : options_(options) {}

Go1HighBackend::~Go1HighBackend() = default;

double Go1HighBackend::now() const { return monotonic_seconds(); }

BackendStatus Go1HighBackend::fail(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(error_, sizeof(error_), fmt, args);
  va_end(args);
  return BackendStatus::Error;
}

BackendStatus Go1HighBackend::configure() {
  const Go1HighBackendOptions& o = options_;
  if (!(o.control_period >= 0.001 && o.control_period <= 0.02))
    return fail("control period %g s: expected 0.001 to 0.02 s (the SDK's example sends every 0.002)",
                o.control_period);
  if (o.robot_port < 1 || o.robot_port > 65535 || o.local_port < 1 || o.local_port > 65535)
    return fail("ports must be in 1..65535 (robot %d, local %d)", o.robot_port, o.local_port);
  if (!(o.link_timeout >= 2 * o.control_period && o.link_timeout <= 2.0))
    return fail("link timeout %g s: expected 2 periods to 2 s", o.link_timeout);
  if (!(o.state_timeout >= 0.025 && o.state_timeout <= 2.0))
    return fail("state timeout %g s: expected 0.025 to 2 s (HighState is refreshed every ~0.02 s)",
                o.state_timeout);
  if (!(o.shutdown_stop >= 0.2 && o.shutdown_stop <= 10.0))
    return fail("shutdown stop %g s: expected 0.2 to 10 s", o.shutdown_stop);
  if (!(o.start_timeout > 0 && o.start_timeout <= 60) || o.start_states < 2)
    return fail("start timeout %g s / start states %d out of range", o.start_timeout, o.start_states);
  if (!link_.open(o.robot_ip, o.robot_port, o.local_port)) return fail("%s", link_.error());
  return BackendStatus::Ok;
}

Go1HighCmd Go1HighBackend::high_cmd(const HighLevelCommand& c, bool* clamped_out) {
  Go1HighCmd h;  // InitCmdData on a zeroed HighCmd: head and level only
  bool any = false;
  switch (c.mode) {
    case SportCommand::Idle: h.mode = static_cast<uint8_t>(Go1HighMode::Idle); break;
    case SportCommand::StandUp: h.mode = static_cast<uint8_t>(Go1HighMode::StandUp); break;
    case SportCommand::Stand: h.mode = static_cast<uint8_t>(Go1HighMode::ForceStand); break;
    case SportCommand::StandDown: h.mode = static_cast<uint8_t>(Go1HighMode::StandDown); break;
    case SportCommand::Damping: h.mode = static_cast<uint8_t>(Go1HighMode::Damping); break;
    case SportCommand::Walk:
      h.mode = static_cast<uint8_t>(Go1HighMode::VelocityWalk);
      h.gaitType = static_cast<uint8_t>(Go1Gait::Trot);
      h.velocity[0] = clamped(c.twist[0], Go1HighRanges::kVxMin, Go1HighRanges::kVxMax, any);
      h.velocity[1] = clamped(c.twist[1], -Go1HighRanges::kVyMax, Go1HighRanges::kVyMax, any);
      h.yawSpeed = clamped(c.twist[2], -Go1HighRanges::kYawSpeedMax, Go1HighRanges::kYawSpeedMax, any);
      break;
  }
  if (clamped_out) *clamped_out = any;
  return h;
}

BackendStatus Go1HighBackend::send(const Go1HighCmd& cmd) {
  encode_high_cmd(cmd, tx_.data());
  if (!link_.send(tx_.data(), tx_.size())) return fail("%s", link_.error());
  return BackendStatus::Ok;
}

int Go1HighBackend::drain(bool* got_valid) {
  *got_valid = false;
  double arrival = 0.0, newest_arrival = 0.0;
  for (;;) {
    const long n = link_.receive(rx_.data(), rx_.size(), &arrival);
    if (n == 0) break;
    if (n < 0) {
      fail("%s", link_.error());
      return -1;
    }
    const WireStatus ws = decode_high_state(rx_.data(), static_cast<std::size_t>(n), state_);
    if (!count_received(ws, stats_)) continue;
    have_state_ = true;
    *got_valid = true;
    // A refresh: the content differs from the last sample's (HighState has no tick).
    if (std::memcmp(rx_.data() + kContentBegin, sample_.data() + kContentBegin,
                    kContentEnd - kContentBegin) != 0) {
      std::memcpy(sample_.data(), rx_.data(), kHighStateLength);
      fresh_ = true;
    }
    newest_arrival = arrival;
  }
  if (*got_valid) link_.note_latency(newest_arrival);
  return 0;
}

BackendStatus Go1HighBackend::activate() {
  if (!link_.is_open()) return fail("activate before configure");
  Go1HighCmd idle;  // mode 0: the robot stays as it is
  timespec next = monotonic_now();
  start_time_ = now();
  int valid = 0, refreshed = 0;
  while (valid < options_.start_states || refreshed < 2) {
    if (options_.interrupt != nullptr && options_.interrupt->load())
      return fail(
          "start-up interrupted by a signal while waiting for the robot's first states (%d valid); only "
          "idle commands were sent",
          valid);
    if (now() - start_time_ > options_.start_timeout)
      return fail(
          "no fresh HighState from the robot at %s:%d within %.1f s (%llu datagrams received, %llu valid, "
          "%llu CRC errors, %llu short, %llu bad; %d refreshed; %llu commands sent, %llu send errors). "
          "Check: the robot is on and in sport mode (its default after power-on), this PC is on "
          "192.168.123.x on the wired port (or the robot's Wi-Fi, 192.168.12.1), and no other program "
          "talks to port %d",
          options_.robot_ip.c_str(), options_.robot_port, options_.start_timeout,
          static_cast<unsigned long long>(stats_.datagrams), static_cast<unsigned long long>(stats_.valid),
          static_cast<unsigned long long>(stats_.crc_errors),
          static_cast<unsigned long long>(stats_.short_packets),
          static_cast<unsigned long long>(stats_.bad_packets), refreshed,
          static_cast<unsigned long long>(stats_.sent), static_cast<unsigned long long>(stats_.send_errors),
          options_.robot_port);
    if (send(idle) == BackendStatus::Error) return BackendStatus::Error;
    add_period(next, options_.control_period);
    sleep_until(next);
    bool got = false;
    fresh_ = false;
    if (drain(&got) < 0) return BackendStatus::Error;
    if (got) ++valid;
    if (fresh_) ++refreshed;
  }
  const Go1Imu& imu = state_.imu;
  const double norm =
      std::sqrt(imu.quaternion[0] * imu.quaternion[0] + imu.quaternion[1] * imu.quaternion[1] +
                imu.quaternion[2] * imu.quaternion[2] + imu.quaternion[3] * imu.quaternion[3]);
  if (!(norm > 0.9 && norm < 1.1))
    return fail("start-up: the robot's IMU quaternion has norm %.3f (no IMU data?): not starting", norm);
  const double t = now();
  last_valid_time_ = last_change_time_ = t;
  refresh_.first_refresh = refresh_.last_refresh = t - start_time_;
  refresh_.refreshes = 1;
  fresh_ = false;
  link_lost_ = stale_ = false;
  timely_refreshes_ = kFreshAgainRefreshes;
  return BackendStatus::Ok;
}

void Go1HighBackend::to_state(HighLevelState& s) const {
  const Go1HighState& h = state_;
  s.robot_mode = h.mode;
  s.position = Eigen::Vector3d(h.position[0], h.position[1], h.position[2]);
  s.velocity = Eigen::Vector3d(h.velocity[0], h.velocity[1], h.yawSpeed);
  s.body_height = h.bodyHeight;
  const Go1Imu& imu = h.imu;
  s.imu.orientation =
      Eigen::Quaterniond(imu.quaternion[0], imu.quaternion[1], imu.quaternion[2], imu.quaternion[3]);
  const double norm = s.imu.orientation.norm();
  if (norm > 0.5 && norm < 1.5) s.imu.orientation.normalize();
  else s.imu.orientation.coeffs().setConstant(NAN);  // no orientation: the estimate is not valid
  s.imu.gyro = Eigen::Vector3d(imu.gyroscope[0], imu.gyroscope[1], imu.gyroscope[2]);
  s.imu.accelerometer = Eigen::Vector3d(imu.accelerometer[0], imu.accelerometer[1], imu.accelerometer[2]);
  for (int j = 0; j < kNumJoints; ++j) {
    s.q[j] = h.motorState[j].q;
    s.dq[j] = h.motorState[j].dq;
    s.tau[j] = h.motorState[j].tauEst;
  }
  for (int leg = 0; leg < kNumLegs; ++leg) s.foot_force[leg] = h.footForce[leg];
}

BackendStatus Go1HighBackend::read(HighLevelState& state) {
  fresh_ = false;
  bool got = false;
  if (drain(&got) < 0) return BackendStatus::Error;
  const double t = now();
  if (got) {
    last_valid_time_ = t;
    link_lost_ = false;
  }
  if (fresh_) {
    const double interval = t - last_change_time_;
    refresh_.max_interval = std::max(refresh_.max_interval, interval);
    if (interval > 1.5 * 0.02) ++stats_.tick_gaps;  // a refresh later than 1.5 x the robot's 50 Hz
    stats_.max_tick_gap = std::max<uint64_t>(stats_.max_tick_gap, std::llround(1e3 * interval));
    last_change_time_ = t;
    ++refresh_.refreshes;
    refresh_.last_refresh = t - start_time_;
    // Fresh again only after a run of timely refreshes (hysteresis: a robot refreshing just slower
    // than the timeout stays stale instead of toggling at its refresh rate).
    timely_refreshes_ = interval <= options_.state_timeout ? timely_refreshes_ + 1 : 0;
    if (stale_ && timely_refreshes_ >= kFreshAgainRefreshes) stale_ = false;
  } else {
    ++stats_.stale_ticks;
  }
  if (!got && !link_lost_ && t - last_valid_time_ > options_.link_timeout) {
    link_lost_ = true;
    ++stats_.link_lost;
  }
  if (!stale_ && (t - last_change_time_ > options_.state_timeout ||
                  (fresh_ && timely_refreshes_ == 0 && refresh_.refreshes > 1))) {
    stale_ = true;  // no refresh for state_timeout, or one that came later than it
    timely_refreshes_ = 0;
    ++refresh_.stale_periods;
  }
  to_state(state);
  state.time = t - start_time_;
  state.fresh = fresh_;
  state.state_age = t - last_change_time_;
  state.fault = link_lost_ ? HighLevelFault::LinkLost
                : stale_   ? HighLevelFault::StaleState
                           : HighLevelFault::None;
  stats_.last_state_age = t - last_valid_time_;
  return got ? BackendStatus::Ok : BackendStatus::Timeout;
}

BackendStatus Go1HighBackend::write(const HighLevelCommand& command) {
  HighLevelCommand c = command;
  if (c.mode == SportCommand::Walk && (link_lost_ || stale_) && !c.twist.isZero()) {
    c.twist.setZero();  // no walking on a state that cannot be trusted, whatever was asked
    ++stats_.damping_forced;
  }
  bool clamped_any = false;
  const Go1HighCmd h = high_cmd(c, &clamped_any);
  if (clamped_any) {
    ++refresh_.velocity_clamps;
    ++stats_.clamped;
  }
  last_mode_ = c.mode;
  return send(h);
}

BackendStatus Go1HighBackend::deactivate() {
  if (!link_.is_open()) return BackendStatus::Ok;
  // Shutdown: a robot on its feet stops (zero velocity), then stands; one standing down or in
  // damping keeps that command (it is not made to stand up on the way out).
  const bool down = last_mode_ == SportCommand::StandDown || last_mode_ == SportCommand::Damping;
  HighLevelCommand stop;
  stop.mode = down ? last_mode_ : SportCommand::Walk;
  HighLevelCommand stand;
  stand.mode = down ? last_mode_ : SportCommand::Stand;
  timespec next = monotonic_now();
  const long periods = static_cast<long>(std::ceil(options_.shutdown_stop / options_.control_period - 1e-9));
  const uint8_t standing = static_cast<uint8_t>(Go1HighMode::ForceStand);
  BackendStatus status = BackendStatus::Ok;
  // Zero velocity for shutdown_stop; then the stand for at least shutdown_stop and until the robot
  // reports it (at most 4 x shutdown_stop more): its gait may take a few steps to stop.
  for (long i = 0; i < 6 * periods; ++i) {
    const bool stopping = i < periods;
    if (!stopping && i >= 2 * periods && (down || state_.mode == standing)) break;
    if (send(high_cmd(stopping ? stop : stand)) == BackendStatus::Error) status = BackendStatus::Error;
    add_period(next, options_.control_period);
    sleep_until(next);
    bool got = false;
    drain(&got);
  }
  last_mode_ = stand.mode;
  return status;
}

bool Go1HighBackend::link_health(LinkHealth& out) const {
  out = stats_;
  return true;
}

}  // namespace quadctl
