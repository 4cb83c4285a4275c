// The tick loop of both levels: read -> step -> write -> account -> publish -> pace, written once.
// What differs between the full stack against a RobotBackend (app/control_loop.hpp: sim, go1-low)
// and the body-control stage against a robot's own gait (app/high_level_loop.hpp: go1-high) is a
// Level: its backend, its state, its controller's step and the write of its command. The loop
// merges the operator's commands from the LCM bridge with the scripted --at schedule, hands the
// telemetry, robot state and status events to the bridge, paces on the wall clock (absolute-time
// sleeps) or runs as fast as possible, and keeps the run's statistics. It never allocates,
// locks, blocks (beyond its pacing) or does I/O: the bridge's threads do the LCM and the log, a
// progress thread the printing. Call run() once.
//
// A Level provides: backend() (name, control_period, activate, deactivate, error_message,
// link_health), read() -> BackendStatus and stale(status), step(command, time, out),
// write(out) -> BackendStatus, wait_next_tick(), push_trunk(push) -> bool, robot_state() (the
// robot_state_t of this tick), mode(), estimate(), error_mode() (the mode a backend error
// reports) and kHasGroundTruth (whether the walking metrics may come from ground truth).
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

#include "app/allocation_counter.hpp"
#include "app/loop_parts.hpp"
#include "comm/lcm_bridge.hpp"
#include "common/clock.hpp"
#include "common/rotation.hpp"

namespace quadctl {

template <class Level>
class TickLoop {
 public:
  // Everything the level refers to must outlive the loop. Allocates its statistics here.
  TickLoop(Level level, LcmBridge& bridge, const ControlLoopOptions& options)
      : level_(std::move(level)), bridge_(bridge), options_(options), schedule_(options.schedule) {
    stats_.metrics_from_ground_truth = Level::kHasGroundTruth;
  }

  // activate(), then ticks until max_ticks, `stop` or a backend Error, then deactivate() (the
  // level's safe stop: damping, or the robot's stand). Returns 0, or 1 when the backend failed
  // (its error is pushed as a status event and printed).
  int run(const std::atomic<bool>& stop, ControlLoopProgress* progress = nullptr);

  const ControlLoopStats& stats() const { return stats_; }

 private:
  void account(const RobotState& state, const Telemetry& tel, double dt);
  void emit(const StatusEvent& e);
  // Hands a push to the backend, records it and says so (status push, or push_refused).
  void push_trunk(const TrunkPush& push, bool from_lcm);
  void report_backend_error(double time, const char* what);

  Level level_;
  LcmBridge& bridge_;
  ControlLoopOptions options_;
  ControlLoopStats stats_;
  ModeSchedule schedule_;
  WalkMetrics walk_;
  std::size_t next_push_ = 0;
};

template <class Level>
int TickLoop<Level>::run(const std::atomic<bool>& stop, ControlLoopProgress* progress) {
  CommandState command;
  ControllerOutput out;
  LinkHealth link;
  auto& backend = level_.backend();
  const double dt = backend.control_period();
  const char* failed = nullptr;  // which backend call failed
  if (backend.activate() == BackendStatus::Error) failed = "activate";
  TickPacer pacer(dt);
  pacer.start();
  const double wall_start = monotonic_seconds();
  double last_t0 = NAN, now = 0.0;
  long tick = 0;
  for (; !failed && (options_.max_ticks < 0 || tick < options_.max_ticks) && !stop.load(); ++tick) {
    const long alloc_before = thread_allocations();
    const BackendStatus read = level_.read();
    if (read == BackendStatus::Error) {
      failed = "read";
      break;
    }
    if (level_.stale(read)) ++stats_.stale_ticks;  // the controller counts it too
    bridge_.latest_commands(command);
    // The controller's clock: ticks x period (the simulation's own time to rounding; exact, so a
    // replay of the logged states through the bindings reproduces the run bit for bit).
    now = static_cast<double>(tick) * dt;
    schedule_.merge(command, now);
    const double t0 = monotonic_seconds();
    level_.step(command, now, out);
    const double compute = monotonic_seconds() - t0;
    if (level_.write(out) == BackendStatus::Error) failed = "write";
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
    const RobotState& state = level_.robot_state();
    if (options_.realtime) {
      bridge_.push_robot_state(state);  // never waits: a full ring drops (counted)
      bridge_.push_telemetry(tel);
    } else {
      // As fast as possible, the simulation waits for the log writer instead of dropping, so the
      // log is complete and the same every run (nothing is real-time here).
      while (!bridge_.push_robot_state(state, true)) std::this_thread::yield();
      while (!bridge_.push_telemetry(tel, true)) std::this_thread::yield();
    }
    if (tick % ControlLoopOptions::kLinkHealthTicks == 0 && backend.link_health(link))
      bridge_.push_link_health(tel.time, backend.name(), link);  // full ring: this report is dropped
    if (failed) break;
    if (level_.wait_next_tick() == BackendStatus::Error) {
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
      progress->time.store(now);
      progress->x.store(tel.x);
      progress->y.store(tel.y);
      progress->distance.store(stats_.distance);
      progress->mode.store(static_cast<int>(tel.mode));
    }
  }
  stats_.ticks = tick;
  stats_.wall_time = monotonic_seconds() - wall_start;
  const double end_time = level_.robot_state().time;
  stats_.last_state_time = end_time;
  const BackendStatus stopped = backend.deactivate();  // the level's safe stop
  stats_.has_link = backend.link_health(stats_.link);
  if (!failed && stopped == BackendStatus::Error) failed = "deactivate";
  if (failed) {
    stats_.end_status = BackendStatus::Error;
    report_backend_error(end_time, failed);
    return 1;
  }
  return 0;
}

template <class Level>
void TickLoop<Level>::account(const RobotState& state, const Telemetry& tel, double dt) {
  for (int j = 0; j < kNumJoints; ++j) {
    stats_.peak_torque[j] = std::max(stats_.peak_torque[j], state.tau_peak[j]);
    stats_.saturated_ticks[j] += tel.saturated[j] ? 1 : 0;
  }
  const bool walking = tel.mode == ControlMode::Walk || tel.mode == ControlMode::Trot;
  if (tel.has_estimate && tel.estimate.has_ground_truth) {
    const EstimateTelemetry& e = tel.estimate;
    ControlLoopStats::Estimator& es = stats_.estimator;
    es.ran = true;
    es.final_drift = e.position_error.template head<2>().norm();
    es.final_yaw_error = e.yaw_error;
    es.max_position_error = std::max(es.max_position_error, e.position_error.norm());
    if (walking) {
      es.velocity_error_sq += e.velocity_error.template head<2>().squaredNorm();
      ++es.velocity_error_n;
    }
    if (!e.valid) es.invalid_time += dt;
  }
  // The trunk's path: ground truth where the backend has it, else the controller's estimate.
  const BodyEstimate& est = level_.estimate();
  const Eigen::Vector2d xy = state.has_ground_truth
                                 ? Eigen::Vector2d(state.base_position.x(), state.base_position.y())
                                 : Eigen::Vector2d(est.position.x(), est.position.y());
  walk_.add(stats_, tel, xy, state.has_ground_truth, state.has_ground_truth || est.valid, dt);
  if (state.has_ground_truth) {  // the path error against the robot frame's true place (Eq. 33)
    const Vector3 p = state.base_position + state.base_orientation * level_.frame_point();
    walk_.add_truth(stats_, tel, Eigen::Vector2d(p.x(), p.y()));
  }
  if (std::isnan(stats_.first_fall_time)) {
    double roll = 0.0, pitch = 0.0, yaw = 0.0;
    roll_pitch_yaw(state.has_ground_truth ? state.base_orientation : state.imu.orientation, roll, pitch, yaw);
    stats_.max_roll = std::max(stats_.max_roll, std::abs(roll));
    stats_.max_pitch = std::max(stats_.max_pitch, std::abs(pitch));
  }
}

template <class Level>
void TickLoop<Level>::emit(const StatusEvent& e) {
  if (options_.realtime) bridge_.push_status(e);  // a full ring drops (counted)
  else
    while (!bridge_.push_status(e, true)) std::this_thread::yield();
  ++stats_.events;
}

template <class Level>
void TickLoop<Level>::push_trunk(const TrunkPush& p, bool from_lcm) {
  const bool applied = level_.push_trunk(p);
  ++stats_.pushes_total;
  if (!applied) ++stats_.pushes_refused;
  if (stats_.num_pushes < ControlLoopStats::kMaxRecordedPushes)
    stats_.pushes[stats_.num_pushes++] = ControlLoopStats::AppliedPush{p, applied, from_lcm};
  StatusEvent e;
  e.time = p.time;
  e.severity = applied ? Severity::Info : Severity::Warning;
  e.mode = level_.mode();
  std::snprintf(e.code, sizeof(e.code), applied ? "push" : "push_refused");
  std::snprintf(e.text, sizeof(e.text), "%s trunk push (%.5g, %.5g, %.5g) N for %.5g s, world frame%s",
                from_lcm ? "LCM" : "--push", p.force[0], p.force[1], p.force[2], p.duration,
                applied ? "" : ": refused (only a simulation can push)");
  emit(e);
}

template <class Level>
void TickLoop<Level>::report_backend_error(double time, const char* what) {
  auto& backend = level_.backend();
  StatusEvent e;
  e.time = time;
  e.severity = Severity::Fault;
  e.mode = level_.error_mode();
  std::snprintf(e.code, sizeof(e.code), "backend_error");
  std::snprintf(e.text, sizeof(e.text), "%s %s: %s", backend.name(), what, backend.error_message());
  for (int i = 0; i < 1000 && !bridge_.push_status(e, i < 999); ++i)  // only the last try counts a drop
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ++stats_.events;
  std::fprintf(stderr, "quadctl: %s backend error (%s): %s\n", backend.name(), what, backend.error_message());
}

}  // namespace quadctl
