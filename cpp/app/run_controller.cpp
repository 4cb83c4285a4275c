#include "app/run_controller.hpp"

#include <pthread.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <thread>

#include "app/cli.hpp"
#include "app/real_time.hpp"
#include "comm/instances.hpp"
#include "control/command_checks.hpp"

namespace quadctl {

namespace {

std::atomic<int> g_stop_signal{0};

void on_signal(int s) {
  g_stop_signal.store(s);
  stop_flag().store(true);
}

// Creates the folders of --log and --summary; fails now, not after the run, when the summary
// cannot be written (and leaves an earlier summary alone).
void prepare_outputs(const RunOptions& o) {
  for (const std::string& f : {o.log, o.summary}) {
    const std::filesystem::path parent = std::filesystem::path(f).parent_path();
    std::error_code ec;
    if (!f.empty() && !parent.empty()) std::filesystem::create_directories(parent, ec);
  }
  if (!o.summary.empty() && !summary_writable(o.summary))
    throw std::runtime_error("--summary '" + o.summary + "': cannot write the file");
}

LcmBridgeOptions bridge_options(const RunOptions& o, const QuadctlConfig& config, double dt) {
  LcmBridgeOptions lo;
  lo.url = o.no_lcm ? "memq://" : o.lcm_url;
  lo.log_path = o.log;
  lo.log_message_time = !o.realtime;  // simulated time stamps: the same run gives the same log
  lo.log_timing = o.realtime || o.log_timing;
  lo.log_max_bytes = static_cast<uint64_t>(o.log_max_bytes);
  const double rate = 1.0 / dt;
  for (const auto& [channel, hz] : o.log_rates) {
    const double every = rate / hz;
    if (every < 1.0 || std::abs(every - std::round(every)) > 1e-9)
      throw std::runtime_error("--log-rate " + channel + "=" + std::to_string(hz) +
                               ": the rate must divide the " + std::to_string(static_cast<int>(rate)) +
                               " Hz control rate");
    (channel == "controller_state" ? lo.log_every_controller_state
     : channel == "robot_state"    ? lo.log_every_robot_state
     : channel == "estimate"       ? lo.log_every_estimate
                                   : lo.log_every_timing) = static_cast<int>(std::lround(every));
  }
  lo.limits = command_limits(config.controller.safety.max_velocity);  // the bridge's checks
  lo.instance_id = o.instance_id;
  return lo;
}

// Another quadctl on the URL (docs/design.md, "Instances"): its telemetry would interleave with
// ours and one command would drive both. Heard within kInstanceCheck (it publishes timing_t every
// tick); not in-process (memq://: nobody else there). 0 to go on, 2 refused.
int check_other_instances(const RunOptions& o, const std::string& url) {
  if (url.rfind("memq://", 0) == 0) return 0;
  constexpr double kInstanceCheck = 0.3;  // [s]
  const std::vector<SeenInstance> others = listen_for_instances(url, kInstanceCheck);
  if (others.empty()) return 0;
  std::string ids;
  bool same = false;
  for (const SeenInstance& s : others) {
    ids += (ids.empty() ? "" : ", ") + (s.id == SeenInstance::kUnknownInstance
                                            ? std::string("unknown: messages of another build")
                                            : std::to_string(s.id));
    same = same || s.id == o.instance_id;
  }
  if (!o.allow_second_instance) {
    std::fprintf(stderr,
                 "quadctl: another quadctl (instance %s) already publishes on %s; --allow-second-instance to "
                 "run anyway\n",
                 ids.c_str(), url.c_str());
    return 2;
  }
  if (same) {
    std::fprintf(stderr,
                 "quadctl: another quadctl with this instance id (%lld) already publishes on %s: give "
                 "--instance-id another value\n",
                 static_cast<long long>(o.instance_id), url.c_str());
    return 2;
  }
  std::fprintf(
      stderr,
      "quadctl: warning: another quadctl (instance %s) publishes on %s too (--allow-second-instance); "
      "address this one with --instance %lld in the tools\n",
      ids.c_str(), url.c_str(), static_cast<long long>(o.instance_id));
  return 0;
}

const char* velocity_source_text(VelocitySource v) {
  switch (v) {
    case VelocitySource::Path: return "path follower";
    case VelocitySource::Command: return "LCM velocity";
    case VelocitySource::Constant: return "constant velocity";
    case VelocitySource::FixedStep: return "fixed step";
  }
  return "?";
}

// The progress line, printed by its own thread from a few atomics: no I/O on the loop.
class ProgressPrinter {
 public:
  explicit ProgressPrinter(const ControlLoopProgress& progress) : progress_(progress) {
    thread_ = std::thread([this] {
      pthread_setname_np(pthread_self(), "progress");
      double printed = 0.0;
      while (!done_.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        const double t = progress_.time.load();
        if (t - printed >= 5.0) {
          printed = t;
          std::fprintf(stderr, "  t = %6.1f s  %-9s x = %+6.2f y = %+6.2f  distance %.2f m\n", t,
                       control_mode_name(static_cast<ControlMode>(progress_.mode.load())), progress_.x.load(),
                       progress_.y.load(), progress_.distance.load());
        }
      }
    });
  }
  ~ProgressPrinter() { stop(); }
  void stop() {
    done_.store(true);
    if (thread_.joinable()) thread_.join();
  }

 private:
  const ControlLoopProgress& progress_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

std::atomic<bool>& stop_flag() {
  static std::atomic<bool> stop{false};
  return stop;
}

int stop_signal() { return g_stop_signal.load(); }

void stop_on_signals() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  // Whatever the process inherited (a background job of a shell starts with SIGINT ignored): a
  // user's Ctrl-C, kill and a closed terminal (SIGHUP) stop the same way (damping, log, summary).
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

QuadctlConfig load_run_config(const RunOptions& o) {
  QuadctlConfig config = load_config(o.config, o.sets);
  if (o.robot && config.sensors.model != SensorModelKind::Ideal)
    cli::refuse(o.command + ": sensors.model=" + sensor_model_name(config.sensors.model) +
                " refused: the robot has real sensors (the sensors section is for sim; use ideal)");
  if (!o.path_file.empty()) {
    const PathConfig p = load_path_file(o.path_file);
    config.controller.path = p.spec;
    config.controller.path_from_start = p.from_start;
    const std::string problem = check_path_spec(
        p.spec, command_limits(config.controller.safety.max_velocity));  // as the bridge would
    if (!problem.empty()) throw std::runtime_error("--path '" + o.path_file + "': " + problem);
  }
  return config;
}

ControllerSettings run_settings(const RunOptions& o, const QuadctlConfig& config) {
  ControllerSettings settings = controller_settings(config);
  settings.auto_walk = o.start == "walk";
  settings.auto_stand = o.start == "stand";
  if (o.has_velocity && o.has_fixed_step) cli::refuse("--velocity and --fixed-step exclude each other");
  if (o.has_velocity) {
    settings.modes.velocity_source = VelocitySource::Constant;
    settings.constant_velocity = Eigen::Vector3d(o.velocity[0], o.velocity[1], o.velocity[2]);
    for (int i = 0; i < 3; ++i)
      if (std::abs(o.velocity[i]) > config.controller.safety.max_velocity[i]) {
        std::ostringstream os;  // the config's limit, itself within the step envelope (config check)
        os << "--velocity: component " << i << " (" << o.velocity[i] << ") exceeds safety.max_velocity[" << i
           << "] " << config.controller.safety.max_velocity[i];
        throw std::runtime_error(os.str());
      }
  }
  if (o.robot) {
    // A robot has no ground truth: its pose is the estimator's, whatever the config says (at the
    // high level the robot's own odometry: the HighLevelController reads it, not an estimator).
    settings.modes.pose_source = PoseSource::Estimator;
    // The path follower only when asked for on the command line; teleop / LCM velocity otherwise.
    bool path_asked = !o.path_file.empty();
    for (const std::string& kv : o.sets)
      if (kv.find("velocity_source=path") != std::string::npos) path_asked = true;
    if (settings.modes.velocity_source == VelocitySource::Path && !path_asked)
      settings.modes.velocity_source = VelocitySource::Command;
  }
  if (o.has_fixed_step) {
    settings.modes.velocity_source = VelocitySource::FixedStep;
    settings.fixed_step_length = o.fixed_step[0];
    settings.fixed_step_direction = o.fixed_step[1] * M_PI / 180.0;
    settings.fixed_step_frequency = o.fixed_step[2];
  }
  validate(settings);
  return settings;
}

LowLevelStack::LowLevelStack(const QuadrupedModel& model, const ControllerSettings& settings,
                             std::unique_ptr<RobotBackend> backend, std::string start_pose,
                             SummaryHook add_to_summary)
    : controller_(model, settings),
      backend_(std::move(backend)),
      start_pose_(std::move(start_pose)),
      add_to_summary_(std::move(add_to_summary)) {}

int LowLevelStack::run(LcmBridge& bridge, const ControlLoopOptions& options, const std::atomic<bool>& stop,
                       ControlLoopProgress* progress) {
  loop_ = std::make_unique<ControlLoop>(*backend_, controller_, bridge, options);
  return loop_->run(stop, progress);
}

int run_controller(const RunOptions& o, const QuadctlConfig& config, const ControllerSettings& settings,
                   RunStack& stack) {
  const double dt = stack.control_period();
  prepare_outputs(o);
  const LcmBridgeOptions lo = bridge_options(o, config, dt);
  if (const int refused = check_other_instances(o, lo.url)) return refused;
  if (o.cpu >= 0) keep_threads_off_cpu(o.cpu);  // the LCM and log threads, started next, inherit it
  LcmBridge bridge(lo);
  bridge.start();

  ControlLoopOptions loop_options;
  loop_options.realtime = o.realtime;
  loop_options.max_ticks = o.duration > 0 ? static_cast<long>(std::llround(o.duration / dt)) : -1;
  loop_options.schedule = o.schedule;
  loop_options.pushes = o.pushes;
  if (!o.quiet)
    std::fprintf(stderr, "quadctl %s: instance %lld, %s, %s, start %s from %s, %s%s\n", o.command.c_str(),
                 static_cast<long long>(o.instance_id), gait_name(config.controller.gait.type),
                 velocity_source_text(settings.modes.velocity_source), o.start.c_str(),
                 stack.start_pose().c_str(), o.realtime ? "real time" : "as fast as possible",
                 o.suspended ? ", suspended" : "");
  ControlLoopProgress progress;
  std::unique_ptr<ProgressPrinter> printer;
  if (!o.quiet) printer = std::make_unique<ProgressPrinter>(progress);
  // This thread runs the loop: pinned and real-time last, so that no thread started here inherits
  // either (the progress printer stays an ordinary thread off the loop's CPU).
  if (o.cpu >= 0) pin_this_thread(o.cpu);
  if (o.realtime && o.rt_priority > 0) enter_real_time(o.rt_priority);
  // ---- the loop --------------------------------------------------------------------------------
  const int exit_code = stack.run(bridge, loop_options, stop_flag(), &progress);
  printer.reset();
  bridge.stop();

  // ---- summary ---------------------------------------------------------------------------------
  RunSummary summary;
  summary.command = o.command;
  summary.backend = stack.backend_name();
  summary.realtime = o.realtime;
  summary.instance = o.instance_id;
  summary.dt = dt;
  summary.stats = &stack.stats();
  summary.lcm = bridge.stats();
  summary.final_mode = stack.final_mode();
  summary.pose = stack.pose();
  summary.model = config.model.get();
  summary.log = o.log;
  stack.add_to_summary(summary);
  print_summary(summary);
  int rc = exit_code;
  if (stop_flag().load() && stack.stats().ticks == 0) {  // a signal during start-up
    std::fprintf(stderr, "quadctl %s: stopped by signal %d during start-up, before the first tick\n",
                 o.command.c_str(), stop_signal());
    rc = 128 + stop_signal();
  }
  if (!o.summary.empty() && !write_summary_file(o.summary, summary)) {
    std::fprintf(stderr, "quadctl: cannot write the summary '%s': %s\n", o.summary.c_str(),
                 std::strerror(errno));
    rc = 1;
  }
  if (bridge.log_error()[0] != '\0' || summary.lcm.log_errors > 0) {  // never a false success
    std::fprintf(stderr, "quadctl: the log is incomplete: %s; %llu events lost\n", bridge.log_error(),
                 static_cast<unsigned long long>(summary.lcm.log_errors));
    rc = 1;
  }
  return rc;
}

}  // namespace quadctl
