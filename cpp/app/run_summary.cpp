#include "app/run_summary.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace quadctl {

namespace {

using json = nlohmann::ordered_json;

json number_or_null(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// "ground truth", "odometry" or "estimate" (`sep`: the separator of "ground truth").
std::string metrics_pose(const RunSummary& s, const char* sep) {
  if (s.stats->metrics_from_ground_truth) return std::string("ground") + sep + "truth";
  return s.pose == "odometry" ? "odometry" : "estimate";
}

// A summary path that exists and is not a regular file (a device, a pipe: /dev/full, /dev/stdout)
// is written in place; anything else is replaced by renaming a temporary file.
bool written_in_place(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  return std::filesystem::exists(status) && !std::filesystem::is_regular_file(status);
}

bool write_json(std::ostream& out, const json& j) {
  out << j.dump(2) << "\n";
  out.flush();
  return static_cast<bool>(out);
}

}  // namespace

void print_summary(const RunSummary& s) {
  const ControlLoopStats& st = *s.stats;
  const LcmBridgeStats& lcm = s.lcm;
  const double sim_time = st.ticks * s.dt, wall = st.wall_time;
  const TickTimeHistogram& h = st.compute_times;
  const double displacement = st.displacement();
  std::printf("quadctl %s summary\n", s.command.c_str());
  std::printf("  simulated %.3f s in %.3f s wall (%.1fx real time), %ld ticks\n", sim_time, wall,
              wall > 0 ? sim_time / wall : 0.0, st.ticks);
  std::printf("  final mode %s, falls %ld, status events %ld\n", control_mode_name(s.final_mode), st.falls,
              st.events);
  std::printf("  largest |roll| %.3f rad, |pitch| %.3f rad%s", st.max_roll, st.max_pitch,
              std::isfinite(st.first_fall_time) ? "" : "\n");
  if (std::isfinite(st.first_fall_time))
    std::printf(" (before the first fall, at %.3f s)\n", st.first_fall_time);
  if (st.pushes_total > 0)
    std::printf("  pushes: %ld handed to the backend, %ld refused\n", st.pushes_total, st.pushes_refused);
  if (!st.pose_known) {  // no ground truth, and a walking tick without a valid estimate
    std::printf("  walked for %.3f s (distance and path error: the pose estimate was not valid throughout)\n",
                st.walk_time);
  } else {
    std::printf("  walked %.3f m (trunk path, %s) in %.3f s: mean speed %.3f m/s; net displacement %.3f m "
                "(%.3f m/s)\n",
                st.distance, metrics_pose(s, " ").c_str(), st.walk_time,
                st.walk_time > 0 ? st.distance / st.walk_time : 0.0, displacement,
                st.walk_time > 0 ? displacement / st.walk_time : 0.0);
    const double rms = st.rms_path_error(), truth = st.rms_path_error_ground_truth();
    if (!std::isfinite(rms)) std::printf("  RMS path error: no path followed\n");
    else if (s.pose != "ground_truth" && std::isfinite(truth))  // the estimate's, and the truth's
      std::printf(
          "  RMS path error after the first 5 s of walking: %.4f m on the %s, %.4f m against ground truth\n",
          rms, s.pose.c_str(), truth);
    else
      std::printf("  RMS path error after the first 5 s of walking: %.4f m (pose: %s)\n", rms,
                  s.pose.c_str());
  }
  if (st.estimator.ran) {
    const ControlLoopStats::Estimator& e = st.estimator;
    std::printf("  estimator vs ground truth: final drift %.3f m (%.2f %% of the distance walked), final yaw "
                "error %.2f deg, RMS planar velocity error %.3f m/s (walking), max position error %.3f m; "
                "not valid for %.3f s\n",
                e.final_drift, st.distance > 0 ? 100.0 * e.final_drift / st.distance : NAN,
                e.final_yaw_error * 180.0 / M_PI, e.rms_velocity_error(), e.max_position_error,
                e.invalid_time);
  }
  std::printf("  tick compute time (after the first tick): median %.1f us, p99 %.1f us, max %.1f us; "
              "%ld ticks over half a period; overruns %ld\n",
              h.percentile(0.5) * 1e6, h.percentile(0.99) * 1e6, h.max * 1e6, h.over_half_period,
              st.overruns);
  if (s.realtime)
    std::printf(
        "  worst period error %.1f us; %ld ticks missed (resynchronised); tick work (read to physics) "
        "max %.1f us, %ld ticks over a period; worst wake-up lateness %.1f us\n",
        st.worst_period_error * 1e6, st.missed_ticks, st.worst_work * 1e6, st.late_work,
        st.worst_wake_late * 1e6);
  if (st.stale_ticks > 0)
    std::printf("  stale robot states (no fresh state read): %ld ticks\n", st.stale_ticks);
  if (st.has_link) {
    const LinkHealth& l = st.link;
    std::printf(
        "  link: %llu commands sent (%llu send errors); %llu states received, %llu valid; %llu CRC errors, "
        "%llu short, %llu bad, %llu old; %llu ticks without a new state; robot tick gaps %llu (largest "
        "%llu ms); link lost %llu times; latency mean %.1f us, max %.1f us\n",
        (unsigned long long)l.sent, (unsigned long long)l.send_errors, (unsigned long long)l.datagrams,
        (unsigned long long)l.valid, (unsigned long long)l.crc_errors, (unsigned long long)l.short_packets,
        (unsigned long long)l.bad_packets, (unsigned long long)l.old_states,
        (unsigned long long)l.stale_ticks, (unsigned long long)l.tick_gaps,
        (unsigned long long)l.max_tick_gap, (unsigned long long)l.link_lost, l.mean_latency() * 1e6,
        l.latency_max * 1e6);
    std::printf(
        "  safety layer: %llu PowerProtect trips, %llu PositionProtect trips, %llu commands turned into "
        "damping by the backend, %llu command fields clamped to the wire's range\n",
        (unsigned long long)l.power_trips, (unsigned long long)l.position_trips,
        (unsigned long long)l.damping_forced, (unsigned long long)l.clamped);
  }
  std::printf("  allocations in the control loop: %ld over %ld ticks\n", st.allocations, st.allocation_ticks);
  if (s.mujoco_warnings > 0)
    std::printf("  MuJoCo warnings: %ld, last: %s\n", s.mujoco_warnings, s.last_mujoco_warning.c_str());
  std::printf("  peak |torque| / limit per joint (applied, over every physics step; [ticks the command was "
              "clamped at the limit]):\n");
  for (int leg = 0; leg < kNumLegs; ++leg) {
    std::printf("    %s", leg_name(leg));
    for (int j = 0; j < 3; ++j)
      std::printf("  %s %5.2f/%5.2f [%ld]", joint_suffix(j), st.peak_torque[3 * leg + j],
                  s.model->legs[leg].limits[j].effort, st.saturated_ticks[3 * leg + j]);
    std::printf("\n");
  }
  std::printf(
      "  LCM: %llu commands received, %llu rejected, %llu not in the log (%llu over 2048 bytes, %llu while "
      "the log writer was behind); %llu messages logged (%llu lost); dropped: %llu telemetry, %llu robot "
      "states, %llu status events\n",
      static_cast<unsigned long long>(lcm.received), static_cast<unsigned long long>(lcm.rejected),
      static_cast<unsigned long long>(lcm.unlogged_oversize + lcm.unlogged_ring_full),
      static_cast<unsigned long long>(lcm.unlogged_oversize),
      static_cast<unsigned long long>(lcm.unlogged_ring_full), static_cast<unsigned long long>(lcm.logged),
      static_cast<unsigned long long>(lcm.log_errors), static_cast<unsigned long long>(lcm.dropped_telemetry),
      static_cast<unsigned long long>(lcm.dropped_robot_state),
      static_cast<unsigned long long>(lcm.dropped_status));
  std::printf("  instance %lld; %llu commands addressed to another instance (ignored)\n",
              static_cast<long long>(s.instance),
              static_cast<unsigned long long>(lcm.other_instance_commands));
  if (!s.log.empty())
    std::printf("  log: %.1f MB written%s\n", lcm.log_bytes * 1e-6,
                lcm.log_size_limited ? " (stopped at --log-max-size; later events not written)" : "");
  if (!s.extra_text.empty()) std::fputs(s.extra_text.c_str(), stdout);
}

json summary_json(const RunSummary& s) {
  const ControlLoopStats& st = *s.stats;
  const LcmBridgeStats& lcm = s.lcm;
  const double sim_time = st.ticks * s.dt, wall = st.wall_time;
  const TickTimeHistogram& h = st.compute_times;
  json j;
  j["sim_time"] = sim_time;
  j["wall_time"] = wall;
  j["real_time_factor"] = wall > 0 ? sim_time / wall : 0.0;
  j["ticks"] = st.ticks;
  j["instance"] = s.instance;
  j["backend"] = s.backend;
  j["backend_status"] = backend_status_name(st.end_status);
  j["final_mode"] = control_mode_name(s.final_mode);
  j["falls"] = st.falls;
  j["status_events"] = st.events;
  j["fell"] = st.falls > 0;
  j["fall_time"] = number_or_null(st.first_fall_time);
  j["max_roll"] = st.max_roll;
  j["max_pitch"] = st.max_pitch;
  long saturated = 0;
  for (long n : st.saturated_ticks) saturated += n;
  j["saturated_ticks_total"] = saturated;
  json pushes = json::array();
  for (int i = 0; i < st.num_pushes; ++i) {
    const ControlLoopStats::AppliedPush& a = st.pushes[i];
    pushes.push_back({{"time", a.push.time},
                      {"force", {a.push.force[0], a.push.force[1], a.push.force[2]}},
                      {"duration", a.push.duration},
                      {"source", a.from_lcm ? "lcm" : "command_line"},
                      {"applied", a.applied}});
  }
  j["pushes"] = pushes;
  j["pushes_total"] = st.pushes_total;
  j["pushes_refused"] = st.pushes_refused;
  if (s.world) {
    const SimWorldSettings& w = *s.world;
    const TerrainSettings& t = w.terrain;
    j["world"] = {{"floor_friction", w.floor_friction},
                  {"payload_mass", w.payload_mass},
                  {"payload_position", w.payload_position},
                  {"terrain",
                   {{"type", terrain_type_name(t.type)},
                    {"start", t.start},
                    {"length", t.length},
                    {"width", t.width},
                    {"step_height", t.step_height},
                    {"ramp_angle", t.ramp_angle},
                    {"rough_amplitude", t.rough_amplitude},
                    {"rough_seed", t.rough_seed},
                    {"patch_friction", t.patch_friction}}}};
  }
  j["metrics_pose"] = metrics_pose(s, "_");
  j["path_error_pose"] = s.pose;
  j["pose_known"] = st.pose_known;
  // a robot run without a pose: unknown (null), not zero
  j["distance"] = st.pose_known ? json(st.distance) : json(nullptr);
  j["displacement"] = st.pose_known ? json(st.displacement()) : json(nullptr);
  // the trunk's x, y at the last walking tick (a terrain's feature crossed: walk_end_x beyond it)
  const bool end_known = st.pose_known && st.walk_to.allFinite();
  j["walk_end_x"] = end_known ? json(st.walk_to.x()) : json(nullptr);
  j["walk_end_y"] = end_known ? json(st.walk_to.y()) : json(nullptr);
  j["walk_time"] = st.walk_time;
  j["mean_speed"] = st.pose_known ? json(st.walk_time > 0 ? st.distance / st.walk_time : 0.0) : json(nullptr);
  j["rms_path_error"] = number_or_null(st.rms_path_error());
  j["rms_path_error_ground_truth"] = number_or_null(st.rms_path_error_ground_truth());
  if (st.estimator.ran) {  // pose_source = estimator with ground truth (a simulation)
    const ControlLoopStats::Estimator& e = st.estimator;
    j["estimator"] = {
        {"final_drift", e.final_drift},
        {"final_drift_percent", st.distance > 0 ? json(100.0 * e.final_drift / st.distance) : json(nullptr)},
        {"final_yaw_error_deg", e.final_yaw_error * 180.0 / M_PI},
        {"rms_velocity_error", number_or_null(e.rms_velocity_error())},
        {"max_position_error", e.max_position_error},
        {"invalid_time", e.invalid_time}};
  }
  j["compute_time_median"] = h.percentile(0.5);
  j["compute_time_p99"] = h.percentile(0.99);
  j["compute_time_max"] = h.max;
  j["slow_ticks"] = h.over_half_period;
  j["overruns"] = st.overruns;
  j["worst_period_error"] = st.worst_period_error;
  j["stale_ticks"] = st.stale_ticks;
  j["allocations"] = st.allocations;
  j["allocation_ticks"] = st.allocation_ticks;
  j["peak_torque"] = st.peak_torque;
  j["saturated_ticks"] = st.saturated_ticks;
  json limits = json::array();
  for (int k = 0; k < kNumJoints; ++k) limits.push_back(s.model->legs[k / 3].limits[k % 3].effort);
  j["torque_limit"] = limits;
  j["lcm_received"] = lcm.received;
  j["lcm_rejected"] = lcm.rejected;
  j["lcm_other_instance"] = lcm.other_instance_commands;
  j["suppressed_status"] = lcm.suppressed_status;
  j["logged"] = lcm.logged;
  j["log_errors"] = lcm.log_errors;
  j["unlogged_oversize"] = lcm.unlogged_oversize;
  j["unlogged_ring_full"] = lcm.unlogged_ring_full;
  j["log_bytes"] = lcm.log_bytes;
  j["log_size_limited"] = lcm.log_size_limited;
  j["log_skipped"] = lcm.log_skipped;
  j["dropped_telemetry"] = lcm.dropped_telemetry;
  j["dropped_robot_state"] = lcm.dropped_robot_state;
  j["dropped_status"] = lcm.dropped_status;
  if (st.has_link) {
    const LinkHealth& l = st.link;
    j["link"] = {{"sent", l.sent},
                 {"send_errors", l.send_errors},
                 {"datagrams", l.datagrams},
                 {"valid", l.valid},
                 {"crc_errors", l.crc_errors},
                 {"short_packets", l.short_packets},
                 {"bad_packets", l.bad_packets},
                 {"old_states", l.old_states},
                 {"stale_ticks", l.stale_ticks},
                 {"tick_gaps", l.tick_gaps},
                 {"max_tick_gap", l.max_tick_gap},
                 {"link_lost", l.link_lost},
                 {"damping_forced", l.damping_forced},
                 {"power_trips", l.power_trips},
                 {"position_trips", l.position_trips},
                 {"clamped", l.clamped},
                 {"latency_mean", l.mean_latency()},
                 {"latency_max", l.latency_max}};
  }
  return j;
}

bool write_summary_file(const std::string& path, const RunSummary& s) {
  return write_json_file(path, summary_json(s));
}

bool write_json_file(const std::string& path, const nlohmann::ordered_json& j) {
  if (written_in_place(path)) {
    std::ofstream out(path);
    return out && write_json(out, j);
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out || !write_json(out, j)) {
      std::remove(tmp.c_str());
      return false;
    }
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

bool summary_writable(const std::string& path) {
  if (written_in_place(path)) return static_cast<bool>(std::ofstream(path, std::ios::app));
  const std::string probe = path + ".tmp";
  const bool ok = static_cast<bool>(std::ofstream(probe));
  std::remove(probe.c_str());
  return ok;
}

}  // namespace quadctl
