// A controller run, the same for every command (quadctl sim, go1-low, go1-high): the start-up
// (configuration, settings, outputs, the LCM bridge, the instance check, real-time priority),
// the loop of the command's level, and the end (summary as text and JSON, the log's verdict).
// What differs between the levels is a RunStack: the backend and the controller behind the loop.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "app/config.hpp"
#include "app/control_loop.hpp"
#include "app/high_level_loop.hpp"
#include "app/run_options.hpp"
#include "app/run_summary.hpp"

namespace quadctl {

// The loaded configuration of a run: the config file with --set, the --path file, and the
// refusal of simulated sensors on a robot. Throws (cli::UsageError for the refusal).
QuadctlConfig load_run_config(const RunOptions& o);

// The controller's settings of the config with what the command line sets (--start, --velocity,
// --fixed-step; on a robot the estimator's pose and LCM velocity unless a path is asked for),
// validated.
ControllerSettings run_settings(const RunOptions& o, const QuadctlConfig& config);

// The flag SIGINT, SIGTERM and SIGHUP set, and the signal's number (0: none yet). main installs
// the handlers before anything else (stop_on_signals), so that a signal during start-up (the
// config loading, the wait for the robot's first states) stops the run cleanly: the loops stop at
// the next tick, a backend's start-up wait at the next period; a run stopped before its first
// tick exits 128 + the signal's number. SIGPIPE is ignored: a log on a pipe whose reader has gone
// is a log failure (EPIPE, counted, exit 1), not the end of the process.
std::atomic<bool>& stop_flag();
int stop_signal();
void stop_on_signals();

// What one level brings to a run: its backend and controller, and the loop over them.
class RunStack {
 public:
  virtual ~RunStack() = default;
  virtual double control_period() const = 0;
  virtual const char* backend_name() const = 0;
  // The loop: activate, ticks until max_ticks or `stop`, deactivate. 0, or 1 when the backend failed.
  virtual int run(LcmBridge& bridge, const ControlLoopOptions& options, const std::atomic<bool>& stop,
                  ControlLoopProgress* progress) = 0;
  virtual const ControlLoopStats& stats() const = 0;
  virtual ControlMode final_mode() const = 0;
  // What the summary's path error is measured on: pose_source_name, or "odometry".
  virtual std::string pose() const = 0;
  // How the robot starts, for the start line ("lying", "hanging", "the robot's sport mode").
  virtual std::string start_pose() const = 0;
  // After the loop: the command's own fields of the summary (the simulated world, MuJoCo's
  // warnings, go1-high's HighState refreshes).
  virtual void add_to_summary(RunSummary&) const {}
};

// The full stack against a RobotBackend (sim, go1-low): QuadrupedController and ControlLoop.
class LowLevelStack final : public RunStack {
 public:
  using SummaryHook = std::function<void(RunSummary&)>;
  LowLevelStack(const QuadrupedModel& model, const ControllerSettings& settings,
                std::unique_ptr<RobotBackend> backend, std::string start_pose,
                SummaryHook add_to_summary = {});
  double control_period() const override { return backend_->control_period(); }
  const char* backend_name() const override { return backend_->name(); }
  int run(LcmBridge& bridge, const ControlLoopOptions& options, const std::atomic<bool>& stop,
          ControlLoopProgress* progress) override;
  const ControlLoopStats& stats() const override { return loop_->stats(); }
  ControlMode final_mode() const override { return controller_.mode(); }
  std::string pose() const override { return pose_source_name(controller_.settings().modes.pose_source); }
  std::string start_pose() const override { return start_pose_; }
  void add_to_summary(RunSummary& s) const override {
    if (add_to_summary_) add_to_summary_(s);
  }

 private:
  QuadrupedController controller_;
  std::unique_ptr<RobotBackend> backend_;
  std::unique_ptr<ControlLoop> loop_;
  std::string start_pose_;
  SummaryHook add_to_summary_;
};

// Runs `stack` with the options' outputs, LCM and pacing. Returns the exit status: the loop's
// (0, or 1 when the backend failed), 1 when the summary or the log could not be written, 2 when
// another controller on the LCM URL refuses the start.
int run_controller(const RunOptions& o, const QuadctlConfig& config, const ControllerSettings& settings,
                   RunStack& stack);

}  // namespace quadctl
