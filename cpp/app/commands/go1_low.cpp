// quadctl go1-low: the real Go1 at the low level (LowCmd / LowState over UDP), docs/real-robot.md.
#include <memory>

#include "app/check_offsets.hpp"
#include "app/cli.hpp"
#include "app/commands/commands.hpp"
#include "app/run_controller.hpp"
#include "backends/go1/go1_low_backend.hpp"

namespace quadctl {

namespace {

using cli::refuse;

std::unique_ptr<RobotBackend> make_backend(const RunOptions& o, const QuadctlConfig& config) {
  Go1LowBackendOptions go;
  go.robot_ip = o.robot_ip;
  go.robot_port = o.robot_port;
  go.local_port = o.local_port;
  go.control_period = o.rate == 500 ? 0.002 : 0.001;
  go.power_level = o.power_level;
  go.link_timeout = o.link_timeout;
  go.expect_lying = !o.suspended;
  go.interrupt = &stop_flag();
  for (int j = 0; j < 3; ++j) go.lying_joints[j] = config.controller.modes.lying_joint_angles[j];
  auto backend = std::make_unique<Go1LowBackend>(go);
  if (backend->configure() == BackendStatus::Error)
    throw std::runtime_error(std::string("go1-low backend: ") + backend->error_message());
  return backend;
}

int run_go1_low(const RunOptions& o) {
  if (o.rate != 1000 && o.rate != 500) refuse("--rate: expected 1000 or 500 (Hz)");
  if (o.power_level < 1 || o.power_level > 10) refuse("--power-level: expected 1..10");
  if (!(o.link_timeout >= 0.002 && o.link_timeout <= 1.0)) refuse("--link-timeout: expected 0.002 to 1 s");
  if (o.has_reference_pose && !o.check_offsets) refuse("--reference-pose goes with --check-offsets");
  if (o.check_offsets && o.start != "passive") refuse("--check-offsets keeps the robot passive: no --start");
  const QuadctlConfig config = load_run_config(o);
  const ControllerSettings settings = run_settings(o, config);
  if (o.link_timeout >= settings.safety.max_stale_ticks * (o.rate == 500 ? 0.002 : 0.001))
    refuse("--link-timeout must be shorter than safety.max_stale_ticks control periods (the link watchdog "
           "reports link_lost before the controller's stale-state check)");
  std::unique_ptr<RobotBackend> backend = make_backend(o, config);
  if (o.check_offsets) {
    return check_offsets({o.suspended, o.has_reference_pose, o.reference_pose}, config, *backend,
                         stop_flag());
  }
  LowLevelStack stack(*config.model, settings, std::move(backend), o.suspended ? "hanging" : "lying");
  return run_controller(o, config, settings, stack);
}

}  // namespace

void add_go1_low_command(CLI::App& app, CommandRunner& run) {
  auto o = std::make_shared<RunOptions>(default_run_options("go1-low", true));
  o->robot_ip = "192.168.123.10";
  o->robot_port = 8007;
  o->local_port = 8090;
  o->rate = 1000;
  o->power_level = 6;
  o->link_timeout = 0.015;
  CLI::App* sub =
      add_run_command(app, run, "go1-low",
                      "The real Go1 at the low level (docs/real-robot.md); try it on the emulator first "
                      "(quadctl emulate-go1). "
                      "The loop always runs in real time, starts in passive and moves only on an explicit "
                      "request (an LCM mode "
                      "command, teleop, --start stand, --at T:MODE). Its pose comes from the state estimator "
                      "(docs/estimation.md); it walks on LCM velocity commands unless --path or --set "
                      "controller.velocity_source=path asks for the path follower.",
                      o, run_go1_low);
  add_link_options(*sub, *o, "1000 (default) or 500",
                   "no valid state for S seconds -> damping, status link_lost (default 0.015; shorter than "
                   "safety.max_stale_ticks periods, checked)");
  sub->add_option_function<std::string>(
         "--power-level",
         [o](const std::string& v) { o->power_level = cli::whole_number("--power-level", v, 1, 65535); },
         "PowerProtect level 1..10: damping when the measured power sum |tau dq| stays over 100 W x N "
         "(default 6)")
      ->type_name("N");
  sub->add_flag("--suspended", o->suspended,
                "the robot hangs (start-up does not expect it lying; legs-only experiments)");
  cli::add_numbers(
      *sub, "--fixed-step", o->fixed_step, o->has_fixed_step, "D DEG F",
      "every leg the same step: length D [m], direction DEG [deg], F [Hz] (with --suspended: the "
      "paper's leg-tracking experiment, Fig. 8)");
  sub->add_flag(
      "--check-offsets", o->check_offsets,
      "joint offset check: the robot stays passive (zero torque) for 2 s while it hangs or lies still; "
      "each joint's mean angle against the reference pose and against its mirror leg; exit 0 when "
      "all agree within 0.05 rad, else 1");
  cli::add_numbers(*sub, "--reference-pose", o->reference_pose, o->has_reference_pose, "H T C",
                   "the pose of every leg during --check-offsets [rad] (default: the lying pose, "
                   "controller.lying_joint_angles; right legs' hips mirrored)");
}

}  // namespace quadctl
