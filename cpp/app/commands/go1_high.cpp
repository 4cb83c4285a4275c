// quadctl go1-high: Unitree's sport mode walks (its trot); quadctl's body controller (Eq. 43-47)
// steers it with HighCmd velocity walking on the robot's own odometry (HighState).
#include <cstdio>
#include <memory>

#include "app/cli.hpp"
#include "app/commands/commands.hpp"
#include "app/run_controller.hpp"
#include "backends/go1/go1_high_backend.hpp"
#include "control/high_level_controller.hpp"

namespace quadctl {

namespace {

using cli::refuse;

// The body-control stage alone (HighLevelController) against the robot's own gait.
class HighLevelStack final : public RunStack {
 public:
  HighLevelStack(const QuadrupedModel& model, const ControllerSettings& settings,
                 const Go1HighBackendOptions& ho)
      : controller_(settings, HighLevelSettings{}, robot_frame_point(model, settings)), backend_(ho) {
    if (backend_.configure() == BackendStatus::Error)
      throw std::runtime_error(std::string("go1-high backend: ") + backend_.error_message());
  }
  double control_period() const override { return backend_.control_period(); }
  const char* backend_name() const override { return backend_.name(); }
  int run(LcmBridge& bridge, const ControlLoopOptions& options, const std::atomic<bool>& stop,
          ControlLoopProgress* progress) override {
    loop_ = std::make_unique<HighLevelLoop>(backend_, controller_, bridge, options);
    return loop_->run(stop, progress);
  }
  const ControlLoopStats& stats() const override { return loop_->stats(); }
  ControlMode final_mode() const override { return controller_.mode(); }
  std::string pose() const override { return "odometry"; }
  std::string start_pose() const override { return "the robot's sport mode"; }
  void add_to_summary(RunSummary& s) const override {
    const Go1HighRefreshStats& r = backend_.refresh_stats();
    char text[512];
    std::snprintf(
        text, sizeof(text),
        "  HighState: %llu refreshes (%.1f Hz mean, longest interval %.1f ms), stale %llu times; %llu "
        "twists clamped into the sport mode's ranges; %llu walks forced to zero velocity\n",
        (unsigned long long)r.refreshes, r.rate(), r.max_interval * 1e3, (unsigned long long)r.stale_periods,
        (unsigned long long)r.velocity_clamps, (unsigned long long)loop_->stats().link.damping_forced);
    s.extra_text = text;
  }

 private:
  HighLevelController controller_;
  Go1HighBackend backend_;
  std::unique_ptr<HighLevelLoop> loop_;
};

int run_go1_high(const RunOptions& o) {
  if (o.rate != 1000 && o.rate != 500 && o.rate != 250) refuse("--rate: expected 1000, 500 or 250 (Hz)");
  if (!(o.link_timeout >= 0.01 && o.link_timeout <= 2.0)) refuse("--link-timeout: expected 0.01 to 2 s");
  if (!(o.state_timeout >= 0.025 && o.state_timeout <= 2.0))
    refuse("--state-timeout: expected 0.025 to 2 s (HighState is refreshed every ~0.02 s)");
  const QuadctlConfig config = load_run_config(o);
  const ControllerSettings settings = run_settings(o, config);
  Go1HighBackendOptions ho;
  ho.robot_ip = o.robot_ip;
  ho.robot_port = o.robot_port;
  ho.local_port = o.local_port;
  ho.control_period = 1.0 / o.rate;
  ho.link_timeout = o.link_timeout;
  ho.interrupt = &stop_flag();
  ho.state_timeout = o.state_timeout;
  HighLevelStack stack(*config.model, settings, ho);
  return run_controller(o, config, settings, stack);
}

}  // namespace

void add_go1_high_command(CLI::App& app, CommandRunner& run) {
  auto o = std::make_shared<RunOptions>(default_run_options("go1-high", true));
  o->robot_ip = "192.168.123.161";
  o->robot_port = 8082;
  o->local_port = 8090;
  o->rate = 500;
  o->link_timeout = 0.1;
  o->state_timeout = 0.15;
  CLI::App* sub = add_run_command(
      app, run, "go1-high",
      "The Go1's own trot steered by our body controller (docs/real-robot.md, \"The high level\"). Unitree's "
      "sport mode walks, quadctl's body controller (Eq. 43-47) sends the body twist as HighCmd velocity "
      "walking; pose and velocity are the robot's own odometry (HighState). Walk and trot requests both ask "
      "for its trot. On exit: zero velocity for 0.5 s and the stand until the robot reports it (0.5 to 2.5 "
      "s; "
      "a robot standing down or damped keeps that command for 1 s).",
      o, run_go1_high);
  add_link_options(
      *sub, *o, "1000, 500 (default: the SDK's walking example) or 250",
      "no valid HighState for S seconds -> link_lost: the robot stops (zero velocity for 1 s), then "
      "stands (default 0.1)");
  cli::add_number(
      *sub, "--state-timeout", o->state_timeout, "S",
      "HighState content not refreshed for S seconds (the robot refreshes it at ~50 Hz) -> "
      "stale_state: stop, then stand; fresh again after 10 timely refreshes (default 0.15: longer "
      "than --link-timeout, so silence is link_lost)");
}

}  // namespace quadctl
