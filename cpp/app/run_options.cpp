#include "app/run_options.hpp"

#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>

#include "app/cli.hpp"
#include "app/data_dir.hpp"
#include "comm/channels.hpp"

namespace quadctl {

using cli::refuse;

namespace {

ModeRequest parse_at_mode(const std::string& name) {
  for (ModeRequest c : {ModeRequest::Stand, ModeRequest::Walk, ModeRequest::Trot, ModeRequest::LieDown,
                        ModeRequest::EStop, ModeRequest::Resume})
    if (name == mode_request_name(c)) return c;
  refuse("--at: unknown mode '" + name + "' (stand, walk, trot, lie_down, estop, resume)");
}

// --log-max-size SIZE: bytes with an optional suffix k, M, G, in [1M, 10000G].
double parse_size(const std::string& v) {
  char* end = nullptr;
  errno = 0;
  double x = std::strtod(v.c_str(), &end);
  const std::string unit = end ? end : "";
  const double scale = unit == ""                   ? 1.0
                       : unit == "k" || unit == "K" ? 1e3
                       : unit == "M"                ? 1e6
                       : unit == "G"                ? 1e9
                                                    : -1;
  if (errno || end == v.c_str() || scale < 0 || !std::isfinite(x))
    refuse("--log-max-size: expected a size in bytes, e.g. 500M or 2G, got '" + v + "'");
  x *= scale;
  if (x < 1e6 || x > 1e13) refuse("--log-max-size must be in [1M, 10000G]");
  return x;
}

// Whether two paths name one file, also through symbolic links and when neither exists yet.

}  // namespace

RunOptions default_run_options(const std::string& command, bool robot) {
  RunOptions o;
  o.command = command;
  o.robot = robot;
  o.config = quadctl::default_config_path();
  o.lcm_url = channels::kDefaultUrl;
  o.start = robot ? "passive" : "walk";
  o.duration = robot ? 0.0 : 30.0;
  return o;
}

void add_run_options(CLI::App& app, RunOptions& o) {
  using cli::add_each;
  using cli::add_number;
  using cli::add_text;
  cli::add_text(app, "--config", o.config, "FILE",
                "run configuration (default: models/go1/quadctl.yaml: PREFIX/share/quadctl/ of an installed "
                "quadctl, else the source tree)");
  app.add_option("--set", "override one config key, e.g. --set gait.type=walk (repeatable)")
      ->type_name("KEY=VALUE")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--gait", "shorthand for --set gait.type=...")
      ->type_name("walk|trot")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  add_text(app, "--path", o.path_file, "FILE",
           "reference path file (YAML: type, from_start, and the type's keys)");
  cli::add_numbers(app, "--velocity", o.velocity, o.has_velocity, "VX VY WZ",
                   "walk at a constant body twist [m/s, m/s, rad/s] instead of the path");
  app.add_option_function<std::string>(
         "--start",
         [&o](const std::string& v) {
           if (v != "passive" && v != "stand" && v != "walk")
             refuse("--start: expected passive, stand or walk, got '" + v + "'");
           o.start = v;
         },
         o.robot
             ? "passive (default): wait for LCM mode commands; stand: stand up and wait (walk is refused: "
               "on the robot the gait never starts by itself)"
             : "passive: wait for LCM mode commands; stand: stand up and wait; walk: stand up, then start "
               "the configured gait (default)")
      ->type_name("MODE");
  add_each(
      app, "--at",
      [&o](const std::string& v) {
        const auto [time, mode] = cli::two_parts("--at", v, ':', "T:MODE");
        const double t = cli::number("--at", time);
        if (t < 0) refuse("--at: the time must be >= 0");
        o.schedule.emplace_back(t, parse_at_mode(mode));
      },
      "T:MODE",
      "at time T [s] request MODE (stand, walk, trot, lie_down, estop, resume), as an LCM mode command "
      "would; repeatable, e.g. --at 10:walk --at 20:trot for a scripted gait switch");
  cli::add_value(app, "--duration", o.duration, cli::duration, "S",
                 o.robot
                     ? "default 0 on the robot: until SIGINT / SIGTERM / SIGHUP, then the command's shut-down"
                     : "simulated seconds to run (default 30; 0 = until SIGINT/SIGTERM; at most 1e7)");
  app.add_flag("--realtime", o.realtime,
               o.robot ? "(always on: a robot is never run faster than real time)"
                       : "pace ticks on the wall clock (absolute-time sleeps); default: as fast as possible "
                         "and deterministic (same inputs, same log, bit for bit)");
  add_text(app, "--log", o.log, "FILE",
           "LCM log of every telemetry message at full rate (lcm-logplayer format)");
  app.add_option_function<std::string>(
         "--log-max-size", [&o](const std::string& v) { o.log_max_bytes = parse_size(v); },
         "stop logging when the log would pass SIZE bytes (suffix k, M, G; at least 1M): a log_size_limit "
         "warning is the last event, the run goes on")
      ->type_name("SIZE");
  add_each(
      app, "--log-rate",
      [&o](const std::string& v) {
        const auto [ch, rate] = cli::two_parts("--log-rate", v, '=', "CHANNEL=HZ");
        if (ch != "controller_state" && ch != "robot_state" && ch != "timing" && ch != "estimate")
          refuse("--log-rate: CHANNEL is controller_state, robot_state, timing or estimate (status events, "
                 "link health and commands are always logged in full), got '" +
                 ch + "'");
        const double hz = cli::number("--log-rate", rate);
        if (hz <= 0) refuse("--log-rate: HZ must be > 0");
        o.log_rates.emplace_back(ch, hz);
      },
      "CH=HZ",
      "log channel CH (controller_state, robot_state, timing, estimate) at HZ instead of every tick; HZ must "
      "divide the control rate. Full-rate logs grow about 2.6 MB per second of run (docs/design.md, \"The "
      "log\"); repeatable. A replay of the estimator needs robot_state and estimate at full rate");
  app.add_flag(
      "--log-timing", o.log_timing,
      "also log the measured timing (timing_t, compute time and period error in controller_state_t; "
      "wall clock: the log is no longer deterministic). Without it a run that is not --realtime logs "
      "no timing_t and zero timing fields; LCM subscribers always get the measured values");
  add_text(app, "--summary", o.summary, "FILE", "write the end-of-run summary as JSON");
  add_text(app, "--lcm-url", o.lcm_url, "URL",
           "LCM provider (default udpm://239.255.76.67:7667?ttl=0, host only)");
  app.add_flag("--no-lcm", o.no_lcm, "no network: LCM in-process only (memq://); --log still works");
  app.add_option_function<std::string>(
         "--instance-id",
         [&o](const std::string& v) {
           errno = 0;
           char* end = nullptr;
           const long long id = std::strtoll(v.c_str(), &end, 10);
           if (errno || end == v.c_str() || *end != '\0' || id < 1)
             refuse("--instance-id: expected a whole number from 1 to 9223372036854775807, got '" + v + "'");
           o.instance_id = id;
         },
         "this controller's instance id (1 to 2^63-1), in every message it publishes (field instance) and "
         "the "
         "commands' target addresses it. Default: random (std::random_device, 1 to 2^32-1) except for a sim "
         "that is not --realtime, whose default is 1, so that its log stays the same bit for bit")
      ->type_name("N");
  app.add_flag("--allow-second-instance", o.allow_second_instance,
               "run although another quadctl already publishes on the LCM URL (found by listening 0.3 s at "
               "start-up, not with memq:// or --no-lcm; without this option that is refused, exit 2); still "
               "refused if it has the same id");
  app.add_option_function<std::string>(
         "--rt-priority",
         [&o](const std::string& v) {
           o.rt_priority =
               static_cast<int>(cli::whole_number("--rt-priority", v, 0, 99, "an integer in 0..99"));
         },
         "with --realtime: lock memory and run the loop at SCHED_FIFO priority P (1-99; needs root, "
         "CAP_SYS_NICE and CAP_IPC_LOCK, or rtprio and memlock limits: docs/real-robot.md, quadctl doctor); "
         "default 0 = off")
      ->type_name("P");
  app.add_option_function<std::string>(
         "--cpu",
         [&o](const std::string& v) {
           o.cpu = static_cast<int>(
               cli::whole_number("--cpu", v, 0, CPU_SETSIZE - 1,
                                 "a CPU number (0 to " + std::to_string(CPU_SETSIZE - 1) + ")"));
         },
         "run the loop on CPU N alone and keep the LCM and log threads off it (N one of the CPUs the "
         "process may use; another must remain); default: not pinned")
      ->type_name("N");
  app.add_flag("--quiet", o.quiet, "no progress line");
}

void add_link_options(CLI::App& app, RunOptions& o, const std::string& rates, const std::string& timeout) {
  cli::add_text(app, "--robot-ip", o.robot_ip, "IP",
                "the robot's address (default " + o.robot_ip +
                    "); 127.0.0.1 for the emulator (quadctl emulate-go1). Refused unless loopback when "
                    "QUADCTL_TEST or CI is set");
  const auto port = [&app](const std::string& name, int& out, const std::string& help) {
    app.add_option_function<std::string>(
           name, [name, &out](const std::string& v) { out = cli::whole_number(name, v, 1, 65535); }, help)
        ->type_name("P");
  };
  port("--robot-port", o.robot_port, "the robot's port (default " + std::to_string(o.robot_port) + ")");
  port("--local-port", o.local_port,
       "the local port quadctl binds (default " + std::to_string(o.local_port) + ")");
  app.add_option_function<std::string>(
         "--rate", [&o](const std::string& v) { o.rate = cli::whole_number("--rate", v, 1, 65535); }, rates)
      ->type_name("HZ");
  cli::add_number(app, "--link-timeout", o.link_timeout, "S", timeout);
}

void finish_run_options(const CLI::App& app, RunOptions& o) {
  // --set, --gait and --terrain in the order given: a later one wins.
  std::map<const CLI::Option*, std::size_t> used;
  for (const CLI::Option* opt : app.parse_order()) {
    const std::string name = opt->get_name();
    const char* prefix = name == "--set"       ? ""
                         : name == "--gait"    ? "gait.type="
                         : name == "--terrain" ? "terrain.type="
                                               : nullptr;
    if (prefix) o.sets.push_back(prefix + opt->results().at(used[opt]++));
  }
  if (o.instance_id == 0) {                          // docs/design.md, "Instances"
    if (!o.robot && !o.realtime) o.instance_id = 1;  // deterministic: same log
    else {
      std::random_device rd;
      uint32_t id = 0;
      while (id == 0) id = rd();
      o.instance_id = id;
    }
  }
  if (o.robot) {
    if (o.start == "walk")
      refuse(o.command +
             ": --start walk refused: on the robot the gait never starts by itself (--start stand, "
             "then an LCM mode command, teleop or --at T:trot)");
    o.realtime = true;  // a robot is never run faster than real time
  }
  if (o.rt_priority > 0 && !o.realtime) refuse("--rt-priority needs --realtime");
  if (!o.log.empty() && !o.summary.empty() && cli::same_file(o.log, o.summary))
    refuse("--log and --summary name the same file ('" + o.log + "', '" + o.summary + "')");
  std::stable_sort(o.schedule.begin(), o.schedule.end(),  // same time: in the order given
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::stable_sort(o.pushes.begin(), o.pushes.end(),
                   [](const TrunkPush& x, const TrunkPush& y) { return x.time < y.time; });
}

CLI::App* add_run_command(CLI::App& app, CommandRunner& run, const std::string& name,
                          const std::string& description, std::shared_ptr<RunOptions> o,
                          int (*body)(const RunOptions&)) {
  CLI::App* sub = add_subcommand(app, name, description);
  add_run_options(*sub, *o);
  sub->callback([o, sub, body, &run] {
    run = [o, sub, body] {
      finish_run_options(*sub, *o);
      return body(*o);
    };
  });
  return sub;
}

}  // namespace quadctl
