#include "app/loop_parts.hpp"

#include <algorithm>
#include <cmath>

#include "common/clock.hpp"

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

double ControlLoopStats::rms_path_error_ground_truth() const {
  return path_error_truth_n ? std::sqrt(path_error_truth_sq / path_error_truth_n) : NAN;
}

double ControlLoopStats::Estimator::rms_velocity_error() const {
  return velocity_error_n ? std::sqrt(velocity_error_sq / velocity_error_n) : NAN;
}

double ControlLoopStats::displacement() const {
  return walk_from.allFinite() ? (walk_to - walk_from).norm() : 0.0;
}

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
    st.path_error_sq +=
        (tel.ref_position - Eigen::Vector2d(tel.x, tel.y)).squaredNorm();  // the controller's pose
    ++st.path_error_n;
  }
}

void WalkMetrics::add_truth(ControlLoopStats& st, const Telemetry& tel,
                            const Eigen::Vector2d& frame_xy) const {
  const bool walking = tel.mode == ControlMode::Walk || tel.mode == ControlMode::Trot;
  if (walking && tel.velocity_source == VelocitySource::Path && gait_start_ >= 0 &&
      tel.time - gait_start_ > 5.0) {
    st.path_error_truth_sq += (tel.ref_position - frame_xy).squaredNorm();
    ++st.path_error_truth_n;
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

}  // namespace quadctl
