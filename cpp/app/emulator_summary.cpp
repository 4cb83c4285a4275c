#include "app/emulator_summary.hpp"

#include <cstdio>

#include "control/quadruped_controller.hpp"

namespace quadctl {

namespace {

using json = nlohmann::ordered_json;
using ull = unsigned long long;

const char* clock_name(const EmulatorRun& run) { return run.realtime ? "realtime" : "lockstep"; }

// Valid commands per wall second after the first (the first starts the clock).
double commands_per_second(uint64_t commands, const ServeStats& s) {
  const double active = s.active_time();
  return active > 0 ? static_cast<double>(commands - 1) / active : 0.0;
}

json bad_packets(const std::array<uint64_t, 5>& b) {
  return {{"short", b[1]}, {"bad_head", b[2]}, {"bad_level", b[3]}, {"bad_crc", b[4]}};
}

// The replies and their faults, the same keys at both levels (Go1EmulatorStats, Go1SportModeStats).
template <class Stats>
void add_replies(json& j, const Stats& s, const ServeStats& rs) {
  j["replies_built"] = s.replies_built;
  j["replies_sent"] = rs.replies_sent;
  j["send_errors"] = rs.send_errors;
  j["dropped_loss"] = s.dropped_loss;
  j["dropped_burst"] = s.dropped_burst;
  j["dropped_silence"] = s.dropped_silence;
  j["corrupted"] = s.corrupted;
  j["delayed"] = s.delayed;
}

void print_emulated(double time, uint32_t tick, const ServeStats& rs, uint64_t steps) {
  std::printf("  emulated %.3f s (tick %u) in %.3f s wall; %llu steps\n", time, tick, rs.wall_time,
              ull(steps));
}

// "(x, y, z) m, orientation (w, x, y, z)" of the trunk (ground truth), the summary's last line.
void print_trunk(const RobotState& st) {
  const Eigen::Vector3d& p = st.base_position;
  const Eigen::Quaterniond& q = st.base_orientation;
  std::printf("(%.4f, %.4f, %.4f) m, orientation (w %.4f, x %.4f, y %.4f, z %.4f)\n", p.x(), p.y(), p.z(),
              q.w(), q.x(), q.y(), q.z());
}

void print_bad_packets(const std::array<uint64_t, 5>& b) {
  std::printf("  bad packets: %llu short, %llu bad head, %llu bad level, %llu bad CRC\n", ull(b[1]),
              ull(b[2]), ull(b[3]), ull(b[4]));
}

// The clock's figures, the same keys at both levels.
void add_clock(json& j, double time, uint32_t tick, double cps, const ServeStats& s) {
  j["final_time"] = time;
  j["tick"] = tick;
  j["wall_time"] = s.wall_time;
  j["commands_per_second"] = cps;
  j["missed_ticks"] = s.missed_ticks;
  j["worst_period_error"] = s.worst_period_error;
  j["mean_period_error"] = s.mean_period_error();
}

// The trunk's ground truth: the last keys at both levels.
void add_trunk(json& j, const RobotState& st) {
  const Eigen::Vector3d& p = st.base_position;
  const Eigen::Quaterniond& q = st.base_orientation;
  j["trunk_position"] = {p.x(), p.y(), p.z()};
  j["trunk_orientation"] = {q.w(), q.x(), q.y(), q.z()};
}

}  // namespace

// ---- the low level ----------------------------------------------------------------------------------

void print_emulator_summary(const Go1Emulator& emu, const EmulatorRun& run) {
  const Go1EmulatorStats& s = emu.stats();
  const ServeStats& rs = run.serve;
  std::printf("quadctl emulate-go1 summary (%s)\n", clock_name(run));
  print_emulated(emu.time(), emu.tick(), rs, s.steps);
  std::printf(
      "  commands: %llu received, %llu applied (%.0f per wall second after the first); %llu motor commands "
      "with an unknown mode (damped); %llu rejected by the backend\n",
      ull(s.commands_received), ull(s.commands_applied), commands_per_second(s.commands_applied, rs),
      ull(s.unknown_mode), ull(s.backend_rejected));
  print_bad_packets(s.bad_packets);
  std::printf(
      "  replies: %llu built, %llu sent (%llu send errors); dropped %llu loss, %llu burst, %llu silence; "
      "%llu corrupted, %llu delayed, %llu reordered\n",
      ull(s.replies_built), ull(rs.replies_sent), ull(rs.send_errors), ull(s.dropped_loss),
      ull(s.dropped_burst), ull(s.dropped_silence), ull(s.corrupted), ull(s.delayed), ull(s.reordered));
  if (run.realtime)
    std::printf(
        "  clock: worst period error %.1f us, mean %.1f us, %llu ticks missed; %llu command timeouts\n",
        rs.worst_period_error * 1e6, rs.mean_period_error() * 1e6, ull(rs.missed_ticks), ull(s.timeouts));
  std::printf("  record: %llu events written, %llu dropped; truth: %llu published, %llu dropped\n",
              ull(run.record_events), ull(s.record_dropped), ull(run.truth_published),
              ull(run.truth_dropped));
  std::printf("  trunk at ");
  print_trunk(emu.robot_state());
}

json emulator_summary_json(const Go1Emulator& emu, const EmulatorRun& run) {
  const Go1EmulatorStats& s = emu.stats();
  json j;
  j["clock"] = clock_name(run);
  j["datagrams"] = s.datagrams;
  j["commands_received"] = s.commands_received;
  j["commands_applied"] = s.commands_applied;
  j["bad_packets"] = bad_packets(s.bad_packets);
  j["unknown_mode"] = s.unknown_mode;
  j["backend_rejected"] = s.backend_rejected;
  j["steps"] = s.steps;
  add_replies(j, s, run.serve);
  j["reordered"] = s.reordered;
  j["command_timeouts"] = s.timeouts;
  j["record_events"] = run.record_events;
  j["record_dropped"] = s.record_dropped;
  j["truth_published"] = run.truth_published;
  j["truth_dropped"] = run.truth_dropped;
  add_clock(j, emu.time(), emu.tick(), commands_per_second(s.commands_applied, run.serve), run.serve);
  add_trunk(j, emu.robot_state());
  return j;
}

// ---- the high level: the sport mode's stand-in --------------------------------------------------------

namespace {

double high_commands_per_second(const Go1SportModeStats& s, const ServeStats& rs) {
  return s.commands > 0 ? commands_per_second(s.commands, rs) : 0.0;
}

}  // namespace

void print_emulator_summary(const Go1SportModeStandIn& emu, const EmulatorRun& run) {
  const Go1SportModeStats& s = emu.stats();
  const ServeStats& rs = run.serve;
  const Go1HighState& h = emu.current_high_state();
  std::printf("quadctl emulate-go1 summary (high level, %s; a stand-in for the sport mode)\n",
              clock_name(run));
  print_emulated(emu.time(), emu.tick(), rs, s.steps);
  std::printf(
      "  HighCmds: %llu valid (%.0f per wall second after the first), %llu with an ignored mode, %llu with a "
      "non-finite velocity; %llu mode requests to the controller, %llu controller events\n",
      ull(s.commands), high_commands_per_second(s, rs), ull(s.ignored_modes), ull(s.nonfinite_velocity),
      ull(s.mode_requests), ull(s.controller_events));
  print_bad_packets(s.bad_packets);
  std::printf("  HighState: %llu refreshes at %.4g Hz; replies %llu built, %llu sent (%llu send errors); "
              "dropped %llu "
              "loss, %llu burst, %llu silence; %llu corrupted, %llu delayed\n",
              ull(s.state_refreshes), emu.options().state_rate, ull(s.replies_built), ull(rs.replies_sent),
              ull(rs.send_errors), ull(s.dropped_loss), ull(s.dropped_burst), ull(s.dropped_silence),
              ull(s.corrupted), ull(s.delayed));
  if (run.realtime)
    std::printf("  clock: worst period error %.1f us, mean %.1f us, %llu ticks missed\n",
                rs.worst_period_error * 1e6, rs.mean_period_error() * 1e6, ull(rs.missed_ticks));
  std::printf("  truth: %llu published, %llu dropped; controller %s (reported mode %u), sensors %s\n",
              ull(run.truth_published), ull(run.truth_dropped), control_mode_name(emu.controller().mode()),
              emu.reported_mode(), sensor_model_name(emu.options().backend.sensors.model));
  std::printf("  odometry at (%.4f, %.4f, %.4f) m; trunk (ground truth) at ",
              static_cast<double>(h.position[0]), static_cast<double>(h.position[1]),
              static_cast<double>(h.position[2]));
  print_trunk(emu.robot_state());
}

json emulator_summary_json(const Go1SportModeStandIn& emu, const EmulatorRun& run) {
  const Go1SportModeStats& s = emu.stats();
  const Go1HighState& h = emu.current_high_state();
  json j;
  j["level"] = "high";
  j["clock"] = clock_name(run);
  j["datagrams"] = s.datagrams;
  j["commands"] = s.commands;
  j["bad_packets"] = bad_packets(s.bad_packets);
  j["ignored_modes"] = s.ignored_modes;
  j["nonfinite_velocity"] = s.nonfinite_velocity;
  j["mode_requests"] = s.mode_requests;
  j["controller_events"] = s.controller_events;
  j["steps"] = s.steps;
  j["state_refreshes"] = s.state_refreshes;
  j["state_rate"] = emu.options().state_rate;
  add_replies(j, s, run.serve);
  j["truth_published"] = run.truth_published;
  j["truth_dropped"] = run.truth_dropped;
  add_clock(j, emu.time(), emu.tick(), high_commands_per_second(s, run.serve), run.serve);
  j["controller_mode"] = control_mode_name(emu.controller().mode());
  j["reported_mode"] = emu.reported_mode();
  j["sensors"] = sensor_model_name(emu.options().backend.sensors.model);
  j["odometry_position"] = {static_cast<double>(h.position[0]), static_cast<double>(h.position[1]),
                            static_cast<double>(h.position[2])};
  add_trunk(j, emu.robot_state());
  return j;
}

}  // namespace quadctl
