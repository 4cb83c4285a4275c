// quadctl emulate-go1: options, the UDP socket, the two clocks (--lockstep, --realtime), the record
// writer, the ground-truth publisher and the summary around Go1Emulator (docs/go1-emulator.md).
#include "app/commands/commands.hpp"
#include "app/source_dir.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "app/config.hpp"
#include "comm/channels.hpp"
#include "comm/lcm_messages.hpp"
#include "common/clock.hpp"
#include "emulator/go1_emulator.hpp"
#include "emulator/go1_sport_mode_stand_in.hpp"
#include "quadctl_lcm/robot_state_t.hpp"

namespace quadctl {
namespace {

constexpr char kTruthChannel[] = "GO1_EMULATOR_TRUTH";  // robot_state_t, ground truth for test oracles

const char* kEmulateUsage =
    R"(usage: quadctl emulate-go1 [--level low|high] (--lockstep | --realtime) [options]

Answers on UDP as the Go1 does, with the Go1 simulated in MuJoCo. For testing quadctl go1-low,
go1-high and Unitree's SDK on loopback, inside a private network namespace (docs/go1-emulator.md).

level:
  --level low          (default) the low-level motor board: 614-byte LowCmd in, 807-byte
                       LowState out (docs/go1-protocol.md), port 8007
  --level high         the high level (sport mode): 129-byte HighCmd in, 1087-byte HighState out
                       ("encrypted" CRC), port 8082. A STAND-IN, NOT UNITREE'S GAIT: quadctl's own
                       controller walks the robot (HighCmd mode 0/1/6/8 stand, 2 trot at
                       velocity/yawSpeed within the config's safety.max_velocity, 2 with gaitType
                       0 stand, 5 lie down, 7 damping; 3, 4, 9+ ignored; euler, bodyHeight and
                       footRaiseHeight are not applied). It stands up at the first HighCmd
                       (unless mode 5 or 7). HighState.position is the controller's estimator
                       (odometry that drifts: the Go1 sensor model feeds it)
  --state-rate HZ      (high) HighState content refreshed every 1/HZ emulated seconds, the same
                       bytes sent in between (default 50: a Go1's HighState is fresh at ~50 Hz)
  --ideal-sensors      (high) the simulator's exact sensors instead of the Go1 sensor model
                       (config sensors: section, its figures and sensors.seed)

clock (one is required):
  --lockstep           one control period (1 ms) of physics per valid command received, then the
                       reply; deterministic (for CI)
  --steps-per-command N (lockstep) N periods of physics per command, then one reply: 2 for a
                       client at 500 Hz (quadctl go1-low --rate 500, go1-high); default 1
  --realtime           its own 1 kHz clock; each tick applies the newest valid command queued,
                       steps and sends the state to the last sender; the last command is held
  --command-timeout S  (realtime, low) damping on every motor once no valid command came for S
                       seconds; default: hold the last command forever (the real boards'
                       behaviour is undocumented, docs/go1-protocol.md §16)
robot:
  --config FILE        run configuration (default: models/go1/quadctl.yaml): the MuJoCo scene
  --set KEY=VALUE      override one config key (repeatable)
  --standing           (low) start standing (the scene's home keyframe); default lying on the floor
  --suspended          trunk held in the air (hung robot)
  --suspended-height M trunk height when suspended [m] (default 0.6)
  --physics-dt S       MuJoCo step (default: the model's, 0.0005); must divide 0.001
network (loopback only):
  --port P             UDP port to listen on (default 8007 low, 8082 high: the Go1's)
  --bind-ip A          address to bind (default 127.0.0.1); anything but 127.0.0.0/8 is refused
                       without --allow-network
  --allow-network      allow a non-loopback address (refused when QUADCTL_TEST or CI is set)
faults (times are emulated seconds; random ones seeded, deterministic with --lockstep):
  --seed N             random seed (default 1)
  --loss P             drop each reply with probability P
  --burst-loss T:N     from time T drop N consecutive replies
  --reorder P          swap a reply with the next one with probability P
  --delay K            send every reply K ticks late (0..1000)
  --corrupt P          flip one byte of a reply's CRC-covered range with probability P
  --silence-after T    no replies from time T on (commands still applied and recorded)
  (--level high takes --seed, --loss, --burst-loss, --delay, --corrupt, --silence-after and
  --state-rate; the ones below, --reorder and --record are low level only)
  --overheat J@T       from time T motor J (0..11) reports mode 0x08 and applies no torque
                       (repeatable)
  --power-cut T        from time T every motor applies no torque (limp legs) and reports 0x00
  --no-foot-sensors    footForce all 0 (a Go1 Air)
  --imu-bias GX,GY,GZ  added to the gyroscope [rad/s]
  --joint-offset J:RAD added to motor J's measured q (repeatable)
outputs:
  --record FILE        (low) JSON lines: every valid command, bad packet and fault (the oracle)
  --record-states      (low) also every LowState sent
  --summary FILE       the end-of-run summary as JSON (also printed)
  --lcm-url URL        LCM provider for ground truth on GO1_EMULATOR_TRUTH (robot_state_t)
                       (default udpm://239.255.76.67:7667?ttl=0)
  --no-lcm             no ground truth publisher
  --duration S         emulated seconds to run (default 0 = until SIGINT/SIGTERM/SIGHUP)
  --quiet              no start-up line
  -h, --help           this text
)";

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "quadctl emulate-go1: %s\n(quadctl emulate-go1 --help for the options)\n",
               what.c_str());
  std::exit(2);
}

double parse_number(const std::string& opt, const std::string& v) {
  double x = 0.0;
  if (!parse_decimal(v, x))
    usage_error(opt + ": expected a number, got '" + v + "' (decimal notation, finite)");
  return x;
}

int parse_int(const std::string& opt, const std::string& v, long lo, long hi) {
  const double x = parse_number(opt, v);
  if (x != std::floor(x) || x < lo || x > hi)
    usage_error(opt + ": expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) +
                ", got '" + v + "'");
  return static_cast<int>(x);
}

double parse_probability(const std::string& opt, const std::string& v) {
  const double p = parse_number(opt, v);
  if (p < 0.0 || p > 1.0) usage_error(opt + ": expected a probability in [0, 1], got '" + v + "'");
  return p;
}

double parse_time(const std::string& opt, const std::string& v) {
  const double t = parse_number(opt, v);
  if (t < 0.0) usage_error(opt + ": the time must be >= 0, got '" + v + "'");
  return t;
}

struct Options {
  enum class Level { Low, High } level = Level::Low;
  enum class Clock { None, Lockstep, Realtime } clock = Clock::None;
  std::string config = std::string(quadctl::source_dir()) + "/models/go1/quadctl.yaml";
  std::vector<std::string> sets;
  bool standing = false, suspended = false;
  double suspended_height = 0.6, physics_dt = 0.0;
  int port = 8007;
  std::string bind_ip = "127.0.0.1";
  bool allow_network = false;
  Go1EmulatorFaults faults;
  double command_timeout = 0.0;
  std::string record, summary;
  bool record_states = false;
  std::string lcm_url = channels::kDefaultUrl;
  bool no_lcm = false, quiet = false;
  double duration = 0.0;
  int steps_per_command = 1;  // --lockstep: control periods (1 ms) of physics per command
  bool port_given = false;
  double state_rate = 50.0;  // --level high: HighState refreshes per emulated second
  bool ideal_sensors = false;
  std::vector<std::string> low_only;   // options given that only the low level has
  std::vector<std::string> high_only;  // options given that only the high level has
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    static const char* const kLowOnly[] = {
        "--command-timeout", "--standing", "--reorder",      "--overheat", "--power-cut",
        "--no-foot-sensors", "--imu-bias", "--joint-offset", "--record",   "--record-states"};
    for (const char* l : kLowOnly)
      if (a == l) o.low_only.push_back(a);
    if (a == "--state-rate" || a == "--ideal-sensors") o.high_only.push_back(a);
    if (a == "-h" || a == "--help") {
      std::fputs(kEmulateUsage, stdout);
      std::exit(0);
    } else if (a == "--level") {
      const std::string v = value();
      if (v == "low") o.level = Options::Level::Low;
      else if (v == "high") o.level = Options::Level::High;
      else usage_error("--level: expected low or high, got '" + v + "'");
    } else if (a == "--state-rate") {
      o.state_rate = parse_number(a, value());
      if (o.state_rate <= 0.0 || o.state_rate > 1000.0)
        usage_error("--state-rate: expected a rate in (0, 1000] Hz, got '" + std::string(argv[i]) + "'");
    } else if (a == "--ideal-sensors") o.ideal_sensors = true;
    else if (a == "--lockstep" || a == "--realtime") {
      const Options::Clock c = a == "--lockstep" ? Options::Clock::Lockstep : Options::Clock::Realtime;
      if (o.clock != Options::Clock::None && o.clock != c)
        usage_error("--lockstep and --realtime exclude each other");
      o.clock = c;
    } else if (a == "--command-timeout") {
      o.command_timeout = parse_number(a, value());
      if (o.command_timeout <= 0.0) usage_error("--command-timeout must be > 0 s");
    } else if (a == "--config") o.config = value();
    else if (a == "--set") o.sets.push_back(value());
    else if (a == "--standing") o.standing = true;
    else if (a == "--suspended") o.suspended = true;
    else if (a == "--suspended-height") {
      o.suspended_height = parse_number(a, value());
      if (o.suspended_height < 0.4 || o.suspended_height > 5.0)
        usage_error("--suspended-height must be in [0.4, 5] m (the legs must hang free)");
    } else if (a == "--physics-dt") o.physics_dt = parse_number(a, value());
    else if (a == "--port") {
      o.port = parse_int(a, value(), 1, 65535);
      o.port_given = true;
    } else if (a == "--bind-ip") o.bind_ip = value();
    else if (a == "--allow-network") o.allow_network = true;
    else if (a == "--seed") {
      const std::string v = value();
      char* end = nullptr;
      errno = 0;
      const unsigned long long s = std::strtoull(v.c_str(), &end, 10);
      if (errno || end == v.c_str() || *end != '\0' || v[0] == '-')
        usage_error("--seed: expected a non-negative integer, got '" + v + "'");
      o.faults.seed = s;
    } else if (a == "--loss") o.faults.loss = parse_probability(a, value());
    else if (a == "--burst-loss") {
      const std::string v = value();
      const auto colon = v.find(':');
      if (colon == std::string::npos) usage_error("--burst-loss: expected T:N, got '" + v + "'");
      o.faults.burst_loss_time = parse_time(a, v.substr(0, colon));
      o.faults.burst_loss_count = parse_int(a, v.substr(colon + 1), 0, 1000000000);
    } else if (a == "--reorder") o.faults.reorder = parse_probability(a, value());
    else if (a == "--delay") o.faults.delay_ticks = parse_int(a, value(), 0, Go1Emulator::kMaxDelayTicks);
    else if (a == "--corrupt") o.faults.corrupt = parse_probability(a, value());
    else if (a == "--silence-after") o.faults.silence_after = parse_time(a, value());
    else if (a == "--overheat") {
      const std::string v = value();
      const auto at = v.find('@');
      if (at == std::string::npos) usage_error("--overheat: expected J@T, got '" + v + "'");
      Go1EmulatorFaults::Overheat oh;
      oh.joint = parse_int(a, v.substr(0, at), 0, kNumJoints - 1);
      oh.time = parse_time(a, v.substr(at + 1));
      o.faults.overheat.push_back(oh);
    } else if (a == "--power-cut") o.faults.power_cut_time = parse_time(a, value());
    else if (a == "--no-foot-sensors") o.faults.no_foot_sensors = true;
    else if (a == "--imu-bias") {
      std::string v = value();
      std::vector<std::string> parts;
      for (std::size_t s = 0;;) {
        const std::size_t c = v.find(',', s);
        parts.push_back(v.substr(s, c == std::string::npos ? std::string::npos : c - s));
        if (c == std::string::npos) break;
        s = c + 1;
      }
      if (parts.size() != 3) usage_error("--imu-bias: expected GX,GY,GZ, got '" + v + "'");
      for (int k = 0; k < 3; ++k) o.faults.imu_bias[k] = parse_number(a, parts[k]);
    } else if (a == "--joint-offset") {
      const std::string v = value();
      const auto colon = v.find(':');
      if (colon == std::string::npos) usage_error("--joint-offset: expected J:RAD, got '" + v + "'");
      const int j = parse_int(a, v.substr(0, colon), 0, kNumJoints - 1);
      o.faults.joint_offset[j] += parse_number(a, v.substr(colon + 1));
    } else if (a == "--record") o.record = value();
    else if (a == "--record-states") o.record_states = true;
    else if (a == "--summary") o.summary = value();
    else if (a == "--lcm-url") o.lcm_url = value();
    else if (a == "--no-lcm") o.no_lcm = true;
    else if (a == "--quiet") o.quiet = true;
    else if (a == "--duration") {
      o.duration = parse_number(a, value());
      if (o.duration < 0 || o.duration > 1e7) usage_error("--duration must be in [0, 1e7] s");
    } else if (a == "--steps-per-command") {
      const double n = parse_number(a, value());
      if (n != std::floor(n) || n < 1 || n > 10) usage_error("--steps-per-command: expected 1..10");
      o.steps_per_command = static_cast<int>(n);
    } else usage_error("unknown option '" + a + "'");
  }
  if (o.clock == Options::Clock::None) usage_error("choose a clock: --lockstep or --realtime");
  if (o.level == Options::Level::High) {
    if (!o.low_only.empty())
      usage_error(
          o.low_only.front() +
          " is a low-level option, not implemented for --level high (the high level takes --seed, "
          "--loss, --burst-loss, --delay, --corrupt, --silence-after, --state-rate, --ideal-sensors)");
    if (!o.port_given) o.port = 8082;  // the sport mode's port
  } else if (!o.high_only.empty()) {
    usage_error(o.high_only.front() + " needs --level high");
  }
  if (o.command_timeout > 0.0 && o.clock == Options::Clock::Lockstep)
    usage_error("--command-timeout needs --realtime (with --lockstep time only moves with commands)");
  if (o.record_states && o.record.empty()) usage_error("--record-states needs --record FILE");
  return o;
}

// Loopback only, unless --allow-network outside tests and CI.
in_addr checked_bind_address(const Options& o) {
  in_addr addr{};
  if (inet_pton(AF_INET, o.bind_ip.c_str(), &addr) != 1)
    usage_error("--bind-ip: '" + o.bind_ip + "' is not an IPv4 address");
  const bool loopback = (ntohl(addr.s_addr) >> 24) == 127;
  if (o.allow_network) {
    for (const char* var : {"QUADCTL_TEST", "CI"}) {
      if (std::getenv(var) != nullptr)
        usage_error(std::string("--allow-network is refused when ") + var +
                    " is set: tests and CI run on loopback only");
    }
  } else if (!loopback) {
    usage_error("--bind-ip " + o.bind_ip +
                " is not a loopback address (127.0.0.0/8); the emulator answers on loopback only "
                "unless --allow-network is given");
  }
  return addr;
}

int open_socket(const Options& o, in_addr addr) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<uint16_t>(o.port));
  sa.sin_addr = addr;
  if (bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof(sa)) != 0) {
    const std::string why = std::strerror(errno);
    close(fd);
    throw std::runtime_error("cannot bind " + o.bind_ip + ":" + std::to_string(o.port) + ": " + why);
  }
  return fd;
}

// ---- the record: JSON lines, formatted and written by its own thread -----------------------------

class RecordWriter {
 public:
  RecordWriter(const std::string& path, SpscRing<EmulatorEvent>* ring) : ring_(ring) {
    file_ = std::fopen(path.c_str(), "w");
    if (!file_) throw std::runtime_error("--record '" + path + "': " + std::strerror(errno));
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
    thread_ = std::thread([this] { run(); });
  }
  ~RecordWriter() { finish(); }
  // Drains what is left and closes the file; false on a write error.
  bool finish() {
    if (!file_) return ok_;
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
    if (std::fflush(file_) != 0) ok_ = false;
    if (std::fclose(file_) != 0) ok_ = false;
    file_ = nullptr;
    return ok_;
  }
  uint64_t written() const { return written_; }

 private:
  void run() {
    EmulatorEvent e;
    for (;;) {
      if (ring_->try_pop(e)) {
        write(e);
        continue;
      }
      if (stop_.load()) {
        while (ring_->try_pop(e)) write(e);
        return;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  void put(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    va_list ap;
    va_start(ap, fmt);
    if (std::vfprintf(file_, fmt, ap) < 0) ok_ = false;
    va_end(ap);
  }
  // float32 values exactly (as doubles, 17 digits): compare with ==.
  void floats(const char* name, const float* v, int n) {
    put("\"%s\": [", name);
    for (int k = 0; k < n; ++k) put("%s%.17g", k ? ", " : "", static_cast<double>(v[k]));
    put("]");
  }
  void write(const EmulatorEvent& e) {
    ++written_;
    put("{\"type\": \"");
    switch (e.kind) {
      case EmulatorEvent::Kind::Command: {
        put("command\", \"time\": %.6f, \"tick\": %u, \"motors\": [", e.time, e.tick);
        Go1LowCmd c;
        decode_low_cmd(e.bytes.data(), kLowCmdLength, c);
        for (int i = 0; i < kNumJoints; ++i) {
          const Go1MotorCmd& m = c.motorCmd[i];
          put("%s{\"mode\": %u, \"q\": %.17g, \"dq\": %.17g, \"tau\": %.17g, \"Kp\": %.17g, \"Kd\": %.17g}",
              i ? ", " : "", m.mode, static_cast<double>(m.q), static_cast<double>(m.dq),
              static_cast<double>(m.tau), static_cast<double>(m.Kp), static_cast<double>(m.Kd));
        }
        put("]}\n");
        break;
      }
      case EmulatorEvent::Kind::BadPacket:
        put("bad_packet\", \"time\": %.6f, \"tick\": %u, \"reason\": \"%s\", \"length\": %u}\n", e.time,
            e.tick, wire_status_name(e.reason), e.length);
        break;
      case EmulatorEvent::Kind::Fault:
        put("fault\", \"time\": %.6f, \"tick\": %u, \"fault\": \"%s\"", e.time, e.tick,
            emulator_fault_name(e.fault));
        if (e.joint >= 0) put(", \"joint\": %d", e.joint);
        put("}\n");
        break;
      case EmulatorEvent::Kind::State: {
        put("state\", \"time\": %.6f, \"tick\": %u, \"corrupted\": %s, \"delayed_ticks\": %u, \"reordered\": "
            "%s, ",
            e.time, e.tick, e.corrupted ? "true" : "false", e.delayed_ticks, e.reordered ? "true" : "false");
        Go1LowState s;
        const WireStatus st = decode_low_state(e.bytes.data(), kLowStateLength, s);
        if (st != WireStatus::Ok) {  // our own encoding failed our own decoder: say so
          put("\"decode_error\": \"%s\"}\n", wire_status_name(st));
          break;
        }
        put("\"state\": {\"tick\": %u, \"SN\": [%u, %u], \"imu\": {", s.tick, s.SN[0], s.SN[1]);
        floats("quaternion", s.imu.quaternion.data(), 4);
        put(", ");
        floats("gyroscope", s.imu.gyroscope.data(), 3);
        put(", ");
        floats("accelerometer", s.imu.accelerometer.data(), 3);
        put(", ");
        floats("rpy", s.imu.rpy.data(), 3);
        put(", \"temperature\": %d}, \"motors\": [", s.imu.temperature);
        for (int i = 0; i < kNumJoints; ++i) {
          const Go1MotorState& m = s.motorState[i];
          put("%s{\"mode\": %u, \"q\": %.17g, \"dq\": %.17g, \"ddq\": %.17g, \"tauEst\": %.17g, "
              "\"temperature\": %d}",
              i ? ", " : "", m.mode, static_cast<double>(m.q), static_cast<double>(m.dq),
              static_cast<double>(m.ddq), static_cast<double>(m.tauEst), m.temperature);
        }
        put("], \"footForce\": [%d, %d, %d, %d], ", s.footForce[0], s.footForce[1], s.footForce[2],
            s.footForce[3]);
        put("\"bms\": {\"bms_status\": %u, \"SOC\": %u, \"current\": %d, \"cell_vol\": [", s.bms.bms_status,
            s.bms.SOC, s.bms.current);
        for (int k = 0; k < 10; ++k) put("%s%u", k ? ", " : "", s.bms.cell_vol[k]);
        put("]}}}\n");
        break;
      }
    }
  }

  SpscRing<EmulatorEvent>* ring_;
  std::FILE* file_ = nullptr;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  bool ok_ = true;
  uint64_t written_ = 0;
};

// ---- ground truth on LCM, published by its own thread ---------------------------------------------

class TruthPublisher {
 public:
  explicit TruthPublisher(const std::string& url) : ring_(4096) {
    lcm_ = std::make_unique<lcm::LCM>(url);
    if (!lcm_->good()) throw std::runtime_error("--lcm-url '" + url + "': LCM could not start");
    thread_ = std::thread([this] { run(); });
  }
  ~TruthPublisher() { stop(); }
  void push(const RobotState& s) { ring_.try_push(s); }  // never blocks; a full ring drops
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  uint64_t published() const { return published_; }
  uint64_t dropped() const { return ring_.dropped(); }

 private:
  void run() {
    RobotState s;
    quadctl_lcm::robot_state_t
        m{};  // instance 0: the emulator is no controller (docs/design.md, "Instances")
    for (;;) {
      bool any = false;
      while (ring_.try_pop(s)) {
        any = true;
        to_message(s, m);
        if (lcm_->publish(kTruthChannel, &m) == 0) ++published_;
      }
      if (stop_.load() && !any) return;
      if (!any) std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  SpscRing<RobotState> ring_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  uint64_t published_ = 0;
};

// ---- the run -------------------------------------------------------------------------------------

struct RunStats {
  uint64_t replies_sent = 0, send_errors = 0, recv_errors = 0;
  double wall_time = 0.0;
  // wall clock from the first valid command to the last step (commands per second)
  bool started = false;
  std::chrono::steady_clock::time_point first_command, last_step;
  double active_time() const {
    return started ? std::chrono::duration<double>(last_step - first_command).count() : 0.0;
  }
  // realtime
  uint64_t ticks = 0, missed_ticks = 0;
  double worst_period_error = 0.0, sum_period_error = 0.0;
  uint64_t period_samples = 0;
};

double seconds_since(const std::chrono::steady_clock::time_point& t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Go1Emulator (low level) or Go1SportModeStandIn (high level): the same calls.
template <class Emulator>
void send_outgoing(int fd, Emulator& emu, const sockaddr_in& to, RunStats& rs) {
  uint8_t out[Emulator::kReplyLength];
  while (emu.pop_outgoing(out)) {
    const ssize_t n = sendto(fd, out, sizeof(out), 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
    if (n == static_cast<ssize_t>(sizeof(out))) ++rs.replies_sent;
    else ++rs.send_errors;
  }
}

template <class Emulator>
bool reached(const Options& o, const Emulator& emu) {
  return o.duration > 0.0 && emu.time() >= o.duration - 1e-9;
}

template <class Emulator>
void run_lockstep(const Options& o, int fd, Emulator& emu, TruthPublisher* truth, RunStats& rs) {
  uint8_t buf[2048];
  while (!g_stop.load() && !reached(o, emu)) {
    pollfd p{fd, POLLIN, 0};
    const int r = poll(&p, 1, 100);
    if (r <= 0) continue;  // timeout or EINTR: check the stop flag
    sockaddr_in from{};
    socklen_t len = sizeof(from);
    const ssize_t n = recvfrom(fd, buf, sizeof(buf), 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      ++rs.recv_errors;
      continue;
    }
    if (emu.receive(buf, static_cast<std::size_t>(n)) != WireStatus::Ok) continue;
    if (!rs.started) {
      rs.started = true;
      rs.first_command = std::chrono::steady_clock::now();
    }
    bool failed = false;
    for (int k = 0; k < o.steps_per_command && !failed; ++k) {  // the robot's 1 kHz ticks per command
      if (emu.step() == BackendStatus::Error) {
        std::fprintf(stderr, "quadctl emulate-go1: %s\n", emu.backend().error_message());
        failed = true;
      } else if (truth) {
        truth->push(emu.robot_state());
      }
    }
    if (failed) break;
    emu.reply();
    send_outgoing(fd, emu, from, rs);
    rs.last_step = std::chrono::steady_clock::now();
  }
}

template <class Emulator>
void run_realtime(const Options& o, int fd, Emulator& emu, TruthPublisher* truth, RunStats& rs) {
  constexpr double kPeriod = 1e-3;  // [s]
  uint8_t buf[2048];
  sockaddr_in last_sender{};
  bool has_sender = false;
  timespec next = monotonic_now();
  while (!g_stop.load() && !reached(o, emu)) {
    add_period(next, kPeriod);
    sleep_until(next, g_stop);
    const timespec now = monotonic_now();
    const double late = seconds_between(now, next);
    rs.worst_period_error = std::max(rs.worst_period_error, std::abs(late));
    rs.sum_period_error += std::abs(late);
    ++rs.period_samples;
    if (late > kPeriod) {  // more than a period behind: resynchronise (emulated time lags the wall)
      rs.missed_ticks += static_cast<uint64_t>(late / kPeriod);
      next = now;
    }
    // every queued datagram; the emulator keeps the newest valid one
    for (;;) {
      sockaddr_in from{};
      socklen_t len = sizeof(from);
      const ssize_t n =
          recvfrom(fd, buf, sizeof(buf), MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &len);
      if (n < 0) {
        if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) ++rs.recv_errors;
        break;
      }
      if (emu.receive(buf, static_cast<std::size_t>(n)) == WireStatus::Ok) {
        last_sender = from;
        has_sender = true;
        if (!rs.started) {
          rs.started = true;
          rs.first_command = std::chrono::steady_clock::now();
        }
      }
    }
    if (emu.step() == BackendStatus::Error) {
      std::fprintf(stderr, "quadctl emulate-go1: %s\n", emu.backend().error_message());
      break;
    }
    ++rs.ticks;
    rs.last_step = std::chrono::steady_clock::now();
    if (truth) truth->push(emu.robot_state());
    if (has_sender) {
      emu.reply();
      send_outgoing(fd, emu, last_sender, rs);
    }
  }
}

void summary_lines(std::FILE* f, const Options& o, const Go1Emulator& emu, const RunStats& rs, bool json,
                   uint64_t record_events, uint64_t truth_published, uint64_t truth_dropped) {
  const Go1EmulatorStats& s = emu.stats();
  const RobotState& st = emu.robot_state();
  const Eigen::Vector3d& p = st.base_position;
  const Eigen::Quaterniond& q = st.base_orientation;
  const double active = rs.active_time();
  const double cps = active > 0 ? static_cast<double>(s.commands_applied - 1) / active : 0.0;
  const double mean_err = rs.period_samples ? rs.sum_period_error / rs.period_samples : 0.0;
  const char* clock = o.clock == Options::Clock::Lockstep ? "lockstep" : "realtime";
  if (json) {
    std::fprintf(
        f,
        "{\n  \"clock\": \"%s\",\n  \"datagrams\": %llu,\n  \"commands_received\": %llu,\n"
        "  \"commands_applied\": %llu,\n  \"bad_packets\": {\"short\": %llu, \"bad_head\": %llu, "
        "\"bad_level\": %llu, \"bad_crc\": %llu},\n  \"unknown_mode\": %llu,\n"
        "  \"backend_rejected\": %llu,\n  \"steps\": %llu,\n  \"replies_built\": %llu,\n"
        "  \"replies_sent\": %llu,\n  \"send_errors\": %llu,\n  \"dropped_loss\": %llu,\n"
        "  \"dropped_burst\": %llu,\n  \"dropped_silence\": %llu,\n  \"corrupted\": %llu,\n"
        "  \"delayed\": %llu,\n  \"reordered\": %llu,\n  \"command_timeouts\": %llu,\n"
        "  \"record_events\": %llu,\n  \"record_dropped\": %llu,\n  \"truth_published\": %llu,\n"
        "  \"truth_dropped\": %llu,\n  \"final_time\": %.6f,\n  \"tick\": %u,\n"
        "  \"wall_time\": %.6f,\n  \"commands_per_second\": %.1f,\n  \"missed_ticks\": %llu,\n"
        "  \"worst_period_error\": %.9f,\n  \"mean_period_error\": %.9f,\n"
        "  \"trunk_position\": [%.9g, %.9g, %.9g],\n  \"trunk_orientation\": [%.9g, %.9g, %.9g, %.9g]\n}\n",
        clock, (unsigned long long)s.datagrams, (unsigned long long)s.commands_received,
        (unsigned long long)s.commands_applied, (unsigned long long)s.bad_packets[1],
        (unsigned long long)s.bad_packets[2], (unsigned long long)s.bad_packets[3],
        (unsigned long long)s.bad_packets[4], (unsigned long long)s.unknown_mode,
        (unsigned long long)s.backend_rejected, (unsigned long long)s.steps,
        (unsigned long long)s.replies_built, (unsigned long long)rs.replies_sent,
        (unsigned long long)rs.send_errors, (unsigned long long)s.dropped_loss,
        (unsigned long long)s.dropped_burst, (unsigned long long)s.dropped_silence,
        (unsigned long long)s.corrupted, (unsigned long long)s.delayed, (unsigned long long)s.reordered,
        (unsigned long long)s.timeouts, (unsigned long long)record_events,
        (unsigned long long)s.record_dropped, (unsigned long long)truth_published,
        (unsigned long long)truth_dropped, emu.time(), emu.tick(), rs.wall_time, cps,
        (unsigned long long)rs.missed_ticks, rs.worst_period_error, mean_err, p.x(), p.y(), p.z(), q.w(),
        q.x(), q.y(), q.z());
    return;
  }
  std::fprintf(f, "quadctl emulate-go1 summary (%s)\n", clock);
  std::fprintf(f, "  emulated %.3f s (tick %u) in %.3f s wall; %llu steps\n", emu.time(), emu.tick(),
               rs.wall_time, (unsigned long long)s.steps);
  std::fprintf(f,
               "  commands: %llu received, %llu applied (%.0f per wall second after the first); %llu motor "
               "commands with an "
               "unknown mode (damped); %llu rejected by the backend\n",
               (unsigned long long)s.commands_received, (unsigned long long)s.commands_applied, cps,
               (unsigned long long)s.unknown_mode, (unsigned long long)s.backend_rejected);
  std::fprintf(f, "  bad packets: %llu short, %llu bad head, %llu bad level, %llu bad CRC\n",
               (unsigned long long)s.bad_packets[1], (unsigned long long)s.bad_packets[2],
               (unsigned long long)s.bad_packets[3], (unsigned long long)s.bad_packets[4]);
  std::fprintf(
      f,
      "  replies: %llu built, %llu sent (%llu send errors); dropped %llu loss, %llu burst, %llu silence; "
      "%llu corrupted, %llu delayed, %llu reordered\n",
      (unsigned long long)s.replies_built, (unsigned long long)rs.replies_sent,
      (unsigned long long)rs.send_errors, (unsigned long long)s.dropped_loss,
      (unsigned long long)s.dropped_burst, (unsigned long long)s.dropped_silence,
      (unsigned long long)s.corrupted, (unsigned long long)s.delayed, (unsigned long long)s.reordered);
  if (o.clock == Options::Clock::Realtime)
    std::fprintf(
        f, "  clock: worst period error %.1f us, mean %.1f us, %llu ticks missed; %llu command timeouts\n",
        rs.worst_period_error * 1e6, mean_err * 1e6, (unsigned long long)rs.missed_ticks,
        (unsigned long long)s.timeouts);
  std::fprintf(f, "  record: %llu events written, %llu dropped; truth: %llu published, %llu dropped\n",
               (unsigned long long)record_events, (unsigned long long)s.record_dropped,
               (unsigned long long)truth_published, (unsigned long long)truth_dropped);
  std::fprintf(f, "  trunk at (%.4f, %.4f, %.4f) m, orientation (w %.4f, x %.4f, y %.4f, z %.4f)\n", p.x(),
               p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
}

// ---- the high level: Go1SportModeStandIn ------------------------------------------------------------

void high_summary_lines(std::FILE* f, const Options& o, const Go1SportModeStandIn& emu, const RunStats& rs,
                        bool json, uint64_t truth_published, uint64_t truth_dropped) {
  const Go1SportModeStats& s = emu.stats();
  const RobotState& st = emu.robot_state();
  const Eigen::Vector3d& p = st.base_position;
  const Eigen::Quaterniond& q = st.base_orientation;
  const Go1HighState& h = emu.current_high_state();
  const double active = rs.active_time();
  const double cps = active > 0 && s.commands > 0 ? static_cast<double>(s.commands - 1) / active : 0.0;
  const double mean_err = rs.period_samples ? rs.sum_period_error / rs.period_samples : 0.0;
  const char* clock = o.clock == Options::Clock::Lockstep ? "lockstep" : "realtime";
  const ControlMode mode = emu.controller().mode();
  auto u = [](uint64_t v) { return static_cast<unsigned long long>(v); };
  if (json) {
    std::fprintf(
        f,
        "{\n  \"level\": \"high\",\n  \"clock\": \"%s\",\n  \"datagrams\": %llu,\n  \"commands\": %llu,\n"
        "  \"bad_packets\": {\"short\": %llu, \"bad_head\": %llu, \"bad_level\": %llu, \"bad_crc\": %llu},\n"
        "  \"ignored_modes\": %llu,\n  \"nonfinite_velocity\": %llu,\n  \"mode_requests\": %llu,\n"
        "  \"controller_events\": %llu,\n  \"steps\": %llu,\n  \"state_refreshes\": %llu,\n"
        "  \"state_rate\": %.6g,\n  \"replies_built\": %llu,\n  \"replies_sent\": %llu,\n"
        "  \"send_errors\": %llu,\n  \"dropped_loss\": %llu,\n  \"dropped_burst\": %llu,\n"
        "  \"dropped_silence\": %llu,\n  \"corrupted\": %llu,\n  \"delayed\": %llu,\n"
        "  \"truth_published\": %llu,\n  \"truth_dropped\": %llu,\n  \"final_time\": %.6f,\n  \"tick\": %u,\n"
        "  \"wall_time\": %.6f,\n  \"commands_per_second\": %.1f,\n  \"missed_ticks\": %llu,\n"
        "  \"worst_period_error\": %.9f,\n  \"mean_period_error\": %.9f,\n"
        "  \"controller_mode\": \"%s\",\n  \"reported_mode\": %u,\n  \"sensors\": \"%s\",\n"
        "  \"odometry_position\": [%.9g, %.9g, %.9g],\n"
        "  \"trunk_position\": [%.9g, %.9g, %.9g],\n  \"trunk_orientation\": [%.9g, %.9g, %.9g, %.9g]\n}\n",
        clock, u(s.datagrams), u(s.commands), u(s.bad_packets[1]), u(s.bad_packets[2]), u(s.bad_packets[3]),
        u(s.bad_packets[4]), u(s.ignored_modes), u(s.nonfinite_velocity), u(s.mode_requests),
        u(s.controller_events), u(s.steps), u(s.state_refreshes), o.state_rate, u(s.replies_built),
        u(rs.replies_sent), u(rs.send_errors), u(s.dropped_loss), u(s.dropped_burst), u(s.dropped_silence),
        u(s.corrupted), u(s.delayed), u(truth_published), u(truth_dropped), emu.time(), emu.tick(),
        rs.wall_time, cps, u(rs.missed_ticks), rs.worst_period_error, mean_err, control_mode_name(mode),
        emu.reported_mode(), sensor_model_name(emu.options().backend.sensors.model),
        static_cast<double>(h.position[0]), static_cast<double>(h.position[1]),
        static_cast<double>(h.position[2]), p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
    return;
  }
  std::fprintf(f, "quadctl emulate-go1 summary (high level, %s; a stand-in for the sport mode)\n", clock);
  std::fprintf(f, "  emulated %.3f s (tick %u) in %.3f s wall; %llu steps\n", emu.time(), emu.tick(),
               rs.wall_time, u(s.steps));
  std::fprintf(
      f,
      "  HighCmds: %llu valid (%.0f per wall second after the first), %llu with an ignored mode, %llu "
      "with a non-finite velocity; %llu mode requests to the controller, %llu controller events\n",
      u(s.commands), cps, u(s.ignored_modes), u(s.nonfinite_velocity), u(s.mode_requests),
      u(s.controller_events));
  std::fprintf(f, "  bad packets: %llu short, %llu bad head, %llu bad level, %llu bad CRC\n",
               u(s.bad_packets[1]), u(s.bad_packets[2]), u(s.bad_packets[3]), u(s.bad_packets[4]));
  std::fprintf(
      f,
      "  HighState: %llu refreshes at %.4g Hz; replies %llu built, %llu sent (%llu send errors); dropped "
      "%llu loss, %llu burst, %llu silence; %llu corrupted, %llu delayed\n",
      u(s.state_refreshes), o.state_rate, u(s.replies_built), u(rs.replies_sent), u(rs.send_errors),
      u(s.dropped_loss), u(s.dropped_burst), u(s.dropped_silence), u(s.corrupted), u(s.delayed));
  if (o.clock == Options::Clock::Realtime)
    std::fprintf(f, "  clock: worst period error %.1f us, mean %.1f us, %llu ticks missed\n",
                 rs.worst_period_error * 1e6, mean_err * 1e6, u(rs.missed_ticks));
  std::fprintf(f, "  truth: %llu published, %llu dropped; controller %s (reported mode %u), sensors %s\n",
               u(truth_published), u(truth_dropped), control_mode_name(mode), emu.reported_mode(),
               sensor_model_name(emu.options().backend.sensors.model));
  std::fprintf(f,
               "  odometry at (%.4f, %.4f, %.4f) m; trunk (ground truth) at (%.4f, %.4f, %.4f) m, "
               "orientation (w %.4f, x %.4f, y %.4f, z %.4f)\n",
               static_cast<double>(h.position[0]), static_cast<double>(h.position[1]),
               static_cast<double>(h.position[2]), p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
}

// The summary printed and, with --summary, written as JSON (atomically: a temporary, renamed).
template <class Print>
int write_summaries(const Options& o, Print print) {
  print(stdout, false);
  std::fflush(stdout);
  if (o.summary.empty()) return 0;
  const std::string tmp = o.summary + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  bool ok = f != nullptr;
  if (f) {
    print(f, true);
    ok = std::fclose(f) == 0;
  }
  if (!ok || std::rename(tmp.c_str(), o.summary.c_str()) != 0) {
    std::fprintf(stderr, "quadctl emulate-go1: cannot write the summary '%s'\n", o.summary.c_str());
    std::remove(tmp.c_str());
    return 1;
  }
  return 0;
}

int run_high(const Options& o, in_addr addr, const QuadctlConfig& config) {
  Go1SportModeOptions so;
  so.backend.scene_path = config.mjcf_path;
  so.backend.physics_timestep = o.physics_dt;
  so.backend.suspended = o.suspended;
  so.backend.suspended_height = o.suspended_height;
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
  const int fd = open_socket(o, addr);
  std::unique_ptr<TruthPublisher> truth;
  if (!o.no_lcm) truth = std::make_unique<TruthPublisher>(o.lcm_url);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);
  const bool lockstep = o.clock == Options::Clock::Lockstep;
  if (!o.quiet)
    std::fprintf(stderr,
                 "quadctl emulate-go1: high level (a stand-in for the sport mode: quadctl's controller), %s, "
                 "listening on %s:%d, lying, sensors %s, HighState at %.4g Hz, seed %llu\n",
                 lockstep ? "lockstep" : "realtime", o.bind_ip.c_str(), o.port,
                 sensor_model_name(so.backend.sensors.model), o.state_rate,
                 (unsigned long long)o.faults.seed);
  RunStats rs;
  const auto t0 = std::chrono::steady_clock::now();
  if (lockstep) run_lockstep(o, fd, emu, truth.get(), rs);
  else run_realtime(o, fd, emu, truth.get(), rs);
  rs.wall_time = seconds_since(t0);
  close(fd);
  uint64_t truth_published = 0, truth_dropped = 0;
  if (truth) {
    truth->stop();
    truth_published = truth->published();
    truth_dropped = truth->dropped();
  }
  const int rc = emu.backend().diverged() ? 1 : 0;
  const int wrc = write_summaries(o, [&](std::FILE* f, bool json) {
    high_summary_lines(f, o, emu, rs, json, truth_published, truth_dropped);
  });
  return rc ? rc : wrc;
}

int run(const Options& o) {
  const in_addr addr = checked_bind_address(o);
  QuadctlConfig config = load_config(o.config, o.sets);
  if (o.level == Options::Level::High) return run_high(o, addr, config);
  // The emulator's board reports its own Go1 figures (foot force counts, the fault options); the
  // config's sensor model is not applied to it (yet): refuse rather than ignore it.
  if (config.sensors.model != SensorModelKind::Ideal)
    usage_error(std::string("sensors.model=") + sensor_model_name(config.sensors.model) +
                " is not supported by emulate-go1 --level low (its MuJoCo state is read ideal); use ideal "
                "(--level high applies the Go1 sensor model itself)");
  Go1EmulatorOptions eo;
  eo.backend.scene_path = config.mjcf_path;
  eo.backend.physics_timestep = o.physics_dt;
  eo.backend.suspended = o.suspended;
  eo.backend.suspended_height = o.suspended_height;
  eo.backend.initial_pose = o.standing ? InitialPose::Standing : InitialPose::Lying;
  eo.faults = o.faults;
  eo.command_timeout = o.command_timeout;
  const bool lockstep = o.clock == Options::Clock::Lockstep;
  if (!o.record.empty()) {
    eo.record_capacity = o.record_states ? 8192 : 65536;
    eo.record_states = o.record_states;
    eo.record_blocking = lockstep;  // the record is the oracle: complete in lockstep
  }
  capture_mujoco_warnings();
  Go1Emulator emu(eo);
  const int fd = open_socket(o, addr);
  std::unique_ptr<RecordWriter> writer;
  if (!o.record.empty()) writer = std::make_unique<RecordWriter>(o.record, emu.events());
  std::unique_ptr<TruthPublisher> truth;
  if (!o.no_lcm) truth = std::make_unique<TruthPublisher>(o.lcm_url);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);
  if (!o.quiet)
    std::fprintf(stderr, "quadctl emulate-go1: %s, listening on %s:%d, %s%s, seed %llu\n",
                 lockstep ? "lockstep" : "realtime", o.bind_ip.c_str(), o.port,
                 initial_pose_name(eo.backend.initial_pose), o.suspended ? " (suspended)" : "",
                 (unsigned long long)o.faults.seed);
  RunStats rs;
  const auto t0 = std::chrono::steady_clock::now();
  if (lockstep) run_lockstep(o, fd, emu, truth.get(), rs);
  else run_realtime(o, fd, emu, truth.get(), rs);
  rs.wall_time = seconds_since(t0);
  close(fd);
  uint64_t truth_published = 0, truth_dropped = 0;
  if (truth) {
    truth->stop();
    truth_published = truth->published();
    truth_dropped = truth->dropped();
  }
  int rc = emu.backend().diverged() ? 1 : 0;
  uint64_t record_events = 0;
  if (writer) {
    if (!writer->finish()) {
      std::fprintf(stderr, "quadctl emulate-go1: cannot write the record '%s'\n", o.record.c_str());
      rc = 1;
    }
    record_events = writer->written();
  }
  summary_lines(stdout, o, emu, rs, false, record_events, truth_published, truth_dropped);
  std::fflush(stdout);
  if (!o.summary.empty()) {
    const std::string tmp = o.summary + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    bool ok = f != nullptr;
    if (f) {
      summary_lines(f, o, emu, rs, true, record_events, truth_published, truth_dropped);
      ok = std::fclose(f) == 0;
    }
    if (!ok || std::rename(tmp.c_str(), o.summary.c_str()) != 0) {
      std::fprintf(stderr, "quadctl emulate-go1: cannot write the summary '%s'\n", o.summary.c_str());
      std::remove(tmp.c_str());
      rc = 1;
    }
  }
  return rc;
}

}  // namespace
}  // namespace quadctl

namespace quadctl {

// Its options are still read by its own parser (parse(), above): the subcommand hands them over.
void add_emulate_go1_command(CLI::App& app, CommandRunner& run) {
  CLI::App* sub =
      app.add_subcommand("emulate-go1", "the Go1's motor board (or its sport mode) on UDP, emulated in "
                                        "MuJoCo; quadctl emulate-go1 --help for its options");
  sub->set_help_flag();  // its own --help
  sub->prefix_command();
  sub->callback([sub, &run] {
    run = [sub] {
      std::vector<std::string> args = {"quadctl", "emulate-go1"};
      for (const std::string& a : sub->remaining()) args.push_back(a);
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      const Options o = parse(static_cast<int>(argv.size()), argv.data());
      try {
        return quadctl::run(o);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "quadctl emulate-go1: %s\n", e.what());
        return 2;
      }
    };
  });
}

}  // namespace quadctl
