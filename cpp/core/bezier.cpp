#include "core/bezier.hpp"

#include <cfloat>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadctl {

namespace {

void check_u(double u) {
  if (!std::isfinite(u) || u < 0.0 || u > 1.0)
    throw std::invalid_argument("Bezier: parameter u must be a finite number in [0, 1], got " +
                                std::to_string(u));
}

}  // namespace

double binomial(int n, int i) {
  if (n < 0 || i < 0 || i > n) return 0.0;
  const int n_in = n, i_in = i;
  if (i > n - i) i = n - i;
  double c = 1.0;
  for (int k = 1; k <= i; ++k) {
    const double num = n - i + k;
    c = c > DBL_MAX / num ? c / k * num : c * num / k;  // Eq. 13, multiplicative form
  }
  if (!std::isfinite(c))
    throw std::invalid_argument("binomial: C(" + std::to_string(n_in) + ", " + std::to_string(i_in) +
                                ") overflows a double (degree n too large; every C(n, i) is finite "
                                "only up to n = 1029)");
  return c;
}

double bernstein(int n, int i, double u) {
  check_u(u);
  if (i < 0 || i > n) return 0.0;
  return binomial(n, i) * std::pow(1.0 - u, n - i) * std::pow(u, i);  // Eq. 12 term
}

namespace {

// All Bernstein basis values b_{i,n}(u), i = 0..n, into b (size >= n+1), by the triangular
// recurrence b_{i,k} = (1-u) b_{i,k-1} + u b_{i-1,k-1} (de Casteljau on the basis): only products
// of non-negative numbers, no binomials, no allocation. Equals C(n,i) (1-u)^(n-i) u^i of Eq. 12.
void bernstein_basis(int n, double u, double* b) {
  const double v = 1.0 - u;
  b[0] = 1.0;
  for (int k = 1; k <= n; ++k) {
    b[k] = u * b[k - 1];
    for (int i = k - 1; i >= 1; --i) b[i] = v * b[i] + u * b[i - 1];
    b[0] *= v;
  }
}

}  // namespace

void bezier_evaluate(const Eigen::Ref<const Eigen::MatrixXd>& W, double u, int order,
                     Eigen::Ref<Eigen::VectorXd> out) {
  check_u(u);
  const int n = static_cast<int>(W.rows()) - 1;
  if (n < 0 || W.cols() == 0) throw std::invalid_argument("Bezier: the weight matrix is empty");
  if (n > kBezierMaxDegree)
    throw std::invalid_argument("Bezier: degree " + std::to_string(n) + " exceeds the maximum " +
                                std::to_string(kBezierMaxDegree));
  if (order < 0) throw std::invalid_argument("Bezier: derivative order must be >= 0");
  if (!W.allFinite()) throw std::invalid_argument("Bezier: the weights W contain NaN or infinity");
  if (out.size() != W.cols())
    throw std::invalid_argument("Bezier: output has " + std::to_string(out.size()) +
                                " entries, the curve dimension is " + std::to_string(W.cols()));
  out.setZero();
  if (order > n) return;  // derivative of a degree-n polynomial beyond n is zero
  const int k = n - order;
  double b[kBezierMaxDegree + 1];
  bernstein_basis(k, u, b);
  // Eq. 14 applied `order` times: B^(r)(u) = n!/(n-r)! sum_i b_{i,n-r}(u) Delta^r W_i,
  // with the forward difference Delta^r W_i = sum_j (-1)^(r-j) C(r,j) W_{i+j}.
  double scale = 1.0;
  for (int r = 0; r < order; ++r) scale *= (n - r);
  for (int i = 0; i <= k; ++i) {
    for (int j = 0; j <= order; ++j) {
      const double sign = ((order - j) % 2 == 0) ? 1.0 : -1.0;
      out.noalias() += (scale * b[i] * sign * binomial(order, j)) * W.row(i + j).transpose();
    }
  }
}

void bezier_derivative_weights(const Eigen::Ref<const Eigen::MatrixXd>& W, Eigen::Ref<Eigen::MatrixXd> out) {
  const int n = static_cast<int>(W.rows()) - 1;
  if (n < 0 || W.cols() == 0) throw std::invalid_argument("Bezier: the weight matrix is empty");
  if (n == 0) {
    if (out.rows() != 1 || out.cols() != W.cols())
      throw std::invalid_argument("Bezier: derivative weights must be 1 x m for degree 0");
    out.setZero();
    return;
  }
  if (out.rows() != n || out.cols() != W.cols())
    throw std::invalid_argument("Bezier: derivative weights must be n x m");
  for (int i = 0; i < n; ++i) out.row(i) = n * (W.row(i + 1) - W.row(i));  // Eq. 14: n (W_{i+1} - W_i)
}

BezierFit::BezierFit(int degree, const Eigen::Ref<const Eigen::VectorXd>& u) : degree_(degree), u_(u) {
  if (degree < 0 || degree > kBezierMaxDegree)
    throw std::invalid_argument("BezierFit: degree must be in [0, " + std::to_string(kBezierMaxDegree) +
                                "], got " + std::to_string(degree));
  const int N = static_cast<int>(u.size());
  if (N < degree + 1)
    throw std::invalid_argument("BezierFit: a degree-" + std::to_string(degree) + " curve needs at least " +
                                std::to_string(degree + 1) + " points, got " + std::to_string(N));
  for (int i = 0; i < N; ++i) check_u(u[i]);
  // Bernstein collocation matrix A = T M (rows: points, columns: weights).
  Eigen::MatrixXd A(N, degree + 1);
  double b[kBezierMaxDegree + 1];
  for (int i = 0; i < N; ++i) {
    bernstein_basis(degree, u[i], b);
    for (int j = 0; j <= degree; ++j) A(i, j) = b[j];
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  qr.setThreshold(1e-12);
  if (qr.rank() < degree + 1)
    throw std::invalid_argument("BezierFit: the parameters u_i do not determine a degree-" +
                                std::to_string(degree) + " curve (rank " + std::to_string(qr.rank()) + " < " +
                                std::to_string(degree + 1) + "); use at least degree+1 distinct u_i");
  // Eq. 15: W = M^-1 (T^T T)^-1 T^T P = A^+ P, A^+ from the QR factors (no normal equations).
  fit_matrix_ = qr.solve(Eigen::MatrixXd::Identity(N, N));
}

void BezierFit::fit(const Eigen::Ref<const Eigen::MatrixXd>& P, Eigen::Ref<Eigen::MatrixXd> W) const {
  if (P.rows() != u_.size())
    throw std::invalid_argument("BezierFit: got " + std::to_string(P.rows()) + " points, expected " +
                                std::to_string(u_.size()));
  if (W.rows() != degree_ + 1 || W.cols() != P.cols())
    throw std::invalid_argument("BezierFit: weight matrix must be (degree+1) x dimension");
  if (!P.allFinite()) throw std::invalid_argument("BezierFit: the points contain NaN or infinity");
  W.noalias() = fit_matrix_ * P;  // Eq. 15
}

}  // namespace quadctl
