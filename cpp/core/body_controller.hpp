// Planar body controller (Pedro et al. 2024, Sec. 2.6, Eq. 43-47): feedback linearisation of the
// unicycle-like planar body plus a proportional + feed-forward law on the world-frame position of
// the robot frame, with the heading aligned to the direction of motion.
#pragma once

#include <Eigen/Dense>

namespace quadctl {

struct BodyControllerGains {
  double k_x = 0.55;  // paper, Sec. 3.1
  double k_y = 0.55;
  double k_theta = 3.5;
  // Below this |u_a| [m/s] the direction of motion is not trusted: the heading reference fades
  // to the current heading in proportion to |u_a| (no spinning on the spot at arrival).
  double min_speed_for_heading = 0.05;
};
void validate(const BodyControllerGains& g);  // throws std::invalid_argument

struct PlanarPose {
  double x = 0.0, y = 0.0, theta = 0.0;  // world frame, theta about z
};

struct BodyControlOutput {
  Eigen::Vector3d twist = Eigen::Vector3d::Zero();      // [v_rx, v_ry, omega_r], robot frame (Eq. 44)
  Eigen::Vector3d auxiliary = Eigen::Vector3d::Zero();  // [u_ax, u_ay, u_aw] (Eq. 45)
  double heading_reference = 0.0;                       // theta_d (Eq. 46)
  Eigen::Vector3d error = Eigen::Vector3d::Zero();      // [p_xd - p_x, p_yd - p_y, wrap(theta_d - theta)]
};

// One step of the body controller. ref_position/ref_velocity: the path's p_d and v_d (world).
// Throws std::invalid_argument on non-finite input.
BodyControlOutput body_control(const BodyControllerGains& gains, const PlanarPose& pose,
                               const Eigen::Vector2d& ref_position, const Eigen::Vector2d& ref_velocity);

// World-frame body velocity from the robot-frame twist (Eq. 43). Throws std::invalid_argument on a
// non-finite theta or twist.
Eigen::Vector3d body_twist_to_world(double theta, const Eigen::Vector3d& twist);

// Angle wrapped into (-pi, pi].
double wrap_angle(double a);

}  // namespace quadctl
