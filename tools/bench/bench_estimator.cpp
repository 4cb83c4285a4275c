// LegInertialOdometry::update per tick, on states recorded from a MuJoCo trot (the controller on
// the estimate), against two baselines measured in the same run: the legs' kinematics alone (four
// leg_jacobian calls, which every update needs) and the textbook dense Kalman update of the same
// 28 measurements (S = H P H^T + R, K = P H^T S^-1, as the anchors write it), which the scalar
// sequential updates replace.
#include <cstdio>
#include <string>
#include <vector>

#include "app/config.hpp"
#include "app/source_dir.hpp"
#include "backends/mujoco/mujoco_backend.hpp"
#include "bench_timing.hpp"
#include "control/quadruped_controller.hpp"
#include "estimation/leg_inertial_odometry.hpp"

using namespace quadctl;

int main() {
  QuadctlConfig config = load_config(std::string(quadctl::source_dir()) + "/models/go1/quadctl.yaml");
  config.controller.modes.pose_source = PoseSource::Estimator;
  ControllerSettings s = controller_settings(config);
  s.auto_walk = true;
  s.modes.velocity_source = VelocitySource::Constant;
  s.constant_velocity = Eigen::Vector3d(0.2, 0.0, 0.2);
  MujocoBackendOptions bo;
  bo.scene_path = config.mjcf_path;
  MujocoBackend backend(bo);
  QuadrupedController controller(*config.model, s);
  std::vector<RobotState> states;
  std::vector<LegContacts> contacts;
  RobotState st;
  CommandState cmd;
  ControllerOutput out;
  for (int k = 0; k < 8000; ++k) {  // stand up, stand, trot: keep the trotting 4 s
    backend.read(st);
    controller.step(st, cmd, k * 0.001, out);
    backend.write(out.commands);
    backend.wait_next_tick();
    if (k >= 4000) {
      states.push_back(st);
      contacts.push_back(controller.estimator_contacts());
    }
  }
  const int n = static_cast<int>(states.size());

  LegInertialOdometry est(*config.model, config.controller.estimator);
  BodyEstimate e;
  int i = 0;
  const double t_update = bench::ns_per_call(
      [&](int calls) {
        for (int c = 0; c < calls; ++c, i = (i + 1) % n) est.update(states[i], contacts[i], 0.001, e);
      },
      20000, 15);

  std::array<LegWorkspace, kNumLegs> ws;
  double sink = 0.0;
  const double t_kin = bench::ns_per_call(
      [&](int calls) {
        for (int c = 0; c < calls; ++c, i = (i + 1) % n)
          for (int leg = 0; leg < kNumLegs; ++leg) {
            const LegVector q(states[i].q[3 * leg], states[i].q[3 * leg + 1], states[i].q[3 * leg + 2]);
            leg_jacobian(config.model->legs[leg], q, ws[leg]);
            sink += ws[leg].J(0, 0);
          }
      },
      20000, 15);

  // The dense update of the same 28 measurements on the same covariance.
  using H28 = Eigen::Matrix<double, 28, 18>;
  H28 H = H28::Zero();
  for (int leg = 0; leg < kNumLegs; ++leg)
    for (int k = 0; k < 3; ++k) {
      H(7 * leg + k, k) = 1.0;
      H(7 * leg + k, 6 + 3 * leg + k) = -1.0;
      H(7 * leg + 3 + k, 3 + k) = 1.0;
    }
  for (int leg = 0; leg < kNumLegs; ++leg) H(7 * leg + 6, 6 + 3 * leg + 2) = 1.0;
  const LegInertialOdometry::Covariance P0 = est.covariance();
  const Eigen::Matrix<double, 28, 1> r = Eigen::Matrix<double, 28, 1>::Constant(1e-4);
  LegInertialOdometry::StateVector x = est.state();
  const Eigen::Matrix<double, 28, 1> innovation = Eigen::Matrix<double, 28, 1>::Constant(1e-3);
  const double t_dense = bench::ns_per_call(
      [&](int calls) {
        for (int c = 0; c < calls; ++c) {
          LegInertialOdometry::Covariance P = P0;
          const Eigen::Matrix<double, 18, 28> PHt = P * H.transpose();
          Eigen::Matrix<double, 28, 28> S = H * PHt;
          S.diagonal() += r;
          const Eigen::Matrix<double, 18, 28> K = S.ldlt().solve(PHt.transpose()).transpose();
          x += K * innovation;
          P -= K * PHt.transpose();
          sink += P(0, 0);
        }
      },
      2000, 15);

  std::printf("estimator update (LegInertialOdometry::update, trot states): %8.0f ns\n", t_update);
  std::printf("  baseline: the legs' kinematics alone (4 x leg_jacobian):    %8.0f ns (update = %.1fx)\n",
              t_kin, t_update / t_kin);
  std::printf("  baseline: the dense 28-measurement Kalman update alone:     %8.0f ns (update = %.2fx)\n",
              t_dense, t_update / t_dense);
  std::printf("  (goal: well under 10 us a tick; the 1 kHz tick is 1 ms)\n");
  return sink == 12345.678 ? 1 : 0;
}
