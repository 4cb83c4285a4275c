// pybind11 module quadctl._core: the C++ core exposed to Python with numpy arrays in and out, so
// the tools and the tests run the same code as the 1 kHz controller.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "app/config.hpp"
#include "control/quadruped_controller.hpp"
#include "core/bezier.hpp"
#include "core/body_controller.hpp"
#include "core/body_kinematics.hpp"
#include "core/gait.hpp"
#include "core/impedance.hpp"
#include "core/leg_model.hpp"
#include "core/reference_paths.hpp"
#include "core/step_curve.hpp"

namespace py = pybind11;
using namespace quadctl;

namespace {

struct IkError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A core std::array as an Eigen vector, so that Python gets a numpy array rather than a list.
template <std::size_t N>
Eigen::Matrix<double, static_cast<int>(N), 1> as_vector(const std::array<double, N>& a) {
  return Eigen::Map<const Eigen::Matrix<double, static_cast<int>(N), 1>>(a.data());
}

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

// Bad input from Python is a ValueError naming the argument, never NaN out.
template <typename Derived>
void require_finite(const Eigen::MatrixBase<Derived>& v, const char* name) {
  if (!v.allFinite()) throw std::invalid_argument(std::string(name) + " must be finite");
}

const LegModel& leg_of(const QuadrupedModel& m, int leg) {
  if (leg < 0 || leg >= kNumLegs)
    throw std::invalid_argument("leg must be 0..3 (FR, FL, RR, RL), got " + std::to_string(leg));
  return m.legs[leg];
}

// py::enum_'s constructor from int takes any value (Gait(7) is "Gait.???"): take only the
// declared ones, 0..last.
template <typename E>
void reject_unknown_values(py::enum_<E>& e, const char* name, E last) {
  e.def(py::init([name, last](int v) {
          if (v < 0 || v > static_cast<int>(last))
            throw std::invalid_argument(std::string(name) + ": unknown value " + std::to_string(v));
          return static_cast<E>(v);
        }),
        py::arg("value"), py::prepend());
}

py::tuple path_sample_many(const ReferencePath& p, const Eigen::Ref<const Eigen::VectorXd>& t) {
  Eigen::MatrixXd pos(t.size(), 2), vel(t.size(), 2);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    const PathSample s = p.sample(t[i]);
    pos.row(i) = s.position.transpose();
    vel.row(i) = s.velocity.transpose();
  }
  return py::make_tuple(pos, vel);
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "quadctl core (C++): Bezier step curves, gaits, Algorithm 1, planar body kinematics "
            "and control, reference paths (Pedro et al., Sensors 2024).";
  py::register_exception<std::runtime_error>(m, "CoreError", PyExc_RuntimeError).attr("__doc__") =
      "A core computation failed at run time (e.g. Algorithm 1 did not converge, a file did not load).";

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
      py::arg("beta_u") = 0.6,
      "The seven u_i of the fit points: [0, (1-bu)/4, (1-bu)/2, 1/2, (1+bu)/2, 1-(1-bu)/4, 1].");
  m.def(
      "step_time_map",
      [](double s, double beta_u, double beta_t) {
        const TimeMap t = step_time_map(s, beta_u, beta_t);
        return py::make_tuple(t.u, t.du_ds, t.support);
      },
      py::arg("s"), py::arg("beta_u") = 0.6, py::arg("beta_t") = 0.8,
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
      .def(py::init<double>(), py::arg("beta_u") = 0.6)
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
          py::arg("s"), py::arg("frequency"), py::arg("beta_t") = 0.8,
          "Foot reference at phase s = t/T_p for step frequency f [Hz] and duty factor beta_t.")
      .def(
          "evaluate_at_time",
          [](const StepCurve& c, double t, double f, double beta_t, double phase_offset) {
            FootReference r;
            c.evaluate_at_time(t, f, beta_t, phase_offset, r);
            return r;
          },
          py::arg("t"), py::arg("frequency"), py::arg("beta_t") = 0.8, py::arg("phase_offset") = 0.0,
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
          py::arg("s"), py::arg("frequency"), py::arg("beta_t") = 0.8,
          "evaluate() at every phase of a 1-D array: (position, velocity, acceleration, u, support).");

  // ---- Gait and Algorithm 1 ------------------------------------------------------------------
  m.attr("LEG_NAMES") = py::make_tuple("FR", "FL", "RR", "RL");
  py::enum_<GaitType> gait(m, "Gait", "Gait type: static walk or trot (Sec. 2.4, Fig. 3/4).");
  gait.value("STATIC_WALK", GaitType::StaticWalk).value("TROT", GaitType::Trot);
  reject_unknown_values(gait, "Gait", GaitType::Trot);
  m.def("gait_from_name", &gait_from_name, py::arg("name"),
        "Gait for a config name: 'walk' / 'static_walk' or 'trot'; raises ValueError otherwise.");
  m.def(
      "gait_phase_offsets", [](GaitType g) { return as_vector(gait_phase_offsets(g)); },
      py::arg("gait"),
      "Relative phase (cycle fraction) by which each leg (FR, FL, RR, RL) lags the gait clock.");
  m.def("leg_phase", &leg_phase, py::arg("clock_phase"), py::arg("offset"),
        "frac(clock_phase - offset): the leg's phase s in [0, 1); s = 0 is mid-swing.");
  py::class_<StepLimits>(m, "StepLimits", "Limits of Algorithm 1.")
      .def(py::init([](double max_length, double min_frequency, double max_frequency) {
             StepLimits l{max_length, min_frequency, max_frequency};
             validate(l);
             return l;
           }),
           py::arg("max_length") = 0.18, py::arg("min_frequency") = 1.0,
           py::arg("max_frequency") = 2.0)
      .def_readonly("max_length", &StepLimits::max_length)
      .def_readonly("min_frequency", &StepLimits::min_frequency)
      .def_readonly("max_frequency", &StepLimits::max_frequency);
  m.def(
      "step_length_frequency_algorithm1",
      [](double v, const StepLimits& l) {
        const auto r = step_length_frequency_algorithm1(v, l);
        return py::make_tuple(r.length, r.frequency);
      },
      py::arg("speed"), py::arg("limits") = StepLimits{},
      "Algorithm 1 exactly as printed: (step length cp [m], step frequency [Hz]) for a leg speed.");
  m.def(
      "step_length_frequency",
      [](double v, const StepLimits& l) {
        const auto r = step_length_frequency(v, l);
        return py::make_tuple(r.length, r.frequency);
      },
      py::arg("speed"), py::arg("limits") = StepLimits{},
      "Closed form of Algorithm 1: (step length [m], step frequency [Hz]).");
  m.def(
      "plan_steps",
      [](const std::array<double, kNumLegs>& speeds, const StepLimits& l) {
        const StepPlan p = plan_steps(speeds, l);
        return py::make_tuple(p.frequency, as_vector(p.length));
      },
      py::arg("leg_speeds"), py::arg("limits") = StepLimits{},
      "Shared frequency from the fastest leg (Algorithm 1) and d_i = v_i / f (Eq. 21): "
      "(frequency, [d_FR, d_FL, d_RR, d_RL]).");

  // ---- Planar body kinematics (Eq. 33-42) -------------------------------------------------
  py::enum_<BodyFrame> body_frame(m, "BodyFrame",
                                  "Origin of the planar body model: the front shoulders (Eq. 33/38) "
                                  "or the body centre (Eq. 39/40).");
  body_frame.value("FRONT_SHOULDERS", BodyFrame::FrontShoulders).value("BODY_CENTRE", BodyFrame::BodyCentre);
  reject_unknown_values(body_frame, "BodyFrame", BodyFrame::BodyCentre);
  m.def("body_frame_from_name", &body_frame_from_name, py::arg("name"),
        "Body frame for a config name: 'front_shoulders' or 'body_centre'; raises ValueError "
        "otherwise.");
  py::class_<BodyGeometry>(m, "BodyGeometry", "Width L and length C of the planar body model.")
      .def(py::init([](double width, double length) {
             BodyGeometry g{width, length};
             validate(g);
             return g;
           }),
           py::arg("width"), py::arg("length"))
      .def_readonly("width", &BodyGeometry::width)
      .def_readonly("length", &BodyGeometry::length);
  m.def("body_geometry_from_feet", &body_geometry_from_feet, py::arg("feet"),
        "L (left-right) and C (front-rear) of the planar model from the four nominal feet "
        "(FR, FL, RR, RL), each [x, y, z] in the body frame.");
  m.def("body_inverse_kinematics", &body_inverse_kinematics, py::arg("frame"), py::arg("geometry"),
        py::arg("twist"),
        "Side velocities [v_d, v_e, v_f, v_t] from the twist [v_rx, v_ry, omega_r] (Eq. 38 / 40).");
  m.def("body_forward_kinematics", &body_forward_kinematics, py::arg("frame"), py::arg("geometry"),
        py::arg("sides"), "Twist [v_rx, v_ry, omega_r] from [v_d, v_e, v_f, v_t] (Eq. 33 / 39).");
  m.def("body_forward_matrix", &body_forward_matrix, py::arg("frame"), py::arg("geometry"),
        "The 3 x 4 matrix of Eq. 33 / 39 (side velocities to twist).");
  m.def("body_inverse_matrix", &body_inverse_matrix, py::arg("frame"), py::arg("geometry"),
        "The 4 x 3 matrix of Eq. 38 / 40 (twist to side velocities).");
  m.def(
      "leg_velocities",
      [](const Eigen::Vector4d& sides) {
        const LegVelocities lv = leg_velocities(sides);
        return py::make_tuple(as_vector(lv.speed), as_vector(lv.direction));
      },
      py::arg("sides"),
      "Speeds (Eq. 41) and directions (Eq. 42) of the legs FR, FL, RR, RL from [v_d, v_e, v_f, v_t].");

  // ---- Body controller (Eq. 43-47) ----------------------------------------------------------
  py::class_<BodyControllerGains>(m, "BodyControllerGains",
                                  "Gains k_x, k_y, k_theta of Eq. 45 and the speed below which "
                                  "the heading reference fades to the current heading.")
      .def(py::init([](double k_x, double k_y, double k_theta, double min_speed) {
             BodyControllerGains g{k_x, k_y, k_theta, min_speed};
             validate(g);
             return g;
           }),
           py::arg("k_x") = 0.55, py::arg("k_y") = 0.55, py::arg("k_theta") = 3.5,
           py::arg("min_speed_for_heading") = 0.05)
      .def_readonly("k_x", &BodyControllerGains::k_x)
      .def_readonly("k_y", &BodyControllerGains::k_y)
      .def_readonly("k_theta", &BodyControllerGains::k_theta)
      .def_readonly("min_speed_for_heading", &BodyControllerGains::min_speed_for_heading);
  py::class_<BodyControlOutput>(m, "BodyControlOutput",
                                "One body-controller step: twist (Eq. 44), auxiliary control "
                                "(Eq. 45), heading reference (Eq. 46) and errors.")
      .def_readonly("twist", &BodyControlOutput::twist, "[v_rx, v_ry, omega_r] in the robot frame (Eq. 44)")
      .def_readonly("auxiliary", &BodyControlOutput::auxiliary, "[u_ax, u_ay, u_aw] (Eq. 45)")
      .def_readonly("heading_reference", &BodyControlOutput::heading_reference, "theta_d (Eq. 46)")
      .def_readonly("error", &BodyControlOutput::error, "[e_x, e_y, e_theta]");
  m.def(
      "body_control",
      [](const BodyControllerGains& g, const Eigen::Vector3d& pose, const Eigen::Vector2d& p_d,
         const Eigen::Vector2d& v_d) {
        return body_control(g, PlanarPose{pose[0], pose[1], pose[2]}, p_d, v_d);
      },
      py::arg("gains"), py::arg("pose"), py::arg("ref_position"), py::arg("ref_velocity"),
      "One body-controller step (Eq. 44-46) for pose [x, y, theta] and the path's p_d, v_d.");
  m.def("body_twist_to_world", &body_twist_to_world, py::arg("theta"), py::arg("twist"),
        "World velocity [v_x, v_y, omega] from the robot-frame twist (Eq. 43).");
  m.def("wrap_angle", &wrap_angle, py::arg("angle"), "The angle wrapped into (-pi, pi].");

  // ---- Reference paths --------------------------------------------------------------------
  py::class_<ReferencePath>(m, "ReferencePath",
                            "Base of the reference paths: p_d(t), v_d(t) in the world plane.")
      .def(
          "sample",
          [](const ReferencePath& p, double t) {
            const PathSample s = p.sample(t);
            return py::make_tuple(s.position, s.velocity);
          },
          py::arg("t"), "(p_d, v_d) at time t >= 0.")
      .def("sample_many", &path_sample_many, py::arg("t"),
           "(positions N x 2, velocities N x 2) at the times of a 1-D array.")
      .def_property_readonly("duration", &ReferencePath::duration,
                             "Time of one loop or to the end [s]; infinity for a line.");
  auto placement = [](const Eigen::Vector2d& origin, double rotation) {
    return PathPlacement{origin, rotation};
  };
  py::class_<LemniscatePath, ReferencePath>(
      m, "LemniscatePath",
      "Bernoulli lemniscate, tip-to-tip length 2a [m], angle parameter rate omega [rad/s].")
      .def(py::init([placement](double length, double w, double phase0, const Eigen::Vector2d& o,
                                double rot) {
             return LemniscatePath(length, w, phase0, placement(o, rot));
           }),
           py::arg("length"), py::arg("angular_speed"), py::arg("phase0") = 0.0,
           py::arg("origin") = Eigen::Vector2d::Zero(), py::arg("rotation") = 0.0)
      .def_property_readonly("arc_length", &LemniscatePath::arc_length);
  py::class_<CirclePath, ReferencePath>(
      m, "CirclePath",
      "Circle of a radius [m] about the origin at a speed [m/s] (negative: clockwise), from a "
      "start angle.")
      .def(py::init([placement](double r, double v, double a0, const Eigen::Vector2d& o, double rot) {
             return CirclePath(r, v, a0, placement(o, rot));
           }),
           py::arg("radius"), py::arg("speed"), py::arg("start_angle") = 0.0,
           py::arg("origin") = Eigen::Vector2d::Zero(), py::arg("rotation") = 0.0);
  py::class_<LinePath, ReferencePath>(
      m, "LinePath", "Straight line from the origin along its rotation at a speed [m/s] (>= 0).")
      .def(py::init([placement](double v, const Eigen::Vector2d& o, double rot) {
             return LinePath(v, placement(o, rot));
           }),
           py::arg("speed"), py::arg("origin") = Eigen::Vector2d::Zero(), py::arg("rotation") = 0.0);
  py::class_<WaypointPath, ReferencePath>(
      m, "WaypointPath",
      "Straight segments through N x 2 waypoints at a constant speed [m/s]; holds the last one.")
      .def(py::init([](const Eigen::Ref<const RowMatrix>& pts, double v) {
             if (pts.cols() != 2) throw std::invalid_argument("waypoints must be an N x 2 array");
             std::vector<Eigen::Vector2d> w;
             for (Eigen::Index i = 0; i < pts.rows(); ++i) w.emplace_back(pts(i, 0), pts(i, 1));
             return WaypointPath(w, v);
           }),
           py::arg("waypoints"), py::arg("speed"))
      .def_property_readonly("total_length", &WaypointPath::total_length);

  // ---- Leg model from the URDF (Eq. 1) and impedance control (Eq. 48-50) ---------------------
  m.attr("JOINT_SUFFIXES") = py::make_tuple("hip", "thigh", "calf");
  py::register_exception<IkError>(m, "IkError", PyExc_ValueError).attr("__doc__") =
      "Inverse kinematics failed: the foot target is out of reach or beyond the joint limits.";
  py::class_<LinkInertia>(m, "LinkInertia", "Mass [kg], centre of mass and inertia of one link.")
      .def_readonly("mass", &LinkInertia::mass)
      .def_readonly("com", &LinkInertia::com)
      .def_readonly("inertia", &LinkInertia::inertia);
  py::class_<JointLimits>(m, "JointLimits",
                          "URDF joint limits: position [rad], velocity [rad/s], effort [N m].")
      .def_readonly("lower", &JointLimits::lower)
      .def_readonly("upper", &JointLimits::upper)
      .def_readonly("velocity", &JointLimits::velocity)
      .def_readonly("effort", &JointLimits::effort);
  py::class_<LegModel>(m, "LegModel",
                       "Constant model of one 3-DoF leg (hip, thigh, calf) read from the URDF.")
      .def_readonly("name", &LegModel::name)
      .def_readonly("joint_names", &LegModel::joint_names)
      .def_readonly("links", &LegModel::link)
      .def_readonly("limits", &LegModel::limits)
      .def_readonly("armature", &LegModel::armature)
      .def_readonly("damping", &LegModel::damping)
      .def_readonly("friction", &LegModel::friction)
      .def_property_readonly("hip_origin", [](const LegModel& l) { return l.origin[0]; })
      .def_readonly("foot_in_calf", &LegModel::foot)
      .def_readonly("hip_offset", &LegModel::hip_offset)
      .def_readonly("thigh_length", &LegModel::thigh_length)
      .def_readonly("calf_length", &LegModel::calf_length);

  py::class_<QuadrupedModel>(m, "QuadrupedModel",
                             "Constant leg models built once from the URDF (urdfdom), legs in SDK "
                             "order FR, FL, RR, RL; all vectors in the trunk frame.")
      .def(py::init([](const std::string& path) { return load_quadruped_model(path); }), py::arg("urdf_path"))
      .def_static("from_string",
                  [](const std::string& xml) { return load_quadruped_model_from_string(xml); },
                  py::arg("urdf_xml"), "QuadrupedModel from URDF text.")
      .def_readonly("source", &QuadrupedModel::source)
      .def_readonly("legs", &QuadrupedModel::legs)
      .def_readonly("trunk", &QuadrupedModel::trunk)
      .def_readonly("total_mass", &QuadrupedModel::total_mass)
      .def_property(
          "gravity", [](const QuadrupedModel& m) { return m.gravity; },
          [](QuadrupedModel& m, const Vector3& g) {
            require_finite(g, "QuadrupedModel.gravity");
            m.gravity = g;
          },
          "Gravity [m/s^2] in the trunk frame for the dynamics (a copy: assign a whole vector).")
      .def("set_armature", &set_armature, py::arg("armature"),
           "Rotor armature [kg m^2] for (hip, thigh, calf), added to M's diagonal.")
      .def(
          "foot_position",
          [](const QuadrupedModel& m, int leg, const LegVector& q) {
            require_finite(q, "foot_position: q");
            LegWorkspace ws;
            leg_forward_kinematics(leg_of(m, leg), q, ws);
            return ws.foot;
          },
          py::arg("leg"), py::arg("q"), "Foot centre in the trunk frame.")
      .def(
          "jacobian",
          [](const QuadrupedModel& m, int leg, const LegVector& q) {
            require_finite(q, "jacobian: q");
            LegWorkspace ws;
            leg_jacobian(leg_of(m, leg), q, ws);
            return ws.J;
          },
          py::arg("leg"), py::arg("q"), "Linear foot Jacobian J (3x3).")
      .def(
          "jdot_qdot",
          [](const QuadrupedModel& m, int leg, const LegVector& q, const LegVector& qd) {
            require_finite(q, "jdot_qdot: q");
            require_finite(qd, "jdot_qdot: qd");
            LegWorkspace ws;
            leg_jdot_qdot(leg_of(m, leg), q, qd, ws);
            return ws.Jdot_qdot;
          },
          py::arg("leg"), py::arg("q"), py::arg("qd"), "J'(q,q') q'.")
      .def(
          "mass_matrix",
          [](const QuadrupedModel& m, int leg, const LegVector& q) {
            require_finite(q, "mass_matrix: q");
            LegWorkspace ws;
            leg_mass_matrix(leg_of(m, leg), q, ws);
            return ws.M;
          },
          py::arg("leg"), py::arg("q"), "M(q) of Eq. 1 (with the armature, if set).")
      .def(
          "nonlinear_effects",
          [](const QuadrupedModel& m, int leg, const LegVector& q, const LegVector& qd) {
            require_finite(q, "nonlinear_effects: q");
            require_finite(qd, "nonlinear_effects: qd");
            LegWorkspace ws;
            leg_nonlinear_effects(leg_of(m, leg), m.gravity, q, qd, ws);
            return ws.nonlinear;
          },
          py::arg("leg"), py::arg("q"), py::arg("qd"), "C(q,q')q' + g(q) of Eq. 1.")
      .def(
          "gravity_torque",
          [](const QuadrupedModel& m, int leg, const LegVector& q) {
            require_finite(q, "gravity_torque: q");
            LegWorkspace ws;
            leg_gravity(leg_of(m, leg), m.gravity, q, ws);
            return ws.gravity;
          },
          py::arg("leg"), py::arg("q"), "g(q) of Eq. 1.")
      .def(
          "inverse_dynamics",
          [](const QuadrupedModel& m, int leg, const LegVector& q, const LegVector& qd,
             const LegVector& qdd) {
            require_finite(q, "inverse_dynamics: q");
            require_finite(qd, "inverse_dynamics: qd");
            require_finite(qdd, "inverse_dynamics: qdd");
            return leg_inverse_dynamics(leg_of(m, leg), m.gravity, q, qd, qdd);
          },
          py::arg("leg"), py::arg("q"), py::arg("qd"), py::arg("qdd"), "M q'' + C q' + g (RNEA).")
      .def(
          "inverse_kinematics",
          [](const QuadrupedModel& m, int leg, const Vector3& foot) {
            const LegModel& lm = leg_of(m, leg);
            const IkResult r = leg_inverse_kinematics(lm, foot);
            if (r.status != IkStatus::Ok) {
              std::string msg = std::string("inverse kinematics of leg ") + lm.name + ": " +
                                ik_status_text(r.status);
              if (r.limit_joint >= 0)
                msg += " (" + lm.joint_names[r.limit_joint] + " = " + std::to_string(r.q[r.limit_joint]) +
                       " rad, limits [" + std::to_string(lm.limits[r.limit_joint].lower) + ", " +
                       std::to_string(lm.limits[r.limit_joint].upper) + "])";
              throw IkError(msg);
            }
            return r.q;
          },
          py::arg("leg"), py::arg("foot"),
          "Joint angles for a foot position (knee backward). Raises IkError (a ValueError) for an "
          "unreachable target or one beyond the joint limits.")
      .def(
          "inverse_kinematics_status",
          [](const QuadrupedModel& m, int leg, const Vector3& foot) {
            const IkResult r = leg_inverse_kinematics(leg_of(m, leg), foot);
            return py::make_tuple(std::string(ik_status_text(r.status)), r.status == IkStatus::Ok, r.q,
                                  r.limit_joint);
          },
          py::arg("leg"), py::arg("foot"), "(status text, ok, q, joint index beyond its limit or -1).")
      .def(
          "nominal_foot_position",
          [](const QuadrupedModel& m, int leg, double h) {
            if (!(h > 0.0) || !std::isfinite(h))
              throw std::invalid_argument("nominal_foot_position: base_height must be finite and > 0");
            return nominal_foot_position(leg_of(m, leg), h);
          },
          py::arg("leg"), py::arg("base_height"),
          "Foot straight below the thigh joint (hip angle 0) at z = -base_height.");
  m.def(
      "damped_inverse",
      [](const Eigen::Matrix3d& J, double eps, double lam) {
        const DampedInverseSettings settings{eps, lam};
        validate(settings);
        Eigen::Matrix3d Ji;
        const double s = damped_inverse(J, settings, Ji);
        return py::make_tuple(Ji, s);
      },
      py::arg("J"), py::arg("epsilon") = 0.02, py::arg("lambda_max") = 0.02,
      "Damped inverse of a 3x3 Jacobian and its smallest singular value.");

  py::enum_<ImpedanceMode> impedance_mode(m, "ImpedanceMode",
                                          "JOINT_PD: Eq. 50 as motor gains (the paper); TASK_TORQUE: "
                                          "the full law Eq. 48 + 49 as torque.");
  impedance_mode.value("JOINT_PD", ImpedanceMode::JointPd).value("TASK_TORQUE", ImpedanceMode::TaskTorque);
  reject_unknown_values(impedance_mode, "ImpedanceMode", ImpedanceMode::TaskTorque);
  py::class_<ImpedanceSettings>(m, "ImpedanceSettings", "Impedance gains (paper: K = 1000 I, B = 44 I).")
      .def(py::init([](ImpedanceMode mode, const Eigen::Matrix3d& K, const Eigen::Matrix3d& B,
                       bool ff, double eps, double lam, bool coupling) {
             ImpedanceSettings s;
             s.mode = mode;
             s.K = K;
             s.B = B;
             s.feed_forward = ff;
             s.inverse = {eps, lam};
             s.joint_coupling_feed_forward = coupling;
             validate(s);
             return s;
           }),
           py::arg("mode") = ImpedanceMode::JointPd,
           py::arg("K") = Eigen::Matrix3d(1000.0 * Eigen::Matrix3d::Identity()),
           py::arg("B") = Eigen::Matrix3d(44.0 * Eigen::Matrix3d::Identity()),
           py::arg("feed_forward") = true, py::arg("epsilon") = 0.02, py::arg("lambda_max") = 0.02,
           py::arg("joint_coupling_feed_forward") = false)
      .def_readonly("mode", &ImpedanceSettings::mode)
      .def_readonly("K", &ImpedanceSettings::K)
      .def_readonly("B", &ImpedanceSettings::B)
      .def_readonly("feed_forward", &ImpedanceSettings::feed_forward)
      .def_readonly("joint_coupling_feed_forward", &ImpedanceSettings::joint_coupling_feed_forward,
                    "ours: off-diagonal part of Eq. 50 added to tau_ff (false = paper)")
      .def_property_readonly("inverse_epsilon", [](const ImpedanceSettings& s) { return s.inverse.epsilon; })
      .def_property_readonly("inverse_lambda_max", [](const ImpedanceSettings& s) { return s.inverse.lambda_max; });
  py::class_<LegMotorCommand>(m, "LegMotorCommand",
                              "One leg's motor command: tau_ff + kp (q_des - q) + kd (qd_des - qd).")
      .def_readonly("tau_ff", &LegMotorCommand::tau_ff)
      .def_readonly("q_des", &LegMotorCommand::q_des)
      .def_readonly("qd_des", &LegMotorCommand::qd_des)
      .def_readonly("kp", &LegMotorCommand::kp)
      .def_readonly("kd", &LegMotorCommand::kd);
  py::class_<ImpedanceOutput>(m, "ImpedanceOutput",
                              "Result of the impedance law of one leg: motor command and its terms.")
      .def_readonly("command", &ImpedanceOutput::command)
      .def_readonly("tau_ff", &ImpedanceOutput::tau_ff, "Eq. 48 (before clamping)")
      .def_readonly("tau_fb", &ImpedanceOutput::tau_fb, "Eq. 49")
      .def_readonly("tau_stance", &ImpedanceOutput::tau_stance, "ours: J^T foot_force (0 = paper)")
      .def_readonly("K_theta", &ImpedanceOutput::K_theta, "Eq. 50: J^T K_xd J")
      .def_readonly("B_theta", &ImpedanceOutput::B_theta, "Eq. 50: J^T B_xd J")
      .def_readonly("tau_expected", &ImpedanceOutput::tau_expected)
      .def_property_readonly(
          "clamped",
          [](const ImpedanceOutput& o) {
            return Eigen::Map<const Eigen::Matrix<bool, kJointsPerLeg, 1>>(o.clamped.data()).eval();
          },
          "per joint (hip, thigh, calf): the torque hit the effort limit (numpy bool array)")
      .def_readonly("foot", &ImpedanceOutput::foot)
      .def_readonly("foot_velocity", &ImpedanceOutput::foot_velocity)
      .def_readonly("error", &ImpedanceOutput::error)
      .def_readonly("error_velocity", &ImpedanceOutput::error_velocity)
      .def_readonly("sigma_min", &ImpedanceOutput::sigma_min)
      .def_property_readonly("ik_status", [](const ImpedanceOutput& o) { return std::string(ik_status_text(o.ik)); })
      .def_readonly("ok", &ImpedanceOutput::ok);
  m.def(
      "impedance_control",
      [](const QuadrupedModel& model, int leg, const ImpedanceSettings& s, const LegVector& q,
         const LegVector& qd, const Vector3& x_d, const Vector3& xd_d, const Vector3& xdd_d,
         const Vector3& foot_force) {
        LegWorkspace ws;
        ImpedanceOutput out;
        impedance_control(leg_of(model, leg), model.gravity, s, q, qd, x_d, xd_d, xdd_d, foot_force, ws, out);
        return out;
      },
      py::arg("model"), py::arg("leg"), py::arg("settings"), py::arg("q"), py::arg("qd"),
      py::arg("x_d"), py::arg("xd_d"), py::arg("xdd_d"), py::arg("foot_force") = Vector3(Vector3::Zero()),
      "Impedance law of one leg (Eq. 48-50) for the foot reference in the trunk frame; foot_force "
      "(ours, trunk frame, default 0 = the paper) adds J^T foot_force to the torque sent.");
  m.def(
      "stance_foot_forces",
      [](const std::array<double, kNumLegs>& w, const std::array<double, kNumLegs>& contact, double mass,
         const Vector3& gravity) {
        require_finite(as_vector(w), "stance_foot_forces: support_weight");
        require_finite(as_vector(contact), "stance_foot_forces: contact_weight");
        if (!(mass > 0.0) || !std::isfinite(mass))
          throw std::invalid_argument("stance_foot_forces: mass must be finite and > 0");
        require_finite(gravity, "stance_foot_forces: gravity");
        std::array<Vector3, kNumLegs> f;
        stance_foot_forces(w, contact, mass, gravity, f);
        Eigen::Matrix<double, kNumLegs, 3, Eigen::RowMajor> out;
        for (int leg = 0; leg < kNumLegs; ++leg) out.row(leg) = f[leg].transpose();
        return out;
      },
      py::arg("support_weight"), py::arg("contact_weight"), py::arg("mass"), py::arg("gravity"),
      "Ours (impedance.stance_force_feed_forward): foot forces f_i = w_i c_i / sum w * mass * gravity "
      "(trunk frame): a 4 x 3 array, rows FR, FL, RR, RL.");

  // ---- Run configuration (YAML) ---------------------------------------------------------------
  py::class_<GaitConfig>(m, "GaitConfig", "The gait section of a run configuration.")
      .def_readonly("type", &GaitConfig::type)
      .def_readonly("occupancy", &GaitConfig::occupancy, "beta_t")
      .def_readonly("curve_support_share", &GaitConfig::curve_support_share, "beta_u")
      .def_readonly("step_height", &GaitConfig::step_height)
      .def_readonly("base_height", &GaitConfig::base_height)
      .def_readonly("step_limits", &GaitConfig::step_limits)
      .def_readonly("support_stroke_matches_speed", &GaitConfig::support_stroke_matches_speed,
                    "ours: the curve's d = Eq. 21's d beta_t / 1.4 (false = paper)");
  py::class_<SafetyConfig>(m, "SafetyConfig", "The safety section of a run configuration.")
      .def_readonly("max_tilt", &SafetyConfig::max_tilt)
      .def_readonly("command_timeout", &SafetyConfig::command_timeout)
      .def_readonly("max_velocity", &SafetyConfig::max_velocity, "|v_x|, |v_y| [m/s], |omega_z| [rad/s]");
  py::class_<QuadctlConfig>(m, "QuadctlConfig", "A validated run configuration.")
      .def_readonly("source", &QuadctlConfig::source)
      .def_readonly("urdf_path", &QuadctlConfig::urdf_path)
      .def_readonly("mjcf_path", &QuadctlConfig::mjcf_path)
      .def_readonly("rotor_armature", &QuadctlConfig::rotor_armature)
      .def_readonly("gait", &QuadctlConfig::gait)
      .def_readonly("body_frame", &QuadctlConfig::body_frame)
      .def_readonly("body_controller", &QuadctlConfig::body_controller)
      .def_readonly("impedance", &QuadctlConfig::impedance)
      .def_property_readonly("stance_force_feed_forward",
                             [](const QuadctlConfig& c) { return c.stance_force.feed_forward; },
                             "ours: impedance.stance_force_feed_forward (false = paper)")
      .def_property_readonly("stance_force_ramp", [](const QuadctlConfig& c) { return c.stance_force.ramp; },
                             "ours: impedance.stance_force_ramp [s]")
      .def_readonly("safety", &QuadctlConfig::safety);
  auto path_dict = [](const PathConfig& p) {
    py::dict d;
    d["type"] = static_cast<int>(p.spec.type);  // path_command_t TYPE_* values
    d["p0"] = p.spec.p0;
    d["p1"] = p.spec.p1;
    d["p2"] = p.spec.p2;
    py::list pts;
    for (int i = 0; i < p.spec.num_waypoints; ++i)
      pts.append(py::make_tuple(p.spec.waypoints[i].x(), p.spec.waypoints[i].y()));
    d["waypoints"] = pts;
    d["from_start"] = p.from_start;
    return d;
  };
  m.def("load_path_file", [path_dict](const std::string& f) { return path_dict(load_path_file(f)); },
        py::arg("path"),
        "Read and validate a path file (the format of `quadctl sim --path`): a dict with type, p0, p1, "
        "p2, waypoints, from_start; raises RuntimeError naming the key.");
  m.def("load_path_from_string",
        [path_dict](const std::string& text) { return path_dict(load_path_from_string(text)); },
        py::arg("yaml"), "load_path_file for YAML text.");
  py::class_<CommandLimits>(m, "CommandLimits",
                            "What an LCM command may ask for (the bridge rejects anything outside); "
                            "quadctl sim sets max_vx, max_vy, max_wz and max_path_speed from "
                            "safety.max_velocity, the rest are these defaults.")
      .def(py::init<>())
      .def_readonly("max_vx", &CommandLimits::max_vx, "|v_x| [m/s]")
      .def_readonly("max_vy", &CommandLimits::max_vy, "|v_y| [m/s]")
      .def_readonly("max_wz", &CommandLimits::max_wz, "|omega_z| [rad/s]")
      .def_readonly("max_path_speed", &CommandLimits::max_path_speed, "peak speed along a path [m/s]")
      .def_readonly("max_path_extent", &CommandLimits::max_path_extent,
                    "|origin|, |waypoints|, radius, half length [m]")
      .def_readonly("min_step_height", &CommandLimits::min_step_height, "[m], closed range")
      .def_readonly("max_step_height", &CommandLimits::max_step_height, "[m], closed range")
      .def_readonly("min_occupancy", &CommandLimits::min_occupancy, "beta_t, open range")
      .def_readonly("max_occupancy", &CommandLimits::max_occupancy, "beta_t, open range")
      .def_readonly("max_stiffness", &CommandLimits::max_stiffness, "K_xd in (0, max] [N/m]")
      .def_readonly("max_damping", &CommandLimits::max_damping, "B_xd in [0, max] [N s/m]")
      .def_readonly("max_body_gain", &CommandLimits::max_body_gain, "k_x, k_y, k_theta in (0, max] [1/s]");
  m.def("load_config", &load_config, py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
        "Read and validate a quadctl YAML config; overrides: ['section.key=VALUE', ...] as by "
        "`quadctl --set`; raises RuntimeError naming the key or file.");
  m.def("load_config_from_string", &load_config_from_string, py::arg("yaml"), py::arg("base_dir"),
        py::arg("source_name") = "<string>", py::arg("overrides") = std::vector<std::string>{},
        "load_config for YAML text; relative model paths resolve against base_dir.");
  // ---- the controller step (cpp/control): the same code the executable runs at 1 kHz ---------
  using Joints = Eigen::Matrix<double, kNumJoints, 1>;
  auto joints_of = [](const std::array<double, kNumJoints>& a) { return Joints(Eigen::Map<const Joints>(a.data())); };
  auto set_joints = [](std::array<double, kNumJoints>& a, const Joints& v, const char* name) {
    if (!v.allFinite()) throw std::invalid_argument(std::string("RobotState.") + name + " must be finite");
    Eigen::Map<Joints>(a.data()) = v;
  };
  auto quat_of = [](const Eigen::Quaterniond& q) { return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()); };
  auto set_quat = [](Eigen::Quaterniond& q, const Eigen::Vector4d& wxyz, const char* name) {
    if (!wxyz.allFinite() || wxyz.norm() < 1e-9)
      throw std::invalid_argument(std::string("RobotState.") + name + " must be a finite, non-zero [w, x, y, z]");
    q = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  };
  py::class_<ControllerSettings>(m, "ControllerSettings",
                                 "Everything the controller step needs; made from a config by "
                                 "controller_settings(config). The executable sets auto_walk / "
                                 "auto_stand from --start.")
      .def_readwrite("auto_walk", &ControllerSettings::auto_walk, "stand up, then start the gait")
      .def_readwrite("auto_stand", &ControllerSettings::auto_stand, "stand up and wait");
  m.def("controller_settings", &controller_settings, py::arg("config"),
        "The controller's settings from a validated config (auto_walk and auto_stand off).");
  py::class_<RobotState>(m, "RobotState",
                         "What a backend measured in one tick (cpp/control/robot_io.hpp). Joint "
                         "index 3 * leg + joint; quaternions [w, x, y, z].")
      .def(py::init<>())
      .def_readwrite("time", &RobotState::time, "backend time [s]")
      .def_property("q", [joints_of](const RobotState& s) { return joints_of(s.q); },
                    [set_joints](RobotState& s, const Joints& v) { set_joints(s.q, v, "q"); }, "[rad] (12)")
      .def_property("dq", [joints_of](const RobotState& s) { return joints_of(s.dq); },
                    [set_joints](RobotState& s, const Joints& v) { set_joints(s.dq, v, "dq"); }, "[rad/s] (12)")
      .def_property("imu_quaternion", [quat_of](const RobotState& s) { return quat_of(s.imu.orientation); },
                    [set_quat](RobotState& s, const Eigen::Vector4d& v) { set_quat(s.imu.orientation, v, "imu_quaternion"); },
                    "IMU orientation body -> world [w, x, y, z]")
      .def_property("imu_gyro", [](const RobotState& s) { return Eigen::Vector3d(s.imu.gyro); },
                    [](RobotState& s, const Eigen::Vector3d& v) { s.imu.gyro = v; }, "body frame [rad/s]")
      .def_property("foot_contact", [](const RobotState& s) { return s.foot_contact; },
                    [](RobotState& s, const std::array<bool, kNumLegs>& v) { s.foot_contact = v; }, "per leg")
      .def_readwrite("has_ground_truth", &RobotState::has_ground_truth, "base pose below is valid")
      .def_property("base_position", [](const RobotState& s) { return Eigen::Vector3d(s.base_position); },
                    [](RobotState& s, const Eigen::Vector3d& v) { s.base_position = v; }, "trunk origin, world [m]")
      .def_property("base_orientation", [quat_of](const RobotState& s) { return quat_of(s.base_orientation); },
                    [set_quat](RobotState& s, const Eigen::Vector4d& v) { set_quat(s.base_orientation, v, "base_orientation"); },
                    "trunk -> world [w, x, y, z]")
      .def_property("base_linear_velocity", [](const RobotState& s) { return Eigen::Vector3d(s.base_linear_velocity); },
                    [](RobotState& s, const Eigen::Vector3d& v) { s.base_linear_velocity = v; }, "world frame [m/s]");
  py::class_<CommandState>(m, "CommandState",
                           "The latest operator commands; each kind acts once per change of its "
                           "sequence number (what the LCM bridge hands the control thread).")
      .def(py::init<>())
      .def_property("velocity", [](const CommandState& c) { return Eigen::Vector3d(c.velocity); },
                    [](CommandState& c, const Eigen::Vector3d& v) { c.velocity = v; }, "[v_x, v_y, omega_z]")
      .def_readwrite("velocity_seq", &CommandState::velocity_seq, "bump to send the velocity")
      .def_property("mode", [](const CommandState& c) { return static_cast<int>(c.mode); },
                    [](CommandState& c, int v) {
                      if (v < 0 || v > static_cast<int>(ModeRequest::Resume))
                        throw std::invalid_argument("CommandState.mode must be 0..6 (none, stand, walk, trot, "
                                                    "lie_down, estop, resume)");
                      c.mode = static_cast<ModeRequest>(v);
                    }, "mode request as in mode_command_t (1 stand ... 6 resume)")
      .def_readwrite("mode_seq", &CommandState::mode_seq, "bump to send the mode request")
      .def_readwrite("estop_seq", &CommandState::estop_seq, "bump for an e-stop (latched)");
  py::class_<ControllerOutput>(m, "ControllerOutput",
                               "One step's result: the 12 motor commands and part of the telemetry.")
      .def_property_readonly("damping", [](const ControllerOutput& o) { return o.commands.damping; },
                             "every motor in damping mode")
      .def_property_readonly("mode", [](const ControllerOutput& o) { return std::string(control_mode_name(o.telemetry.mode)); },
                             "the controller's mode after the step")
      .def_property_readonly("q", [](const ControllerOutput& o) { Joints v; for (int j = 0; j < kNumJoints; ++j) v[j] = o.commands.joint[j].q; return v; },
                             "motor command q [rad] (12)")
      .def_property_readonly("dq", [](const ControllerOutput& o) { Joints v; for (int j = 0; j < kNumJoints; ++j) v[j] = o.commands.joint[j].dq; return v; },
                             "motor command dq [rad/s] (12)")
      .def_property_readonly("kp", [](const ControllerOutput& o) { Joints v; for (int j = 0; j < kNumJoints; ++j) v[j] = o.commands.joint[j].kp; return v; },
                             "motor command Kp [N m/rad] (12)")
      .def_property_readonly("kd", [](const ControllerOutput& o) { Joints v; for (int j = 0; j < kNumJoints; ++j) v[j] = o.commands.joint[j].kd; return v; },
                             "motor command Kd [N m s/rad] (12)")
      .def_property_readonly("tau", [](const ControllerOutput& o) { Joints v; for (int j = 0; j < kNumJoints; ++j) v[j] = o.commands.joint[j].tau; return v; },
                             "motor command tau_ff [N m] (12), clamped at the effort limits")
      .def_property_readonly("tau_cmd", [joints_of](const ControllerOutput& o) { return joints_of(o.telemetry.tau_cmd); },
                             "the motor law's torque at this state [N m] (12)")
      .def_property_readonly("events", [](const ControllerOutput& o) {
                               std::vector<std::pair<std::string, std::string>> e;
                               for (int i = 0; i < o.num_events; ++i) e.emplace_back(o.events[i].code, o.events[i].text);
                               return e;
                             }, "status events of this step: [(code, text)]");
  py::class_<QuadrupedController>(m, "QuadrupedController",
                                  "The whole controller step of the executable (mode machine, safety, "
                                  "body control, gait, step curves, impedance).")
      .def(py::init<const QuadrupedModel&, const ControllerSettings&>(), py::arg("model"), py::arg("settings"),
           py::keep_alive<1, 2>(), "Raises ValueError for bad settings; keeps the model alive.")
      .def("step", [](QuadrupedController& c, const RobotState& s, const CommandState& cmd, double t) {
             auto out = std::make_unique<ControllerOutput>();
             c.step(s, cmd, t, *out);
             return out;
           }, py::arg("state"), py::arg("commands"), py::arg("time"),
           "One 1 kHz step: (robot state, latest commands, time [s]) -> ControllerOutput.")
      .def_property_readonly("mode", [](const QuadrupedController& c) { return std::string(control_mode_name(c.mode())); },
                             "current mode");

  m.def(
      "load_model_from_config",
      [](const QuadctlConfig& c) {
        QuadrupedModel model = load_quadruped_model(c.urdf_path);
        set_armature(model, c.rotor_armature);
        return model;
      },
      py::arg("config"), "The leg models of the config's URDF, with its rotor armature.");
}
