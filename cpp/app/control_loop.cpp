#include "app/control_loop.hpp"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

#include "app/allocation_counter.hpp"
#include "common/clock.hpp"
#include "estimation/state_estimator.hpp"

namespace quadctl {

void TickTimeHistogram::add(double t, double half_period) {
  const double b = std::max(t, 0.0) / kBin;
  ++count[b >= double(kBins) ? kBins : static_cast<std::size_t>(b)];
  ++n;
  if (t > half_period) ++over_half_period;
  max = std::max(max, t);
}

double TickTimeHistogram::percentile(double p) const {
  if (n == 0) return 0.0;
  const long rank = std::max(1L, static_cast<long>(std::ceil(p * n)));
  long seen = 0;
  for (std::size_t i = 0; i <= kBins; ++i)
    if ((seen += count[i]) >= rank) return i == kBins ? max : std::min(max, (i + 1) * kBin);
  return max;
}

double ControlLoopStats::rms_path_error() const {
  return path_error_n ? std::sqrt(path_error_sq / path_error_n) : NAN;
}

double ControlLoopStats::Estimator::rms_velocity_error() const {
  return velocity_error_n ? std::sqrt(velocity_error_sq / velocity_error_n) : NAN;
}

double ControlLoopStats::displacement() const {
  return walk_from.allFinite() ? (walk_to - walk_from).norm() : 0.0;
}

ControlLoop::ControlLoop(RobotBackend& backend, QuadrupedController& controller, LcmBridge& bridge,
                         const ControlLoopOptions& options)
    : backend_(backend),
      controller_(controller),
      bridge_(bridge),
      options_(options),
      schedule_(options.schedule) {}

void ModeSchedule::merge(CommandState& command, double now) {
  if (command.mode_seq != lcm_mode_seq_) {
    lcm_mode_seq_ = command.mode_seq;
    request_ = command.mode;
    ++mode_seq_;
  }
  for (; next_ < schedule_.size() && schedule_[next_].first <= now + 1e-9; ++next_) {
    request_ = schedule_[next_].second;
    ++mode_seq_;
    if (request_ == ModeRequest::EStop) ++extra_estops_;
  }
  command.mode_seq = mode_seq_;
  command.mode = request_;
  command.estop_seq += extra_estops_;
}

void WalkMetrics::add(ControlLoopStats& st, const Telemetry& tel, const Eigen::Vector2d& xy,
                      bool from_ground_truth, bool known, double dt) {
  const bool walking = tel.mode == ControlMode::Walk || tel.mode == ControlMode::Trot;
  if (!walking) {
    last_xy_.setConstant(NAN);
    return;
  }
  if (gait_start_ < 0) gait_start_ = tel.time;
  st.walk_time += dt;
  st.metrics_from_ground_truth = from_ground_truth;
  if (!known) st.pose_known = false;
  if (last_xy_.allFinite()) st.distance += (xy - last_xy_).norm();
  if (!st.walk_from.allFinite()) st.walk_from = xy;
  st.walk_to = xy;
  last_xy_ = xy;
  if (tel.velocity_source == VelocitySource::Path && tel.time - gait_start_ > 5.0) {
    st.path_error_sq += (tel.ref_position - Eigen::Vector2d(tel.x, tel.y)).squaredNorm();
    ++st.path_error_n;
  }
}

TickPacer::TickPacer(double period) : period_(period) {}

void TickPacer::start() {
  next_ = monotonic_now();
  last_wake_ = monotonic_seconds();
}

void TickPacer::wait(ControlLoopStats& st, const std::atomic<bool>& stop) {
  add_period(next_, period_);
  const double target = to_seconds(next_);
  const double before_sleep = monotonic_seconds();
  const double work = before_sleep - last_wake_;
  st.worst_work = std::max(st.worst_work, work);
  if (work > period_) ++st.late_work;
  const double late = before_sleep - target;
  if (late > 0.0) {
    ++st.overruns;
    if (late > period_) {  // more than a period behind: resynchronise instead of bursting ticks
      st.missed_ticks += static_cast<long>(late / period_);
      next_ = monotonic_now();
    }
  } else {
    sleep_until(next_, stop);
    st.worst_wake_late = std::max(st.worst_wake_late, monotonic_seconds() - target);
  }
  const double wake = monotonic_seconds();
  st.worst_period_error = std::max(st.worst_period_error, std::abs(wake - last_wake_ - period_));
  last_wake_ = wake;
}

void ControlLoop::account(const RobotState& state, const Telemetry& tel, double dt) {
  for (int j = 0; j < kNumJoints; ++j) {
    stats_.peak_torque[j] = std::max(stats_.peak_torque[j], state.tau_peak[j]);
    stats_.saturated_ticks[j] += tel.saturated[j] ? 1 : 0;
  }
  const bool walking = tel.mode == ControlMode::Walk || tel.mode == ControlMode::Trot;
  if (tel.has_estimate && tel.estimate.has_ground_truth) {
    const EstimateTelemetry& e = tel.estimate;
    ControlLoopStats::Estimator& es = stats_.estimator;
    es.ran = true;
    es.final_drift = e.position_error.head<2>().norm();
    es.final_yaw_error = e.yaw_error;
    es.max_position_error = std::max(es.max_position_error, e.position_error.norm());
    if (walking) {
      es.velocity_error_sq += e.velocity_error.head<2>().squaredNorm();
      ++es.velocity_error_n;
    }
    if (!e.valid) es.invalid_time += dt;
  }
  // The trunk's path: ground truth where the backend has it, else the controller's estimate.
  const BodyEstimate& est = controller_.estimate();
  const Eigen::Vector2d xy = state.has_ground_truth
                                 ? Eigen::Vector2d(state.base_position.x(), state.base_position.y())
                                 : Eigen::Vector2d(est.position.x(), est.position.y());
  walk_.add(stats_, tel, xy, state.has_ground_truth, state.has_ground_truth || est.valid, dt);
  if (std::isnan(stats_.first_fall_time)) {
    double roll = 0.0, pitch = 0.0, yaw = 0.0;
    roll_pitch_yaw(state.has_ground_truth ? state.base_orientation : state.imu.orientation, roll, pitch, yaw);
    stats_.max_roll = std::max(stats_.max_roll, std::abs(roll));
    stats_.max_pitch = std::max(stats_.max_pitch, std::abs(pitch));
  }
}

void ControlLoop::emit(const StatusEvent& e) {
  if (options_.realtime) bridge_.push_status(e);  // a full ring drops (counted)
  else
    while (!bridge_.push_status(e, true)) std::this_thread::yield();
  ++stats_.events;
}

void ControlLoop::push_trunk(const TrunkPush& p, bool from_lcm) {
  const bool applied = backend_.push_trunk(p.force, p.duration);
  ++stats_.pushes_total;
  if (!applied) ++stats_.pushes_refused;
  if (stats_.num_pushes < ControlLoopStats::kMaxRecordedPushes)
    stats_.pushes[stats_.num_pushes++] = ControlLoopStats::AppliedPush{p, applied, from_lcm};
  StatusEvent e;
  e.time = p.time;
  e.severity = applied ? Severity::Info : Severity::Warning;
  e.mode = controller_.mode();
  std::snprintf(e.code, sizeof(e.code), applied ? "push" : "push_refused");
  std::snprintf(e.text, sizeof(e.text), "%s trunk push (%.5g, %.5g, %.5g) N for %.5g s, world frame%s",
                from_lcm ? "LCM" : "--push", p.force[0], p.force[1], p.force[2], p.duration,
                applied ? "" : ": refused (only a simulation can push)");
  emit(e);
}

void ControlLoop::report_backend_error(const RobotState& state, const char* what) {
  StatusEvent e;
  e.time = state.time;
  e.severity = Severity::Fault;
  e.mode = ControlMode::Damping;
  std::snprintf(e.code, sizeof(e.code), "backend_error");
  std::snprintf(e.text, sizeof(e.text), "%s %s: %s", backend_.name(), what, backend_.error_message());
  for (int i = 0; i < 1000 && !bridge_.push_status(e, i < 999); ++i)  // only the last try counts a drop
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ++stats_.events;
  std::fprintf(stderr, "quadctl: %s backend error (%s): %s\n", backend_.name(), what,
               backend_.error_message());
}

int ControlLoop::run(const std::atomic<bool>& stop, ControlLoopProgress* progress) {
  RobotState state;
  CommandState command;
  ControllerOutput out;
  LinkHealth link;
  const double dt = backend_.control_period();
  const char* failed = nullptr;  // which backend call failed
  if (backend_.activate() == BackendStatus::Error) failed = "activate";

  TickPacer pacer(dt);
  pacer.start();
  const double wall_start = monotonic_seconds();
  double last_t0 = NAN;
  long tick = 0;
  for (; !failed && (options_.max_ticks < 0 || tick < options_.max_ticks) && !stop.load(); ++tick) {
    const long alloc_before = thread_allocations();
    const BackendStatus read = backend_.read(state);
    if (read == BackendStatus::Error) {
      failed = "read";
      break;
    }
    if (read == BackendStatus::Timeout)
      ++stats_.stale_ticks;  // state.fresh = false: the controller counts it
    bridge_.latest_commands(command);
    // The controller's clock: ticks x period (the simulation's own time to rounding; exact, so a
    // replay of the logged states through the bindings reproduces the run bit for bit).
    const double now = static_cast<double>(tick) * dt;
    schedule_.merge(command, now);
    const double t0 = monotonic_seconds();
    controller_.step(state, command, now, out);
    const double compute = monotonic_seconds() - t0;
    if (backend_.write(out.commands) == BackendStatus::Error) failed = "write";
    Telemetry& tel = out.telemetry;
    tel.compute_time = compute;
    tel.period_error = std::isfinite(last_t0) ? t0 - last_t0 - dt : 0.0;  // start-to-start period
    tel.overruns = static_cast<uint64_t>(stats_.overruns);
    last_t0 = t0;
    // status events and robot state before the telemetry: the log keeps this push order
    for (int i = 0; i < out.num_events; ++i) {
      emit(out.events[i]);
      if (std::strcmp(out.events[i].code, "fall") == 0) {
        ++stats_.falls;
        if (std::isnan(stats_.first_fall_time)) stats_.first_fall_time = out.events[i].time;
      }
    }
    // The pushes due now act from the next physics step on (before this tick's robot state in the log).
    for (; next_push_ < options_.pushes.size() && options_.pushes[next_push_].time <= now + 1e-9;
         ++next_push_)
      push_trunk(options_.pushes[next_push_], false);
    for (PushRequest r; bridge_.next_push(r);) {  // LCM push commands (QUADCTL_CMD_PUSH)
      TrunkPush p;
      p.time = now;
      for (int k = 0; k < 3; ++k) p.force[k] = r.force[k];
      p.duration = r.duration;
      push_trunk(p, true);
    }
    if (options_.realtime) {
      bridge_.push_robot_state(state);  // never waits: a full ring drops (counted)
      bridge_.push_telemetry(tel);
    } else {
      // As fast as possible, the simulation waits for the log writer instead of dropping, so the
      // log is complete and the same every run (nothing is real-time here).
      while (!bridge_.push_robot_state(state, true)) std::this_thread::yield();
      while (!bridge_.push_telemetry(tel, true)) std::this_thread::yield();
    }
    if (tick % ControlLoopOptions::kLinkHealthTicks == 0 && backend_.link_health(link))
      bridge_.push_link_health(tel.time, backend_.name(), link);  // full ring: this report is dropped
    if (failed) break;
    if (backend_.wait_next_tick() == BackendStatus::Error) {
      failed = "step";
      break;
    }
    if (tick > 0) {  // the first tick initialises function-local statics
      stats_.allocations += thread_allocations() - alloc_before;
      ++stats_.allocation_ticks;
      stats_.compute_times.add(compute, 0.5 * dt);
    }
    account(state, tel, dt);
    if (options_.realtime) pacer.wait(stats_, stop);
    if (progress) {
      progress->time.store(state.time);
      progress->x.store(tel.x);
      progress->y.store(tel.y);
      progress->distance.store(stats_.distance);
      progress->mode.store(static_cast<int>(tel.mode));
    }
  }
  stats_.ticks = tick;
  stats_.wall_time = monotonic_seconds() - wall_start;
  stats_.last_state_time = state.time;
  // Leave the motors in damping mode (on the robot this is what a stop must do).
  const BackendStatus stopped = backend_.deactivate();
  stats_.has_link = backend_.link_health(stats_.link);
  if (!failed && stopped == BackendStatus::Error) failed = "deactivate";
  if (failed) {
    stats_.end_status = BackendStatus::Error;
    report_backend_error(state, failed);
    return 1;
  }
  return 0;
}

}  // namespace quadctl
