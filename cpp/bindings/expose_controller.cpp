// The controller step of the executable (cpp/control), and the model a config names.
#include "bindings/expose.hpp"

#include <memory>

#include "app/config.hpp"
#include "control/quadruped_controller.hpp"
#include "core/leg_model.hpp"

namespace quadctl::bindings {

namespace {

using Joints = Eigen::Matrix<double, kNumJoints, 1>;

// ControllerOutput's `field` of the 12 motor commands as a numpy vector.
auto motor_command_field(double MotorCommand::*field) {
  return [field](const ControllerOutput& o) {
    Joints v;
    for (int j = 0; j < kNumJoints; ++j) v[j] = o.commands.joint[j].*field;
    return v;
  };
}

}  // namespace

void expose_controller(py::module_& m) {
  // ---- the controller step (cpp/control): the same code the executable runs at 1 kHz ---------
  auto joints_of = [](const std::array<double, kNumJoints>& a) {
    return Joints(Eigen::Map<const Joints>(a.data()));
  };
  auto set_joints = [](std::array<double, kNumJoints>& a, const Joints& v, const char* name) {
    if (!v.allFinite()) throw std::invalid_argument(std::string("RobotState.") + name + " must be finite");
    Eigen::Map<Joints>(a.data()) = v;
  };
  auto quat_of = [](const Eigen::Quaterniond& q) { return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()); };
  auto set_quat = [](Eigen::Quaterniond& q, const Eigen::Vector4d& wxyz, const char* name) {
    if (!wxyz.allFinite() || wxyz.norm() < 1e-9)
      throw std::invalid_argument(std::string("RobotState.") + name +
                                  " must be a finite, non-zero [w, x, y, z]");
    q = Eigen::Quaterniond(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  };
  py::class_<ControllerSettings>(m, "ControllerSettings",
                                 "Everything the controller step needs; made from a config by "
                                 "controller_settings(config). The executable sets auto_walk / "
                                 "auto_stand from --start.")
      .def_readwrite("auto_walk", &ControllerSettings::auto_walk, "stand up, then start the gait")
      .def_readwrite("auto_stand", &ControllerSettings::auto_stand, "stand up and wait")
      .def_readwrite("estimator", &ControllerSettings::estimator,
                     "EstimatorSettings (a copy: assign it back)")
      .def_property(
          "pose_source",
          [](const ControllerSettings& s) { return std::string(pose_source_name(s.modes.pose_source)); },
          [](ControllerSettings& s, const std::string& name) {
            s.modes.pose_source = pose_source_from_name(name);
          },
          "'ground_truth' or 'estimator'");
  m.def("controller_settings", &controller_settings, py::arg("config"),
        "The controller's settings from a validated config (auto_walk and auto_stand off).");
  py::class_<RobotState>(m, "RobotState",
                         "What a backend measured in one tick (cpp/robot/robot_io.hpp). Joint "
                         "index 3 * leg + joint; quaternions [w, x, y, z].")
      .def(py::init<>())
      .def_readwrite("time", &RobotState::time, "backend time [s]")
      .def_property(
          "q", [joints_of](const RobotState& s) { return joints_of(s.q); },
          [set_joints](RobotState& s, const Joints& v) { set_joints(s.q, v, "q"); }, "[rad] (12)")
      .def_property(
          "dq", [joints_of](const RobotState& s) { return joints_of(s.dq); },
          [set_joints](RobotState& s, const Joints& v) { set_joints(s.dq, v, "dq"); }, "[rad/s] (12)")
      .def_property(
          "imu_quaternion", [quat_of](const RobotState& s) { return quat_of(s.imu.orientation); },
          [set_quat](RobotState& s, const Eigen::Vector4d& v) {
            set_quat(s.imu.orientation, v, "imu_quaternion");
          },
          "IMU orientation body -> world [w, x, y, z]")
      .def_property(
          "tau", [joints_of](const RobotState& s) { return joints_of(s.tau); },
          [set_joints](RobotState& s, const Joints& v) { set_joints(s.tau, v, "tau"); },
          "torque the motor applied [N m] (12)")
      .def_property(
          "imu_gyro", [](const RobotState& s) { return Eigen::Vector3d(s.imu.gyro); },
          [](RobotState& s, const Eigen::Vector3d& v) { s.imu.gyro = v; }, "body frame [rad/s]")
      .def_property(
          "imu_accelerometer", [](const RobotState& s) { return Eigen::Vector3d(s.imu.accelerometer); },
          [](RobotState& s, const Eigen::Vector3d& v) { s.imu.accelerometer = v; },
          "body frame, specific force [m/s^2] (what the estimator integrates)")
      .def_property(
          "foot_force", [](const RobotState& s) { return Eigen::Vector4d(as_vector(s.foot_force)); },
          [](RobotState& s, const Eigen::Vector4d& v) {
            Eigen::Map<Eigen::Vector4d>(s.foot_force.data()) = v;
          },
          "per leg: normal contact force [N] (sim) or the robot's footForce")
      .def_property(
          "foot_contact", [](const RobotState& s) { return s.foot_contact; },
          [](RobotState& s, const std::array<bool, kNumLegs>& v) { s.foot_contact = v; }, "per leg")
      .def_readwrite("fresh", &RobotState::fresh,
                     "False: nothing new was read this tick (the controller counts stale ticks)")
      .def_readwrite("has_ground_truth", &RobotState::has_ground_truth, "base pose below is valid")
      .def_property(
          "base_position", [](const RobotState& s) { return Eigen::Vector3d(s.base_position); },
          [](RobotState& s, const Eigen::Vector3d& v) { s.base_position = v; }, "trunk origin, world [m]")
      .def_property(
          "base_orientation", [quat_of](const RobotState& s) { return quat_of(s.base_orientation); },
          [set_quat](RobotState& s, const Eigen::Vector4d& v) {
            set_quat(s.base_orientation, v, "base_orientation");
          },
          "trunk -> world [w, x, y, z]")
      .def_property(
          "base_linear_velocity", [](const RobotState& s) { return Eigen::Vector3d(s.base_linear_velocity); },
          [](RobotState& s, const Eigen::Vector3d& v) { s.base_linear_velocity = v; }, "world frame [m/s]")
      .def_property(
          "base_angular_velocity",
          [](const RobotState& s) { return Eigen::Vector3d(s.base_angular_velocity); },
          [](RobotState& s, const Eigen::Vector3d& v) { s.base_angular_velocity = v; },
          "trunk frame [rad/s]");
  py::class_<CommandState>(m, "CommandState",
                           "The latest operator commands; each kind acts once per change of its "
                           "sequence number (what the LCM bridge hands the control thread).")
      .def(py::init<>())
      .def_property(
          "velocity", [](const CommandState& c) { return Eigen::Vector3d(c.velocity); },
          [](CommandState& c, const Eigen::Vector3d& v) { c.velocity = v; }, "[v_x, v_y, omega_z]")
      .def_readwrite("velocity_seq", &CommandState::velocity_seq, "bump to send the velocity")
      .def_property(
          "mode", [](const CommandState& c) { return static_cast<int>(c.mode); },
          [](CommandState& c, int v) {
            if (v < 0 || v > static_cast<int>(ModeRequest::Resume))
              throw std::invalid_argument("CommandState.mode must be 0..6 (none, stand, walk, trot, "
                                          "lie_down, estop, resume)");
            c.mode = static_cast<ModeRequest>(v);
          },
          "mode request as in mode_command_t (1 stand ... 6 resume)")
      .def_readwrite("mode_seq", &CommandState::mode_seq, "bump to send the mode request")
      .def_readwrite("estop_seq", &CommandState::estop_seq, "bump for an e-stop (latched)");
  py::class_<ControllerOutput>(m, "ControllerOutput",
                               "One step's result: the 12 motor commands and part of the telemetry.")
      .def_property_readonly(
          "damping", [](const ControllerOutput& o) { return o.commands.damping; },
          "every motor in damping mode")
      .def_property_readonly(
          "mode", [](const ControllerOutput& o) { return std::string(control_mode_name(o.telemetry.mode)); },
          "the controller's mode after the step")
      .def_property_readonly("q", motor_command_field(&MotorCommand::q), "motor command q [rad] (12)")
      .def_property_readonly("dq", motor_command_field(&MotorCommand::dq), "motor command dq [rad/s] (12)")
      .def_property_readonly("kp", motor_command_field(&MotorCommand::kp), "motor command Kp [N m/rad] (12)")
      .def_property_readonly("kd", motor_command_field(&MotorCommand::kd),
                             "motor command Kd [N m s/rad] (12)")
      .def_property_readonly("tau", motor_command_field(&MotorCommand::tau),
                             "motor command tau_ff [N m] (12), clamped at the effort limits")
      .def_property_readonly(
          "tau_cmd", [joints_of](const ControllerOutput& o) { return joints_of(o.telemetry.tau_cmd); },
          "the motor law's torque at this state [N m] (12)")
      .def_property_readonly(
          "events",
          [](const ControllerOutput& o) {
            std::vector<std::pair<std::string, std::string>> e;
            for (int i = 0; i < o.num_events; ++i) e.emplace_back(o.events[i].code, o.events[i].text);
            return e;
          },
          "status events of this step: [(code, text)]");
  py::class_<QuadrupedController>(m, "QuadrupedController",
                                  "The whole controller step of the executable (mode machine, safety, "
                                  "body control, gait, step curves, impedance).")
      .def(py::init<const QuadrupedModel&, const ControllerSettings&>(), py::arg("model"),
           py::arg("settings"), py::keep_alive<1, 2>(),
           "Raises ValueError for bad settings; keeps the model alive.")
      .def(
          "step",
          [](QuadrupedController& c, const RobotState& s, const CommandState& cmd, double t) {
            auto out = std::make_unique<ControllerOutput>();
            c.step(s, cmd, t, *out);
            return out;
          },
          py::arg("state"), py::arg("commands"), py::arg("time"),
          "One 1 kHz step: (robot state, latest commands, time [s]) -> ControllerOutput.")
      .def_property_readonly(
          "mode", [](const QuadrupedController& c) { return std::string(control_mode_name(c.mode())); },
          "current mode")
      .def_property_readonly(
          "estimate", [](const QuadrupedController& c) { return c.estimate(); },
          "this tick's BodyEstimate (a copy)")
      .def_property_readonly(
          "estimator_contacts", [](const QuadrupedController& c) { return c.estimator_contacts(); },
          "the LegContacts the estimator was given this tick (a copy)");

  m.def(
      "velocity_envelope", [](const QuadctlConfig& c) { return velocity_envelope(*c.model, c.controller); },
      py::arg("config"),
      "The config's step envelope per axis [|v_x|, |v_y|, |omega_z|] alone (its gait limits, body frame "
      "and nominal stance): what safety.max_velocity is checked against.");
  m.def(
      "load_model_from_config",
      [](const QuadctlConfig& c) { return QuadrupedModel(*c.model); },  // the loader's, loaded once
      py::arg("config"), "The leg models of the config's URDF, with its rotor armature.");
}

}  // namespace quadctl::bindings
