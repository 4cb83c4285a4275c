// The step curve of Pedro et al. 2024 (Sec. 2.3-2.4): one closed sixth-degree Bézier curve for
// both the swing and the support phase of a foot, fitted to the seven points of Eq. 19 and
// traversed in time through the piecewise-linear map u(t) of Eq. 20.
#pragma once

#include <Eigen/Dense>
#include <array>

#include "core/bezier.hpp"
#include "core/gait.hpp"

namespace quadctl {

constexpr int kStepCurveDegree = 6;
constexpr int kStepCurvePoints = 7;
using StepPoints = Eigen::Matrix<double, kStepCurvePoints, 3>;  // rows P_0..P_6
using StepWeights = Eigen::Matrix<double, kStepCurveDegree + 1, 3>;

// Eq. 19: the support stroke P2 -> P4 is 2 * 0.7 d = 1.4 d long (d_x = 0.7 d cos theta).
constexpr double kStepSupportStroke = 1.4;

// Shape of one step (Fig. 1): P3 is the lowest point (mid-support, the nominal foot position in
// the leg's frame), d the step length, h the step height, theta the step direction in the x-y
// plane of the body (0 = forward, pi/2 = left).
struct StepShape {
  Eigen::Vector3d p3 = Eigen::Vector3d::Zero();
  double length = 0.0;     // d [m], >= 0
  double height = 0.0;     // h [m], >= 0
  double direction = 0.0;  // theta [rad]
};

// The seven fit points of Eq. 19. Throws std::invalid_argument on non-finite input or negative
// d or h.
StepPoints step_fit_points(const StepShape& shape);

// The seven u_i at which the curve passes P_0..P_6, chosen so that the support P2 -> P4 spans
// beta_u of the parameter, symmetric about u = 0.5 (P3), P0 at u = 0 and P6 = P0 at u = 1, and
// P1/P5 half-way through the two swing halves:
//   u = [0, (1-beta_u)/4, (1-beta_u)/2, 1/2, (1+beta_u)/2, 1-(1-beta_u)/4, 1]
// (beta_u = 0.6: [0, 0.1, 0.2, 0.5, 0.8, 0.9, 1]).
std::array<double, kStepCurvePoints> step_fit_parameters(double beta_u);

// u(t) of Eq. 20 for the normalised time s = t / T_p in [0, 1]: returns u and du/ds.
// beta_u: support share of the parameter, beta_t: support share of the time (duty factor);
// both in (0, 1). Throws std::invalid_argument otherwise.
struct TimeMap {
  double u;
  double du_ds;
  bool support;  // s inside the support window [(1-beta_t)/2, (1+beta_t)/2]
};
TimeMap step_time_map(double s, double beta_u, double beta_t);

// Ours (impedance.stance_force_feed_forward): how much a leg at phase s in [0, 1] is planned to
// carry, in [0, 1]: 0 outside the support window [(1-beta_t)/2, (1+beta_t)/2] of Eq. 20, 1 inside
// it, with a minimum-jerk ramp of `ramp` (phase units, capped at beta_t/2) after touchdown and
// before lift-off, so that it is continuous (C2) in s. Throws std::invalid_argument for s outside
// [0, 1], beta_t outside (0, 1) or a negative or non-finite ramp.
double stance_weight(double s, double beta_t, double ramp);

// Desired foot motion at one instant: x_d, x_d', x_d'' of the impedance law, in the frame of P3.
struct FootReference {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double u = 0.0;
  bool support = false;
};

// A step curve: the fit (Eq. 15) is prepared once for the seven u_i; set_shape() refits the
// weights for a new (P3, d, h, theta) without allocating, and evaluate() gives the foot reference
// at any phase and step frequency.
class StepCurve {
 public:
  explicit StepCurve(double beta_u = 0.6);

  double beta_u() const { return beta_u_; }
  const std::array<double, kStepCurvePoints>& fit_parameters() const { return u_fit_; }

  // Eq. 19 points, then Eq. 15 weights, and the derivative weights of Eq. 17 and Eq. 18.
  void set_shape(const StepShape& shape);
  const StepShape& shape() const { return shape_; }
  const StepPoints& points() const { return points_; }
  const StepWeights& weights() const { return W_; }

  // B(u), B'(u), B''(u) (Eq. 12, 17, 18) at u in [0, 1].
  Eigen::Vector3d position_at(double u) const;
  Eigen::Vector3d derivative_at(double u) const;
  Eigen::Vector3d second_derivative_at(double u) const;

  // Foot reference at phase s = t/T_p in [0, 1] of a step at `frequency` = 1/T_p [Hz] with duty
  // factor beta_t: x = B(u(s)), x' = B'(u) du/ds f, x'' = B''(u) (du/ds f)^2 (chain rule through
  // Eq. 20; u(s) is piecewise linear, so d2u/dt2 = 0 inside each piece).
  void evaluate(double s, double frequency, double beta_t, FootReference& out) const;

  // Foot reference at any time t [s]: t is wrapped by the period T_p = 1/f into the phase
  // s = frac(t f - phase_offset) (leg_phase of gait.hpp; phase_offset in cycles, as the gait's
  // relative phases), then evaluate(s, ...). The derivatives are with respect to t. Throws
  // std::invalid_argument for a non-finite t or phase_offset and as evaluate() does.
  void evaluate_at_time(double t, double frequency, double beta_t, double phase_offset,
                        FootReference& out) const;

 private:
  double beta_u_;
  std::array<double, kStepCurvePoints> u_fit_;
  BezierFit fit_;
  StepShape shape_;
  StepPoints points_;
  StepWeights W_;
  Eigen::Matrix<double, kStepCurveDegree, 3> W1_;      // W'_i = 6 (W_{i+1} - W_i), Eq. 17
  Eigen::Matrix<double, kStepCurveDegree - 1, 3> W2_;  // W''_i = 5 (W'_{i+1} - W'_i), Eq. 18
};

}  // namespace quadctl
