// Reference paths for the body controller: position p_d(t) and velocity v_d(t) in the world plane.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <limits>
#include <vector>

namespace quadctl {

struct PathSample {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
  // The rate of the tangent's direction atan2(v_y, v_x) [rad/s] (counter-clockwise > 0): the
  // turn rate a robot facing along the path needs. 0 on a line and on a waypoint path's segments
  // (a corner is a jump of the direction, not a rate).
  double turn_rate = 0.0;
};

// A path placed in the world by a rigid transform: p_world = origin + R(rotation) p_path.
struct PathPlacement {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  double rotation = 0.0;  // [rad]
};

class ReferencePath {
 public:
  explicit ReferencePath(const PathPlacement& placement);
  virtual ~ReferencePath() = default;
  // p_d(t), v_d(t) for t >= 0 (world frame). Throws std::invalid_argument for non-finite or
  // negative t. Never allocates.
  PathSample sample(double t) const;
  // Time of one loop (periodic paths) or to the end (finite paths); infinity for a line.
  virtual double duration() const = 0;

 protected:
  virtual PathSample sample_local(double t) const = 0;

 private:
  PathPlacement placement_;
  Eigen::Matrix2d R_;
};

// Bernoulli lemniscate (figure eight) with tips at +-a on the x axis:
//   p(phi) = a [cos(phi), sin(phi) cos(phi)] / (1 + sin^2(phi)),  phi = phi_0 + omega t.
// `length` is the tip-to-tip extent 2a [m] and `angular_speed` omega is the rate of the angle
// parameter phi [rad/s] (the paper's case: 2 m and 15 deg/s, one loop in 24 s).
// phi_0 = 0 starts at the tip (a, 0) heading +y; phi_0 = pi/2 starts at the centre crossing.
class LemniscatePath : public ReferencePath {
 public:
  LemniscatePath(double length, double angular_speed, double phase0 = 0.0,
                 const PathPlacement& placement = {});
  double duration() const override;
  double arc_length() const;  // one loop, 2 * 2.62205755429... * a

 protected:
  PathSample sample_local(double t) const override;

 private:
  double a_, omega_, phi0_;
};

// Circle of `radius` about the path origin, travelled at `speed` [m/s] (negative: clockwise),
// starting at angle `start_angle`.
class CirclePath : public ReferencePath {
 public:
  CirclePath(double radius, double speed, double start_angle = 0.0, const PathPlacement& placement = {});
  double duration() const override;

 protected:
  PathSample sample_local(double t) const override;

 private:
  double r_, v_, a0_;
};

// Straight line from the path origin along its rotation, at `speed` [m/s] (>= 0).
class LinePath : public ReferencePath {
 public:
  LinePath(double speed, const PathPlacement& placement = {});
  double duration() const override { return std::numeric_limits<double>::infinity(); }

 protected:
  PathSample sample_local(double t) const override;

 private:
  double v_;
};

// Polyline through waypoints (world frame, 2 to kMaxPathWaypoints, consecutive points distinct)
// at constant `speed` [m/s] > 0; after the last waypoint it stays there with zero velocity.
// Fixed capacity: constructing one does not allocate.
constexpr int kMaxPathWaypoints = 64;
class WaypointPath : public ReferencePath {
 public:
  WaypointPath(const Eigen::Vector2d* waypoints, int count, double speed);
  WaypointPath(const std::vector<Eigen::Vector2d>& waypoints, double speed)
      : WaypointPath(waypoints.data(), static_cast<int>(waypoints.size()), speed) {}
  double duration() const override { return total_length_ / speed_; }
  double total_length() const { return total_length_; }

 protected:
  PathSample sample_local(double t) const override;

 private:
  std::array<Eigen::Vector2d, kMaxPathWaypoints> points_;
  std::array<double, kMaxPathWaypoints> cumulative_{};  // arc length at each waypoint
  int count_;
  double speed_;
  double total_length_;
};

}  // namespace quadctl
