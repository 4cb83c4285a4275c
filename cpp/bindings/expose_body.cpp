// The planar body model (Eq. 33-42) and the body controller (Eq. 43-47).
#include "bindings/expose.hpp"

#include "core/body_controller.hpp"
#include "core/body_kinematics.hpp"

namespace quadctl::bindings {

void expose_body(py::module_& m) {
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

  // ---- The step envelope (Algorithm 1 line 7 through Eq. 38/40-41) ------------------------------
  m.def("max_leg_speed", &max_leg_speed, py::arg("limits"),
        "max step length x max frequency [m/s]: no leg steps faster (Algorithm 1, line 7).");
  m.def("fastest_leg_speed", &fastest_leg_speed, py::arg("frame"), py::arg("geometry"), py::arg("twist"),
        "Speed of the fastest leg (Eq. 38/40-41) for the twist [v_rx, v_ry, omega_r].");
  m.def("twist_envelope", &twist_envelope, py::arg("frame"), py::arg("geometry"), py::arg("limits"),
        "Per axis, the largest |v_rx|, |v_ry|, |omega_r| alone whose fastest leg is within "
        "max_leg_speed(limits).");
  m.def("envelope_scale", &envelope_scale, py::arg("frame"), py::arg("geometry"), py::arg("limits"),
        py::arg("twist"),
        "The factor in (0, 1] that brings the twist's fastest leg within max_leg_speed (1 inside).");

  // ---- Body controller (Eq. 43-47) ----------------------------------------------------------
  py::class_<BodyControllerGains>(m, "BodyControllerGains",
                                  "Gains k_x, k_y, k_theta of Eq. 45 and the speed below which "
                                  "the heading reference fades to the current heading.")
      .def(py::init([](double k_x, double k_y, double k_theta, double min_speed) {
             BodyControllerGains g{k_x, k_y, k_theta, min_speed};
             validate(g);
             return g;
           }),
           py::arg("k_x") = BodyControllerGains{}.k_x, py::arg("k_y") = BodyControllerGains{}.k_y,
           py::arg("k_theta") = BodyControllerGains{}.k_theta,
           py::arg("min_speed_for_heading") = BodyControllerGains{}.min_speed_for_heading)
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
}

}  // namespace quadctl::bindings
