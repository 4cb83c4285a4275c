#include "core/step_curve.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadctl {

namespace {

void check_beta(double beta, const char* name) {
  if (!std::isfinite(beta) || beta <= 0.0 || beta >= 1.0)
    throw std::invalid_argument(std::string("step curve: ") + name +
                                " must be in the open interval (0, 1), got " + std::to_string(beta));
}

void check_frequency(double frequency) {
  if (!std::isfinite(frequency) || frequency < 0.0)
    throw std::invalid_argument("step curve: step frequency must be finite and >= 0, got " +
                                std::to_string(frequency));
}

Eigen::VectorXd as_vector(const std::array<double, kStepCurvePoints>& a) {
  Eigen::VectorXd v(kStepCurvePoints);
  for (int i = 0; i < kStepCurvePoints; ++i) v[i] = a[i];
  return v;
}

}  // namespace

StepPoints step_fit_points(const StepShape& s) {
  if (!s.p3.allFinite() || !std::isfinite(s.length) || !std::isfinite(s.height) ||
      !std::isfinite(s.direction))
    throw std::invalid_argument("step curve: P3, d, h and theta must be finite");
  if (s.length < 0.0) throw std::invalid_argument("step curve: step length d must be >= 0");
  if (s.height < 0.0) throw std::invalid_argument("step curve: step height h must be >= 0");
  const double half_stroke = 0.5 * kStepSupportStroke;               // 0.7
  const double dx = s.length * half_stroke * std::cos(s.direction);  // Eq. 19: d_x = 0.7 d cos(theta)
  const double dy = s.length * half_stroke * std::sin(s.direction);  // Eq. 19: d_y = 0.7 d sin(theta)
  const double h = s.height;
  const Eigen::Vector3d& p = s.p3;
  StepPoints P;
  P.row(0) << p.x(), p.y(), p.z() + h;                                    // Eq. 19: P0
  P.row(1) << p.x() + dx * 4 / 5, p.y() + dy * 4 / 5, p.z() + h * 3 / 5;  // Eq. 19: P1
  P.row(2) << p.x() + dx, p.y() + dy, p.z() + h * 1 / 5;                  // Eq. 19: P2
  P.row(3) << p.x(), p.y(), p.z();                                        // Eq. 19: P3
  P.row(4) << p.x() - dx, p.y() - dy, p.z() + h * 1 / 5;                  // Eq. 19: P4
  P.row(5) << p.x() - dx * 4 / 5, p.y() - dy * 4 / 5, p.z() + h * 3 / 5;  // Eq. 19: P5
  P.row(6) = P.row(0);                                                    // Eq. 19: P6 = P0
  return P;
}

std::array<double, kStepCurvePoints> step_fit_parameters(double beta_u) {
  check_beta(beta_u, "beta_u");
  const double a = (1.0 - beta_u) / 2.0;  // parameter span of each swing half
  return {0.0, a / 2.0, a, 0.5, 1.0 - a, 1.0 - a / 2.0, 1.0};
}

TimeMap step_time_map(double s, double bu, double bt) {
  check_beta(bu, "beta_u");
  check_beta(bt, "beta_t (duty factor)");
  if (!std::isfinite(s) || s < 0.0 || s > 1.0)
    throw std::invalid_argument("step curve: normalised time t/T_p must be in [0, 1], got " +
                                std::to_string(s));
  TimeMap m;
  if (s < (1.0 - bt) / 2.0) {
    m.u = s * ((bu - 1.0) / (bt - 1.0));  // Eq. 20, first swing half
    m.du_ds = (bu - 1.0) / (bt - 1.0);
    m.support = false;
  } else if (s <= (bt + 1.0) / 2.0) {
    m.u = bu * (2.0 * s - 1.0) / (2.0 * bt) + 0.5;  // Eq. 20, support
    m.du_ds = bu / bt;
    m.support = true;
  } else {
    m.u =
        bu / 2.0 - (bu - 1.0) * (bt - 2.0 * s + 1.0) / (2.0 * (bt - 1.0)) + 0.5;  // Eq. 20, second swing half
    m.du_ds = (bu - 1.0) / (bt - 1.0);
    m.support = false;
  }
  // Rounding can leave u a few ulps outside [0, 1] at s = 0 or 1.
  m.u = std::min(1.0, std::max(0.0, m.u));
  return m;
}

double stance_weight(double s, double bt, double ramp) {  // ours
  check_beta(bt, "beta_t (duty factor)");
  if (!std::isfinite(s) || s < 0.0 || s > 1.0)
    throw std::invalid_argument("stance weight: phase must be in [0, 1], got " + std::to_string(s));
  if (!std::isfinite(ramp) || ramp < 0.0)
    throw std::invalid_argument("stance weight: ramp must be finite and >= 0, got " + std::to_string(ramp));
  const double s0 = (1.0 - bt) / 2.0, s1 = (1.0 + bt) / 2.0;  // support window of Eq. 20
  if (s <= s0 || s >= s1) return 0.0;
  const double r = std::min(ramp, bt / 2.0);
  if (r <= 0.0) return 1.0;
  auto smooth = [](double a) {  // minimum-jerk 0 -> 1 on [0, 1]
    a = std::min(1.0, std::max(0.0, a));
    return std::min(1.0, a * a * a * (10.0 + a * (-15.0 + 6.0 * a)));  // rounding: <= 1
  };
  return smooth((s - s0) / r) * smooth((s1 - s) / r);
}

StepCurve::StepCurve(double beta_u)
    : beta_u_(beta_u), u_fit_(step_fit_parameters(beta_u)), fit_(kStepCurveDegree, as_vector(u_fit_)) {
  set_shape(StepShape{});
}

void StepCurve::set_shape(const StepShape& shape) {
  points_ = step_fit_points(shape);  // Eq. 19 (validates)
  shape_ = shape;
  fit_.fit(points_, W_);  // Eq. 15
  for (int i = 0; i < kStepCurveDegree; ++i)
    W1_.row(i) = 6.0 * (W_.row(i + 1) - W_.row(i));  // Eq. 17: W'_i = 6 (W_{i+1} - W_i)
  for (int i = 0; i < kStepCurveDegree - 1; ++i)
    W2_.row(i) = 5.0 * (W1_.row(i + 1) - W1_.row(i));  // Eq. 18: W''_i = 5 (W'_{i+1} - W'_i)
}

Eigen::Vector3d StepCurve::position_at(double u) const {
  Eigen::Vector3d x;
  bezier_evaluate(W_, u, 0, x);  // Eq. 12
  return x;
}

Eigen::Vector3d StepCurve::derivative_at(double u) const {
  Eigen::Vector3d x;
  bezier_evaluate(W1_, u, 0, x);  // Eq. 17
  return x;
}

Eigen::Vector3d StepCurve::second_derivative_at(double u) const {
  Eigen::Vector3d x;
  bezier_evaluate(W2_, u, 0, x);  // Eq. 18
  return x;
}

void StepCurve::evaluate(double s, double frequency, double beta_t, FootReference& out) const {
  check_frequency(frequency);
  const TimeMap m = step_time_map(s, beta_u_, beta_t);  // Eq. 20
  const double du_dt = m.du_ds * frequency;             // t = s T_p, T_p = 1/f
  // The Bernstein bases of degree 4, 5 and 6 are successive stages of one triangular recurrence
  // (see bernstein_basis in bezier.cpp), so B'', B' and B come out of a single pass.
  const double u = m.u, v = 1.0 - u;
  Eigen::Matrix<double, kStepCurveDegree + 1, 1> b;
  b[0] = 1.0;
  for (int k = 1; k <= kStepCurveDegree; ++k) {
    b[k] = u * b[k - 1];
    for (int i = k - 1; i >= 1; --i) b[i] = v * b[i] + u * b[i - 1];
    b[0] *= v;
    if (k == kStepCurveDegree - 2)
      out.acceleration.noalias() =
          (du_dt * du_dt) *
          (W2_.transpose() * b.head<kStepCurveDegree - 1>());  // Eq. 18, x'' = B''(u) (du/dt)^2
    else if (k == kStepCurveDegree - 1)
      out.velocity.noalias() =
          du_dt * (W1_.transpose() * b.head<kStepCurveDegree>());  // Eq. 17, x' = B'(u) du/dt
  }
  out.position.noalias() = W_.transpose() * b;  // Eq. 12
  out.u = m.u;
  out.support = m.support;
}

void StepCurve::evaluate_at_time(double t, double frequency, double beta_t, double phase_offset,
                                 FootReference& out) const {
  check_frequency(frequency);
  if (!std::isfinite(t)) throw std::invalid_argument("step curve: time t must be finite");
  if (!std::isfinite(phase_offset)) throw std::invalid_argument("step curve: phase_offset must be finite");
  // Eq. 20's t/T_p wrapped into one period, T_p = 1/f: s = frac(t f - offset), the same wrap as a
  // leg's phase on the gait clock. ds/dt = f, which evaluate() carries through du/dt = du/ds f.
  evaluate(leg_phase(t * frequency, phase_offset), frequency, beta_t, out);
}

}  // namespace quadctl
