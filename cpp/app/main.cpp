// quadctl: the 1 kHz control stack as one executable.
//   quadctl sim [options]       the Go1 in MuJoCo (headless)
//   quadctl go1-low [options]   the real Go1 at the low level (LowCmd / LowState over UDP)
//   quadctl go1-high [options]  the real Go1 at the high level: its own gait, our body controller
// main parses the options, loads the configuration and the model, builds the controller and the
// backend (make_backend), runs the 1 kHz loop (app/control_loop.hpp, written against RobotBackend
// only) and writes the summary.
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
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/config.hpp"
#include "app/control_loop.hpp"
#include "app/emulate_go1.hpp"
#include "app/high_level_loop.hpp"
#include "app/source_dir.hpp"
#include "backends/go1/go1_high_backend.hpp"
#include "backends/go1/go1_low_backend.hpp"
#include "backends/mujoco/mujoco_backend.hpp"
#include "comm/lcm_bridge.hpp"
#include "common/clock.hpp"
#include "control/command_checks.hpp"
#include "control/high_level_controller.hpp"
#include "control/quadruped_controller.hpp"

using namespace quadctl;

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

const char* kUsage = R"(usage: quadctl sim [options]
       quadctl go1-low [options]     the real Go1 (docs/real-robot.md); try it on the emulator first
       quadctl emulate-go1 --help    the Go1's motor board on UDP, emulated in MuJoCo
       quadctl go1-high [options]    the Go1's own trot steered by our body controller (HighCmd)

Runs the whole 1 kHz control stack of Pedro et al. (Sensors 2024) against MuJoCo or a real Go1:
stand up, walk or trot, follow the configured path (or LCM velocity commands), with telemetry on
LCM. On the robot (go1-low) the loop always runs in real time, starts in passive and moves only on
an explicit request (an LCM mode command, teleop, --start stand, --at T:MODE). Its pose comes from
the state estimator (controller.pose_source estimator, docs/estimation.md); it walks on LCM
velocity commands unless --path or --set controller.velocity_source=path asks for the path follower.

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
  --push T:FX,FY,FZ[:DURATION]  at simulated time T [s] push the trunk with the force (FX, FY, FZ)
                       [N, world frame] at its centre of mass for DURATION [s] (default 0.1);
                       repeatable, e.g. --push 10:0,60,0 (sim only; docs/terrain-and-pushes.md)
  --terrain TYPE       shorthand for --set terrain.type=TYPE: flat, step, ramp, rough, slippery
                       (their parameters: --set terrain.step_height=0.05 etc.)
  --duration S         simulated seconds to run (default 30; 0 = until SIGINT/SIGTERM; at most 1e7)
  --realtime           pace ticks on the wall clock (absolute-time sleeps); default: as fast as
                       possible and deterministic (same inputs, same log, bit for bit)
  --suspended          trunk held fixed in the air (leg-tracking tests, paper Fig. 8)
  --suspended-height M trunk height when suspended [m] (default 0.6; 0.4 to 5)
  --standing           start in the standing keyframe instead of lying on the floor
  --physics-dt S       MuJoCo step (default: the model's, 0.0005); must divide 0.001
  --quantize           apply the Go1 wire quantisation of tau/Kp/Kd in the simulation
  --log FILE           LCM log of every telemetry message at full rate (lcm-logplayer format)
  --log-max-size SIZE  stop logging when the log would pass SIZE bytes (suffix k, M, G; at least
                       1M): a log_size_limit warning is the last event, the run goes on
  --log-rate CH=HZ     log channel CH (controller_state, robot_state, timing, estimate) at HZ
                       instead of every tick; HZ must divide the control rate (1000 or 500).
                       Full-rate logs grow about 2.6 MB per second of run (docs/design.md, "The
                       log"); repeatable. A replay of the estimator needs robot_state and estimate
                       at full rate
  --log-timing         also log the measured timing (timing_t, compute time and period error in
                       controller_state_t; wall clock: the log is no longer deterministic). Without
                       it a run that is not --realtime logs no timing_t and zero timing fields;
                       LCM subscribers always get the measured values
  --summary FILE       write the end-of-run summary as JSON
  --lcm-url URL        LCM provider (default udpm://239.255.76.67:7667?ttl=0, host only)
  --no-lcm             no network: LCM in-process only (memq://); --log still works
  --instance-id N      this controller's instance id (1 to 2^63-1), in every message it publishes
                       (field instance) and the commands' target addresses it. Default: random
                       (std::random_device, 1 to 2^32-1) except for a sim that is not --realtime,
                       whose default is 1, so that its log stays the same bit for bit
  --allow-second-instance  run although another quadctl already publishes on the LCM URL (found by
                       listening 0.3 s at start-up, not with memq:// or --no-lcm; without this
                       option that is refused, exit 2); still refused if it has the same id
  --rt-priority P      with --realtime: lock memory and run the loop at SCHED_FIFO priority P
                       (1-99; needs the privilege, e.g. root or CAP_SYS_NICE); default 0 = off

go1-low options (docs/real-robot.md):
  --robot-ip IP        the Go1's low-level board (default 192.168.123.10); 127.0.0.1 for the
                       emulator (quadctl emulate-go1). Refused unless loopback when QUADCTL_TEST or
                       CI is set
  --robot-port P       the robot's port (default 8007)
  --local-port P       the local port quadctl binds (default 8090)
  --rate HZ            1000 (default) or 500
  --power-level N      PowerProtect level 1..10: damping when the measured power sum |tau dq|
                       stays over 100 W x N (default 6)
  --link-timeout S     no valid state for S seconds -> damping, status link_lost (default 0.015;
                       shorter than safety.max_stale_ticks periods, checked)
  --suspended          the robot hangs (start-up does not expect it lying; legs-only experiments)
  --check-offsets      joint offset check: the robot stays passive (zero torque) for 2 s while it
                       hangs or lies still; each joint's mean angle against the reference pose and
                       against its mirror leg; exit 0 when all agree within 0.05 rad, else 1
  --reference-pose H T C  the pose of every leg during --check-offsets [rad] (default: the lying
                       pose, controller.lying_joint_angles; right legs' hips mirrored)
  --duration S         default 0 on the robot: until SIGINT / SIGTERM / SIGHUP, then damping for
                       0.5 s before exiting

go1-high options (docs/real-robot.md, "The high level"): Unitree's sport mode walks (its trot),
quadctl's body controller (Eq. 43-47) sends the body twist as HighCmd velocity walking; pose and
velocity are the robot's own odometry (HighState). Walk and trot requests both ask for its trot.
  --robot-ip IP        the sport controller (default 192.168.123.161); 127.0.0.1 for the emulator
                       (quadctl emulate-go1 --level high)
  --robot-port P       default 8082
  --local-port P       default 8090
  --rate HZ            1000, 500 (default: the SDK's walking example) or 250
  --link-timeout S     no valid HighState for S seconds -> link_lost: the robot stops (zero
                       velocity for 1 s), then stands (default 0.1)
  --state-timeout S    HighState content not refreshed for S seconds (the robot refreshes it at
                       ~50 Hz) -> stale_state: stop, then stand; fresh again after 10 timely
                       refreshes (default 0.15: longer than --link-timeout, so silence is link_lost)
  --duration S         default 0: until SIGINT / SIGTERM / SIGHUP; then zero velocity for 0.5 s
                       and the stand until the robot reports it (0.5 to 2.5 s; a robot standing
                       down or damped keeps that command for 1 s)
  --quiet              no progress line
  -h, --help           this text
)";

struct Options {
  std::string command;
  std::string config = std::string(quadctl::source_dir()) + "/models/go1/quadctl.yaml";
  std::vector<std::string> sets;
  std::vector<std::pair<double, ModeRequest>> schedule;  // --at T:MODE, sorted by T
  std::vector<TrunkPush> pushes;                         // --push, sorted by T
  std::string path_file;
  std::string start;  // "" : not given (sim walk, robot passive)
  bool has_velocity = false, has_fixed_step = false;
  double velocity[3] = {0, 0, 0};
  double fixed_step[3] = {0, 0, 1};
  double duration = -1.0;  // < 0: not given (sim 30 s, robot until signalled)
  // robot options; empty / 0 / < 0: not given (the command's default: go1-low's or go1-high's)
  std::string robot_ip;
  int robot_port = 0, local_port = 0, rate = 0, power_level = 0;
  double link_timeout = -1.0, state_timeout = -1.0;
  bool check_offsets = false;
  bool has_reference_pose = false;
  double reference_pose[3] = {0, 0, 0};  // hip, thigh, calf [rad]; default: the lying pose
  bool realtime = false, suspended = false, standing = false, quantize = false;
  double suspended_height = 0.6, physics_dt = 0.0;
  std::string log, summary;
  bool log_timing = false;
  double log_max_bytes = 0;                               // --log-max-size; 0: no limit
  std::vector<std::pair<std::string, double>> log_rates;  // --log-rate CHANNEL=HZ
  std::string lcm_url = channels::kDefaultUrl;
  bool no_lcm = false, quiet = false;
  int rt_priority = 0;
  int64_t instance_id = 0;  // 0: not given (resolve_instance_id)
  bool allow_second_instance = false;
};

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "quadctl: %s\n(quadctl --help for the options)\n", what.c_str());
  std::exit(2);
}

double parse_number(const std::string& opt, const char* v) {
  double x = 0.0;
  if (!parse_decimal(v, x))
    usage_error(opt + ": expected a number, got '" + v + "' (decimal notation, finite)");
  return x;
}

// --push T:FX,FY,FZ[:DURATION]: time >= 0, then check_push_command (as an LCM push command).
TrunkPush parse_push(const std::string& v) {
  const std::string form =
      "--push: expected T:FX,FY,FZ[:DURATION] (e.g. 10:0,60,0 or 10:0,60,0:0.1), got '" + v + "'";
  std::vector<std::string> parts;
  for (std::size_t a = 0;;) {
    const std::size_t b = v.find(':', a);
    parts.push_back(v.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  if (parts.size() != 2 && parts.size() != 3) usage_error(form);
  TrunkPush p;
  const auto number = [&](const std::string& text, const char* what) {
    double x = 0.0;
    if (!parse_decimal(text, x)) usage_error(form + ": " + what + " '" + text + "' is not a number");
    return x;
  };
  p.time = number(parts[0], "the time");
  if (p.time < 0) usage_error("--push '" + v + "': the time must be >= 0 s");
  std::vector<std::string> f;
  for (std::size_t a = 0;;) {
    const std::size_t b = parts[1].find(',', a);
    f.push_back(parts[1].substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  if (f.size() != 3) usage_error(form + ": the force needs 3 components FX,FY,FZ");
  for (int k = 0; k < 3; ++k) p.force[k] = number(f[k], "a force component");
  if (parts.size() == 3) p.duration = number(parts[2], "the duration");
  // The LCM push command's check, the same words (control/command_checks.hpp).
  const std::string problem = check_push_command(p.force[0], p.force[1], p.force[2], p.duration);
  if (!problem.empty()) usage_error("--push '" + v + "': " + problem);
  return p;
}

// Whether two paths name one file, also through symbolic links and when neither exists yet.
bool same_file(const std::string& a, const std::string& b) {
  std::error_code ea, eb, e;
  if (std::filesystem::exists(a, ea) && std::filesystem::exists(b, eb))
    return std::filesystem::equivalent(a, b, e);
  return std::filesystem::weakly_canonical(a, ea) == std::filesystem::weakly_canonical(b, eb);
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
    else if (a == "--terrain") o.sets.push_back(std::string("terrain.type=") + value());
    else if (a == "--push") o.pushes.push_back(parse_push(value()));
    else if (a == "--path") o.path_file = value();
    else if (a == "--robot-ip") o.robot_ip = value();
    else if (a == "--robot-port" || a == "--local-port" || a == "--rate" || a == "--power-level") {
      const double v = parse_number(a, value());
      if (v != std::floor(v) || v < 1 || v > 65535) usage_error(a + ": expected a whole number");
      (a == "--robot-port"   ? o.robot_port
       : a == "--local-port" ? o.local_port
       : a == "--rate"       ? o.rate
                             : o.power_level) = static_cast<int>(v);
    } else if (a == "--link-timeout") o.link_timeout = parse_number(a, value());
    else if (a == "--state-timeout") o.state_timeout = parse_number(a, value());
    else if (a == "--check-offsets") o.check_offsets = true;
    else if (a == "--reference-pose") {
      for (double& v : o.reference_pose) v = parse_number(a, value());
      o.has_reference_pose = true;
    } else if (a == "--velocity") {
      for (double& v : o.velocity) v = parse_number(a, value());
      o.has_velocity = true;
    } else if (a == "--fixed-step") {
      for (double& v : o.fixed_step) v = parse_number(a, value());
      o.has_fixed_step = true;
    } else if (a == "--start") {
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
    } else if (a == "--standing") o.standing = true;
    else if (a == "--physics-dt") o.physics_dt = parse_number(a, value());  // range: the backend's
    else if (a == "--quantize") o.quantize = true;
    else if (a == "--log") o.log = value();
    else if (a == "--log-timing") o.log_timing = true;
    else if (a == "--log-max-size") {
      const std::string v = value();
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
        usage_error("--log-max-size: expected a size in bytes, e.g. 500M or 2G, got '" + v + "'");
      x *= scale;
      if (x < 1e6 || x > 1e13) usage_error("--log-max-size must be in [1M, 10000G]");
      o.log_max_bytes = x;
    } else if (a == "--log-rate") {
      const std::string v = value();
      const auto eq = v.find('=');
      if (eq == std::string::npos) usage_error("--log-rate: expected CHANNEL=HZ, got '" + v + "'");
      std::string ch = v.substr(0, eq);
      if (ch != "controller_state" && ch != "robot_state" && ch != "timing" && ch != "estimate")
        usage_error("--log-rate: CHANNEL is controller_state, robot_state, timing or estimate (status "
                    "events, link health and commands are always logged in full), got '" +
                    ch + "'");
      const double hz = parse_number(a, v.substr(eq + 1).c_str());
      if (hz <= 0) usage_error("--log-rate: HZ must be > 0");
      o.log_rates.emplace_back(ch, hz);
    } else if (a == "--summary") o.summary = value();
    else if (a == "--lcm-url") o.lcm_url = value();
    else if (a == "--no-lcm") o.no_lcm = true;
    else if (a == "--instance-id") {
      const std::string v = value();
      errno = 0;
      char* end = nullptr;
      const long long id = std::strtoll(v.c_str(), &end, 10);
      if (errno || end == v.c_str() || *end != '\0' || id < 1)
        usage_error("--instance-id: expected a whole number from 1 to 9223372036854775807, got '" + v + "'");
      o.instance_id = id;
    } else if (a == "--allow-second-instance") o.allow_second_instance = true;
    else if (a == "--quiet") o.quiet = true;
    else if (a == "--rt-priority") {
      const double p = parse_number(a, value());
      if (p < 0 || p > 99 || p != std::floor(p)) usage_error("--rt-priority: expected an integer in 0..99");
      o.rt_priority = static_cast<int>(p);
    } else usage_error("unknown option '" + a + "'");
  }
  const bool low = o.command == "go1-low", high = o.command == "go1-high", robot = low || high;
  if (o.start.empty()) o.start = robot ? "passive" : "walk";
  if (o.instance_id == 0) {                                              // docs/design.md, "Instances"
    if (o.command == "sim" && !o.realtime && !robot) o.instance_id = 1;  // deterministic: same log
    else {
      std::random_device rd;
      uint32_t id = 0;
      while (id == 0) id = rd();
      o.instance_id = id;
    }
  }
  if (o.duration < 0) o.duration = robot ? 0.0 : 30.0;
  if (robot) {
    if (o.start == "walk")
      usage_error(o.command + ": --start walk refused: on the robot the gait never starts by itself (--start "
                              "stand, then an LCM mode command, teleop or --at T:trot)");
    if (o.standing || o.physics_dt != 0.0 || o.quantize || o.suspended_height != 0.6)
      usage_error(o.command +
                  ": --standing, --physics-dt, --quantize and --suspended-height are sim options");
    if (!o.pushes.empty())
      usage_error(o.command + ": --push is a sim option (a robot cannot push itself; push it by hand)");
    o.realtime = true;  // a robot is never run faster than real time
  }
  if (low) {
    if (o.robot_ip.empty()) o.robot_ip = "192.168.123.10";
    if (o.robot_port == 0) o.robot_port = 8007;
    if (o.local_port == 0) o.local_port = 8090;
    if (o.rate == 0) o.rate = 1000;
    if (o.power_level == 0) o.power_level = 6;
    if (o.link_timeout < 0) o.link_timeout = 0.015;
    if (o.state_timeout >= 0) usage_error("--state-timeout is a go1-high option");
    if (o.rate != 1000 && o.rate != 500) usage_error("--rate: expected 1000 or 500 (Hz)");
    if (o.power_level < 1 || o.power_level > 10) usage_error("--power-level: expected 1..10");
    if (!(o.link_timeout >= 0.002 && o.link_timeout <= 1.0))
      usage_error("--link-timeout: expected 0.002 to 1 s");
    if (o.has_reference_pose && !o.check_offsets) usage_error("--reference-pose goes with --check-offsets");
    if (o.check_offsets && o.start != "passive")
      usage_error("--check-offsets keeps the robot passive: no --start");
  } else if (high) {
    if (o.robot_ip.empty()) o.robot_ip = "192.168.123.161";
    if (o.robot_port == 0) o.robot_port = 8082;
    if (o.local_port == 0) o.local_port = 8090;
    if (o.rate == 0) o.rate = 500;
    if (o.link_timeout < 0) o.link_timeout = 0.1;
    if (o.state_timeout < 0) o.state_timeout = 0.15;
    if (o.rate != 1000 && o.rate != 500 && o.rate != 250)
      usage_error("--rate: expected 1000, 500 or 250 (Hz)");
    if (!(o.link_timeout >= 0.01 && o.link_timeout <= 2.0))
      usage_error("--link-timeout: expected 0.01 to 2 s");
    if (!(o.state_timeout >= 0.025 && o.state_timeout <= 2.0))
      usage_error("--state-timeout: expected 0.025 to 2 s (HighState is refreshed every ~0.02 s)");
    if (o.power_level != 0 || o.check_offsets || o.has_reference_pose || o.suspended || o.has_fixed_step)
      usage_error(
          "go1-high: --power-level, --check-offsets, --reference-pose, --suspended and --fixed-step need "
          "the motors (go1-low); at the high level the robot's own gait drives them");
  } else if (o.check_offsets || o.has_reference_pose) {
    usage_error("--check-offsets and --reference-pose are go1-low options");
  } else if (!o.robot_ip.empty() || o.robot_port || o.local_port || o.rate || o.power_level ||
             o.link_timeout >= 0 || o.state_timeout >= 0) {
    usage_error("--robot-ip, --robot-port, --local-port, --rate, --power-level, --link-timeout and "
                "--state-timeout are "
                "robot options (go1-low, go1-high)");
  }
  if (o.rt_priority > 0 && !o.realtime) usage_error("--rt-priority needs --realtime");
  if (!o.log.empty() && !o.summary.empty() && same_file(o.log, o.summary))
    usage_error("--log and --summary name the same file ('" + o.log + "', '" + o.summary + "')");
  std::stable_sort(o.schedule.begin(), o.schedule.end(),  // same time: in the order given
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::stable_sort(o.pushes.begin(), o.pushes.end(),
                   [](const TrunkPush& x, const TrunkPush& y) { return x.time < y.time; });
  return o;
}

// The backend the command names, configured (open, nothing moves). MuJoCo's start-up checks
// (model agreement with the controller's URDF and config) live with the backend.
std::unique_ptr<RobotBackend> make_backend(const Options& o, const QuadctlConfig& config,
                                           const QuadrupedModel& model) {
  if (o.command == "go1-low") {
    Go1LowBackendOptions go;
    go.robot_ip = o.robot_ip;
    go.robot_port = o.robot_port;
    go.local_port = o.local_port;
    go.control_period = o.rate == 500 ? 0.002 : 0.001;
    go.power_level = o.power_level;
    go.link_timeout = o.link_timeout;
    go.expect_lying = !o.suspended;
    for (int j = 0; j < 3; ++j) go.lying_joints[j] = config.controller.modes.lying_joint_angles[j];
    auto backend = std::make_unique<Go1LowBackend>(go);
    if (backend->configure() == BackendStatus::Error)
      throw std::runtime_error(std::string("go1-low backend: ") + backend->error_message());
    return backend;
  }
  if (o.command != "sim") throw std::runtime_error("no backend for '" + o.command + "'");
  MujocoBackendOptions bo;
  bo.scene_path = config.mjcf_path;
  bo.physics_timestep = o.physics_dt;
  bo.suspended = o.suspended;
  bo.suspended_height = o.suspended_height;
  bo.initial_pose = o.standing ? InitialPose::Standing : InitialPose::Lying;
  bo.quantize_wire = o.quantize;
  bo.sensors = config.sensors;
  bo.apply_world = true;  // the config's sim and terrain sections
  bo.world = config.world;
  bo.scene_path = terrain_scene_path(config.mjcf_path, config.world.terrain.type);
  capture_mujoco_warnings();
  auto backend = std::make_unique<MujocoBackend>(bo);
  check_model_agreement(*backend, model, config.rotor_armature, config.source);
  if (backend->configure() == BackendStatus::Error)
    throw std::runtime_error(std::string(backend->name()) + " backend: " + backend->error_message());
  return backend;
}

ControllerSettings run_settings(const Options& o, const QuadctlConfig& config) {
  ControllerSettings settings = controller_settings(config);
  settings.auto_walk = o.start == "walk";
  settings.auto_stand = o.start == "stand";
  if (o.has_velocity && o.has_fixed_step) usage_error("--velocity and --fixed-step exclude each other");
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
  if (o.command == "go1-low" &&
      o.link_timeout >= settings.safety.max_stale_ticks * (o.rate == 500 ? 0.002 : 0.001))
    usage_error("--link-timeout must be shorter than safety.max_stale_ticks control periods (the link "
                "watchdog reports link_lost before the controller's stale-state check)");
  if (o.command == "go1-low" || o.command == "go1-high") {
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

// `final_mode`: the controller's at the end; `pose`: what the walking metrics' pose came from
// (pose_source_name, or "odometry" for the robot's own at the high level).
void print_summary(const Options& o, const ControlLoopStats& st, const LcmBridgeStats& lcm,
                   ControlMode final_mode, const char* pose, const QuadrupedModel& model, double dt) {
  const double sim_time = st.ticks * dt, wall = st.wall_time;
  const double rms = st.rms_path_error();
  const TickTimeHistogram& h = st.compute_times;
  const double displacement = st.displacement();
  const bool odometry = std::strcmp(pose, "odometry") == 0;  // the robot's own (go1-high)
  const char* metrics_pose = st.metrics_from_ground_truth ? "ground truth"
                             : odometry                   ? "odometry"
                                                          : "estimate";
  std::printf("quadctl %s summary\n", o.command.c_str());
  std::printf("  simulated %.3f s in %.3f s wall (%.1fx real time), %ld ticks\n", sim_time, wall,
              wall > 0 ? sim_time / wall : 0.0, st.ticks);
  std::printf("  final mode %s, falls %ld, status events %ld\n", control_mode_name(final_mode), st.falls,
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
                st.distance, metrics_pose, st.walk_time, st.walk_time > 0 ? st.distance / st.walk_time : 0.0,
                displacement, st.walk_time > 0 ? displacement / st.walk_time : 0.0);
    std::printf("  RMS path error after the first 5 s of walking: %.4f m (pose: %s)\n", rms, pose);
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
  if (o.realtime)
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
  if (mujoco_warning_count() > 0)
    std::printf("  MuJoCo warnings: %ld, last: %s\n", mujoco_warning_count(), last_mujoco_warning());
  std::printf("  peak |torque| / limit per joint (applied, over every physics step; [ticks the command was "
              "clamped at the limit]):\n");
  for (int leg = 0; leg < kNumLegs; ++leg) {
    std::printf("    %s", leg_name(leg));
    for (int j = 0; j < 3; ++j)
      std::printf("  %s %5.2f/%5.2f [%ld]", joint_suffix(j), st.peak_torque[3 * leg + j],
                  model.legs[leg].limits[j].effort, st.saturated_ticks[3 * leg + j]);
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
              static_cast<long long>(o.instance_id),
              static_cast<unsigned long long>(lcm.other_instance_commands));
  if (!o.log.empty())
    std::printf("  log: %.1f MB written%s\n", lcm.log_bytes * 1e-6,
                lcm.log_size_limited ? " (stopped at --log-max-size; later events not written)" : "");
}

// A summary path that exists and is not a regular file (a device, a pipe: /dev/full, /dev/stdout)
// is written in place; anything else is replaced by renaming a temporary file.
bool written_in_place(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  return std::filesystem::exists(status) && !std::filesystem::is_regular_file(status);
}

bool summary_json(std::ostream& js, const ControlLoopStats& st, const LcmBridgeStats& lcm,
                  ControlMode final_mode, const char* pose, const QuadrupedModel& model, const char* backend,
                  double dt, int64_t instance, const SimWorldSettings* world) {
  const double sim_time = st.ticks * dt, wall = st.wall_time;
  const double rms = st.rms_path_error();
  const double displacement = st.displacement();
  const TickTimeHistogram& h = st.compute_times;
  js.precision(9);
  js << "{\n  \"sim_time\": " << sim_time << ",\n  \"wall_time\": " << wall
     << ",\n  \"real_time_factor\": " << (wall > 0 ? sim_time / wall : 0.0) << ",\n  \"ticks\": " << st.ticks
     << ",\n  \"instance\": " << instance << ",\n  \"backend\": \"" << backend
     << "\",\n  \"backend_status\": \"" << backend_status_name(st.end_status) << "\""
     << ",\n  \"final_mode\": \"" << control_mode_name(final_mode) << "\",\n  \"falls\": " << st.falls
     << ",\n  \"status_events\": " << st.events << ",\n  \"fell\": " << (st.falls > 0 ? "true" : "false")
     << ",\n  \"fall_time\": ";
  if (std::isfinite(st.first_fall_time)) js << st.first_fall_time;
  else js << "null";
  js << ",\n  \"max_roll\": " << st.max_roll << ",\n  \"max_pitch\": " << st.max_pitch
     << ",\n  \"saturated_ticks_total\": ";
  long saturated = 0;
  for (long n : st.saturated_ticks) saturated += n;
  js << saturated << ",\n  \"pushes\": [";
  for (int i = 0; i < st.num_pushes; ++i) {
    const ControlLoopStats::AppliedPush& a = st.pushes[i];
    js << (i ? ", " : "") << "{\"time\": " << a.push.time << ", \"force\": [" << a.push.force[0] << ", "
       << a.push.force[1] << ", " << a.push.force[2] << "], \"duration\": " << a.push.duration
       << ", \"source\": \"" << (a.from_lcm ? "lcm" : "command_line")
       << "\", \"applied\": " << (a.applied ? "true" : "false") << "}";
  }
  js << "],\n  \"pushes_total\": " << st.pushes_total << ",\n  \"pushes_refused\": " << st.pushes_refused;
  if (world) {  // the simulated world (sim only)
    const TerrainSettings& t = world->terrain;
    js << ",\n  \"world\": {\"floor_friction\": [" << world->floor_friction[0] << ", "
       << world->floor_friction[1] << ", " << world->floor_friction[2]
       << "], \"payload_mass\": " << world->payload_mass << ", \"payload_position\": ["
       << world->payload_position[0] << ", " << world->payload_position[1] << ", "
       << world->payload_position[2] << "], \"terrain\": {\"type\": \"" << terrain_type_name(t.type)
       << "\", \"start\": " << t.start << ", \"length\": " << t.length << ", \"width\": " << t.width
       << ", \"step_height\": " << t.step_height << ", \"ramp_angle\": " << t.ramp_angle
       << ", \"rough_amplitude\": " << t.rough_amplitude << ", \"rough_seed\": " << t.rough_seed
       << ", \"patch_friction\": " << t.patch_friction << "}}";
  }
  js << ",\n  \"metrics_pose\": \""
     << (st.metrics_from_ground_truth         ? "ground_truth"
         : std::strcmp(pose, "odometry") == 0 ? "odometry"
                                              : "estimate")
     << "\""
     << ",\n  \"path_error_pose\": \"" << pose << "\""
     << ",\n  \"pose_known\": " << (st.pose_known ? "true" : "false");
  if (st.pose_known) js << ",\n  \"distance\": " << st.distance << ",\n  \"displacement\": " << displacement;
  else  // a robot run without a pose: unknown, not zero
    js << ",\n  \"distance\": null,\n  \"displacement\": null";
  // the trunk's x, y at the last walking tick (a terrain's feature crossed: walk_end_x beyond it)
  if (st.pose_known && st.walk_to.allFinite())
    js << ",\n  \"walk_end_x\": " << st.walk_to.x() << ",\n  \"walk_end_y\": " << st.walk_to.y();
  else js << ",\n  \"walk_end_x\": null,\n  \"walk_end_y\": null";
  js << ",\n  \"walk_time\": " << st.walk_time << ",\n  \"mean_speed\": ";
  if (st.pose_known) js << (st.walk_time > 0 ? st.distance / st.walk_time : 0.0);
  else js << "null";
  js << ",\n  \"rms_path_error\": ";
  if (std::isfinite(rms)) js << rms;
  else js << "null";
  if (st.estimator.ran) {  // pose_source = estimator with ground truth (a simulation)
    const ControlLoopStats::Estimator& e = st.estimator;
    const double rms_v = e.rms_velocity_error();
    js << ",\n  \"estimator\": {\"final_drift\": " << e.final_drift << ", \"final_drift_percent\": ";
    if (st.distance > 0) js << 100.0 * e.final_drift / st.distance;
    else js << "null";
    js << ", \"final_yaw_error_deg\": " << e.final_yaw_error * 180.0 / M_PI << ", \"rms_velocity_error\": ";
    if (std::isfinite(rms_v)) js << rms_v;
    else js << "null";
    js << ", \"max_position_error\": " << e.max_position_error << ", \"invalid_time\": " << e.invalid_time
       << "}";
  }
  js << ",\n  \"compute_time_median\": " << h.percentile(0.5)
     << ",\n  \"compute_time_p99\": " << h.percentile(0.99) << ",\n  \"compute_time_max\": " << h.max
     << ",\n  \"slow_ticks\": " << h.over_half_period << ",\n  \"overruns\": " << st.overruns
     << ",\n  \"worst_period_error\": " << st.worst_period_error << ",\n  \"stale_ticks\": " << st.stale_ticks
     << ",\n  \"allocations\": " << st.allocations << ",\n  \"allocation_ticks\": " << st.allocation_ticks
     << ",\n  \"peak_torque\": [";
  for (int j = 0; j < kNumJoints; ++j) js << (j ? ", " : "") << st.peak_torque[j];
  js << "],\n  \"saturated_ticks\": [";
  for (int j = 0; j < kNumJoints; ++j) js << (j ? ", " : "") << st.saturated_ticks[j];
  js << "],\n  \"torque_limit\": [";
  for (int j = 0; j < kNumJoints; ++j) js << (j ? ", " : "") << model.legs[j / 3].limits[j % 3].effort;
  js << "],\n  \"lcm_received\": " << lcm.received << ",\n  \"lcm_rejected\": " << lcm.rejected
     << ",\n  \"lcm_other_instance\": " << lcm.other_instance_commands
     << ",\n  \"suppressed_status\": " << lcm.suppressed_status << ",\n  \"logged\": " << lcm.logged
     << ",\n  \"log_errors\": " << lcm.log_errors << ",\n  \"unlogged_oversize\": " << lcm.unlogged_oversize
     << ",\n  \"unlogged_ring_full\": " << lcm.unlogged_ring_full << ",\n  \"log_bytes\": " << lcm.log_bytes
     << ",\n  \"log_size_limited\": " << (lcm.log_size_limited ? "true" : "false")
     << ",\n  \"log_skipped\": " << lcm.log_skipped << ",\n  \"dropped_telemetry\": " << lcm.dropped_telemetry
     << ",\n  \"dropped_robot_state\": " << lcm.dropped_robot_state
     << ",\n  \"dropped_status\": " << lcm.dropped_status;
  if (st.has_link) {
    const LinkHealth& l = st.link;
    js << ",\n  \"link\": {\"sent\": " << l.sent << ", \"send_errors\": " << l.send_errors
       << ", \"datagrams\": " << l.datagrams << ", \"valid\": " << l.valid
       << ", \"crc_errors\": " << l.crc_errors << ", \"short_packets\": " << l.short_packets
       << ", \"bad_packets\": " << l.bad_packets << ", \"old_states\": " << l.old_states
       << ", \"stale_ticks\": " << l.stale_ticks << ", \"tick_gaps\": " << l.tick_gaps
       << ", \"max_tick_gap\": " << l.max_tick_gap << ", \"link_lost\": " << l.link_lost
       << ", \"damping_forced\": " << l.damping_forced << ", \"power_trips\": " << l.power_trips
       << ", \"position_trips\": " << l.position_trips << ", \"clamped\": " << l.clamped
       << ", \"latency_mean\": " << l.mean_latency() << ", \"latency_max\": " << l.latency_max << "}";
  }
  js << "\n}\n";
  js.flush();
  return static_cast<bool>(js);
}

// The summary goes to a temporary file renamed into place at the end, so a run that dies never
// leaves a truncated summary nor destroys an earlier one.
bool write_summary_json(const std::string& path, int64_t instance, const ControlLoopStats& st,
                        const LcmBridgeStats& lcm, ControlMode final_mode, const char* pose,
                        const QuadrupedModel& model, const char* backend, double dt,
                        const SimWorldSettings* world) {
  if (written_in_place(path)) {
    std::ofstream js(path);
    return js && summary_json(js, st, lcm, final_mode, pose, model, backend, dt, instance, world);
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream js(tmp);
    if (!js || !summary_json(js, st, lcm, final_mode, pose, model, backend, dt, instance, world)) {
      std::remove(tmp.c_str());
      return false;
    }
  }
  return std::rename(tmp.c_str(), path.c_str()) == 0;
}

// go1-low --check-offsets: 2 s of zero-torque commands while the robot keeps still; each joint's
// mean measured angle against the reference pose and against the same joint of its mirror leg
// (FR-FL, RR-RL: the hips mirrored). A joint whose zero is off shows in both. Exit 0 / 1.
int check_offsets(const Options& o, const QuadctlConfig& config, RobotBackend& backend) {
  constexpr double kTolerance = 0.05;  // [rad]
  constexpr int kTicks = 2000;
  double ref[3];
  for (int j = 0; j < 3; ++j)
    ref[j] = o.has_reference_pose ? o.reference_pose[j] : config.controller.modes.lying_joint_angles[j];
  if (backend.activate() == BackendStatus::Error) {
    std::fprintf(stderr, "quadctl: go1-low start-up: %s\n", backend.error_message());
    backend.deactivate();
    return 1;
  }
  MotorCommands zero_torque;  // servo mode, PosStopF, VelStopF, no gains, no torque
  std::array<double, kNumJoints> sum{}, sum_sq{};
  int n = 0;
  timespec next = monotonic_now();
  RobotState s;
  for (int tick = 0; tick < kTicks && !g_stop.load(); ++tick) {
    const BackendStatus r = backend.read(s);
    if (r == BackendStatus::Error) break;
    if (r == BackendStatus::Ok) {
      for (int j = 0; j < kNumJoints; ++j) {
        sum[j] += s.q[j];
        sum_sq[j] += s.q[j] * s.q[j];
      }
      ++n;
    }
    backend.write(zero_torque);
    add_period(next, backend.control_period());
    sleep_until(next, g_stop);
  }
  backend.deactivate();
  if (n < kTicks / 2) {
    std::fprintf(stderr, "quadctl: --check-offsets: only %d fresh states in %d ticks\n", n, kTicks);
    return 1;
  }
  std::array<double, kNumJoints> mean{};
  for (int j = 0; j < kNumJoints; ++j) mean[j] = sum[j] / n;
  std::printf(
      "joint offset check: %d states over %.1f s, robot %s; reference pose (%.3f, %.3f, %.3f) rad%s\n", n,
      kTicks * backend.control_period(), o.suspended ? "hanging" : "lying", ref[0], ref[1], ref[2],
      o.has_reference_pose ? "" : " (lying)");
  std::printf("  joint       measured   std      reference  diff     mirror diff\n");
  bool ok = true;
  const QuadrupedModel& model = *config.model;
  for (int j = 0; j < kNumJoints; ++j) {
    const int leg = j / 3, k = j % 3;
    const double sign = (k == 0 && (leg == 0 || leg == 2)) ? -1.0 : 1.0;  // right hips mirrored
    const double reference = sign * ref[k];
    const double stdev = std::sqrt(std::max(0.0, sum_sq[j] / n - mean[j] * mean[j]));
    const int mirror = 3 * (leg ^ 1) + k;  // FR <-> FL, RR <-> RL
    const double mirror_diff = (k == 0 ? mean[j] + mean[mirror] : mean[j] - mean[mirror]);
    const bool bad = std::abs(mean[j] - reference) > kTolerance || std::abs(mirror_diff) > kTolerance;
    ok = ok && !bad;
    std::printf("  %-14s %+8.4f  %7.4f  %+8.4f  %+8.4f  %+8.4f%s\n", model.legs[leg].joint_names[k].c_str(),
                mean[j], stdev, reference, mean[j] - reference, mirror_diff,
                bad ? "   <-- off by more than 0.05 rad" : "");
  }
  std::printf("%s\n",
              ok ? "all joints agree with the reference pose and their mirror within 0.05 rad"
                 : "some joints disagree: check their zero (the robot still, in the reference pose?)");
  return ok ? 0 : 1;
}

int run(const Options& o) {
  // ---- start-up: everything that can fail or allocate happens here -------------------------
  QuadctlConfig config = load_config(o.config, o.sets);
  const bool high = o.command == "go1-high";
  if (o.command != "sim" && config.sensors.model != SensorModelKind::Ideal)
    usage_error(o.command + ": sensors.model=" + sensor_model_name(config.sensors.model) +
                " refused: the robot has real sensors (the sensors section is for sim; use ideal)");
  if (!o.path_file.empty()) {
    const PathConfig p = load_path_file(o.path_file);
    config.controller.path = p.spec;
    config.controller.path_from_start = p.from_start;
    const std::string problem = check_path_spec(
        p.spec, command_limits(config.controller.safety.max_velocity));  // as the bridge would
    if (!problem.empty()) throw std::runtime_error("--path '" + o.path_file + "': " + problem);
  }
  const QuadrupedModel& model = *config.model;  // loaded once, by the config loader
  const ControllerSettings settings = run_settings(o, config);
  // The full stack against a RobotBackend (sim, go1-low), or the body-control stage alone against
  // the robot's own gait (go1-high).
  std::unique_ptr<QuadrupedController> controller;
  std::unique_ptr<RobotBackend> backend;
  std::unique_ptr<HighLevelController> high_controller;
  std::unique_ptr<Go1HighBackend> high_backend;
  if (high) {
    high_controller = std::make_unique<HighLevelController>(settings, HighLevelSettings{},
                                                            robot_frame_point(model, settings));
    Go1HighBackendOptions ho;
    ho.robot_ip = o.robot_ip;
    ho.robot_port = o.robot_port;
    ho.local_port = o.local_port;
    ho.control_period = 1.0 / o.rate;
    ho.link_timeout = o.link_timeout;
    ho.state_timeout = o.state_timeout;
    high_backend = std::make_unique<Go1HighBackend>(ho);
    if (high_backend->configure() == BackendStatus::Error)
      throw std::runtime_error(std::string("go1-high backend: ") + high_backend->error_message());
  } else {
    controller = std::make_unique<QuadrupedController>(model, settings);
    backend = make_backend(o, config, model);
  }
  const double dt = high ? high_backend->control_period() : backend->control_period();
  const char* backend_name = high ? high_backend->name() : backend->name();
  if (o.check_offsets) {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::signal(SIGHUP, on_signal);
    return check_offsets(o, config, *backend);
  }

  for (const std::string& f : {o.log, o.summary}) {  // create the output folders
    const std::filesystem::path parent = std::filesystem::path(f).parent_path();
    std::error_code ec;
    if (!f.empty() && !parent.empty()) std::filesystem::create_directories(parent, ec);
  }
  if (!o.summary.empty()) {  // fail now, not after the run, and leave an earlier summary alone
    bool writable;
    if (written_in_place(o.summary)) {
      writable = static_cast<bool>(std::ofstream(o.summary, std::ios::app));
    } else {
      const std::string probe = o.summary + ".tmp";
      writable = static_cast<bool>(std::ofstream(probe));
      std::remove(probe.c_str());
    }
    if (!writable) throw std::runtime_error("--summary '" + o.summary + "': cannot write the file");
  }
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
  lo.limits = command_limits(
      config.controller.safety.max_velocity);  // the bridge's checks (control/command_checks.hpp)
  lo.instance_id = o.instance_id;
  // Another quadctl on the URL (docs/design.md, "Instances"): its telemetry would interleave with
  // ours and one command would drive both. Heard within kInstanceCheck (it publishes timing_t every
  // tick); not in-process (memq://: nobody else there).
  if (lo.url.rfind("memq://", 0) != 0) {
    constexpr double kInstanceCheck = 0.3;  // [s]
    const std::vector<SeenInstance> others = listen_for_instances(lo.url, kInstanceCheck);
    if (!others.empty()) {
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
                     "quadctl: another quadctl (instance %s) already publishes on %s; "
                     "--allow-second-instance to run anyway\n",
                     ids.c_str(), lo.url.c_str());
        return 2;
      }
      if (same) {
        std::fprintf(stderr,
                     "quadctl: another quadctl with this instance id (%lld) already publishes on %s: give "
                     "--instance-id another value\n",
                     static_cast<long long>(o.instance_id), lo.url.c_str());
        return 2;
      }
      std::fprintf(stderr,
                   "quadctl: warning: another quadctl (instance %s) publishes on %s too "
                   "(--allow-second-instance); address this one with --instance %lld in the tools\n",
                   ids.c_str(), lo.url.c_str(), static_cast<long long>(o.instance_id));
    }
  }
  LcmBridge bridge(lo);
  bridge.start();

  ControlLoopOptions loop_options;
  loop_options.realtime = o.realtime;
  loop_options.max_ticks = o.duration > 0 ? static_cast<long>(std::llround(o.duration / dt)) : -1;
  loop_options.schedule = o.schedule;
  loop_options.pushes = o.pushes;
  std::unique_ptr<ControlLoop> loop;
  std::unique_ptr<HighLevelLoop> high_loop;
  if (high)
    high_loop = std::make_unique<HighLevelLoop>(*high_backend, *high_controller, bridge, loop_options);
  else loop = std::make_unique<ControlLoop>(*backend, *controller, bridge, loop_options);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);  // the terminal closed: stop the same way (damping, log, summary)

  if (!o.quiet)
    std::fprintf(stderr, "quadctl %s: instance %lld, %s, %s, start %s from %s, %s%s\n", o.command.c_str(),
                 static_cast<long long>(o.instance_id), gait_name(config.controller.gait.type),
                 settings.modes.velocity_source == VelocitySource::Path       ? "path follower"
                 : settings.modes.velocity_source == VelocitySource::Command  ? "LCM velocity"
                 : settings.modes.velocity_source == VelocitySource::Constant ? "constant velocity"
                                                                              : "fixed step",
                 o.start.c_str(),
                 high ? "the robot's sport mode"
                 : o.command == "go1-low"
                     ? (o.suspended ? "hanging" : "lying")
                     : initial_pose_name(o.standing ? InitialPose::Standing : InitialPose::Lying),
                 o.realtime ? "real time" : "as fast as possible", o.suspended ? ", suspended" : "");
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
  ControlLoopProgress progress;
  std::atomic<bool> loop_done{false};
  std::thread printer;
  if (!o.quiet)
    printer = std::thread([&] {
      double printed = 0.0;
      while (!loop_done.load()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        const double t = progress.time.load();
        if (t - printed >= 5.0) {
          printed = t;
          std::fprintf(stderr, "  t = %6.1f s  %-9s x = %+6.2f y = %+6.2f  distance %.2f m\n", t,
                       control_mode_name(static_cast<ControlMode>(progress.mode.load())), progress.x.load(),
                       progress.y.load(), progress.distance.load());
        }
      }
    });
  // ---- the 1 kHz loop ------------------------------------------------------------------------
  const int exit_code = high ? high_loop->run(g_stop, &progress) : loop->run(g_stop, &progress);
  loop_done.store(true);
  if (printer.joinable()) printer.join();
  bridge.stop();
  const LcmBridgeStats lcm = bridge.stats();

  // ---- summary ---------------------------------------------------------------------------------
  const ControlLoopStats& stats = high ? high_loop->stats() : loop->stats();
  const ControlMode final_mode = high ? high_controller->mode() : controller->mode();
  const char* pose = high ? "odometry" : pose_source_name(settings.modes.pose_source);
  print_summary(o, stats, lcm, final_mode, pose, model, dt);
  if (high) {
    const Go1HighRefreshStats& r = high_backend->refresh_stats();
    std::printf(
        "  HighState: %llu refreshes (%.1f Hz mean, longest interval %.1f ms), stale %llu times; %llu "
        "twists clamped into the sport mode's ranges; %llu walks forced to zero velocity\n",
        (unsigned long long)r.refreshes, r.rate(), r.max_interval * 1e3, (unsigned long long)r.stale_periods,
        (unsigned long long)r.velocity_clamps, (unsigned long long)stats.link.damping_forced);
  }
  int rc = exit_code;
  if (!o.summary.empty() &&
      !write_summary_json(o.summary, o.instance_id, stats, lcm, final_mode, pose, model, backend_name, dt,
                          o.command == "sim" ? &config.world : nullptr)) {
    std::fprintf(stderr, "quadctl: cannot write the summary '%s': %s\n", o.summary.c_str(),
                 std::strerror(errno));
    rc = 1;
  }
  if (bridge.log_error()[0] != '\0' || lcm.log_errors > 0) {  // never a false success
    std::fprintf(stderr, "quadctl: the log is incomplete: %s; %llu events lost\n", bridge.log_error(),
                 static_cast<unsigned long long>(lcm.log_errors));
    rc = 1;
  }
  return rc;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]) == "emulate-go1") return emulate_go1_main(argc, argv);
  const Options o = parse(argc, argv);
  if (o.command != "sim" && o.command != "go1-low" && o.command != "go1-high")
    usage_error("unknown command '" + o.command + "' (expected sim, go1-low or go1-high)");
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quadctl: %s\n", e.what());
    return 2;
  }
}
