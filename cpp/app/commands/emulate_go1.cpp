// quadctl emulate-go1: the Go1's motor board (or its sport mode) on UDP, emulated in MuJoCo
// (docs/go1-emulator.md). Here: its options and its run; the socket and the two clocks are
// emulator/emulator_server.*, the record emulator/emulator_record.*, the ground truth
// emulator/truth_publisher.*, the summary app/emulator_summary.*.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "app/cli.hpp"
#include "app/commands/commands.hpp"
#include "app/data_dir.hpp"
#include "app/emulator_summary.hpp"
#include "app/run_controller.hpp"
#include "comm/channels.hpp"
#include "emulator/emulator_record.hpp"
#include "emulator/emulator_server.hpp"
#include "emulator/go1_emulator.hpp"
#include "emulator/go1_sport_mode_stand_in.hpp"
#include "emulator/truth_publisher.hpp"

namespace quadctl {

namespace {

using cli::refuse;

struct EmulateOptions {
  bool high = false;  // --level high: the sport mode's stand-in
  bool lockstep = false, realtime = false;
  std::string config = default_config_path();
  std::vector<std::string> sets;
  bool standing = false, suspended = false;
  double suspended_height = 0.6, physics_dt = 0.0;
  int port = 8007;  // 8082 with --level high unless given
  std::string bind_ip = "127.0.0.1";
  bool allow_network = false;
  Go1EmulatorFaults faults;  // the high level takes its link faults
  double command_timeout = 0.0;
  std::string record, summary;
  bool record_states = false;
  std::string lcm_url = channels::kDefaultUrl;
  bool no_lcm = false, quiet = false;
  ServeOptions serve;        // --duration, --steps-per-command; realtime: the clock
  double state_rate = 50.0;  // --level high: HighState refreshes per emulated second
  bool ideal_sensors = false;
};

// The options only one level has.
constexpr const char* kLowOnly[] = {"--command-timeout", "--standing",        "--reorder",  "--overheat",
                                    "--power-cut",       "--no-foot-sensors", "--imu-bias", "--joint-offset",
                                    "--record",          "--record-states"};
constexpr const char* kHighOnly[] = {"--state-rate", "--ideal-sensors"};

// ---- values -------------------------------------------------------------------------------------

double probability(const std::string& option, const std::string& text) {
  const double p = cli::number(option, text);
  if (p < 0.0 || p > 1.0) refuse(option + ": expected a probability in [0, 1], got '" + text + "'");
  return p;
}

double time_value(const std::string& option, const std::string& text) {
  const double t = cli::number(option, text);
  if (t < 0.0) refuse(option + ": the time must be >= 0, got '" + text + "'");
  return t;
}

long integer(const std::string& option, const std::string& text, long lo, long hi) {
  return cli::whole_number(option, text, lo, hi,
                           "an integer in " + std::to_string(lo) + ".." + std::to_string(hi));
}

int joint(const std::string& option, const std::string& text) {
  return static_cast<int>(integer(option, text, 0, kNumJoints - 1));
}

uint64_t seed(const std::string& option, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long s = std::strtoull(text.c_str(), &end, 10);
  if (errno || end == text.c_str() || *end != '\0' || text[0] == '-')
    refuse(option + ": expected a non-negative integer, got '" + text + "'");
  return s;
}

std::array<double, 3> imu_bias(const std::string& option, const std::string& text) {
  const std::vector<std::string> parts = cli::split(text, ',');
  if (parts.size() != 3) refuse(option + ": expected GX,GY,GZ, got '" + text + "'");
  return {cli::number(option, parts[0]), cli::number(option, parts[1]), cli::number(option, parts[2])};
}

// ---- the options, by group as the help lists them -------------------------------------------------

constexpr char kLevel[] = "level";
constexpr char kClock[] = "clock (one is required)";
constexpr char kRobot[] = "robot";
constexpr char kNetwork[] = "network (loopback only)";
constexpr char kFaults[] =
    "faults, both levels (times are emulated seconds; random ones seeded, deterministic with --lockstep)";
constexpr char kLowFaults[] = "faults, low level only";
constexpr char kOutputs[] = "outputs";

void add_level_options(CLI::App& sub, EmulateOptions& o) {
  sub.add_option_function<std::string>(
         "--level",
         [&o](const std::string& v) {
           if (v != "low" && v != "high") refuse("--level: expected low or high, got '" + v + "'");
           o.high = v == "high";
         },
         "low (default): the low-level motor board, 614-byte LowCmd in, 807-byte LowState out "
         "(docs/go1-protocol.md), port 8007; high: the high level (sport mode), 129-byte HighCmd in, "
         "1087-byte HighState out (\"encrypted\" CRC), port 8082: a stand-in (below)")
      ->type_name("low|high")
      ->group(kLevel);
  sub.add_option_function<std::string>(
         "--state-rate",
         [&o](const std::string& v) {
           o.state_rate = cli::number("--state-rate", v);
           if (o.state_rate <= 0.0 || o.state_rate > 1000.0)
             refuse("--state-rate: expected a rate in (0, 1000] Hz, got '" + v + "'");
         },
         "(high) HighState content refreshed every 1/HZ emulated seconds, the same bytes sent in between "
         "(default 50: a Go1's HighState is fresh at ~50 Hz)")
      ->type_name("HZ")
      ->group(kLevel);
  sub.add_flag("--ideal-sensors", o.ideal_sensors,
               "(high) the simulator's exact sensors instead of the Go1 sensor model (config sensors: "
               "section, its figures and sensors.seed)")
      ->group(kLevel);
}

void add_clock_options(CLI::App& sub, EmulateOptions& o) {
  sub.add_flag("--lockstep", o.lockstep,
               "one control period (1 ms) of physics per valid command received, then the reply; "
               "deterministic (for CI)")
      ->group(kClock);
  sub.add_option_function<std::string>(
         "--steps-per-command",
         [&o](const std::string& v) {
           const double n = cli::number("--steps-per-command", v);
           if (n != std::floor(n) || n < 1 || n > 10) refuse("--steps-per-command: expected 1..10");
           o.serve.steps_per_command = static_cast<int>(n);
         },
         "(lockstep) N periods of physics per command, then one reply: 2 for a client at 500 Hz "
         "(quadctl go1-low --rate 500, go1-high); default 1")
      ->type_name("N")
      ->group(kClock);
  sub.add_flag("--realtime", o.realtime,
               "its own 1 kHz clock; each tick applies the newest valid command queued, steps and sends the "
               "state to the last sender; the last command is held")
      ->group(kClock);
  sub.add_option_function<std::string>(
         "--command-timeout",
         [&o](const std::string& v) {
           o.command_timeout = cli::number("--command-timeout", v);
           if (o.command_timeout <= 0.0) refuse("--command-timeout must be > 0 s");
         },
         "(realtime, low) damping on every motor once no valid command came for S seconds; default: hold "
         "the last command forever (the real boards' behaviour is undocumented, docs/go1-protocol.md §16)")
      ->type_name("S")
      ->group(kClock);
}

void add_robot_options(CLI::App& sub, EmulateOptions& o) {
  cli::add_text(sub, "--config", o.config, "FILE",
                "run configuration (default: models/go1/quadctl.yaml): the MuJoCo scene")
      ->group(kRobot);
  cli::add_each(
      sub, "--set", [&o](const std::string& v) { o.sets.push_back(v); }, "KEY=VALUE",
      "override one config key (repeatable)")
      ->group(kRobot);
  sub.add_flag("--standing", o.standing,
               "(low) start standing (the scene's home keyframe); default lying on the floor")
      ->group(kRobot);
  sub.add_flag("--suspended", o.suspended, "trunk held in the air (hung robot)")->group(kRobot);
  cli::add_value(sub, "--suspended-height", o.suspended_height, cli::suspended_height, "M",
                 "trunk height when suspended [m] (default 0.6)")
      ->group(kRobot);
  cli::add_number(sub, "--physics-dt", o.physics_dt, "S",
                  "MuJoCo step (default: the model's, 0.0005); must divide 0.001")
      ->group(kRobot);
}

void add_network_options(CLI::App& sub, EmulateOptions& o) {
  cli::add_value(
      sub, "--port", o.port, [](auto& n, auto& t) { return integer(n, t, 1, 65535); }, "P",
      "UDP port to listen on (default 8007 low, 8082 high: the Go1's)")
      ->group(kNetwork);
  cli::add_text(
      sub, "--bind-ip", o.bind_ip, "A",
      "address to bind (default 127.0.0.1); anything but 127.0.0.0/8 is refused without --allow-network")
      ->group(kNetwork);
  sub.add_flag("--allow-network", o.allow_network,
               "allow a non-loopback address (refused when QUADCTL_TEST or CI is set)")
      ->group(kNetwork);
}

void add_fault_options(CLI::App& sub, EmulateOptions& o) {
  Go1EmulatorFaults& f = o.faults;
  cli::add_value(sub, "--seed", f.seed, seed, "N", "random seed (default 1)")->group(kFaults);
  cli::add_value(sub, "--loss", f.loss, probability, "P", "drop each reply with probability P")
      ->group(kFaults);
  sub.add_option_function<std::string>(
         "--burst-loss",
         [&f](const std::string& v) {
           const auto [t, n] = cli::two_parts("--burst-loss", v, ':', "T:N");
           f.burst_loss_time = time_value("--burst-loss", t);
           f.burst_loss_count = static_cast<int>(integer("--burst-loss", n, 0, 1000000000));
         },
         "from time T drop N consecutive replies")
      ->type_name("T:N")
      ->group(kFaults);
  cli::add_value(
      sub, "--delay", f.delay_ticks,
      [](auto& n, auto& t) { return integer(n, t, 0, Go1Emulator::kMaxDelayTicks); }, "K",
      "send every reply K ticks late (0..1000)")
      ->group(kFaults);
  cli::add_value(sub, "--corrupt", f.corrupt, probability, "P",
                 "flip one byte of a reply's CRC-covered range with probability P")
      ->group(kFaults);
  cli::add_value(sub, "--silence-after", f.silence_after, time_value, "T",
                 "no replies from time T on (commands still applied and recorded)")
      ->group(kFaults);
  // the low level's own
  cli::add_value(sub, "--reorder", f.reorder, probability, "P",
                 "swap a reply with the next one with probability P")
      ->group(kLowFaults);
  cli::add_each(
      sub, "--overheat",
      [&f](const std::string& v) {
        const auto [j, t] = cli::two_parts("--overheat", v, '@', "J@T");
        Go1EmulatorFaults::Overheat oh;
        oh.joint = joint("--overheat", j);
        oh.time = time_value("--overheat", t);
        f.overheat.push_back(oh);
      },
      "J@T", "from time T motor J (0..11) reports mode 0x08 and applies no torque (repeatable)")
      ->group(kLowFaults);
  cli::add_value(sub, "--power-cut", f.power_cut_time, time_value, "T",
                 "from time T every motor applies no torque (limp legs) and reports 0x00")
      ->group(kLowFaults);
  sub.add_flag("--no-foot-sensors", f.no_foot_sensors, "footForce all 0 (a Go1 Air)")->group(kLowFaults);
  cli::add_value(sub, "--imu-bias", f.imu_bias, imu_bias, "GX,GY,GZ", "added to the gyroscope [rad/s]")
      ->group(kLowFaults);
  cli::add_each(
      sub, "--joint-offset",
      [&f](const std::string& v) {
        const auto [j, rad] = cli::two_parts("--joint-offset", v, ':', "J:RAD");
        const int k = joint("--joint-offset", j);
        f.joint_offset[k] += cli::number("--joint-offset", rad);
      },
      "J:RAD", "added to motor J's measured q (repeatable)")
      ->group(kLowFaults);
}

void add_output_options(CLI::App& sub, EmulateOptions& o) {
  cli::add_text(sub, "--record", o.record, "FILE",
                "(low) JSON lines: every valid command, bad packet and fault (the oracle)")
      ->group(kOutputs);
  sub.add_flag("--record-states", o.record_states, "(low) also every LowState sent")->group(kOutputs);
  cli::add_text(sub, "--summary", o.summary, "FILE", "the end-of-run summary as JSON (also printed)")
      ->group(kOutputs);
  cli::add_text(sub, "--lcm-url", o.lcm_url, "URL",
                "LCM provider for ground truth on GO1_EMULATOR_TRUTH (robot_state_t) (default "
                "udpm://239.255.76.67:7667?ttl=0)")
      ->group(kOutputs);
  sub.add_flag("--no-lcm", o.no_lcm, "no ground truth publisher")->group(kOutputs);
  cli::add_value(sub, "--duration", o.serve.duration, cli::duration, "S",
                 "emulated seconds to run (default 0 = until SIGINT/SIGTERM/SIGHUP)")
      ->group(kOutputs);
  sub.add_flag("--quiet", o.quiet, "no start-up line")->group(kOutputs);
}

template <std::size_t N>
bool listed(const char* const (&names)[N], const std::string& name) {
  return std::find(std::begin(names), std::end(names), name) != std::end(names);
}

// After parsing: the checks across options (the first option given is the one named).
void finish_options(const CLI::App& sub, EmulateOptions& o) {
  if (o.lockstep && o.realtime) refuse("--lockstep and --realtime exclude each other");
  if (!o.lockstep && !o.realtime) refuse("choose a clock: --lockstep or --realtime");
  o.serve.realtime = o.realtime;
  std::string low_only, high_only;
  for (const CLI::Option* opt : sub.parse_order()) {
    const std::string name = opt->get_name();
    if (low_only.empty() && listed(kLowOnly, name)) low_only = name;
    if (high_only.empty() && listed(kHighOnly, name)) high_only = name;
  }
  if (o.high) {
    if (!low_only.empty())
      refuse(low_only +
             " is a low-level option, not implemented for --level high (the high level takes --seed, --loss, "
             "--burst-loss, --delay, --corrupt, --silence-after, --state-rate, --ideal-sensors)");
    if (sub.count("--port") == 0) o.port = 8082;  // the sport mode's port
  } else if (!high_only.empty()) {
    refuse(high_only + " needs --level high");
  }
  if (o.command_timeout > 0.0 && o.lockstep)
    refuse("--command-timeout needs --realtime (with --lockstep time only moves with commands)");
  if (o.record_states && o.record.empty()) refuse("--record-states needs --record FILE");
  if (!o.record.empty() && !o.summary.empty() && cli::same_file(o.record, o.summary))
    refuse("--record and --summary name the same file ('" + o.record + "', '" + o.summary + "')");
  if (const std::string problem = bind_address_problem(o.bind_ip, o.allow_network); !problem.empty())
    refuse(problem);
}

// ---- the run ------------------------------------------------------------------------------------

// The ground truth and the clock around `emu` on the bound socket `fd` (closed after), until a
// signal or the duration; `announce` prints the start-up line.
template <class Emulator, class Announce>
EmulatorRun serve_emulator(const EmulateOptions& o, Emulator& emu, int fd, Announce announce) {
  std::unique_ptr<TruthPublisher> truth;
  if (!o.no_lcm) truth = std::make_unique<TruthPublisher>(o.lcm_url);
  if (!o.quiet) announce();
  EmulatorRun run;
  run.realtime = o.realtime;
  serve(fd, emu, o.serve, truth.get(), stop_flag(), run.serve);
  close(fd);
  if (truth) {
    truth->stop();
    run.truth_published = truth->published();
    run.truth_dropped = truth->dropped();
  }
  return run;
}

// The summary printed and, with --summary, written as JSON; 1 when it could not be written.
template <class Emulator>
int write_summaries(const EmulateOptions& o, const Emulator& emu, const EmulatorRun& run) {
  print_emulator_summary(emu, run);
  std::fflush(stdout);
  if (o.summary.empty() || write_json_file(o.summary, emulator_summary_json(emu, run))) return 0;
  std::fprintf(stderr, "quadctl emulate-go1: cannot write the summary '%s'\n", o.summary.c_str());
  return 1;
}

void set_scene(MujocoBackendOptions& b, const EmulateOptions& o, const QuadctlConfig& config) {
  b.scene_path = config.mjcf_path;
  b.physics_timestep = o.physics_dt;
  b.suspended = o.suspended;
  b.suspended_height = o.suspended_height;
}

int run_high(const EmulateOptions& o, const QuadctlConfig& config) {
  Go1SportModeOptions so;
  set_scene(so.backend, o, config);
  so.backend.initial_pose = InitialPose::Lying;
  so.backend.sensors = config.sensors;  // its figures and seed
  so.backend.sensors.model = o.ideal_sensors ? SensorModelKind::Ideal : SensorModelKind::Go1;
  so.controller = controller_settings(config);
  so.model = config.model;
  so.faults.seed = o.faults.seed;
  so.faults.loss = o.faults.loss;
  so.faults.burst_loss_time = o.faults.burst_loss_time;
  so.faults.burst_loss_count = o.faults.burst_loss_count;
  so.faults.delay_ticks = o.faults.delay_ticks;
  so.faults.corrupt = o.faults.corrupt;
  so.faults.silence_after = o.faults.silence_after;
  so.state_rate = o.state_rate;
  capture_mujoco_warnings();
  Go1SportModeStandIn emu(so);
  check_model_agreement(emu.backend(), *config.model, config.rotor_armature, config.source);
  const int fd = open_udp_socket(o.bind_ip, o.port);
  const EmulatorRun run = serve_emulator(o, emu, fd, [&] {
    std::fprintf(stderr,
                 "quadctl emulate-go1: high level (a stand-in for the sport mode: quadctl's controller), %s, "
                 "listening on %s:%d, lying, sensors %s, HighState at %.4g Hz, seed %llu\n",
                 o.realtime ? "realtime" : "lockstep", o.bind_ip.c_str(), o.port,
                 sensor_model_name(so.backend.sensors.model), o.state_rate,
                 (unsigned long long)o.faults.seed);
  });
  const int rc = emu.backend().diverged() ? 1 : 0;
  const int wrc = write_summaries(o, emu, run);
  return rc ? rc : wrc;
}

int run_low(const EmulateOptions& o, const QuadctlConfig& config) {
  // The emulator's board reports its own Go1 figures (foot force counts, the fault options); the
  // config's sensor model is not applied to it (yet): refuse rather than ignore it.
  if (config.sensors.model != SensorModelKind::Ideal)
    refuse(std::string("sensors.model=") + sensor_model_name(config.sensors.model) +
           " is not supported by emulate-go1 --level low (its MuJoCo state is read ideal); use ideal "
           "(--level high applies the Go1 sensor model itself)");
  Go1EmulatorOptions eo;
  set_scene(eo.backend, o, config);
  eo.backend.initial_pose = o.standing ? InitialPose::Standing : InitialPose::Lying;
  eo.faults = o.faults;
  eo.command_timeout = o.command_timeout;
  if (!o.record.empty()) {
    eo.record_capacity = o.record_states ? 8192 : 65536;
    eo.record_states = o.record_states;
    eo.record_blocking = o.lockstep;  // the record is the oracle: complete in lockstep
  }
  capture_mujoco_warnings();
  Go1Emulator emu(eo);
  const int fd = open_udp_socket(o.bind_ip, o.port);
  std::unique_ptr<RecordWriter> writer;
  if (!o.record.empty()) writer = std::make_unique<RecordWriter>(o.record, emu.events());
  EmulatorRun run = serve_emulator(o, emu, fd, [&] {
    std::fprintf(stderr, "quadctl emulate-go1: %s, listening on %s:%d, %s%s, seed %llu\n",
                 o.realtime ? "realtime" : "lockstep", o.bind_ip.c_str(), o.port,
                 initial_pose_name(eo.backend.initial_pose), o.suspended ? " (suspended)" : "",
                 (unsigned long long)o.faults.seed);
  });
  int rc = emu.backend().diverged() ? 1 : 0;
  if (writer) {
    if (!writer->finish()) {
      std::fprintf(stderr, "quadctl emulate-go1: cannot write the record '%s'\n", o.record.c_str());
      rc = 1;
    }
    run.record_events = writer->written();
  }
  const int wrc = write_summaries(o, emu, run);
  return rc ? rc : wrc;
}

int run_emulate(const EmulateOptions& o) {
  const QuadctlConfig config = load_config(o.config, o.sets);
  return o.high ? run_high(o, config) : run_low(o, config);
}

}  // namespace

void add_emulate_go1_command(CLI::App& app, CommandRunner& run) {
  auto o = std::make_shared<EmulateOptions>();
  CLI::App* sub = add_subcommand(
      app, "emulate-go1",
      "Answers on UDP as the Go1 does, with the Go1 simulated in MuJoCo: the low-level motor board, or "
      "the sport mode's stand-in (--level high). For testing quadctl go1-low, go1-high and Unitree's SDK "
      "on loopback, inside a private network namespace (docs/go1-emulator.md). A clock is required: "
      "--lockstep or --realtime.");
  // A fixture, not a controller: another command's option is not pointed here (cli.cpp, home_of).
  sub->group("Test fixtures");
  sub->footer(
      "The high level (--level high) is a STAND-IN, NOT UNITREE'S GAIT: quadctl's own controller walks "
      "the robot (HighCmd mode 0/1/6/8 stand, 2 trot at velocity/yawSpeed within the config's "
      "safety.max_velocity, 2 with gaitType 0 stand, 5 lie down, 7 damping; 3, 4, 9+ ignored; euler, "
      "bodyHeight and footRaiseHeight are not applied). It stands up at the first HighCmd (unless mode 5 "
      "or 7). HighState.position is the controller's estimator (odometry that drifts: the Go1 sensor "
      "model feeds it).");
  add_level_options(*sub, *o);
  add_clock_options(*sub, *o);
  add_robot_options(*sub, *o);
  add_network_options(*sub, *o);
  add_fault_options(*sub, *o);
  add_output_options(*sub, *o);
  sub->callback([o, sub, &run] {
    finish_options(*sub, *o);
    run = [o] { return run_emulate(*o); };
  });
}

}  // namespace quadctl
