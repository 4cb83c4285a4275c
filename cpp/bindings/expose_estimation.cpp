// The body state estimator (cpp/estimation): its settings, the contacts the controller gives it,
// the estimate, LegInertialOdometry itself and the telemetry a tick of it makes (body_estimate_t),
// so that a log replays through the same code (python/quadctl/estimator_replay.py).
#include "bindings/expose.hpp"

#include "control/controller_io.hpp"
#include "estimation/leg_inertial_odometry.hpp"

namespace quadctl::bindings {

namespace {

using Legs = Eigen::Matrix<double, kNumLegs, 1>;

Eigen::Vector4d wxyz(const Eigen::Quaterniond& q) { return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z()); }

// LegInertialOdometry with the estimate it writes into: an update on bad input sets only valid and
// status and leaves the rest as the last update left it, as in the controller.
struct Odometry {
  Odometry(const QuadrupedModel& model, const EstimatorSettings& settings) : filter(model, settings) {}
  LegInertialOdometry filter;
  BodyEstimate estimate;
};

// EstimateTelemetry as the fields of body_estimate_t (without utime and tick).
py::dict telemetry_dict(const EstimateTelemetry& e) {
  py::dict d;
  d["valid"] = e.valid;
  d["status"] = static_cast<int>(e.status);
  d["position"] = Eigen::Vector3d(e.position);
  d["velocity"] = Eigen::Vector3d(e.velocity);
  d["orientation"] = wxyz(e.orientation);
  d["rpy"] = Eigen::Vector3d(e.rpy);
  d["angular_velocity"] = Eigen::Vector3d(e.angular_velocity);
  d["position_std"] = Eigen::Vector3d(e.position_std);
  d["velocity_std"] = Eigen::Vector3d(e.velocity_std);
  d["gyro_bias"] = Eigen::Vector3d(e.gyro_bias);
  d["contact_probability"] = as_vector(e.contact_probability);
  d["force_threshold"] = as_vector(e.force_threshold);
  d["updated"] = e.updated;
  d["dt"] = e.dt;
  d["planned_weight"] = as_vector(e.planned_weight);
  d["standing"] = e.standing;
  d["motors_off"] = e.motors_off;
  d["has_ground_truth"] = e.has_ground_truth;
  d["position_error"] = Eigen::Vector3d(e.position_error);
  d["velocity_error"] = Eigen::Vector3d(e.velocity_error);
  d["yaw_error"] = e.yaw_error;
  return d;
}

}  // namespace

void expose_estimation(py::module_& m) {
  py::class_<ContactSettings>(m, "ContactSettings",
                              "ContactEstimator's settings (force_threshold_fraction is the config's "
                              "estimator.force_threshold_fraction, the rest fixed).")
      .def(py::init<>())
      .def_readwrite("force_threshold_fraction", &ContactSettings::force_threshold_fraction)
      .def_readwrite("min_force_span_sigmas", &ContactSettings::min_force_span_sigmas)
      .def_readwrite("touchdown_height", &ContactSettings::touchdown_height, "[m]")
      .def_readwrite("height_scale", &ContactSettings::height_scale, "[m] per unit of log-odds")
      .def_readwrite("slip_speed", &ContactSettings::slip_speed, "[m/s]")
      .def_readwrite("speed_scale", &ContactSettings::speed_scale, "[m/s] per unit of log-odds");
  py::class_<EstimatorSettings>(m, "EstimatorSettings",
                                "The config's estimator section (NaN = unset: validate() and "
                                "LegInertialOdometry refuse it). config.estimator gives the config's.")
      .def(py::init<>())
      .def_readwrite("accelerometer_noise", &EstimatorSettings::accelerometer_noise, "[m/s^2 per sqrt(Hz)]")
      .def_readwrite("foot_slip_noise", &EstimatorSettings::foot_slip_noise, "[m per sqrt(s)]")
      .def_readwrite("swing_noise_scale", &EstimatorSettings::swing_noise_scale)
      .def_readwrite("kinematics_noise", &EstimatorSettings::kinematics_noise, "[m]")
      .def_readwrite("foot_velocity_noise", &EstimatorSettings::foot_velocity_noise, "[m/s]")
      .def_readwrite("foot_height_noise", &EstimatorSettings::foot_height_noise, "[m]")
      .def_readwrite("foot_radius", &EstimatorSettings::foot_radius, "[m]")
      .def_readwrite("gyro_bias_window", &EstimatorSettings::gyro_bias_window, "[s]")
      .def_readwrite("still_rate", &EstimatorSettings::still_rate, "[rad/s]")
      .def_readwrite("max_velocity_std", &EstimatorSettings::max_velocity_std, "[m/s]")
      .def_readwrite("max_speed", &EstimatorSettings::max_speed, "[m/s]")
      .def_readwrite("yaw_from_legs", &EstimatorSettings::yaw_from_legs)
      .def_readwrite("gyro_noise", &EstimatorSettings::gyro_noise, "[rad/s per sqrt(Hz)]")
      .def_readwrite("gyro_bias_walk", &EstimatorSettings::gyro_bias_walk, "[rad/s^2 per sqrt(Hz)]")
      .def_readwrite("stance_heading_noise", &EstimatorSettings::stance_heading_noise, "[rad]")
      .def_readwrite("stance_turn_noise", &EstimatorSettings::stance_turn_noise)
      .def_readwrite("rolling_foot_position", &EstimatorSettings::rolling_foot_position)
      .def_readwrite("contact", &EstimatorSettings::contact, "ContactSettings (a copy: assign it back)")
      .def(
          "validate", [](const EstimatorSettings& s) { validate(s); },
          "Raises ValueError naming the config key of a value out of range.");

  py::class_<LegContacts>(m, "LegContacts",
                          "What the controller tells the estimator about the feet each tick "
                          "(body_estimate_t carries planned_weight, standing and motors_off).")
      .def(py::init<>())
      .def_property(
          "planned_weight", [](const LegContacts& c) { return Legs(as_vector(c.planned_weight)); },
          [](LegContacts& c, const Legs& w) {
            require_finite(w, "LegContacts.planned_weight");
            Eigen::Map<Legs>(c.planned_weight.data()) = w;
          },
          "the gait's support weight per leg in [0, 1]")
      .def_readwrite("standing", &LegContacts::standing, "mode Stand")
      .def_readwrite("motors_off", &LegContacts::motors_off, "mode Passive");

  py::class_<BodyEstimate>(m, "BodyEstimate", "The body's pose and velocity of one estimator update.")
      .def(py::init<>())
      .def_readonly("valid", &BodyEstimate::valid)
      .def_property_readonly(
          "status", [](const BodyEstimate& e) { return static_cast<int>(e.status); },
          "body_estimate_t.STATUS_*")
      .def_property_readonly(
          "status_name", [](const BodyEstimate& e) { return std::string(estimate_status_name(e.status)); },
          "'ok', 'no_ground_truth', 'bad_input', 'no_contact', ...")
      .def_property_readonly(
          "position", [](const BodyEstimate& e) { return Eigen::Vector3d(e.position); },
          "trunk origin, world [m]")
      .def_property_readonly(
          "orientation", [](const BodyEstimate& e) { return wxyz(e.orientation); },
          "trunk -> world [w, x, y, z]")
      .def_readonly("roll", &BodyEstimate::roll)
      .def_readonly("pitch", &BodyEstimate::pitch)
      .def_readonly("yaw", &BodyEstimate::yaw)
      .def_property_readonly(
          "linear_velocity", [](const BodyEstimate& e) { return Eigen::Vector3d(e.linear_velocity); },
          "trunk origin, world frame [m/s]")
      .def_property_readonly(
          "angular_velocity", [](const BodyEstimate& e) { return Eigen::Vector3d(e.angular_velocity); },
          "trunk frame [rad/s]")
      .def_property_readonly(
          "covariance", [](const BodyEstimate& e) { return Eigen::Matrix<double, 6, 6>(e.covariance); },
          "of [position, linear velocity] (world), 6 x 6")
      .def_property_readonly("contact_probability",
                             [](const BodyEstimate& e) { return Legs(as_vector(e.contact_probability)); })
      .def_property_readonly(
          "gyro_bias", [](const BodyEstimate& e) { return Eigen::Vector3d(e.gyro_bias); }, "[rad/s]")
      .def_property_readonly(
          "force_threshold", [](const BodyEstimate& e) { return Legs(as_vector(e.force_threshold)); },
          "per leg (foot_force units), NaN until calibrated");

  py::class_<Odometry>(m, "LegInertialOdometry",
                       "The IMU + leg-kinematics Kalman filter the controller runs with "
                       "controller.pose_source = estimator (cpp/estimation/leg_inertial_odometry.hpp).")
      .def(py::init<const QuadrupedModel&, const EstimatorSettings&>(), py::arg("model"), py::arg("settings"),
           py::keep_alive<1, 2>(), "Raises ValueError for bad settings; keeps the model alive.")
      .def(
          "update",
          [](Odometry& o, const RobotState& s, const LegContacts& c, double dt) {
            o.filter.update(s, c, dt, o.estimate);
            return o.estimate;
          },
          py::arg("state"), py::arg("contacts"), py::arg("dt"),
          "One tick: the estimate after `state` (dt [s] since the previous update). On bad input only "
          "valid and status change (the rest is the last update's), as in the controller.")
      .def(
          "reset",
          [](Odometry& o) {
            o.filter.reset();
            o.estimate = BodyEstimate{};
          },
          "Forget everything: the next update starts again at x = y = 0.")
      .def_property_readonly(
          "state", [](const Odometry& o) { return LegInertialOdometry::StateVector(o.filter.state()); },
          "x = [p, v, f_1..f_4] (18), world frame")
      .def_property_readonly(
          "covariance",
          [](const Odometry& o) { return LegInertialOdometry::Covariance(o.filter.covariance()); }, "18 x 18")
      .def_property_readonly(
          "still_time", [](const Odometry& o) { return o.filter.still_time(); },
          "[s] of gyro-bias averaging so far")
      .def_property_readonly(
          "velocity_nis", [](const Odometry& o) { return o.filter.velocity_nis(); },
          "low-passed normalised innovation squared of the stance velocity measurements")
      .def_property_readonly(
          "force_threshold",
          [](const Odometry& o) {
            Legs v;
            for (int leg = 0; leg < kNumLegs; ++leg) v[leg] = o.filter.contacts().threshold(leg);
            return v;
          },
          "ContactEstimator's threshold per leg, NaN until calibrated")
      .def_property_readonly("contact_calibrated",
                             [](const Odometry& o) {
                               std::array<bool, kNumLegs> c;
                               for (int leg = 0; leg < kNumLegs; ++leg)
                                 c[leg] = o.filter.contacts().calibrated(leg);
                               return c;
                             })
      .def_property_readonly(
          "loaded_level",
          [](const Odometry& o) {
            Legs v;
            for (int leg = 0; leg < kNumLegs; ++leg) v[leg] = o.filter.contacts().loaded_level(leg);
            return v;
          },
          "the mean foot force while standing, per leg")
      .def_property_readonly("unloaded_level", [](const Odometry& o) {
        Legs v;
        for (int leg = 0; leg < kNumLegs; ++leg) v[leg] = o.filter.contacts().unloaded_level(leg);
        return v;
      });

  m.def(
      "estimate_telemetry",
      [](const BodyEstimate& e, const LegContacts& c, bool updated, double dt, const RobotState& s) {
        EstimateTelemetry t;
        fill_estimate_telemetry(e, c, updated, dt, s, t);
        return telemetry_dict(t);
      },
      py::arg("estimate"), py::arg("contacts"), py::arg("updated"), py::arg("dt"), py::arg("state"),
      "The controller's telemetry of an estimator tick (fill_estimate_telemetry): a dict of the "
      "body_estimate_t fields but utime and tick (standard deviations, errors against the state's "
      "ground truth).");
}

}  // namespace quadctl::bindings
