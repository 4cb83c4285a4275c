#include "core/body_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quadctl {

BodyFrame body_frame_from_name(const std::string& name) {
  if (name == "front_shoulders") return BodyFrame::FrontShoulders;
  if (name == "body_centre" || name == "body_center") return BodyFrame::BodyCentre;
  throw std::invalid_argument("unknown body frame '" + name +
                              "' (expected 'front_shoulders' or 'body_centre')");
}

const char* body_frame_name(BodyFrame frame) {
  return frame == BodyFrame::FrontShoulders ? "front_shoulders" : "body_centre";
}

void validate(const BodyGeometry& g) {
  if (!std::isfinite(g.width) || g.width <= 0.0 || !std::isfinite(g.length) || g.length <= 0.0)
    throw std::invalid_argument("body geometry: width L and length C must be finite and > 0");
}

BodyGeometry body_geometry_from_feet(const std::array<Eigen::Vector3d, kNumLegs>& f) {
  BodyGeometry g;
  g.width = 0.5 * ((f[FL].y() + f[RL].y()) - (f[FR].y() + f[RR].y()));   // L
  g.length = 0.5 * ((f[FR].x() + f[FL].x()) - (f[RR].x() + f[RL].x()));  // C
  validate(g);
  return g;
}

Eigen::Matrix<double, 3, 4> body_forward_matrix(BodyFrame frame, const BodyGeometry& g) {
  validate(g);
  const double L = g.width, C = g.length;
  Eigen::Matrix<double, 3, 4> F;
  if (frame == BodyFrame::FrontShoulders) {
    F << 0.5, 0.5, 0, 0,                                       // Eq. 33, row v_rx
        0, 0, 1, 0,                                            // Eq. 33, row v_ry
        1 / (2 * L), -1 / (2 * L), 1 / (2 * C), -1 / (2 * C);  // Eq. 33, row omega_r
  } else {
    F << 0.5, 0.5, 0, 0,                                       // Eq. 39, row v_rx
        0, 0, 0.5, 0.5,                                        // Eq. 39, row v_ry
        1 / (2 * L), -1 / (2 * L), 1 / (2 * C), -1 / (2 * C);  // Eq. 39, row omega_r
  }
  return F;
}

Eigen::Matrix<double, 4, 3> body_inverse_matrix(BodyFrame frame, const BodyGeometry& g) {
  validate(g);
  const double L = g.width, C = g.length;
  Eigen::Matrix<double, 4, 3> I;
  if (frame == BodyFrame::FrontShoulders) {
    I << 1, 0, L / 2,  // Eq. 38 / 34: v_d = v_rx + omega L/2
        1, 0, -L / 2,  // Eq. 38 / 35: v_e = v_rx - omega L/2
        0, 1, 0,       // Eq. 38 / 36: v_f = v_ry
        0, 1, -C;      // Eq. 38 / 37: v_t = v_ry - omega C
  } else {
    I << 1, 0, L / 2,  // Eq. 40: v_d
        1, 0, -L / 2,  // Eq. 40: v_e
        0, 1, C / 2,   // Eq. 40: v_f = v_ry + omega C/2
        0, 1, -C / 2;  // Eq. 40: v_t = v_ry - omega C/2
  }
  return I;
}

Eigen::Vector4d body_inverse_kinematics(BodyFrame frame, const BodyGeometry& g,
                                        const Eigen::Vector3d& twist) {
  if (!twist.allFinite())
    throw std::invalid_argument("body inverse kinematics: twist [v_rx, v_ry, omega_r] must be finite");
  return body_inverse_matrix(frame, g) * twist;  // Eq. 38 / 40
}

Eigen::Vector3d body_forward_kinematics(BodyFrame frame, const BodyGeometry& g,
                                        const Eigen::Vector4d& sides) {
  if (!sides.allFinite())
    throw std::invalid_argument(
        "body forward kinematics: side velocities [v_d, v_e, v_f, v_t] must be finite");
  return body_forward_matrix(frame, g) * sides;  // Eq. 33 / 39
}

LegVelocities leg_velocities(const Eigen::Vector4d& s) {
  if (!s.allFinite())
    throw std::invalid_argument("leg velocities: side velocities [v_d, v_e, v_f, v_t] must be finite");
  const double v_d = s[0], v_e = s[1], v_f = s[2], v_t = s[3];
  LegVelocities out;
  // Each leg sits at a vertex: its longitudinal velocity is its side's (v_d right, v_e left), its
  // lateral velocity its end's (v_f front, v_t rear).
  const double lon[kNumLegs] = {v_d, v_e, v_d, v_e};  // FR, FL, RR, RL
  const double lat[kNumLegs] = {v_f, v_f, v_t, v_t};
  for (int i = 0; i < kNumLegs; ++i) {
    out.speed[i] = std::hypot(lat[i], lon[i]);      // Eq. 41: v = sqrt(v_lat^2 + v_lon^2)
    out.direction[i] = std::atan2(lat[i], lon[i]);  // Eq. 42: atan2(y = lateral, x = longitudinal)
  }
  return out;
}

double max_leg_speed(const StepLimits& limits) {
  validate(limits);
  return limits.max_length * limits.max_frequency;  // Algorithm 1, line 7
}

double fastest_leg_speed(BodyFrame frame, const BodyGeometry& g, const Eigen::Vector3d& twist) {
  const LegVelocities lv = leg_velocities(body_inverse_kinematics(frame, g, twist));  // Eq. 38/40-41
  double fastest = 0.0;
  for (double v : lv.speed) fastest = std::max(fastest, v);
  return fastest;
}

Eigen::Vector3d twist_envelope(BodyFrame frame, const BodyGeometry& g, const StepLimits& limits) {
  const double v_max = max_leg_speed(limits);
  Eigen::Vector3d envelope;
  for (int axis = 0; axis < 3; ++axis)
    envelope[axis] = v_max / fastest_leg_speed(frame, g, Eigen::Vector3d::Unit(axis));
  return envelope;
}

double envelope_scale(BodyFrame frame, const BodyGeometry& g, const StepLimits& limits,
                      const Eigen::Vector3d& twist) {
  const double v_max = max_leg_speed(limits);
  const double fastest = fastest_leg_speed(frame, g, twist);
  return fastest > v_max * (1.0 + 1e-9) ? v_max / fastest : 1.0;
}

}  // namespace quadctl
