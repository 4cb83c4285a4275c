#include "control/velocity_cap.hpp"

#include <limits>

namespace quadctl {

VelocityCap::VelocityCap(BodyFrame frame, const BodyGeometry& geometry, const StepLimits& limits)
    : frame_(frame),
      geometry_(geometry),
      limits_(limits),
      max_leg_speed_(quadctl::max_leg_speed(limits)),
      per_axis_(twist_envelope(frame, geometry, limits)) {}

double VelocityCap::headroom(const Eigen::Vector3d& twist) const {
  const double fastest = fastest_leg_speed(frame_, geometry_, twist);
  return fastest > 0.0 ? max_leg_speed_ / fastest : std::numeric_limits<double>::infinity();
}

Eigen::Vector3d VelocityCap::plan(const Eigen::Vector3d& twist) {
  const double s = envelope_scale(frame_, geometry_, limits_, twist);
  if (s >= 1.0) return twist;
  ++capped_ticks_;
  ++unreported_;
  last_twist_ = twist;
  last_scale_ = s;
  return twist * s;  // one factor: the direction is kept
}

void VelocityCap::report(double time, ControlMode mode, ControllerOutput& out) {
  if (unreported_ == 0 || time - last_report_ < kReportInterval) return;
  const Eigen::Vector3d& c = last_twist_;
  const Eigen::Vector3d p = last_twist_ * last_scale_;
  const double fastest = max_leg_speed_ / last_scale_;
  add_event(out, time, Severity::Warning, mode, "velocity_capped",
            "%llu tick%s capped (fastest leg %.4f > step envelope %.4f m/s): twist "
            "[%.3f, %.3f, %.3f] planned as [%.3f, %.3f, %.3f] (x %.4f)",
            static_cast<unsigned long long>(unreported_), unreported_ == 1 ? "" : "s", fastest,
            max_leg_speed_, c[0], c[1], c[2], p[0], p[1], p[2], last_scale_);
  unreported_ = 0;
  last_report_ = time;
}

}  // namespace quadctl
