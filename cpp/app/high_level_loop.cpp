#include "app/high_level_loop.hpp"

#include <time.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>

#include "app/allocation_counter.hpp"
#include "common/clock.hpp"

namespace quadctl {

void to_robot_state(const HighLevelState& s, RobotState& out) {
  out.time = s.time;
  out.fresh = s.fresh;
  out.fault = s.fault == HighLevelFault::LinkLost ? RobotFault::LinkLost : RobotFault::None;
  out.q = s.q;
  out.dq = s.dq;
  out.tau = s.tau;
  for (int j = 0; j < kNumJoints; ++j) out.tau_peak[j] = std::abs(s.tau[j]);
  out.imu = s.imu;
  out.foot_force = s.foot_force;
  out.foot_contact.fill(false);
  out.has_ground_truth = false;
}

HighLevelLoop::HighLevelLoop(HighLevelBackend& backend, HighLevelController& controller, LcmBridge& bridge,
                             const ControlLoopOptions& options)
    : backend_(backend),
      controller_(controller),
      bridge_(bridge),
      options_(options),
      schedule_(options.schedule) {
  stats_.metrics_from_ground_truth = false;
}

void HighLevelLoop::report_backend_error(double time, const char* what) {
  StatusEvent e;
  e.time = time;
  e.severity = Severity::Fault;
  e.mode = controller_.mode();
  std::snprintf(e.code, sizeof(e.code), "backend_error");
  std::snprintf(e.text, sizeof(e.text), "%s %s: %s", backend_.name(), what, backend_.error_message());
  for (int i = 0; i < 1000 && !bridge_.push_status(e, i < 999); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ++stats_.events;
  std::fprintf(stderr, "quadctl: %s backend error (%s): %s\n", backend_.name(), what,
               backend_.error_message());
}

int HighLevelLoop::run(const std::atomic<bool>& stop, ControlLoopProgress* progress) {
  HighLevelState state;
  RobotState robot;
  HighLevelCommand cmd;
  CommandState command;
  ControllerOutput out;
  LinkHealth link;
  const double dt = backend_.control_period();
  const char* failed = nullptr;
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
    if (!state.fresh) ++stats_.stale_ticks;  // no refreshed HighState this tick (normal between refreshes)
    bridge_.latest_commands(command);
    const double now = static_cast<double>(tick) * dt;
    schedule_.merge(command, now);
    const double t0 = monotonic_seconds();
    controller_.step(state, command, now, cmd, out);
    const double compute = monotonic_seconds() - t0;
    if (backend_.write(cmd) == BackendStatus::Error) failed = "write";
    Telemetry& tel = out.telemetry;
    tel.compute_time = compute;
    tel.period_error = std::isfinite(last_t0) ? t0 - last_t0 - dt : 0.0;
    tel.overruns = static_cast<uint64_t>(stats_.overruns);
    last_t0 = t0;
    for (int i = 0; i < out.num_events; ++i) {
      bridge_.push_status(out.events[i]);  // a full ring drops (counted)
      ++stats_.events;
    }
    for (PushRequest r; bridge_.next_push(r);) {  // a robot cannot push itself: refused, said so
      StatusEvent e;
      e.time = now;
      e.severity = Severity::Warning;
      e.mode = controller_.mode();
      std::snprintf(e.code, sizeof(e.code), "push_refused");
      std::snprintf(e.text, sizeof(e.text),
                    "LCM trunk push (%.5g, %.5g, %.5g) N for %.5g s: refused (only a simulation can push)",
                    r.force[0], r.force[1], r.force[2], r.duration);
      bridge_.push_status(e);
      ++stats_.events;
      ++stats_.pushes_total;
      ++stats_.pushes_refused;
    }
    to_robot_state(state, robot);
    bridge_.push_robot_state(robot);
    bridge_.push_telemetry(tel);
    if (tick % ControlLoopOptions::kLinkHealthTicks == 0 && backend_.link_health(link))
      bridge_.push_link_health(tel.time, backend_.name(), link);
    if (failed) break;
    if (tick > 0) {
      stats_.allocations += thread_allocations() - alloc_before;
      ++stats_.allocation_ticks;
      stats_.compute_times.add(compute, 0.5 * dt);
    }
    const BodyEstimate& est = controller_.estimate();
    walk_.add(stats_, tel, Eigen::Vector2d(est.position.x(), est.position.y()), false, est.valid, dt);
    pacer.wait(stats_, stop);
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
  stats_.last_state_time = state.time;
  const BackendStatus stopped = backend_.deactivate();  // zero velocity, then the stand
  stats_.has_link = backend_.link_health(stats_.link);
  if (!failed && stopped == BackendStatus::Error) failed = "deactivate";
  if (failed) {
    stats_.end_status = BackendStatus::Error;
    report_backend_error(state.time, failed);
    return 1;
  }
  return 0;
}

}  // namespace quadctl
