// The leg model read from the URDF (Eq. 1) and the impedance law (Eq. 48-50).
#include "app/model_file.hpp"
#include "bindings/expose.hpp"

#include <cmath>
#include <type_traits>

#include "core/impedance.hpp"
#include "core/leg_model.hpp"

namespace quadctl::bindings {

namespace {

struct IkError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

const LegModel& leg_of(const QuadrupedModel& m, int leg) {
  if (leg < 0 || leg >= kNumLegs)
    throw std::invalid_argument("leg must be 0..3 (FR, FL, RR, RL), got " + std::to_string(leg));
  return m.legs[leg];
}

// One algorithm of core/leg_model.hpp on a fresh workspace: compute(leg, [gravity,] joints..., ws)
// (those of the dynamics take the model's gravity, the kinematic ones do not).
template <typename Compute, typename... Joints>
LegWorkspace run_on_leg(Compute compute, const QuadrupedModel& m, int leg, const Joints&... joints) {
  LegWorkspace ws;
  if constexpr (std::is_invocable_v<Compute, const LegModel&, const Vector3&, const Joints&...,
                                    LegWorkspace&>)
    compute(leg_of(m, leg), m.gravity, joints..., ws);
  else compute(leg_of(m, leg), joints..., ws);
  return ws;
}

// The QuadrupedModel method `name`(leg, q): the workspace's `result` after `compute`; a q that is
// not finite is a ValueError naming the method.
template <typename Compute, typename Result>
auto leg_method(const char* name, Compute compute, Result LegWorkspace::*result) {
  const std::string q_name = std::string(name) + ": q";
  return [q_name, compute, result](const QuadrupedModel& m, int leg, const LegVector& q) {
    require_finite(q, q_name.c_str());
    return Result(run_on_leg(compute, m, leg, q).*result);
  };
}

// The same for a method of (leg, q, qd).
template <typename Compute, typename Result>
auto leg_method_qd(const char* name, Compute compute, Result LegWorkspace::*result) {
  const std::string q_name = std::string(name) + ": q", qd_name = std::string(name) + ": qd";
  return [q_name, qd_name, compute, result](const QuadrupedModel& m, int leg, const LegVector& q,
                                            const LegVector& qd) {
    require_finite(q, q_name.c_str());
    require_finite(qd, qd_name.c_str());
    return Result(run_on_leg(compute, m, leg, q, qd).*result);
  };
}

}  // namespace

void expose_leg(py::module_& m) {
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
      .def_static(
          "from_string", [](const std::string& xml) { return load_quadruped_model_from_string(xml); },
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
      .def("foot_position", leg_method("foot_position", &leg_forward_kinematics, &LegWorkspace::foot),
           py::arg("leg"), py::arg("q"), "Foot centre in the trunk frame.")
      .def("jacobian", leg_method("jacobian", &leg_jacobian, &LegWorkspace::J), py::arg("leg"), py::arg("q"),
           "Linear foot Jacobian J (3x3).")
      .def("jdot_qdot", leg_method_qd("jdot_qdot", &leg_jdot_qdot, &LegWorkspace::Jdot_qdot), py::arg("leg"),
           py::arg("q"), py::arg("qd"), "J'(q,q') q'.")
      .def("mass_matrix", leg_method("mass_matrix", &leg_mass_matrix, &LegWorkspace::M), py::arg("leg"),
           py::arg("q"), "M(q) of Eq. 1 (with the armature, if set).")
      .def("nonlinear_effects",
           leg_method_qd("nonlinear_effects", &leg_nonlinear_effects, &LegWorkspace::nonlinear),
           py::arg("leg"), py::arg("q"), py::arg("qd"), "C(q,q')q' + g(q) of Eq. 1.")
      .def("gravity_torque", leg_method("gravity_torque", &leg_gravity, &LegWorkspace::gravity),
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
              std::string msg =
                  std::string("inverse kinematics of leg ") + lm.name + ": " + ik_status_text(r.status);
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
      py::arg("J"), py::arg("epsilon") = DampedInverseSettings{}.epsilon,
      py::arg("lambda_max") = DampedInverseSettings{}.lambda_max,
      "Damped inverse of a 3x3 Jacobian and its smallest singular value.");

  py::enum_<ImpedanceMode> impedance_mode(m, "ImpedanceMode",
                                          "JOINT_PD: Eq. 50 as motor gains (the paper); TASK_TORQUE: "
                                          "the full law Eq. 48 + 49 as torque.");
  impedance_mode.value("JOINT_PD", ImpedanceMode::JointPd).value("TASK_TORQUE", ImpedanceMode::TaskTorque);
  reject_unknown_values(impedance_mode, "ImpedanceMode", ImpedanceMode::TaskTorque);
  const ImpedanceSettings paper;  // the core's defaults: the paper's gains
  py::class_<ImpedanceSettings>(m, "ImpedanceSettings", "Impedance gains (paper: K = 1000 I, B = 44 I).")
      .def(py::init([](ImpedanceMode mode, const Eigen::Matrix3d& K, const Eigen::Matrix3d& B, bool ff,
                       double eps, double lam, bool coupling) {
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
           py::arg("mode") = paper.mode, py::arg("K") = paper.K, py::arg("B") = paper.B,
           py::arg("feed_forward") = paper.feed_forward, py::arg("epsilon") = paper.inverse.epsilon,
           py::arg("lambda_max") = paper.inverse.lambda_max,
           py::arg("joint_coupling_feed_forward") = paper.joint_coupling_feed_forward)
      .def_readonly("mode", &ImpedanceSettings::mode)
      .def_readonly("K", &ImpedanceSettings::K)
      .def_readonly("B", &ImpedanceSettings::B)
      .def_readonly("feed_forward", &ImpedanceSettings::feed_forward)
      .def_readonly("joint_coupling_feed_forward", &ImpedanceSettings::joint_coupling_feed_forward,
                    "ours: off-diagonal part of Eq. 50 added to tau_ff (false = paper)")
      .def_property_readonly("inverse_epsilon", [](const ImpedanceSettings& s) { return s.inverse.epsilon; })
      .def_property_readonly("inverse_lambda_max",
                             [](const ImpedanceSettings& s) { return s.inverse.lambda_max; });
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
      .def_property_readonly("ik_status",
                             [](const ImpedanceOutput& o) { return std::string(ik_status_text(o.ik)); })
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
      py::arg("model"), py::arg("leg"), py::arg("settings"), py::arg("q"), py::arg("qd"), py::arg("x_d"),
      py::arg("xd_d"), py::arg("xdd_d"), py::arg("foot_force") = Vector3(Vector3::Zero()),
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
}

}  // namespace quadctl::bindings
