// Bézier curves of any degree and dimension (Pedro et al. 2024, Sec. 2.2, Eq. 12-18).
//
// The weights W are stored one per row: W is (n+1) x m for a curve of degree n in R^m.
// Evaluation uses the Bernstein basis directly (Eq. 12), which is the well-conditioned form;
// the paper's power-basis matrix form (Eq. 16-18) is the same polynomial and is only used in the
// tests as an independent reference.
#pragma once

#include <Eigen/Dense>

namespace quadctl {

// Largest degree the evaluation supports (the basis is built in a fixed stack buffer so that
// evaluation never allocates). Degree 6 is what the step curve uses.
constexpr int kBezierMaxDegree = 64;

// Binomial coefficient C(n, i) of Eq. 13, as a double (0 for i outside [0, n]). Throws
// std::invalid_argument where it overflows a double (n > 1029 and i near n/2).
double binomial(int n, int i);

// Bernstein basis value b_{i,n}(u) = C(n,i) (1-u)^(n-i) u^i (the scalar factor of Eq. 12).
// Throws std::invalid_argument for u outside [0, 1] or not finite, and where C(n, i) overflows.
double bernstein(int n, int i, double u);

// B^(order)(u): the curve (order 0, Eq. 12) or its derivative of the given order (Eq. 14 applied
// `order` times) at u in [0, 1]. W: (n+1) x m weights, out: m entries. Throws std::invalid_argument
// on bad input (u outside [0,1] or not finite, empty or non-finite W, degree > kBezierMaxDegree,
// wrong out size).
void bezier_evaluate(const Eigen::Ref<const Eigen::MatrixXd>& W, double u, int order,
                     Eigen::Ref<Eigen::VectorXd> out);

// Weights of the derivative curve (Eq. 14): W'_i = n (W_{i+1} - W_i), i = 0..n-1.
// W: (n+1) x m, out: n x m. For n = 0 the derivative is the zero curve of degree 0 (out 1 x m, 0).
void bezier_derivative_weights(const Eigen::Ref<const Eigen::MatrixXd>& W, Eigen::Ref<Eigen::MatrixXd> out);

// Least-squares fit of the weights to points (Eq. 15): the weights W minimising
// sum_i |B(u_i) - P_i|^2 for N >= n+1 points P_i reached at u_i.
//
// The paper writes W = M^-1 (T^T T)^-1 T^T P with T the power basis and M the (lower triangular)
// Bernstein coefficient matrix of Eq. 16. Forming T^T T squares the condition number, so here the
// Bernstein collocation matrix A = T M (A_ij = b_{j,n}(u_i)) is factorised once by column-pivoting
// Householder QR and its pseudo-inverse A^+ = M^-1 T^+ is kept: W = A^+ P is the same least-squares
// solution (exactly the paper's formula when T has full column rank), computed without the normal
// equations. Construction allocates; fit() does not.
class BezierFit {
 public:
  // degree n >= 0; u: N >= n+1 parameters in [0, 1]. Throws std::invalid_argument if there are too
  // few points, a u_i is outside [0,1] or not finite, or the u_i do not determine the curve
  // (fewer than n+1 distinct values: rank deficient).
  BezierFit(int degree, const Eigen::Ref<const Eigen::VectorXd>& u);

  int degree() const { return degree_; }
  int num_points() const { return static_cast<int>(u_.size()); }
  const Eigen::VectorXd& parameters() const { return u_; }
  // The (n+1) x N matrix A^+ mapping the points to the weights (Eq. 15).
  const Eigen::MatrixXd& fit_matrix() const { return fit_matrix_; }

  // W = A^+ P. P: N x m points (one per row), W: (n+1) x m. Does not allocate.
  void fit(const Eigen::Ref<const Eigen::MatrixXd>& P, Eigen::Ref<Eigen::MatrixXd> W) const;

 private:
  int degree_;
  Eigen::VectorXd u_;
  Eigen::MatrixXd fit_matrix_;
};

}  // namespace quadctl
