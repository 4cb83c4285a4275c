// quadctl: the 1 kHz control stack as one executable.
//   quadctl sim [options]       the Go1 in MuJoCo (headless)
//   quadctl go1-low | go1-high  the real robot (not in this build yet)
// The control thread runs read -> controller step -> write -> wait for the next tick; it never
// allocates, locks, blocks or does I/O (LCM and the log run on the bridge's own threads).
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <thread>
#include <string>
#include <vector>


#include "app/allocation_counter.hpp"
#include "app/config.hpp"
#include "backends/mujoco_backend.hpp"
#include "comm/lcm_bridge.hpp"
#include "control/quadruped_controller.hpp"

#ifndef QUADCTL_SOURCE_DIR
#define QUADCTL_SOURCE_DIR "."
#endif

using namespace quadctl;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

// MuJoCo's default warning handler prints and appends to MUJOCO_LOG.TXT: I/O on the control
// thread. Keep the last message instead (the backend detects divergence from mjData's counters).
char g_mujoco_warning[256] = "";
std::atomic<long> g_mujoco_warnings{0};
void on_mujoco_warning(const char* msg) {
  std::snprintf(g_mujoco_warning, sizeof(g_mujoco_warning), "%s", msg);
  g_mujoco_warnings.fetch_add(1);
}

const char* kUsage = R"(usage: quadctl sim [options]
       quadctl go1-low | go1-high    (the real Go1: not in this build yet)

Runs the whole 1 kHz control stack of Pedro et al. (Sensors 2024) against MuJoCo: stand up, walk
or trot, follow the configured path (or LCM velocity commands), with telemetry on LCM.

options:
  --config FILE        run configuration (default: models/go1/quadctl.yaml of the source tree)
  --set KEY=VALUE      override one config key, e.g. --set gait.type=walk (repeatable)
  --gait walk|trot     shorthand for --set gait.type=...
  --path FILE          reference path file (YAML: type, from_start, and the type's keys)
  --velocity VX VY WZ  walk at a constant body twist [m/s, m/s, rad/s] instead of the path
  --fixed-step D DEG F every leg the same step: length D [m], direction DEG [deg], F [Hz]
                       (with --suspended: the paper's leg-tracking experiment, Fig. 8)
  --start MODE         passive: wait for LCM mode commands; stand: stand up and wait;
                       walk: stand up, then start the configured gait (default)
  --at T:MODE          at simulated time T [s] request MODE (stand, walk, trot, lie_down, estop,
                       resume), as an LCM mode command would; repeatable, e.g. --at 10:walk
                       --at 20:trot for a scripted gait switch
  --duration S         simulated seconds to run (default 30; 0 = until SIGINT/SIGTERM; at most 1e7)
  --realtime           pace ticks on the wall clock (absolute-time sleeps); default: as fast as
                       possible and deterministic (same inputs, same log, bit for bit)
  --suspended          trunk held fixed in the air (leg-tracking tests, paper Fig. 8)
  --suspended-height M trunk height when suspended [m] (default 0.6; 0.4 to 5)
  --standing           start in the standing keyframe instead of lying on the floor
  --physics-dt S       MuJoCo step (default: the model's, 0.0005); must divide 0.001
  --quantize           apply the Go1 wire quantisation of tau/Kp/Kd in the simulation
  --log FILE           LCM log of every telemetry message at full rate (lcm-logplayer format)
  --log-timing         also log the measured timing (timing_t, compute time and period error in
                       controller_state_t; wall clock: the log is no longer deterministic). Without
                       it a run that is not --realtime logs no timing_t and zero timing fields;
                       LCM subscribers always get the measured values
  --summary FILE       write the end-of-run summary as JSON
  --lcm-url URL        LCM provider (default udpm://239.255.76.67:7667?ttl=0, host only)
  --no-lcm             no network: LCM in-process only (memq://); --log still works
  --rt-priority P      with --realtime: lock memory and run the loop at SCHED_FIFO priority P
                       (1-99; needs the privilege, e.g. root or CAP_SYS_NICE); default 0 = off
  --quiet              no progress line
  -h, --help           this text
)";

struct Options {
  std::string command;
  std::string config = std::string(QUADCTL_SOURCE_DIR) + "/models/go1/quadctl.yaml";
  std::vector<std::string> sets;
  std::vector<std::pair<double, ModeRequest>> schedule;  // --at T:MODE, sorted by T
  std::string path_file;
  std::string start = "walk";
  bool has_velocity = false, has_fixed_step = false;
  double velocity[3] = {0, 0, 0};
  double fixed_step[3] = {0, 0, 1};
  double duration = 30.0;
  bool realtime = false, suspended = false, standing = false, quantize = false;
  double suspended_height = 0.6, physics_dt = 0.0;
  std::string log, summary;
  bool log_timing = false;
  std::string lcm_url = channels::kDefaultUrl;
  bool no_lcm = false, quiet = false;
  int rt_priority = 0;
};

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "quadctl: %s\n(quadctl --help for the options)\n", what.c_str());
  std::exit(2);
}

double parse_number(const std::string& opt, const char* v) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(v, &end);
  if (errno || end == v || *end != '\0' || !std::isfinite(x))
    usage_error(opt + ": expected a number, got '" + v + "'");
  return x;
}

Options parse(int argc, char** argv) {
  Options o;
  if (argc < 2) usage_error("missing command (sim, go1-low, go1-high)");
  o.command = argv[1];
  if (o.command == "-h" || o.command == "--help") {
    std::fputs(kUsage, stdout);
    std::exit(0);
  }
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](void) -> const char* {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "-h" || a == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (a == "--config") o.config = value();
    else if (a == "--set") o.sets.push_back(value());
    else if (a == "--gait") o.sets.push_back(std::string("gait.type=") + value());
    else if (a == "--path") o.path_file = value();
    else if (a == "--velocity") {
      for (double& v : o.velocity) v = parse_number(a, value());
      o.has_velocity = true;
    } else if (a == "--fixed-step") {
      for (double& v : o.fixed_step) v = parse_number(a, value());
      o.has_fixed_step = true;
    }
    else if (a == "--start") {
      o.start = value();
      if (o.start != "passive" && o.start != "stand" && o.start != "walk")
        usage_error("--start: expected passive, stand or walk, got '" + o.start + "'");
    } else if (a == "--at") {
      const std::string v = value();
      const auto colon = v.find(':');
      if (colon == std::string::npos) usage_error("--at: expected T:MODE, got '" + v + "'");
      const double t = parse_number(a, v.substr(0, colon).c_str());
      if (t < 0) usage_error("--at: the time must be >= 0");
      const std::string name = v.substr(colon + 1);
      ModeRequest r = ModeRequest::None;
      for (ModeRequest c : {ModeRequest::Stand, ModeRequest::Walk, ModeRequest::Trot, ModeRequest::LieDown,
                            ModeRequest::EStop, ModeRequest::Resume})
        if (name == mode_request_name(c)) r = c;
      if (r == ModeRequest::None)
        usage_error("--at: unknown mode '" + name + "' (stand, walk, trot, lie_down, estop, resume)");
      o.schedule.emplace_back(t, r);
    } else if (a == "--duration") {
      o.duration = parse_number(a, value());
      if (o.duration < 0 || o.duration > 1e7) usage_error("--duration must be in [0, 1e7] s");
    } else if (a == "--realtime") o.realtime = true;
    else if (a == "--suspended") o.suspended = true;
    else if (a == "--suspended-height") {
      o.suspended_height = parse_number(a, value());
      if (o.suspended_height < 0.4 || o.suspended_height > 5.0)
        usage_error("--suspended-height must be in [0.4, 5] m (the legs must hang free)");
    }
    else if (a == "--standing") o.standing = true;
    else if (a == "--physics-dt") o.physics_dt = parse_number(a, value());
    else if (a == "--quantize") o.quantize = true;
    else if (a == "--log") o.log = value();
    else if (a == "--log-timing") o.log_timing = true;
    else if (a == "--summary") o.summary = value();
    else if (a == "--lcm-url") o.lcm_url = value();
    else if (a == "--no-lcm") o.no_lcm = true;
    else if (a == "--quiet") o.quiet = true;
    else if (a == "--rt-priority") {
      const double p = parse_number(a, value());
      if (p < 0 || p > 99 || p != std::floor(p)) usage_error("--rt-priority: expected an integer in 0..99");
      o.rt_priority = static_cast<int>(p);
    }
    else usage_error("unknown option '" + a + "'");
  }
  if (o.rt_priority > 0 && !o.realtime) usage_error("--rt-priority needs --realtime");
  std::stable_sort(o.schedule.begin(), o.schedule.end(),  // same time: in the order given
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  return o;
}

// Tick compute times in 0.1 us bins up to 10 ms (and one bin beyond): fixed memory, so the
// statistics cover a run of any length; percentiles to 0.1 us, the maximum exact.
struct TickTimeHistogram {
  static constexpr double kBin = 1e-7;
  static constexpr std::size_t kBins = 100000;
  std::vector<uint32_t> count = std::vector<uint32_t>(kBins + 1, 0);
  long n = 0, over_half_period = 0;
  double max = 0.0;
  void add(double t, double half_period) {
    const double b = std::max(t, 0.0) / kBin;
    ++count[b >= double(kBins) ? kBins : static_cast<std::size_t>(b)];
    ++n;
    if (t > half_period) ++over_half_period;
    max = std::max(max, t);
  }
  double percentile(double p) const {  // upper edge of the bin holding the p-quantile
    if (n == 0) return 0.0;
    const long rank = std::max(1L, static_cast<long>(std::ceil(p * n)));
    long seen = 0;
    for (std::size_t i = 0; i <= kBins; ++i)
      if ((seen += count[i]) >= rank) return i == kBins ? max : std::min(max, (i + 1) * kBin);
    return max;
  }
};

void sleep_until(const timespec& t) {
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR && !g_stop.load()) {
  }
}

double now_s() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

int run_sim(const Options& o) {
  // ---- start-up: everything that can fail or allocate happens here -------------------------
  QuadctlConfig config = load_config(o.config, o.sets);
  if (!o.path_file.empty()) {
    const PathConfig p = load_path_file(o.path_file);
    config.path = p.spec;
    config.path_from_start = p.from_start;
  }
  QuadrupedModel model = load_quadruped_model(config.urdf_path);
  set_armature(model, config.rotor_armature);
  ControllerSettings settings = controller_settings(config);
  validate(settings);
  settings.auto_walk = o.start == "walk";
  settings.auto_stand = o.start == "stand";
  if (o.has_velocity && o.has_fixed_step) usage_error("--velocity and --fixed-step exclude each other");
  if (o.has_velocity) {
    settings.velocity_source = VelocitySource::Constant;
    settings.constant_velocity = Eigen::Vector3d(o.velocity[0], o.velocity[1], o.velocity[2]);
    for (int i = 0; i < 3; ++i)
      if (std::abs(o.velocity[i]) > config.safety.max_velocity[i])
        throw std::runtime_error("--velocity: component " + std::to_string(i) + " exceeds safety.max_velocity");
  }
  if (o.has_fixed_step) {
    settings.velocity_source = VelocitySource::FixedStep;
    settings.fixed_step_length = o.fixed_step[0];
    settings.fixed_step_direction = o.fixed_step[1] * M_PI / 180.0;
    settings.fixed_step_frequency = o.fixed_step[2];
  }
  QuadrupedController controller(model, settings);

  MujocoBackendOptions bo;
  bo.scene_path = config.mjcf_path;
  bo.physics_timestep = o.physics_dt;
  bo.suspended = o.suspended;
  bo.suspended_height = o.suspended_height;
  bo.initial_pose = o.standing ? InitialPose::Standing : InitialPose::Lying;
  bo.quantize_wire = o.quantize;
  mju_user_warning = on_mujoco_warning;
  MujocoBackend backend(bo);
  // The controller and the simulator must agree on the robot: rotor armature (config vs MJCF)
  // and effort limits (URDF vs MJCF).
  for (int j = 0; j < kNumJoints; ++j) {
    const int jid = mj_name2id(backend.model(), mjOBJ_JOINT, model.legs[j / 3].joint_names[j % 3].c_str());
    const double mj_armature = jid >= 0 ? backend.model()->dof_armature[backend.model()->jnt_dofadr[jid]] : NAN;
    if (!(std::abs(mj_armature - config.rotor_armature[j % 3]) <= 1e-12))
      throw std::runtime_error("config '" + config.source + "': model.rotor_armature[" + std::to_string(j % 3) +
                               "] = " + std::to_string(config.rotor_armature[j % 3]) + " but the MJCF joint " +
                               model.legs[j / 3].joint_names[j % 3] + " has armature " + std::to_string(mj_armature));
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const double effort = model.legs[j / 3].limits[j % 3].effort;
    if (std::abs(backend.torque_max()[j] - effort) > 1e-9 || std::abs(backend.torque_min()[j] + effort) > 1e-9)
      throw std::runtime_error("model files disagree: " + model.legs[j / 3].joint_names[j % 3] +
                               " effort limit " + std::to_string(effort) + " (URDF) vs actuator forcerange " +
                               std::to_string(backend.torque_max()[j]) + " (MJCF)");
  }

  for (const std::string& f : {o.log, o.summary}) {  // create the output folders
    const std::filesystem::path parent = std::filesystem::path(f).parent_path();
    std::error_code ec;
    if (!f.empty() && !parent.empty()) std::filesystem::create_directories(parent, ec);
  }
  if (!o.summary.empty() && !std::ofstream(o.summary))  // fail now, not after the run
    throw std::runtime_error("--summary '" + o.summary + "': cannot write the file");
  LcmBridgeOptions lo;
  lo.url = o.no_lcm ? "memq://" : o.lcm_url;
  lo.log_path = o.log;
  lo.log_message_time = !o.realtime;  // simulated time stamps: the same run gives the same log
  lo.log_timing = o.realtime || o.log_timing;
  lo.limits.max_vx = config.safety.max_velocity[0];
  lo.limits.max_vy = config.safety.max_velocity[1];
  lo.limits.max_wz = config.safety.max_velocity[2];
  lo.limits.max_path_speed = std::hypot(config.safety.max_velocity[0], config.safety.max_velocity[1]);
  LcmBridge bridge(lo);
  bridge.start();

  const double dt = backend.control_period();
  const long max_ticks = o.duration > 0 ? static_cast<long>(std::llround(o.duration / dt)) : -1;
  TickTimeHistogram compute_times;
  std::array<double, kNumJoints> peak_torque{};
  std::array<long, kNumJoints> saturated_ticks{};  // ticks whose command was clamped at the effort limit
  // --at: scheduled mode requests merged with the LCM ones (whichever came last wins).
  std::size_t next_scheduled = 0;
  uint64_t lcm_mode_seq = 0, mode_seq = 0, extra_estops = 0;
  ModeRequest mode_request = ModeRequest::None;
  double distance = 0.0, walk_time = 0.0, err2 = 0.0;
  long err_n = 0, falls = 0, overruns = 0, events = 0;
  long allocations = 0, allocation_ticks = 0;
  Eigen::Vector2d last_xy = Eigen::Vector2d::Constant(NAN);
  Eigen::Vector2d walk_from = Eigen::Vector2d::Constant(NAN), walk_to = Eigen::Vector2d::Constant(NAN);
  double gait_start = -1.0;
  double worst_period_error = 0.0;

  RobotState state;
  CommandState command;
  ControllerOutput out;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  if (!o.quiet)
    std::fprintf(stderr, "quadctl sim: %s, %s, start %s, %s%s\n", gait_name(config.gait.type),
                 settings.velocity_source == VelocitySource::Path       ? "path follower"
                 : settings.velocity_source == VelocitySource::Command  ? "LCM velocity"
                 : settings.velocity_source == VelocitySource::Constant ? "constant velocity"
                                                                        : "fixed step",
                 o.start.c_str(), o.realtime ? "real time" : "as fast as possible",
                 o.suspended ? ", suspended" : "");
  // Before any thread starts (a refusal must end start-up cleanly).
  if (o.realtime && o.rt_priority > 0) {  // no page faults and no preemption by ordinary threads
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
      throw std::runtime_error(std::string("--rt-priority: mlockall failed: ") + std::strerror(errno));
    sched_param sp{};
    sp.sched_priority = o.rt_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
      throw std::runtime_error(std::string("--rt-priority: SCHED_FIFO refused: ") + std::strerror(errno));
  }
  // The progress line is printed by its own thread from a few atomics: no I/O on the loop.
  std::atomic<double> progress_time{0.0}, progress_x{0.0}, progress_y{0.0}, progress_distance{0.0};
  std::atomic<int> progress_mode{0};
  std::atomic<bool> loop_done{false};
  std::thread progress;
  if (!o.quiet)
    progress = std::thread([&] {
      double printed = 0.0;
      while (!loop_done.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        const double t = progress_time.load();
        if (t - printed >= 5.0) {
          printed = t;
          std::fprintf(stderr, "  t = %6.1f s  %-9s x = %+6.2f y = %+6.2f  distance %.2f m\n", t,
                       control_mode_name(static_cast<ControlMode>(progress_mode.load())), progress_x.load(),
                       progress_y.load(), progress_distance.load());
        }
      }
    });
  timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  const double wall_start = now_s();
  double last_wake = wall_start;
  double last_t0 = NAN;
  long missed_ticks = 0;
  double worst_work = 0.0, worst_wake_late = 0.0;  // realtime: tick work (read..physics), sleep overshoot
  long late_work = 0;
  int exit_code = 0;
  long tick = 0;
  // ---- the 1 kHz loop ------------------------------------------------------------------------
  for (; (max_ticks < 0 || tick < max_ticks) && !g_stop.load(); ++tick) {
    const long alloc_before = thread_allocations();
    if (backend.read(state) == BackendStatus::Error) {
      exit_code = 1;
      break;
    }
    bridge.latest_commands(command);
    // The controller's clock: ticks x period (the simulation's own time to rounding; exact, so a
    // replay of the logged states through the bindings reproduces the run bit for bit).
    const double now = static_cast<double>(tick) * dt;
    if (command.mode_seq != lcm_mode_seq) {
      lcm_mode_seq = command.mode_seq;
      mode_request = command.mode;
      ++mode_seq;
    }
    for (; next_scheduled < o.schedule.size() && o.schedule[next_scheduled].first <= now + 1e-9;
         ++next_scheduled) {
      mode_request = o.schedule[next_scheduled].second;
      ++mode_seq;
      if (mode_request == ModeRequest::EStop) ++extra_estops;
    }
    command.mode_seq = mode_seq;
    command.mode = mode_request;
    command.estop_seq += extra_estops;
    const double t0 = now_s();
    controller.step(state, command, now, out);
    const double compute = now_s() - t0;
    backend.write(out.commands);
    Telemetry& tel = out.telemetry;
    tel.compute_time = compute;
    tel.period_error = std::isfinite(last_t0) ? t0 - last_t0 - dt : 0.0;  // start-to-start period
    tel.overruns = static_cast<uint64_t>(overruns);
    last_t0 = t0;
    // status events and robot state before the telemetry: the log keeps this push order
    for (int i = 0; i < out.num_events; ++i) {
      while (!bridge.push_status(out.events[i]) && !o.realtime) std::this_thread::yield();
      if (std::strcmp(out.events[i].code, "fall") == 0) ++falls;
      ++events;
    }
    if (o.realtime) {
      bridge.push_robot_state(state);  // never waits: a full ring drops (counted)
      bridge.push_telemetry(tel);
    } else {
      // As fast as possible, the simulation waits for the log writer instead of dropping, so the
      // log is complete and the same every run (nothing is real-time here).
      while (!bridge.push_robot_state(state)) std::this_thread::yield();
      while (!bridge.push_telemetry(tel)) std::this_thread::yield();
    }
    if (backend.wait_next_tick() == BackendStatus::Error) {
      exit_code = 1;
      break;
    }
    if (tick > 0) {  // the first tick initialises function-local statics
      allocations += thread_allocations() - alloc_before;
      ++allocation_ticks;
    }
    // statistics (preallocated; no I/O)
    if (tick > 0) compute_times.add(compute, 0.5 * dt);
    for (int j = 0; j < kNumJoints; ++j) {
      peak_torque[j] = std::max(peak_torque[j], state.tau_peak[j]);
      saturated_ticks[j] += tel.saturated[j] ? 1 : 0;
    }
    const bool walking = tel.mode == ControlMode::Walk || tel.mode == ControlMode::Trot;
    if (walking) {
      if (gait_start < 0) gait_start = tel.time;
      walk_time += dt;
      const Eigen::Vector2d xy(state.base_position.x(), state.base_position.y());
      if (last_xy.allFinite()) distance += (xy - last_xy).norm();
      if (!walk_from.allFinite()) walk_from = xy;
      walk_to = xy;
      last_xy = xy;
      if (tel.velocity_source == VelocitySource::Path && tel.time - gait_start > 5.0) {
        err2 += (tel.ref_position - Eigen::Vector2d(tel.x, tel.y)).squaredNorm();
        ++err_n;
      }
    } else {
      last_xy.setConstant(NAN);
    }
    if (o.realtime) {
      next.tv_nsec += 1000000;
      if (next.tv_nsec >= 1000000000) {
        next.tv_nsec -= 1000000000;
        ++next.tv_sec;
      }
      const double target = next.tv_sec + 1e-9 * next.tv_nsec;
      const double before_sleep = now_s();
      const double work = before_sleep - last_wake;
      worst_work = std::max(worst_work, work);
      if (work > dt) ++late_work;
      const double late = before_sleep - target;
      if (late > 0.0) {
        ++overruns;
        if (late > dt) {  // more than a period behind: resynchronise instead of bursting ticks
          missed_ticks += static_cast<long>(late / dt);
          clock_gettime(CLOCK_MONOTONIC, &next);
        }
      } else {
        sleep_until(next);
        worst_wake_late = std::max(worst_wake_late, now_s() - target);
      }
      const double wake = now_s();
      worst_period_error = std::max(worst_period_error, std::abs(wake - last_wake - dt));
      last_wake = wake;
    }
    progress_time.store(state.time);
    progress_x.store(tel.x);
    progress_y.store(tel.y);
    progress_distance.store(distance);
    progress_mode.store(static_cast<int>(tel.mode));
  }
  const double wall = now_s() - wall_start;
  // Leave the motors in damping mode (on the robot this is what a stop must do).
  MotorCommands damping;
  damping.damping = true;
  backend.write(damping);
  if (exit_code != 0) {  // the simulation failed: say so on the status channel and here
    StatusEvent e;
    e.time = state.time;
    e.severity = Severity::Fault;
    e.mode = ControlMode::Damping;
    std::snprintf(e.code, sizeof(e.code), "simulation_error");
    std::snprintf(e.text, sizeof(e.text), "%s", backend.error_message());
    for (int i = 0; i < 1000 && !bridge.push_status(e); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ++events;
    std::fprintf(stderr, "quadctl: simulation error: %s\n", backend.error_message());
  }
  loop_done.store(true);
  if (progress.joinable()) progress.join();
  bridge.stop();
  const LcmBridgeStats st = bridge.stats();

  // ---- summary ---------------------------------------------------------------------------------
  const double sim_time = tick * dt;
  const double rms = err_n ? std::sqrt(err2 / err_n) : NAN;
  const double med = compute_times.percentile(0.5), p99 = compute_times.percentile(0.99),
               mx = compute_times.max;
  std::printf("quadctl sim summary\n");
  std::printf("  simulated %.3f s in %.3f s wall (%.1fx real time), %ld ticks\n", sim_time, wall,
              wall > 0 ? sim_time / wall : 0.0, tick);
  std::printf("  final mode %s, falls %ld, status events %ld\n", control_mode_name(controller.mode()), falls, events);
  const double displacement = walk_from.allFinite() ? (walk_to - walk_from).norm() : 0.0;
  std::printf("  walked %.3f m (trunk path) in %.3f s: mean speed %.3f m/s; net displacement %.3f m (%.3f m/s)\n",
              distance, walk_time, walk_time > 0 ? distance / walk_time : 0.0, displacement,
              walk_time > 0 ? displacement / walk_time : 0.0);
  std::printf("  RMS path error after the first 5 s of walking: %.4f m\n", rms);
  const long slow = compute_times.over_half_period;
  std::printf("  tick compute time (after the first tick): median %.1f us, p99 %.1f us, max %.1f us; "
              "%ld ticks over half a period; overruns %ld\n", med * 1e6, p99 * 1e6, mx * 1e6, slow, overruns);
  if (o.realtime)
    std::printf("  worst period error %.1f us; %ld ticks missed (resynchronised); tick work (read to physics) "
                "max %.1f us, %ld ticks over a period; worst wake-up lateness %.1f us\n",
                worst_period_error * 1e6, missed_ticks, worst_work * 1e6, late_work, worst_wake_late * 1e6);
  std::printf("  allocations in the control loop: %ld over %ld ticks\n", allocations, allocation_ticks);
  if (g_mujoco_warnings.load() > 0)
    std::printf("  MuJoCo warnings: %ld, last: %s\n", g_mujoco_warnings.load(), g_mujoco_warning);
  std::printf("  peak |torque| / limit per joint (applied, over every physics step; [ticks the command was "
              "clamped at the limit]):\n");
  for (int leg = 0; leg < kNumLegs; ++leg) {
    std::printf("    %s", leg_name(leg));
    for (int j = 0; j < 3; ++j)
      std::printf("  %s %5.2f/%5.2f [%ld]", joint_suffix(j), peak_torque[3 * leg + j], model.legs[leg].limits[j].effort,
                  saturated_ticks[3 * leg + j]);
    std::printf("\n");
  }
  std::printf("  LCM: %llu commands received, %llu rejected; %llu messages logged; dropped: %llu telemetry, "
              "%llu robot states, %llu status events\n",
              static_cast<unsigned long long>(st.received), static_cast<unsigned long long>(st.rejected),
              static_cast<unsigned long long>(st.logged), static_cast<unsigned long long>(st.dropped_telemetry),
              static_cast<unsigned long long>(st.dropped_robot_state),
              static_cast<unsigned long long>(st.dropped_status));
  if (!o.summary.empty()) {
    std::ofstream js(o.summary);
    if (!js) {
      std::fprintf(stderr, "quadctl: cannot write the summary '%s'\n", o.summary.c_str());
      return 1;
    }
    js.precision(9);
    js << "{\n  \"sim_time\": " << sim_time << ",\n  \"wall_time\": " << wall
       << ",\n  \"real_time_factor\": " << (wall > 0 ? sim_time / wall : 0.0) << ",\n  \"ticks\": " << tick
       << ",\n  \"final_mode\": \"" << control_mode_name(controller.mode()) << "\",\n  \"falls\": " << falls
       << ",\n  \"status_events\": " << events << ",\n  \"distance\": " << distance
       << ",\n  \"displacement\": " << displacement << ",\n  \"walk_time\": " << walk_time << ",\n  \"mean_speed\": " << (walk_time > 0 ? distance / walk_time : 0.0)
       << ",\n  \"rms_path_error\": " << (std::isfinite(rms) ? std::to_string(rms) : "null")
       << ",\n  \"compute_time_median\": " << med << ",\n  \"compute_time_p99\": " << p99
       << ",\n  \"compute_time_max\": " << mx << ",\n  \"slow_ticks\": " << slow
       << ",\n  \"overruns\": " << overruns
       << ",\n  \"worst_period_error\": " << worst_period_error << ",\n  \"allocations\": " << allocations
       << ",\n  \"allocation_ticks\": " << allocation_ticks << ",\n  \"peak_torque\": [";
    for (int j = 0; j < kNumJoints; ++j) js << (j ? ", " : "") << peak_torque[j];
    js << "],\n  \"saturated_ticks\": [";
    for (int j = 0; j < kNumJoints; ++j) js << (j ? ", " : "") << saturated_ticks[j];
    js << "],\n  \"torque_limit\": [";
    for (int j = 0; j < kNumJoints; ++j) js << (j ? ", " : "") << model.legs[j / 3].limits[j % 3].effort;
    js << "],\n  \"lcm_received\": " << st.received << ",\n  \"lcm_rejected\": " << st.rejected
       << ",\n  \"logged\": " << st.logged << ",\n  \"dropped_telemetry\": " << st.dropped_telemetry
       << ",\n  \"dropped_robot_state\": " << st.dropped_robot_state
       << ",\n  \"dropped_status\": " << st.dropped_status << "\n}\n";
  }
  return exit_code;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  if (o.command == "go1-low" || o.command == "go1-high") {
    std::fprintf(stderr, "quadctl: '%s' is not in this build yet (the Go1 backends are a later issue)\n",
                 o.command.c_str());
    return 2;
  }
  if (o.command != "sim") usage_error("unknown command '" + o.command + "' (expected sim, go1-low or go1-high)");
  try {
    return run_sim(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quadctl: %s\n", e.what());
    return 2;
  }
}
