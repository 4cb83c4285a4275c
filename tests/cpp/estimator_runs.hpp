// Closed-loop runs of the controller on MuJoCo with the estimator as its pose source, measured
// against MuJoCo's ground truth: shared by the estimator accuracy tests and the figures tool.
#pragma once

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include <mujoco/mujoco.h>

#include "app/config.hpp"
#include "app/source_dir.hpp"
#include "backends/mujoco/mujoco_backend.hpp"
#include "control/quadruped_controller.hpp"

namespace quadctl {
namespace test {

struct EstimatorRun {
  std::string name;
  GaitType gait = GaitType::Trot;
  VelocitySource source = VelocitySource::Constant;  // Path: the config's lemniscate
  Eigen::Vector3d velocity = Eigen::Vector3d(0.2, 0.0, 0.0);
  bool walk = true;          // false: stand only
  double lying_time = 2.0;   // [s] lying passive before the stand-up (a robot's start-up)
  double stand_time = 3.0;   // [s] standing before the gait starts (gyro bias, force levels)
  double duration = 30.0;    // [s] walking (or standing) measured
  double foot_friction = 0;  // > 0: the feet's sliding friction (MJCF 0.8)
  bool go1_sensors = true;   // sensors.model go1 (false: ideal)
  bool foot_sensors = true;  // sensors.foot_force_sensors
  std::function<void(QuadctlConfig&)> configure;  // more config changes (sensors, estimator)
};

struct EstimatorFigures {
  double distance = 0.0;            // [m] walked (ground truth, planar)
  double start_error = 0.0;         // [m] planar |p_est - p_true| when the measured part starts
  double final_drift = 0.0;         // [m] planar growth of p_est - p_true over the measured part
  double drift_percent = 0.0;       // of the distance
  double drift_along = 0.0;         // [m] the drift's part along the walk's net displacement (+: ahead)
  double drift_cross = 0.0;         // [m] its part across (+: to the left)
  double max_position_error = 0.0;  // [m] planar
  double final_yaw_error = 0.0;     // [rad]
  double max_yaw_error = 0.0;       // [rad]
  double rms_velocity_error = 0.0;  // [m/s] planar
  double mean_velocity_error[3] = {0, 0, 0};  // [m/s] bias
  double path_rms_error = 0.0;                // [m] path follower: reference vs the true robot frame
  double invalid_time = 0.0;                  // [s] the estimate was not valid
  bool fell = false;
  double height_error = 0.0;  // [m] final z error
  double max_nis = 0.0;       // the largest low-passed velocity NIS (LegInertialOdometry)
};

inline EstimatorFigures run_estimator(const EstimatorRun& run) {
  QuadctlConfig config = load_config(std::string(quadctl::source_dir()) + "/models/go1/quadctl.yaml");
  config.controller.modes.pose_source = PoseSource::Estimator;
  if (run.configure) run.configure(config);
  ControllerSettings s = controller_settings(config);
  s.gait.type = run.gait;
  s.auto_stand = false;
  s.modes.velocity_source = run.source;
  s.constant_velocity = run.velocity;
  MujocoBackendOptions bo;
  bo.scene_path = config.mjcf_path;
  bo.sensors = config.sensors;
  bo.sensors.model = run.go1_sensors ? SensorModelKind::Go1 : SensorModelKind::Ideal;
  bo.sensors.foot_force_sensors = run.foot_sensors;
  MujocoBackend backend(bo);
  if (run.foot_friction > 0.0) {  // the feet's geoms win the friction by priority (docs/model-choices.md)
    mjModel* m = const_cast<mjModel*>(backend.model());
    for (int g = 0; g < m->ngeom; ++g)
      if (m->geom_priority[g] > 0) m->geom_friction[3 * g] = run.foot_friction;
  }
  QuadrupedController controller(*config.model, s);
  const auto& nf = controller.nominal_feet();
  const Vector3 frame(0.5 * (nf[FR].x() + nf[FL].x()), 0.5 * (nf[FR].y() + nf[FL].y()), 0.0);

  RobotState state;
  CommandState command;
  ControllerOutput out;
  EstimatorFigures f;
  const double dt = backend.control_period();
  const double t_walk = run.lying_time + s.modes.stand_up_duration + run.stand_time;
  bool stand_requested = false;
  const double t_end = t_walk + run.duration;
  bool walking_requested = false;
  double sum_v2 = 0.0, sum_p2 = 0.0;
  long n_v = 0, n_p = 0;
  Eigen::Vector3d sum_v = Eigen::Vector3d::Zero();
  Eigen::Vector2d last_xy(0.0, 0.0), error0(0.0, 0.0), first_xy(0.0, 0.0), last_err(0.0, 0.0);
  bool have_last = false;
  const long ticks = std::lround(t_end / dt);
  for (long k = 0; k <= ticks; ++k) {
    const double t = k * dt;
    backend.read(state);
    if (!stand_requested && t >= run.lying_time) {
      command.mode_seq += 1;
      command.mode = ModeRequest::Stand;
      stand_requested = true;
    }
    if (run.walk && !walking_requested && t >= t_walk) {
      command.mode_seq += 1;
      command.mode = run.gait == GaitType::Trot ? ModeRequest::Trot : ModeRequest::Walk;
      walking_requested = true;
    }
    controller.step(state, command, t, out);
    for (int i = 0; i < out.num_events; ++i)
      if (std::string(out.events[i].code) == "fall") f.fell = true;
    backend.write(out.commands);
    const BodyEstimate& e = controller.estimate();
    if (t >= t_walk) {  // measured: walking (or standing) after the settle
      if (!e.valid) f.invalid_time += dt;
      if (controller.estimator().source() == PoseSource::Estimator)
        f.max_nis = std::max(f.max_nis,
                             static_cast<const LegInertialOdometry&>(controller.estimator()).velocity_nis());
      const Eigen::Vector2d xy = state.base_position.head<2>();
      if (have_last) f.distance += (xy - last_xy).norm();
      last_xy = xy;
      have_last = true;
      const Eigen::Vector3d dv = e.linear_velocity - state.base_linear_velocity;
      sum_v2 += dv.head<2>().squaredNorm();
      sum_v += dv;
      ++n_v;
      const Eigen::Vector2d err = (e.position - state.base_position).head<2>();
      if (n_v == 1) {
        error0 = err;
        f.start_error = err.norm();
      }
      if (n_v == 1) first_xy = xy;
      last_err = err - error0;
      const double perr = last_err.norm();
      f.max_position_error = std::max(f.max_position_error, perr);
      double r, p, yaw_true;
      roll_pitch_yaw(state.base_orientation, r, p, yaw_true);
      const double yerr = wrap_angle(e.yaw - yaw_true);
      f.max_yaw_error = std::max(f.max_yaw_error, std::abs(yerr));
      f.final_yaw_error = yerr;
      f.final_drift = perr;
      f.height_error = e.position.z() - state.base_position.z();
      if (run.source == VelocitySource::Path && is_gait_mode(controller.mode()) && t > t_walk + 5.0) {
        BodyEstimate truth;
        truth.position = state.base_position;
        truth.orientation = state.base_orientation;
        roll_pitch_yaw(state.base_orientation, truth.roll, truth.pitch, truth.yaw);
        const PlanarPose pose = robot_frame_pose(truth, frame);
        const Eigen::Vector2d ref = out.telemetry.ref_position;
        sum_p2 += (ref - Eigen::Vector2d(pose.x, pose.y)).squaredNorm();
        ++n_p;
      }
    }
    if (backend.wait_next_tick() != BackendStatus::Ok) break;
  }
  f.rms_velocity_error = n_v ? std::sqrt(sum_v2 / n_v) : 0.0;
  for (int k = 0; k < 3; ++k) f.mean_velocity_error[k] = n_v ? sum_v[k] / n_v : 0.0;
  f.path_rms_error = n_p ? std::sqrt(sum_p2 / n_p) : 0.0;
  f.drift_percent = f.distance > 0.0 ? 100.0 * f.final_drift / f.distance : 0.0;
  const Eigen::Vector2d net = last_xy - first_xy;
  if (net.norm() > 1e-6) {
    const Eigen::Vector2d along = net.normalized();
    f.drift_along = last_err.dot(along);
    f.drift_cross = along.x() * last_err.y() - along.y() * last_err.x();
  }
  std::printf("[estimator] %-24s distance %6.2f m  start err %.3f m  drift %.3f m (%.2f %%; along %+.3f, "
              "across %+.3f)  max pos err "
              "%.3f m  yaw err %+.2f deg (max "
              "%.2f)  RMS v err %.4f m/s  v bias (%+.4f %+.4f %+.4f)  path RMS %.4f m  z err %+.4f  invalid "
              "%.2f s  max NIS %.1f%s\n",
              run.name.c_str(), f.distance, f.start_error, f.final_drift, f.drift_percent, f.drift_along,
              f.drift_cross, f.max_position_error, f.final_yaw_error * 180 / M_PI,
              f.max_yaw_error * 180 / M_PI, f.rms_velocity_error, f.mean_velocity_error[0],
              f.mean_velocity_error[1], f.mean_velocity_error[2], f.path_rms_error, f.height_error,
              f.invalid_time, f.max_nis, f.fell ? "  FELL" : "");
  std::fflush(stdout);
  return f;
}

}  // namespace test
}  // namespace quadctl
