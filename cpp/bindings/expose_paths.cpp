// The reference paths p_d(t), v_d(t) the body controller follows.
#include "bindings/expose.hpp"

#include <vector>

#include "core/reference_paths.hpp"

namespace quadctl::bindings {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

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

void expose_paths(py::module_& m) {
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
      .def(
          "turn_rate", [](const ReferencePath& p, double t) { return p.sample(t).turn_rate; }, py::arg("t"),
          "The rate of the tangent's direction at time t [rad/s] (0 on lines and waypoint segments).")
      .def("sample_many", &path_sample_many, py::arg("t"),
           "(positions N x 2, velocities N x 2) at the times of a 1-D array.")
      .def_property_readonly("duration", &ReferencePath::duration,
                             "Time of one loop or to the end [s]; infinity for a line.");
  auto placement = [](const Eigen::Vector2d& origin, double rotation) {
    return PathPlacement{origin, rotation};
  };
  const PathPlacement unplaced;  // the defaults: at the world origin, not rotated
  py::class_<LemniscatePath, ReferencePath>(
      m, "LemniscatePath",
      "Bernoulli lemniscate, tip-to-tip length 2a [m], angle parameter rate omega [rad/s].")
      .def(py::init([placement](double length, double w, double phase0, const Eigen::Vector2d& o,
                                double rot) { return LemniscatePath(length, w, phase0, placement(o, rot)); }),
           py::arg("length"), py::arg("angular_speed"), py::arg("phase0") = 0.0,
           py::arg("origin") = unplaced.origin, py::arg("rotation") = unplaced.rotation)
      .def_property_readonly("arc_length", &LemniscatePath::arc_length);
  py::class_<CirclePath, ReferencePath>(
      m, "CirclePath",
      "Circle of a radius [m] about the origin at a speed [m/s] (negative: clockwise), from a "
      "start angle.")
      .def(py::init([placement](double r, double v, double a0, const Eigen::Vector2d& o, double rot) {
             return CirclePath(r, v, a0, placement(o, rot));
           }),
           py::arg("radius"), py::arg("speed"), py::arg("start_angle") = 0.0,
           py::arg("origin") = unplaced.origin, py::arg("rotation") = unplaced.rotation);
  py::class_<LinePath, ReferencePath>(
      m, "LinePath", "Straight line from the origin along its rotation at a speed [m/s] (>= 0).")
      .def(py::init([placement](double v, const Eigen::Vector2d& o, double rot) {
             return LinePath(v, placement(o, rot));
           }),
           py::arg("speed"), py::arg("origin") = unplaced.origin, py::arg("rotation") = unplaced.rotation);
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
}

}  // namespace quadctl::bindings
