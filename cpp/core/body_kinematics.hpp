// Planar kinematic model of the body (Pedro et al. 2024, Sec. 2.5, Fig. 6): the body twist
// (v_rx, v_ry, omega_r) in the robot frame against the side velocities v_d (right), v_e (left),
// v_f (front, lateral) and v_t (rear, lateral), and from those the speed and direction of each leg.
//
// L is the width (lateral distance between the left and right nominal feet) and C the length
// (longitudinal distance between the front and rear nominal feet); see docs/paper-notes.md.
#pragma once

#include <Eigen/Dense>
#include <array>

#include "core/gait.hpp"

namespace quadctl {

// Where the robot frame of the planar model sits.
enum class BodyFrame {
  FrontShoulders,  // middle of the segment joining the front shoulders (Fig. 6; Eq. 33, 38)
  BodyCentre,      // centre of the body (Eq. 39, 40)
};
BodyFrame body_frame_from_name(const std::string& name);  // "front_shoulders" | "body_centre"
const char* body_frame_name(BodyFrame frame);

struct BodyGeometry {
  double width = 0.0;   // L [m]
  double length = 0.0;  // C [m]
};
void validate(const BodyGeometry& g);  // both finite and > 0, else std::invalid_argument

// L and C from the nominal foot positions (body frame, legs FR, FL, RR, RL):
// L = mean y of the left feet - mean y of the right feet, C = mean x of the front feet - mean x
// of the rear feet. Throws std::invalid_argument if they do not form a proper stance rectangle
// (L or C not positive).
BodyGeometry body_geometry_from_feet(const std::array<Eigen::Vector3d, kNumLegs>& feet);

// Side velocities [v_d, v_e, v_f, v_t] from the body twist [v_rx, v_ry, omega_r] (Eq. 38 / 40).
// These and leg_velocities throw std::invalid_argument on a non-finite input vector.
Eigen::Vector4d body_inverse_kinematics(BodyFrame frame, const BodyGeometry& g, const Eigen::Vector3d& twist);
// Body twist from the side velocities (Eq. 33 / 39).
Eigen::Vector3d body_forward_kinematics(BodyFrame frame, const BodyGeometry& g, const Eigen::Vector4d& sides);
// The 3x4 and 4x3 matrices themselves.
Eigen::Matrix<double, 3, 4> body_forward_matrix(BodyFrame frame, const BodyGeometry& g);
Eigen::Matrix<double, 4, 3> body_inverse_matrix(BodyFrame frame, const BodyGeometry& g);

// Speed (Eq. 41) and direction (Eq. 42, angle from the body x axis towards y) of each leg,
// in leg order FR, FL, RR, RL.
struct LegVelocities {
  std::array<double, kNumLegs> speed{};
  std::array<double, kNumLegs> direction{};
};
LegVelocities leg_velocities(const Eigen::Vector4d& sides);

// ---- The step envelope ----------------------------------------------------------------------
// No leg steps faster than max step length x max frequency (Algorithm 1, line 7; Eq. 21): beyond
// it Algorithm 1 caps the leg's step length, each leg on its own. A body twist is inside the
// envelope when its fastest leg (Eq. 38/40-41) is within that speed. The fastest leg's speed is a
// norm-like function of the twist (positively homogeneous: twist * s moves every leg at s times the
// speed), so one factor brings any twist inside while keeping its direction.

// cp_max f_max [m/s]; validates the limits.
double max_leg_speed(const StepLimits& limits);
// Speed of the fastest leg (Eq. 41) for a body twist [v_rx, v_ry, omega_r].
double fastest_leg_speed(BodyFrame frame, const BodyGeometry& g, const Eigen::Vector3d& twist);
// Per axis: the largest |v_rx| (v_ry = omega_r = 0), |v_ry| and |omega_r| alone inside the envelope.
Eigen::Vector3d twist_envelope(BodyFrame frame, const BodyGeometry& g, const StepLimits& limits);
// The factor in (0, 1] that brings the twist inside the envelope: 1 when it is inside (within a
// relative 1e-9, so that a twist at an envelope figure is not capped by rounding), otherwise
// max_leg_speed / fastest_leg_speed.
double envelope_scale(BodyFrame frame, const BodyGeometry& g, const StepLimits& limits,
                      const Eigen::Vector3d& twist);

}  // namespace quadctl
