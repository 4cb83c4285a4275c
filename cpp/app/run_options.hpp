// The options of a controller run (quadctl sim, go1-low, go1-high): what every command shares is
// declared here, what one command alone has in its file (app/commands/). Defaults are the
// command's: the command sets them before the options are declared.
#pragma once

#include <CLI/CLI.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "app/commands/commands.hpp"
#include "app/loop_parts.hpp"  // TrunkPush, ModeRequest

namespace quadctl {

struct RunOptions {
  std::string command;  // "sim", "go1-low", "go1-high"
  bool robot = false;   // go1-low, go1-high: always real time, start passive, pose estimated
  std::string config;
  std::vector<std::string> sets;
  std::vector<std::pair<double, ModeRequest>> schedule;  // --at T:MODE, sorted by T
  std::vector<TrunkPush> pushes;                         // --push, sorted by T
  std::string path_file;
  std::string start = "walk";
  bool has_velocity = false, has_fixed_step = false;
  std::array<double, 3> velocity{0, 0, 0};
  std::array<double, 3> fixed_step{0, 0, 1};
  double duration = 30.0;
  // robot link (go1-low, go1-high)
  std::string robot_ip;
  int robot_port = 0, local_port = 0, rate = 0, power_level = 0;
  double link_timeout = 0.0, state_timeout = 0.0;
  bool check_offsets = false;
  bool has_reference_pose = false;
  std::array<double, 3> reference_pose{0, 0, 0};  // hip, thigh, calf [rad]; default: the lying pose
  // simulation (sim)
  bool realtime = false, suspended = false, standing = false, quantize = false;
  double suspended_height = 0.6, physics_dt = 0.0;
  // outputs
  std::string log, summary;
  bool log_timing = false;
  double log_max_bytes = 0;                               // --log-max-size; 0: no limit
  std::vector<std::pair<std::string, double>> log_rates;  // --log-rate CHANNEL=HZ
  std::string lcm_url;
  bool no_lcm = false, quiet = false;
  int rt_priority = 0;
  int cpu = -1;             // --cpu N: the loop's CPU (-1: not pinned)
  int64_t instance_id = 0;  // 0: not given (finish_run_options picks one)
  bool allow_second_instance = false;
};

// RunOptions with the defaults every command shares (the default config, app/data_dir.hpp; the LCM URL).
RunOptions default_run_options(const std::string& command, bool robot);

// The options every run command has: configuration, motion (--path, --velocity, --start, --at,
// --duration, --realtime), outputs (--log*, --summary), LCM, instance, --rt-priority, --quiet.
void add_run_options(CLI::App& app, RunOptions& o);
// The options of the commands that talk to a robot: --robot-ip, --robot-port, --local-port,
// --rate, --link-timeout (their defaults and ranges are the command's).
void add_link_options(CLI::App& app, RunOptions& o, const std::string& rates, const std::string& timeout);

// After parsing: the checks and defaults that need several options (the instance id, --start on
// a robot, --rt-priority without --realtime, --log and --summary the same file), the schedule and
// the pushes sorted by time. Throws cli::UsageError.
// `app`: the parsed subcommand (--set, --gait and --terrain are applied in the order given).
void finish_run_options(const CLI::App& app, RunOptions& o);

// The subcommand of a controller run: declares the options every run has on it (the command adds
// its own on the returned subcommand); once it is the one parsed, `run` finishes the options
// (finish_run_options) and calls `body`.
CLI::App* add_run_command(CLI::App& app, CommandRunner& run, const std::string& name,
                          const std::string& description, std::shared_ptr<RunOptions> o,
                          int (*body)(const RunOptions&));

}  // namespace quadctl
