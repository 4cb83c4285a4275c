// Bezier curves (Eq. 12-15) and the step curve built from them (Eq. 19, 20).
#include "bindings/expose.hpp"

#include "core/bezier.hpp"
#include "core/step_curve.hpp"

namespace quadctl::bindings {

namespace {

// Accept a 1-D array as a column (n x 1 curve in R^1).
Eigen::MatrixXd weights_from_array(py::array_t<double, py::array::c_style | py::array::forcecast> a) {
  if (a.ndim() == 1) {
    Eigen::MatrixXd W(a.shape(0), 1);
    for (py::ssize_t i = 0; i < a.shape(0); ++i) W(i, 0) = a.at(i);
    return W;
  }
  if (a.ndim() != 2) throw std::invalid_argument("Bezier: weights must be a 1-D or 2-D array");
  Eigen::MatrixXd W(a.shape(0), a.shape(1));
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t j = 0; j < a.shape(1); ++j) W(i, j) = a.at(i, j);
  return W;
}

}  // namespace

void expose_bezier(py::module_& m) {
  // ---- Bezier (Eq. 12-15) ---------------------------------------------------------------
  m.attr("BEZIER_MAX_DEGREE") = kBezierMaxDegree;
  m.def("binomial", &binomial, py::arg("n"), py::arg("i"), "Binomial coefficient C(n, i) (Eq. 13).");
  m.def("bernstein", &bernstein, py::arg("n"), py::arg("i"), py::arg("u"),
        "Bernstein basis value C(n,i) (1-u)^(n-i) u^i (Eq. 12).");
  m.def(
      "bezier_evaluate",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> W, double u, int order) {
        const Eigen::MatrixXd Wm = weights_from_array(W);
        Eigen::VectorXd out(Wm.cols());
        bezier_evaluate(Wm, u, order, out);
        return out;
      },
      py::arg("weights"), py::arg("u"), py::arg("order") = 0,
      "Point (order 0, Eq. 12) or derivative of the given order (Eq. 14) of the Bezier curve with "
      "weights W ((n+1) x m, one weight per row) at u in [0, 1].");
  m.def(
      "bezier_evaluate_many",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> W,
         const Eigen::Ref<const Eigen::VectorXd>& u, int order) {
        const Eigen::MatrixXd Wm = weights_from_array(W);
        Eigen::MatrixXd out(u.size(), Wm.cols());
        Eigen::VectorXd row(Wm.cols());
        for (Eigen::Index i = 0; i < u.size(); ++i) {
          bezier_evaluate(Wm, u[i], order, row);
          out.row(i) = row.transpose();
        }
        return out;
      },
      py::arg("weights"), py::arg("u"), py::arg("order") = 0,
      "bezier_evaluate at every u of a 1-D array; returns len(u) x m.");
  m.def(
      "bezier_derivative_weights",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> W) {
        const Eigen::MatrixXd Wm = weights_from_array(W);
        Eigen::MatrixXd out(std::max<Eigen::Index>(Wm.rows() - 1, 1), Wm.cols());
        bezier_derivative_weights(Wm, out);
        return out;
      },
      py::arg("weights"), "Weights of the derivative curve, n (W_{i+1} - W_i) (Eq. 14, 17, 18).");

  py::class_<BezierFit>(m, "BezierFit",
                        "Least-squares fit of Bezier weights to points at given u_i (Eq. 15), by "
                        "QR of the Bernstein collocation matrix.")
      .def(py::init<int, const Eigen::Ref<const Eigen::VectorXd>&>(), py::arg("degree"), py::arg("u"))
      .def_property_readonly("degree", &BezierFit::degree)
      .def_property_readonly("parameters", &BezierFit::parameters)
      .def_property_readonly("fit_matrix", &BezierFit::fit_matrix,
                             "(n+1) x N matrix mapping the N points to the weights.")
      .def(
          "fit",
          [](const BezierFit& f, py::array_t<double, py::array::c_style | py::array::forcecast> P) {
            const Eigen::MatrixXd Pm = weights_from_array(P);
            Eigen::MatrixXd W(f.degree() + 1, Pm.cols());
            f.fit(Pm, W);
            return W;
          },
          py::arg("points"), "Weights ((n+1) x m) for the points (N x m).");
  m.def(
      "bezier_fit",
      [](int degree, const Eigen::Ref<const Eigen::VectorXd>& u,
         py::array_t<double, py::array::c_style | py::array::forcecast> P) {
        BezierFit f(degree, u);
        const Eigen::MatrixXd Pm = weights_from_array(P);
        Eigen::MatrixXd W(degree + 1, Pm.cols());
        f.fit(Pm, W);
        return W;
      },
      py::arg("degree"), py::arg("u"), py::arg("points"),
      "Least-squares Bezier weights for points P_i reached at u_i (Eq. 15).");

  // ---- Step curve (Eq. 19, 20) ------------------------------------------------------------
  const double default_beta_u = StepCurve().beta_u();  // the core's default support share of u (paper: 0.6)
  const double default_beta_t = 0.8;                   // default duty factor of the evaluations (paper: 0.8)
  m.attr("STEP_SUPPORT_STROKE") = kStepSupportStroke;  // Eq. 19: the support stroke is 1.4 d
  m.def(
      "step_fit_points",
      [](const Eigen::Vector3d& p3, double d, double h, double theta) {
        return Eigen::MatrixXd(step_fit_points(StepShape{p3, d, h, theta}));
      },
      py::arg("p3"), py::arg("length"), py::arg("height"), py::arg("direction"),
      "The seven fit points P0..P6 of Eq. 19 (7 x 3) for P3, step length d, height h, direction theta.");
  m.def(
      "step_fit_parameters", [](double beta_u) { return as_vector(step_fit_parameters(beta_u)); },
      py::arg("beta_u") = default_beta_u,
      "The seven u_i of the fit points: [0, (1-bu)/4, (1-bu)/2, 1/2, (1+bu)/2, 1-(1-bu)/4, 1].");
  m.def(
      "step_time_map",
      [](double s, double beta_u, double beta_t) {
        const TimeMap t = step_time_map(s, beta_u, beta_t);
        return py::make_tuple(t.u, t.du_ds, t.support);
      },
      py::arg("s"), py::arg("beta_u") = default_beta_u, py::arg("beta_t") = default_beta_t,
      "u(t) of Eq. 20 at s = t/T_p in [0, 1]: returns (u, du/ds, in_support).");

  py::class_<FootReference>(m, "FootReference", "Desired foot position, velocity, acceleration.")
      .def_readonly("position", &FootReference::position)
      .def_readonly("velocity", &FootReference::velocity)
      .def_readonly("acceleration", &FootReference::acceleration)
      .def_readonly("u", &FootReference::u)
      .def_readonly("support", &FootReference::support);

  m.def("stance_weight", &stance_weight, py::arg("s"), py::arg("beta_t"), py::arg("ramp"),
        "Ours (stance force): planned support weight in [0, 1] at phase s; 0 outside the support "
        "window of Eq. 20, minimum-jerk ramps of `ramp` (phase) after touchdown and before lift-off.");
  py::class_<StepCurve>(m, "StepCurve",
                        "Closed sixth-degree Bezier step curve (Sec. 2.3-2.4) fitted to Eq. 19's "
                        "points, traversed in time by Eq. 20.")
      .def(py::init<double>(), py::arg("beta_u") = default_beta_u)
      .def_property_readonly("beta_u", &StepCurve::beta_u)
      .def_property_readonly(
          "fit_parameters", [](const StepCurve& c) { return as_vector(c.fit_parameters()); },
          "The seven u_i at which the curve passes the fit points (see step_fit_parameters).")
      .def(
          "set_shape",
          [](StepCurve& c, const Eigen::Vector3d& p3, double d, double h, double theta) {
            c.set_shape(StepShape{p3, d, h, theta});
          },
          py::arg("p3"), py::arg("length"), py::arg("height"), py::arg("direction"),
          "Refit for P3, step length d [m], height h [m], direction theta [rad].")
      .def_property_readonly("points", [](const StepCurve& c) { return Eigen::MatrixXd(c.points()); })
      .def_property_readonly("weights", [](const StepCurve& c) { return Eigen::MatrixXd(c.weights()); })
      .def("position_at", &StepCurve::position_at, py::arg("u"), "B(u) (Eq. 12).")
      .def("derivative_at", &StepCurve::derivative_at, py::arg("u"), "dB/du (Eq. 17).")
      .def("second_derivative_at", &StepCurve::second_derivative_at, py::arg("u"), "d2B/du2 (Eq. 18).")
      .def(
          "evaluate",
          [](const StepCurve& c, double s, double f, double beta_t) {
            FootReference r;
            c.evaluate(s, f, beta_t, r);
            return r;
          },
          py::arg("s"), py::arg("frequency"), py::arg("beta_t") = default_beta_t,
          "Foot reference at phase s = t/T_p for step frequency f [Hz] and duty factor beta_t.")
      .def(
          "evaluate_at_time",
          [](const StepCurve& c, double t, double f, double beta_t, double phase_offset) {
            FootReference r;
            c.evaluate_at_time(t, f, beta_t, phase_offset, r);
            return r;
          },
          py::arg("t"), py::arg("frequency"), py::arg("beta_t") = default_beta_t,
          py::arg("phase_offset") = 0.0,
          "Foot reference at any time t [s]: t wrapped by T_p = 1/f into s = frac(t f - phase_offset) "
          "(Eq. 20), velocity and acceleration with respect to t (chain rule through du/dt).")
      .def(
          "evaluate_many",
          [](const StepCurve& c, const Eigen::Ref<const Eigen::VectorXd>& s, double f, double beta_t) {
            const Eigen::Index n = s.size();
            Eigen::MatrixXd x(n, 3), v(n, 3), a(n, 3);
            Eigen::VectorXd u(n);
            Eigen::Matrix<bool, Eigen::Dynamic, 1> sup(n);
            FootReference r;
            for (Eigen::Index i = 0; i < n; ++i) {
              c.evaluate(s[i], f, beta_t, r);
              x.row(i) = r.position.transpose();
              v.row(i) = r.velocity.transpose();
              a.row(i) = r.acceleration.transpose();
              u[i] = r.u;
              sup[i] = r.support;
            }
            return py::make_tuple(x, v, a, u, sup);
          },
          py::arg("s"), py::arg("frequency"), py::arg("beta_t") = default_beta_t,
          "evaluate() at every phase of a 1-D array: (position, velocity, acceleration, u, support).");
}

}  // namespace quadctl::bindings
