// replay_controller: the robot states of a quadctl LCM log (QUADCTL_ROBOT_STATE), replayed through
// the controller step alone, with the run's options; nothing else runs (no backend, no physics, no
// LCM, no threads). What it answers: does this build's controller, given exactly the inputs the
// logged run's controller got, give exactly its outputs? Between two machines (x86_64 and aarch64,
// tools/cross-arm64.sh) that is the question of bit equality, without a second physics engine in
// the way.
//
//   replay_controller LOG [--robot] [--period S] [--commands-out FILE] [--reference FILE] [--max-diff X]
//                     [--log-out FILE] [RUN OPTIONS of the logged run: --gait, --set, --start, --velocity,
//                     --at, ...]
//
// Each tick: the logged robot state (the one before the tick's controller_state_t), the run's
// command (no LCM: the --at schedule merged as the loop merges it), time = tick x period, one
// controller step. Compared with the log: the tick's controller_state_t as the replay's telemetry
// encodes it, byte for byte (the loop's own fields compute_time, period_error, overruns and the
// instance taken from the log), and the max |difference| of the motor command's fields. With
// --commands-out the replay's motor commands are written (per tick: the tick, the damping flag,
// then q, dq, kp, kd, tau of the 12 motors, as doubles in this machine's byte order); --reference
// compares them with such a file written elsewhere (another machine's replay of the same log).
// Exit 0 when everything compared is equal bit for bit (or, with --max-diff X, when no command field
// differs by more than X), 1 otherwise, 2 for a bad command line or log. The logged run must be one without
// LCM commands (--no-lcm) and, for a robot (--robot: go1-low's settings), without stale ticks (their `fresh`
// flag is not logged).
#include <lcm/lcm-cpp.hpp>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "app/commands/commands.hpp"
#include "app/config.hpp"
#include "app/loop_parts.hpp"
#include "app/run_controller.hpp"
#include "app/run_options.hpp"
#include "comm/channels.hpp"
#include "comm/lcm_messages.hpp"
#include "control/quadruped_controller.hpp"
#include "quadctl_lcm/controller_state_t.hpp"
#include "quadctl_lcm/robot_state_t.hpp"

namespace {

using namespace quadctl;
namespace lcmt = quadctl_lcm;

// One tick of the replay's motor commands, as --commands-out writes it.
struct CommandRecord {
  double tick = 0, damping = 0;
  double q[kNumJoints], dq[kNumJoints], kp[kNumJoints], kd[kNumJoints], tau[kNumJoints];
};

CommandRecord record_of(long tick, const MotorCommands& c) {
  CommandRecord r;
  r.tick = static_cast<double>(tick);
  r.damping = c.damping ? 1.0 : 0.0;
  for (int j = 0; j < kNumJoints; ++j) {
    r.q[j] = c.joint[j].q;
    r.dq[j] = c.joint[j].dq;
    r.kp[j] = c.joint[j].kp;
    r.kd[j] = c.joint[j].kd;
    r.tau[j] = c.joint[j].tau;
  }
  return r;
}

// The largest |a - b| of one field over the run, where it was, and how many ticks differ.
struct FieldDiff {
  const char* name;
  double max = 0.0, rel = 0.0;  // rel: max |a - b| / max(|a|, |b|)
  long at_tick = -1, ticks = 0;
  void add(long tick, const double* a, const double* b, int n) {
    bool differs = false;
    for (int i = 0; i < n; ++i) {
      if (std::memcmp(&a[i], &b[i], sizeof(double)) == 0) continue;
      differs = true;
      const double d = std::abs(a[i] - b[i]);
      if (!(d <= max)) {  // NaN counts as the largest
        max = d;
        at_tick = tick;
      }
      const double scale = std::max(std::abs(a[i]), std::abs(b[i]));
      if (scale > 0 && d / scale > rel) rel = d / scale;
    }
    if (differs) ++ticks;
  }
  void print(const char* indent) const {
    if (ticks == 0) std::printf("%s%-8s equal\n", indent, name);
    else
      std::printf("%s%-8s %ld ticks differ, max |diff| %.3g (relative %.3g) at tick %ld\n", indent, name,
                  ticks, max, rel, at_tick);
  }
};

struct Options {
  std::string log, commands_out, reference, log_out;
  bool robot = false;
  double period = 0.001;
  double max_diff = -1.0;  // < 0: bit for bit
};

int replay(const Options& opt, const RunOptions& ro) {
  const QuadctlConfig config = load_run_config(ro);
  const ControllerSettings settings = run_settings(ro, config);
  QuadrupedController controller(*config.model, settings);
  ModeSchedule schedule(ro.schedule);

  lcm::LogFile log(opt.log, "r");
  if (!log.good()) cli::refuse("cannot read the log '" + opt.log + "'");
  std::vector<CommandRecord> reference;
  if (!opt.reference.empty()) {
    std::ifstream f(opt.reference, std::ios::binary);
    if (!f) cli::refuse("cannot read --reference '" + opt.reference + "'");
    for (CommandRecord r; f.read(reinterpret_cast<char*>(&r), sizeof r);) reference.push_back(r);
  }
  std::unique_ptr<lcm::LogFile> log_out;
  if (!opt.log_out.empty()) {
    log_out = std::make_unique<lcm::LogFile>(opt.log_out, "w");
    if (!log_out->good()) cli::refuse("cannot write --log-out '" + opt.log_out + "'");
  }
  std::FILE* out_file = nullptr;
  if (!opt.commands_out.empty() && !(out_file = std::fopen(opt.commands_out.c_str(), "wb")))
    cli::refuse("cannot write --commands-out '" + opt.commands_out + "'");

  FieldDiff log_diff[] = {{"q_des"}, {"qd_des"}, {"kp"}, {"kd"}, {"tau_ff"}, {"tau_fb"}, {"tau_cmd"}};
  FieldDiff ref_diff[] = {{"q"}, {"dq"}, {"kp"}, {"kd"}, {"tau"}, {"damping"}};
  CommandState command;
  ControllerOutput out;
  lcmt::robot_state_t rs;
  lcmt::controller_state_t logged, mine;
  bool have_state = false;
  long ticks = 0, telemetry_equal = 0, first_unequal = -1, ref_compared = 0, ref_equal = 0;
  std::map<std::string, long> modes;
  std::vector<uint8_t> a, b;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == channels::kRobotState) {
      if (rs.decode(e->data, 0, e->datalen) < 0) cli::refuse("a robot_state_t of the log does not decode");
      have_state = true;
      continue;
    }
    if (e->channel != channels::kControllerState) continue;
    if (logged.decode(e->data, 0, e->datalen) < 0)
      cli::refuse("a controller_state_t of the log does not decode");
    if (logged.tick != ticks)
      cli::refuse("the log's ticks are not consecutive (tick " + std::to_string(logged.tick) + " where " +
                  std::to_string(ticks) + " was expected: messages dropped?)");
    if (!have_state) cli::refuse("no robot state before tick " + std::to_string(ticks));
    have_state = false;

    const double now = static_cast<double>(ticks) * opt.period;  // the loop's clock: tick x period
    schedule.merge(command, now);
    controller.step(robot_state_from_message(rs), command, now, out);
    ++modes[control_mode_name(out.telemetry.mode)];

    // the telemetry as the log would hold it: the loop's fields from the log
    to_message(out.telemetry, mine);
    mine.compute_time = logged.compute_time;
    mine.period_error = logged.period_error;
    mine.overruns = logged.overruns;
    mine.instance = logged.instance;
    a.resize(logged.getEncodedSize());
    b.resize(mine.getEncodedSize());
    logged.encode(a.data(), 0, static_cast<int>(a.size()));
    mine.encode(b.data(), 0, static_cast<int>(b.size()));
    if (log_out) {
      lcm::LogEvent le;
      le.eventnum = ticks;
      le.timestamp = e->timestamp;
      le.channel = channels::kControllerState;
      le.datalen = static_cast<int32_t>(b.size());
      le.data = b.data();
      log_out->writeEvent(&le);
    }
    if (a == b) ++telemetry_equal;
    else if (first_unequal < 0) first_unequal = ticks;
    log_diff[0].add(ticks, logged.q_des, mine.q_des, kNumJoints);
    log_diff[1].add(ticks, logged.qd_des, mine.qd_des, kNumJoints);
    log_diff[2].add(ticks, logged.kp, mine.kp, kNumJoints);
    log_diff[3].add(ticks, logged.kd, mine.kd, kNumJoints);
    log_diff[4].add(ticks, logged.tau_ff, mine.tau_ff, kNumJoints);
    log_diff[5].add(ticks, logged.tau_fb, mine.tau_fb, kNumJoints);
    log_diff[6].add(ticks, logged.tau_cmd, mine.tau_cmd, kNumJoints);

    const CommandRecord r = record_of(ticks, out.commands);
    if (out_file) std::fwrite(&r, sizeof r, 1, out_file);
    if (static_cast<std::size_t>(ticks) < reference.size()) {
      const CommandRecord& x = reference[ticks];
      ++ref_compared;
      if (std::memcmp(&x, &r, sizeof r) == 0) ++ref_equal;
      ref_diff[0].add(ticks, x.q, r.q, kNumJoints);
      ref_diff[1].add(ticks, x.dq, r.dq, kNumJoints);
      ref_diff[2].add(ticks, x.kp, r.kp, kNumJoints);
      ref_diff[3].add(ticks, x.kd, r.kd, kNumJoints);
      ref_diff[4].add(ticks, x.tau, r.tau, kNumJoints);
      ref_diff[5].add(ticks, &x.damping, &r.damping, 1);
    }
    ++ticks;
  }
  if (out_file && std::fclose(out_file) != 0)
    cli::refuse("cannot write --commands-out '" + opt.commands_out + "'");
  if (ticks == 0)
    cli::refuse("the log '" + opt.log + "' has no controller_state_t (QUADCTL_CONTROLLER_STATE)");

  std::printf("replay_controller: %ld ticks of %s replayed (", ticks, opt.log.c_str());
  const char* sep = "";
  for (const auto& [mode, n] : modes) {
    std::printf("%s%s %ld", sep, mode.c_str(), n);
    sep = ", ";
  }
  std::printf(")\n  telemetry against the log: %ld of %ld ticks equal byte for byte", telemetry_equal, ticks);
  if (first_unequal >= 0) std::printf(" (the first other at tick %ld)", first_unequal);
  std::printf("\n");
  for (const FieldDiff& d : log_diff) d.print("    ");
  double largest = 0.0;
  for (const FieldDiff& d : log_diff) largest = std::max(largest, d.max);
  bool equal = telemetry_equal == ticks;
  if (!opt.reference.empty()) {
    std::printf("  motor commands against %s: %ld of %ld ticks equal bit for bit\n", opt.reference.c_str(),
                ref_equal, ref_compared);
    for (const FieldDiff& d : ref_diff) d.print("    ");
    if (static_cast<std::size_t>(ticks) != reference.size())
      std::printf("    the reference has %zu ticks, the replay %ld\n", reference.size(), ticks);
    for (const FieldDiff& d : ref_diff) largest = std::max(largest, d.max);
    equal = equal && ref_equal == ticks;
    if (reference.size() != static_cast<std::size_t>(ticks)) largest = INFINITY;
  }
  if (equal) {
    std::printf("  equal: bit for bit\n");
    return 0;
  }
  if (opt.max_diff >= 0 && largest <= opt.max_diff) {
    std::printf("  not bit for bit; the largest difference %.3g is within --max-diff %.3g\n", largest,
                opt.max_diff);
    return 0;
  }
  std::printf("  DIFFERENT: the largest difference %.3g%s\n", largest,
              opt.max_diff >= 0 ? " exceeds --max-diff" : "");
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  // --robot (go1-low's defaults and settings) must be known before the run options are declared
  Options opt;
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--robot") == 0) opt.robot = true;
  RunOptions ro = default_run_options(opt.robot ? "go1-low" : "sim", opt.robot);
  CLI::App app(
      "The robot states of a quadctl LCM log replayed through the controller step alone; its telemetry "
      "and motor commands compared with the log's, bit for bit (and with --reference, another replay's).",
      "replay_controller");
  app.formatter(help_formatter());
  app.add_option("log", opt.log, "the LCM log of a quadctl run without LCM commands")->required();
  app.add_flag("--robot", opt.robot,
               "the run was go1-low's (its settings: start passive, pose from the estimator)");
  cli::add_number(app, "--period", opt.period, "S", "the control period of the run [s] (default 0.001)");
  cli::add_number(
      app, "--max-diff", opt.max_diff, "X",
      "pass when no compared command field differs by more than X (absolute; default: bit for bit)");
  cli::add_text(app, "--commands-out", opt.commands_out, "FILE", "write the replay's motor commands");
  cli::add_text(app, "--log-out", opt.log_out, "FILE",
                "write the replay's telemetry (controller_state_t) as an LCM log, one message a tick");
  cli::add_text(app, "--reference", opt.reference, "FILE",
                "compare the motor commands with another replay's --commands-out");
  add_run_options(app, ro);
  if (const int rc = cli::parse(app, argc, argv); rc >= 0) return rc;
  return cli::run_command([&] {
    finish_run_options(app, ro);
    return replay(opt, ro);
  });
}
