// quadctl sim: the Go1 in MuJoCo (headless), deterministic unless --realtime.
#include <memory>

#include "app/cli.hpp"
#include "app/commands/commands.hpp"
#include "app/run_controller.hpp"
#include "backends/mujoco/mujoco_backend.hpp"
#include "control/command_checks.hpp"

namespace quadctl {

namespace {

using cli::refuse;

// --push T:FX,FY,FZ[:DURATION]: time >= 0, then check_push_command (as an LCM push command).
TrunkPush parse_push(const std::string& v) {
  const std::string form =
      "--push: expected T:FX,FY,FZ[:DURATION] (e.g. 10:0,60,0 or 10:0,60,0:0.1), got '" + v + "'";
  const std::vector<std::string> parts = cli::split(v, ':');
  if (parts.size() != 2 && parts.size() != 3) refuse(form);
  TrunkPush p;
  const auto number = [&](const std::string& text, const char* what) {
    double x = 0.0;
    if (!parse_decimal(text, x)) refuse(form + ": " + what + " '" + text + "' is not a number");
    return x;
  };
  p.time = number(parts[0], "the time");
  if (p.time < 0) refuse("--push '" + v + "': the time must be >= 0 s");
  const std::vector<std::string> f = cli::split(parts[1], ',');
  if (f.size() != 3) refuse(form + ": the force needs 3 components FX,FY,FZ");
  for (int k = 0; k < 3; ++k) p.force[k] = number(f[k], "a force component");
  if (parts.size() == 3) p.duration = number(parts[2], "the duration");
  // The LCM push command's check, the same words (control/command_checks.hpp).
  const std::string problem = check_push_command(p.force[0], p.force[1], p.force[2], p.duration);
  if (!problem.empty()) refuse("--push '" + v + "': " + problem);
  return p;
}

int run_sim(const RunOptions& o) {
  const QuadctlConfig config = load_run_config(o);
  const ControllerSettings settings = run_settings(o, config);
  MujocoBackendOptions bo;
  bo.physics_timestep = o.physics_dt;
  bo.suspended = o.suspended;
  bo.suspended_height = o.suspended_height;
  bo.initial_pose = o.standing ? InitialPose::Standing : InitialPose::Lying;
  bo.quantize_wire = o.quantize;
  bo.sensors = config.sensors;
  bo.apply_world = true;  // the config's sim and terrain sections
  bo.world = config.world;
  bo.scene_path = terrain_scene_path(config.mjcf_path, config.world.terrain.type);
  capture_mujoco_warnings();
  auto backend = std::make_unique<MujocoBackend>(bo);
  // MuJoCo's start-up checks: the model's agreement with the controller's URDF and config.
  check_model_agreement(*backend, *config.model, config.rotor_armature, config.source);
  if (backend->configure() == BackendStatus::Error)
    throw std::runtime_error(std::string(backend->name()) + " backend: " + backend->error_message());
  LowLevelStack stack(*config.model, settings, std::move(backend), initial_pose_name(bo.initial_pose),
                      [&config](RunSummary& s) {
                        s.world = config.world;
                        s.mujoco_warnings = mujoco_warning_count();
                        if (s.mujoco_warnings > 0) s.last_mujoco_warning = last_mujoco_warning();
                      });
  return run_controller(o, config, settings, stack);
}

}  // namespace

void add_sim_command(CLI::App& app, CommandRunner& run) {
  auto o = std::make_shared<RunOptions>(default_run_options("sim", false));
  CLI::App* sub =
      add_run_command(app, run, "sim",
                      "The Go1 in MuJoCo (headless): stand up, walk or trot, follow the configured "
                      "path (or LCM velocity commands), with telemetry on LCM.",
                      o, run_sim);
  sub->add_option(
         "--terrain",
         "shorthand for --set terrain.type=TYPE: flat, step, ramp, rough, slippery (their parameters: "
         "--set terrain.step_height=0.05 etc.)")
      ->type_name("TYPE")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cli::add_each(
      *sub, "--push", [o](const std::string& v) { o->pushes.push_back(parse_push(v)); },
      "T:FX,FY,FZ[:DURATION]",
      "at simulated time T [s] push the trunk with the force (FX, FY, FZ) [N, world frame] at its centre of "
      "mass for DURATION [s] (default 0.1); repeatable, e.g. --push 10:0,60,0 (docs/terrain-and-pushes.md)");
  cli::add_numbers(
      *sub, "--fixed-step", o->fixed_step, o->has_fixed_step, "D DEG F",
      "every leg the same step: length D [m], direction DEG [deg], F [Hz] (with --suspended: the "
      "paper's leg-tracking experiment, Fig. 8)");
  sub->add_flag("--suspended", o->suspended,
                "trunk held fixed in the air (leg-tracking tests, paper Fig. 8)");
  cli::add_value(*sub, "--suspended-height", o->suspended_height, cli::suspended_height, "M",
                 "trunk height when suspended [m] (default 0.6; 0.4 to 5)");
  sub->add_flag("--standing", o->standing, "start in the standing keyframe instead of lying on the floor");
  cli::add_number(*sub, "--physics-dt", o->physics_dt, "S",  // its range: the backend's
                  "MuJoCo step (default: the model's, 0.0005); must divide 0.001");
  sub->add_flag("--quantize", o->quantize, "apply the Go1 wire quantisation of tau/Kp/Kd in the simulation");
}

}  // namespace quadctl
