#include "core/reference_paths.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadctl {

namespace {
// `what` is a literal: nothing is built (or allocated) unless the check fails.
void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("reference path: ") + what);
}
}  // namespace

ReferencePath::ReferencePath(const PathPlacement& p) : placement_(p) {
  require(p.origin.allFinite() && std::isfinite(p.rotation), "origin and rotation must be finite");
  R_ << std::cos(p.rotation), -std::sin(p.rotation), std::sin(p.rotation), std::cos(p.rotation);
}

PathSample ReferencePath::sample(double t) const {
  if (!std::isfinite(t) || t < 0.0)  // message built only on failure: sample() must not allocate
    throw std::invalid_argument("reference path: time must be finite and >= 0, got " + std::to_string(t));
  PathSample local = sample_local(t);
  PathSample world;
  world.position = placement_.origin + R_ * local.position;
  world.velocity = R_ * local.velocity;
  world.turn_rate = local.turn_rate;  // a rotation keeps the rate of the direction
  return world;
}

LemniscatePath::LemniscatePath(double length, double angular_speed, double phase0,
                               const PathPlacement& placement)
    : ReferencePath(placement), a_(length / 2.0), omega_(angular_speed), phi0_(phase0) {
  require(std::isfinite(length) && length > 0.0, "lemniscate length must be > 0");
  require(std::isfinite(angular_speed) && angular_speed != 0.0,
          "lemniscate angular speed must be finite and non-zero");
  require(std::isfinite(phase0), "lemniscate start phase must be finite");
}

double LemniscatePath::duration() const { return 2.0 * M_PI / std::abs(omega_); }

double LemniscatePath::arc_length() const {
  constexpr double kLemniscateConstant = 2.622057554292119810464839589891;  // varpi
  return 2.0 * kLemniscateConstant * a_;
}

PathSample LemniscatePath::sample_local(double t) const {
  const double phi = phi0_ + omega_ * t;
  const double s = std::sin(phi), c = std::cos(phi);
  const double D = 1.0 + s * s;
  PathSample out;
  out.position << a_ * c / D, a_ * s * c / D;
  // d/dphi of the above, times dphi/dt = omega.
  const double dx = -a_ * s * (2.0 + c * c) / (D * D);
  const double dy = a_ * ((c * c - s * s) * D - 2.0 * s * s * c * c) / (D * D);
  out.velocity << omega_ * dx, omega_ * dy;
  // d/dphi of the tangent's direction is 3 cos(phi) / (1 + sin^2 phi) (its curvature is the
  // classical 3 rho / a^2 times the speed a / sqrt(D), signed by the lobe), times omega.
  out.turn_rate = omega_ * 3.0 * c / D;
  return out;
}

CirclePath::CirclePath(double radius, double speed, double start_angle, const PathPlacement& placement)
    : ReferencePath(placement), r_(radius), v_(speed), a0_(start_angle) {
  require(std::isfinite(radius) && radius > 0.0, "circle radius must be > 0");
  require(std::isfinite(speed) && speed != 0.0, "circle speed must be finite and non-zero");
  require(std::isfinite(start_angle), "circle start angle must be finite");
}

double CirclePath::duration() const { return 2.0 * M_PI * r_ / std::abs(v_); }

PathSample CirclePath::sample_local(double t) const {
  const double w = v_ / r_;
  const double a = a0_ + w * t;
  PathSample out;
  out.position << r_ * std::cos(a), r_ * std::sin(a);
  out.velocity << -r_ * w * std::sin(a), r_ * w * std::cos(a);
  out.turn_rate = w;
  return out;
}

LinePath::LinePath(double speed, const PathPlacement& placement) : ReferencePath(placement), v_(speed) {
  require(std::isfinite(speed) && speed >= 0.0, "line speed must be finite and >= 0");
}

PathSample LinePath::sample_local(double t) const {
  PathSample out;
  out.position << v_ * t, 0.0;
  out.velocity << v_, 0.0;
  return out;
}

WaypointPath::WaypointPath(const Eigen::Vector2d* waypoints, int count, double speed)
    : ReferencePath(PathPlacement{}), count_(count), speed_(speed), total_length_(0.0) {
  if (count < 2) throw std::invalid_argument("reference path: a waypoint path needs at least two waypoints");
  if (count > kMaxPathWaypoints)
    throw std::invalid_argument("reference path: at most " + std::to_string(kMaxPathWaypoints) +
                                " waypoints, got " + std::to_string(count));
  if (!std::isfinite(speed) || speed <= 0.0)
    throw std::invalid_argument("reference path: waypoint path speed must be finite and > 0");
  for (int i = 0; i < count; ++i) {
    if (!waypoints[i].allFinite()) throw std::invalid_argument("reference path: waypoints must be finite");
    points_[i] = waypoints[i];
  }
  cumulative_[0] = 0.0;
  for (int i = 1; i < count; ++i) {
    const double seg = (points_[i] - points_[i - 1]).norm();
    if (!(seg > 1e-9))
      throw std::invalid_argument("reference path: consecutive waypoints " + std::to_string(i - 1) + " and " +
                                  std::to_string(i) + " coincide");
    total_length_ += seg;
    cumulative_[i] = total_length_;
  }
}

PathSample WaypointPath::sample_local(double t) const {
  PathSample out;
  const double s = speed_ * t;
  if (s >= total_length_) {
    out.position = points_[count_ - 1];
    return out;  // arrived: zero velocity
  }
  // Segment containing arc length s.
  const auto it = std::upper_bound(cumulative_.begin(), cumulative_.begin() + count_, s);
  const int i = static_cast<int>(it - cumulative_.begin()) - 1;
  const Eigen::Vector2d dir = (points_[i + 1] - points_[i]).normalized();
  out.position = points_[i] + (s - cumulative_[i]) * dir;
  out.velocity = speed_ * dir;
  return out;
}

}  // namespace quadctl
