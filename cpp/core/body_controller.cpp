#include "core/body_controller.hpp"

#include <cmath>
#include <stdexcept>

namespace quadctl {

double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * M_PI);  // [-pi, pi]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

void validate(const BodyControllerGains& g) {
  if (!std::isfinite(g.k_x) || !std::isfinite(g.k_y) || !std::isfinite(g.k_theta) || g.k_x < 0 || g.k_y < 0 ||
      g.k_theta < 0)
    throw std::invalid_argument("body controller: gains k_x, k_y, k_theta must be finite and >= 0");
  if (!std::isfinite(g.min_speed_for_heading) || g.min_speed_for_heading < 0)
    throw std::invalid_argument("body controller: min_speed_for_heading must be finite and >= 0");
}

Eigen::Vector3d body_twist_to_world(double theta, const Eigen::Vector3d& t) {
  if (!std::isfinite(theta) || !t.allFinite())
    throw std::invalid_argument("body twist to world: theta and twist must be finite");
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * t[0] - s * t[1], s * t[0] + c * t[1], t[2]};  // Eq. 43
}

BodyControlOutput body_control(const BodyControllerGains& k, const PlanarPose& pose,
                               const Eigen::Vector2d& p_d, const Eigen::Vector2d& v_d) {
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.theta) || !p_d.allFinite() ||
      !v_d.allFinite())
    throw std::invalid_argument("body controller: pose and reference must be finite");
  BodyControlOutput out;
  const double e_x = p_d.x() - pose.x;
  const double e_y = p_d.y() - pose.y;
  // Eq. 45 with the feedback sign that gives the error dynamics of Eq. 47 (e = p_d - p,
  // e' = v_d - u_a = -K e): u_a = v_d + K e. The print has "- K e".
  const double u_ax = v_d.x() + k.k_x * e_x;
  const double u_ay = v_d.y() + k.k_y * e_y;
  // Eq. 46, theta_d = atan2(u_ay, u_ax) (the print swaps the arguments). Near rest the direction
  // of motion is undefined (it swings with the tiny position error), so the heading reference
  // fades to the current heading below min_speed_for_heading: theta_d = theta + w (atan2 - theta),
  // w = min(1, |u_a| / min_speed_for_heading).
  const double speed = std::hypot(u_ax, u_ay);
  const double w = k.min_speed_for_heading > 0.0 ? std::min(1.0, speed / k.min_speed_for_heading)
                                                 : (speed > 0.0 ? 1.0 : 0.0);
  const double e_theta = w * wrap_angle(std::atan2(u_ay, u_ax) - pose.theta);
  const double theta_d = wrap_angle(pose.theta + e_theta);
  const double u_aw = k.k_theta * e_theta;  // Eq. 45, third row: proportional only
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  out.twist << c * u_ax + s * u_ay,  // Eq. 44
      -s * u_ax + c * u_ay,          // Eq. 44
      u_aw;                          // Eq. 44
  out.auxiliary << u_ax, u_ay, u_aw;
  out.heading_reference = theta_d;
  out.error << e_x, e_y, e_theta;
  return out;
}

}  // namespace quadctl
