// Benchmark of the MuJoCo backend against bare MuJoCo stepping of models/go1/scene.xml. Prints the
// wall time per simulated second and the real-time factor (median of interleaved runs) of
//   (a)  bare mj_step at the model's timestep, zero control (from `home` the robot sags to the floor);
//   (a') bare mj_step with the standing PD computed in the loop (same contacts as (b));
//   (b)  MujocoBackend read / write / wait_next_tick with the standing PD (1 kHz ticks),
// and the ratios b/a and b/a'. Not a test: this machine is shared and noisy.
//   build/bench_mujoco [--quick]
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "app/config.hpp"
#include "app/model_file.hpp"
#include "app/source_dir.hpp"
#include "backends/mujoco/mujoco_backend.hpp"
#include "control/quadruped_controller.hpp"

using namespace quadctl;
using Clock = std::chrono::steady_clock;

static volatile double g_sink = 0.0;

static double wall_of(const std::function<void()>& run) {
  const auto t0 = Clock::now();
  run();
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

static void print_row(const char* what, double wall, double sim_seconds) {
  std::printf("  %-52s %8.2f ms per sim s   RTF %7.1f\n", what, 1e3 * wall / sim_seconds, sim_seconds / wall);
}

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const double sim_seconds = quick ? 1.0 : 5.0;
  const int runs = quick ? 3 : 7;
  const std::string scene = std::string(quadctl::source_dir()) + "/models/go1/scene.xml";

  char err[1000] = "";
  mjModel* m = mj_loadXML(scene.c_str(), nullptr, err, sizeof(err));
  if (!m) {
    std::fprintf(stderr, "bench_mujoco: cannot load %s: %s\n", scene.c_str(), err);
    return 1;
  }
  mjData* d = mj_makeData(m);
  const int home = mj_name2id(m, mjOBJ_KEY, "home");
  const long steps = std::lround(sim_seconds / m->opt.timestep);
  // Stance PD of unitree_guide's Gazebo model (docs/model-choices.md §3.5), to the home pose.
  const double kp[3] = {180.0, 180.0, 300.0}, kd[3] = {8.0, 8.0, 15.0};
  double q_home[kNumJoints];
  for (int i = 0; i < kNumJoints; ++i) q_home[i] = m->key_qpos[home * m->nq + 7 + i];

  const std::function<void()> bare_zero = [&] {
    mj_resetDataKeyframe(m, d, home);
    for (long k = 0; k < steps; ++k) mj_step(m, d);
    g_sink = g_sink + d->qpos[2];
  };

  const std::function<void()> bare_pd = [&] {
    mj_resetDataKeyframe(m, d, home);
    for (long k = 0; k < steps; ++k) {
      for (int i = 0; i < kNumJoints; ++i) {  // go1.xml: qpos 7.., qvel 6.., ctrl in SDK order
        const double tau = kp[i % 3] * (q_home[i] - d->qpos[7 + i]) - kd[i % 3] * d->qvel[6 + i];
        d->ctrl[i] =
            std::min(std::max(tau, m->actuator_forcerange[2 * i]), m->actuator_forcerange[2 * i + 1]);
      }
      mj_step(m, d);
    }
    g_sink = g_sink + d->qpos[2];
  };

  MujocoBackendOptions o;
  o.scene_path = scene;
  o.initial_pose = InitialPose::Standing;
  MujocoBackend backend(o);
  MotorCommands stand;
  for (int i = 0; i < kNumJoints; ++i) stand.joint[i] = {q_home[i], 0.0, kp[i % 3], kd[i % 3], 0.0};
  const long ticks = std::lround(sim_seconds / backend.control_period());
  RobotState state;
  const std::function<void()> backend_pd = [&] {
    backend.reset(InitialPose::Standing);
    for (long k = 0; k < ticks; ++k) {
      backend.read(state);
      backend.write(stand);
      backend.wait_next_tick();
    }
    g_sink = g_sink + state.base_position.z();
  };

  // (c) the whole stack of quadctl sim without LCM: the controller step (trot at 0.2 m/s after a
  // short stand-up, paper gains) on the backend.
  const QuadctlConfig config = load_config(std::string(quadctl::source_dir()) + "/models/go1/quadctl.yaml");
  QuadrupedModel model = load_quadruped_model(config.urdf_path);
  set_armature(model, config.rotor_armature);
  ControllerSettings settings = controller_settings(config);
  settings.auto_walk = true;
  settings.modes.stand_up_duration = 0.5;
  settings.modes.auto_walk_delay = 0.2;
  settings.modes.velocity_source = VelocitySource::Constant;
  settings.constant_velocity = Eigen::Vector3d(0.2, 0.0, 0.0);
  CommandState no_commands;
  ControllerOutput out;
  long final_mode = 0;
  const std::function<void()> full_stack = [&] {
    backend.reset(InitialPose::Standing);
    QuadrupedController controller(model, settings);
    for (long k = 0; k < ticks; ++k) {
      backend.read(state);
      controller.step(state, no_commands, state.time, out);
      backend.write(out.commands);
      backend.wait_next_tick();
    }
    final_mode = static_cast<long>(controller.mode());
    g_sink = g_sink + state.base_position.x();
  };

  // Round-robin, so the machine's load shifts hit all of them alike; ratios taken within a round.
  std::vector<double> ta, tp, tb, tc, rab, rpb, rca;
  for (int r = 0; r < runs; ++r) {
    ta.push_back(wall_of(bare_zero));
    tp.push_back(wall_of(bare_pd));
    tb.push_back(wall_of(backend_pd));
    tc.push_back(wall_of(full_stack));
    rab.push_back(tb.back() / ta.back());
    rpb.push_back(tb.back() / tp.back());
    rca.push_back(tc.back() / ta.back());
  }

  std::printf(
      "bench_mujoco: %s, timestep %.4g s, %d sub-steps per %.4g s tick, %.0f sim s x %d runs (median)\n",
      scene.c_str(), m->opt.timestep, backend.substeps(), backend.control_period(), sim_seconds, runs);
  print_row("(a)  bare mj_step, zero control", median(ta), sim_seconds);
  print_row("(a') bare mj_step, standing PD in the loop", median(tp), sim_seconds);
  print_row("(b)  MujocoBackend read/write/wait_next_tick, PD", median(tb), sim_seconds);
  print_row("(c)  quadctl stack: backend + controller step, trotting", median(tc), sim_seconds);
  std::printf("  ratio b / a  = %.3f   (median of per-round ratios)\n  ratio b / a' = %.3f\n", median(rab),
              median(rpb));
  std::printf(
      "  ratio c / a  = %.3f   (full stack against bare stepping with no controller; final mode %s)\n",
      median(rca), control_mode_name(static_cast<ControlMode>(final_mode)));
  if (backend.diverged()) std::printf("  warning: the backend run diverged: %s\n", backend.error_message());

  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
