// The Go1's high level emulated (cpp/emulator/go1_sport_mode_stand_in.hpp): HighCmd bytes from
// encode_high_cmd() in, HighState bytes out through decode_high_state(), no network; MuJoCo with
// quadctl's controller and the Go1 sensor model behind it. A client at 500 Hz: 2 steps per command.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "app/allocation_counter.hpp"
#include "app/config.hpp"
#include "app/source_dir.hpp"
#include "backends/go1/go1_wire.hpp"
#include "emulator/go1_sport_mode_stand_in.hpp"
#include "estimation/state_estimator.hpp"

using namespace quadctl;

namespace {

const QuadctlConfig& config() {
  static const QuadctlConfig c = load_config(std::string(quadctl::source_dir()) + "/models/go1/quadctl.yaml");
  return c;
}

Go1SportModeOptions base_options(bool go1_sensors = true) {
  const QuadctlConfig& c = config();
  Go1SportModeOptions o;
  o.backend.scene_path = c.mjcf_path;
  o.backend.sensors = c.sensors;
  if (go1_sensors) o.backend.sensors.model = SensorModelKind::Go1;
  o.controller = c.controller;
  o.model = c.model;
  return o;
}

Go1HighCmd high_cmd(uint8_t mode, uint8_t gait = 0, float vx = 0, float vy = 0, float yaw_speed = 0) {
  Go1HighCmd c;
  c.mode = mode;
  c.gaitType = gait;
  c.velocity = {vx, vy};
  c.yawSpeed = yaw_speed;
  return c;
}

std::vector<uint8_t> bytes_of(const Go1HighCmd& c) {
  std::vector<uint8_t> b(kHighCmdLength);
  encode_high_cmd(c, b.data());
  return b;
}

double yaw_of(const Eigen::Quaterniond& q) {
  double r, p, y;
  roll_pitch_yaw(q, r, p, y);
  return y;
}

// The lockstep cycle of a 500 Hz client: one command, 2 steps, the replies.
struct Client {
  explicit Client(Go1SportModeStandIn& e) : emu(e) {}
  Go1SportModeStandIn& emu;
  std::vector<std::vector<uint8_t>> replies;  // of the last cycle
  int cycles = 0;

  void cycle(const std::vector<uint8_t>& cmd) {
    ASSERT_EQ(emu.receive(cmd.data(), cmd.size()), WireStatus::Ok);
    for (int k = 0; k < 2; ++k) ASSERT_EQ(emu.step(), BackendStatus::Ok);
    emu.reply();
    replies.clear();
    std::vector<uint8_t> b(kHighStateLength);
    while (emu.pop_outgoing(b.data())) replies.push_back(b);
    ++cycles;
  }
  // `seconds` of emulated time at 500 Hz
  void run(const Go1HighCmd& c, double seconds) {
    const auto b = bytes_of(c);
    const int n = static_cast<int>(std::lround(seconds * 500.0));
    for (int k = 0; k < n; ++k) {
      cycle(b);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
  Go1HighState state() const {
    Go1HighState s{};
    EXPECT_EQ(replies.size(), 1u);
    if (!replies.empty()) {
      EXPECT_EQ(decode_high_state(replies.back().data(), replies.back().size(), s), WireStatus::Ok);
    }
    return s;
  }
};

}  // namespace

TEST(Go1SportModeStandIn, LiesUntilTheFirstCommandThenStandsUp) {
  Go1SportModeStandIn emu(base_options());
  for (int k = 0; k < 200; ++k) ASSERT_EQ(emu.step(), BackendStatus::Ok);  // no command: lies
  EXPECT_EQ(emu.controller().mode(), ControlMode::Passive);
  EXPECT_EQ(emu.reported_mode(), static_cast<uint8_t>(Go1HighMode::StandDown));
  EXPECT_LT(emu.robot_state().base_position.z(), 0.13);
  Client cl{emu};
  cl.run(high_cmd(0), 0.1);
  EXPECT_EQ(emu.controller().mode(), ControlMode::StandUp);
  EXPECT_EQ(cl.state().mode, static_cast<uint8_t>(Go1HighMode::StandUp));
  cl.run(high_cmd(0), 3.0);
  EXPECT_EQ(emu.controller().mode(), ControlMode::Stand);
  const Go1HighState s = cl.state();
  EXPECT_EQ(s.mode, 0);
  EXPECT_GT(emu.robot_state().base_position.z(), 0.25);
  EXPECT_NEAR(s.bodyHeight, emu.robot_state().base_position.z(), 0.03);  // estimated trunk height
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(s.motorState[i].mode, kMotorServo);
  // force stand is reported as such
  cl.run(high_cmd(1), 0.1);
  EXPECT_EQ(cl.state().mode, 1);
  // one ModeRequest (stand), none repeated while it stands: no "ignored" flood
  EXPECT_EQ(emu.stats().mode_requests, 1u);
}

TEST(Go1SportModeStandIn, TrotsAtTheCommandedSpeedAndOdometryFollowsTheTruth) {
  Go1SportModeStandIn emu(base_options());
  Client cl{emu};
  cl.run(high_cmd(0), 3.0);  // stand up
  ASSERT_EQ(emu.controller().mode(), ControlMode::Stand);
  const Eigen::Vector3d p0 = emu.robot_state().base_position;
  const Go1HighState s0 = cl.state();
  const Eigen::Vector3d o0(s0.position[0], s0.position[1], s0.position[2]);
  const Go1HighCmd walk = high_cmd(2, 1, 0.2f);
  cl.run(walk, 2.0);  // gait start and fade-in
  EXPECT_EQ(emu.controller().mode(), ControlMode::Trot);
  const Eigen::Vector3d p1 = emu.robot_state().base_position;
  double max_drift = 0.0, sum_vx = 0.0;
  const auto b = bytes_of(walk);
  for (int k = 0; k < 8 * 500; ++k) {
    cl.cycle(b);
    ASSERT_FALSE(HasFatalFailure());
    const Go1HighState s = cl.state();
    sum_vx += s.velocity[0];
    // odometry against the ground truth, both from where the walk started
    const Eigen::Vector3d truth = emu.robot_state().base_position - p0;
    const Eigen::Vector2d odo(s.position[0] - o0.x(), s.position[1] - o0.y());
    max_drift = std::max(max_drift, (odo - truth.head<2>()).norm());
  }
  const Eigen::Vector3d p2 = emu.robot_state().base_position;
  const double speed = (p2 - p1).x() / 8.0;
  const double travelled = (p2 - p0).x();
  const Go1HighState s = cl.state();
  const double reported_vx = sum_vx / (8 * 500);
  std::printf("trot 0.2 m/s: steady speed %.4f m/s (ratio %.3f), 10 s walk %.3f m x, %.3f m y; "
              "odometry drift max %.4f m (%.2f %% of the distance); HighState velocity[0] mean %.4f\n",
              speed, speed / 0.2, travelled, (p2 - p0).y(), max_drift, 100.0 * max_drift / travelled,
              reported_vx);
  EXPECT_NEAR(speed, 0.2, 0.15 * 0.2);
  EXPECT_NEAR(travelled, 2.0, 0.3);
  EXPECT_LT(std::abs((p2 - p0).y()), 0.3);
  EXPECT_EQ(s.mode, static_cast<uint8_t>(Go1HighMode::VelocityWalk));
  EXPECT_EQ(s.gaitType, 1);
  EXPECT_NEAR(reported_vx, speed, 0.02);  // the estimated forward speed, averaged
  // Odometry drift bound: measured 0.029-0.038 m (1.4-1.8 % of the 2 m) over sensors.seed 1..7,
  // 0.036 m for seed 1 (docs/go1-emulator.md); twice the worst of those.
  EXPECT_LT(max_drift, 0.075);
  EXPECT_GT(max_drift, 0.0);  // the estimator is not the ground truth
}

TEST(Go1SportModeStandIn, YawSpeedTurnsIt) {
  Go1SportModeStandIn emu(base_options());
  Client cl{emu};
  cl.run(high_cmd(0), 3.0);
  cl.run(high_cmd(2, 1, 0.0f, 0.0f, 0.3f), 1.0);
  const double y0 = yaw_of(emu.robot_state().base_orientation);
  const auto b = bytes_of(high_cmd(2, 1, 0.0f, 0.0f, 0.3f));
  double sum = 0.0;  // HighState.yawSpeed: the estimator's (gyro) rate, which the trot rocks
  for (int k = 0; k < 5 * 500; ++k) {
    cl.cycle(b);
    ASSERT_FALSE(HasFatalFailure());
    sum += cl.state().yawSpeed;
  }
  const double reported = sum / (5 * 500);
  const double y1 = yaw_of(emu.robot_state().base_orientation);
  const double rate = std::remainder(y1 - y0, 2 * M_PI) / 5.0;
  std::printf("yawSpeed 0.3 rad/s: turned at %.4f rad/s (ratio %.3f); HighState yawSpeed mean %.4f\n", rate,
              rate / 0.3, reported);
  EXPECT_NEAR(rate, 0.3, 0.15 * 0.3);
  EXPECT_NEAR(reported, rate, 0.03);
}

TEST(Go1SportModeStandIn, ContentChangesAtTheStateRateOnly) {
  for (double rate : {50.0, 5.0}) {
    Go1SportModeOptions o = base_options();
    o.state_rate = rate;
    Go1SportModeStandIn emu(o);
    Client cl{emu};
    cl.run(high_cmd(0), 0.5);
    std::vector<uint8_t> last;
    std::vector<uint32_t> changed_at;  // tick of each change
    const auto b = bytes_of(high_cmd(0));
    for (int k = 0; k < 1000; ++k) {  // 2 s
      cl.cycle(b);
      ASSERT_EQ(cl.replies.size(), 1u);
      if (!last.empty() && cl.replies[0] != last) changed_at.push_back(emu.tick());
      last = cl.replies[0];
    }
    const uint32_t period = static_cast<uint32_t>(std::lround(1000.0 / rate));
    EXPECT_EQ(changed_at.size(), static_cast<std::size_t>(std::lround(2.0 * rate))) << rate;
    for (uint32_t t : changed_at) EXPECT_EQ(t % period, 0u) << "rate " << rate << " tick " << t;
    std::printf("state_rate %.0f Hz: %zu content changes in 2 s, every %u ms\n", rate, changed_at.size(),
                period);
  }
}

TEST(Go1SportModeStandIn, StandDownLiesItDownAndDampingDamps) {
  Go1SportModeStandIn emu(base_options());
  Client cl{emu};
  cl.run(high_cmd(0), 3.0);
  ASSERT_EQ(emu.controller().mode(), ControlMode::Stand);
  cl.run(high_cmd(5), 3.0);
  EXPECT_EQ(emu.controller().mode(), ControlMode::Passive);
  EXPECT_EQ(cl.state().mode, 5);
  EXPECT_LT(emu.robot_state().base_position.z(), 0.15);
  cl.run(high_cmd(6), 3.0);  // stand up again
  EXPECT_EQ(emu.controller().mode(), ControlMode::Stand);
  cl.run(high_cmd(7), 2.0);
  EXPECT_EQ(emu.controller().mode(), ControlMode::Damping);
  const Go1HighState s = cl.state();
  EXPECT_EQ(s.mode, 7);
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(s.motorState[i].mode, kMotorDamping);
  EXPECT_LT(emu.robot_state().base_position.z(), 0.2);  // it sank down
  // out of damping: resume, then stand up
  cl.run(high_cmd(0), 3.5);
  EXPECT_EQ(emu.controller().mode(), ControlMode::Stand);
  EXPECT_GT(emu.robot_state().base_position.z(), 0.25);
}

TEST(Go1SportModeStandIn, IgnoredModesHoldThePrevious) {
  Go1SportModeStandIn emu(base_options());
  Client cl{emu};
  cl.run(high_cmd(3), 3.0);  // the first command, even an ignored one: it stands up
  EXPECT_EQ(emu.controller().mode(), ControlMode::Stand);
  EXPECT_EQ(emu.stats().ignored_modes, 1500u);
  cl.run(high_cmd(2, 1, 0.2f), 1.0);
  ASSERT_EQ(emu.controller().mode(), ControlMode::Trot);
  cl.run(high_cmd(9), 0.3);  // reserved: it keeps trotting (the last velocity holds until the watchdog)
  EXPECT_EQ(emu.controller().mode(), ControlMode::Trot);
  EXPECT_EQ(emu.stats().ignored_modes, 1500u + 150u);
}

TEST(Go1SportModeStandIn, BadOrWrongLevelCommandsAreCountedNotApplied) {
  Go1SportModeStandIn emu(base_options());
  std::vector<uint8_t> corrupt = bytes_of(high_cmd(0));
  corrupt[30] ^= 0x10;
  Go1HighCmd low_level = high_cmd(0);
  low_level.levelFlag = kLowLevel;
  const std::vector<uint8_t> wrong_level = bytes_of(low_level);
  Go1LowCmd lc;
  std::vector<uint8_t> low_cmd(kLowCmdLength);
  encode_low_cmd(lc, low_cmd.data());
  std::vector<uint8_t> shorter = bytes_of(high_cmd(0));
  shorter.resize(100);
  for (int k = 0; k < 500; ++k) {
    EXPECT_EQ(emu.receive(corrupt.data(), corrupt.size()), WireStatus::BadCrc);
    EXPECT_EQ(emu.receive(wrong_level.data(), wrong_level.size()), WireStatus::BadLevel);
    EXPECT_EQ(emu.receive(low_cmd.data(), low_cmd.size()), WireStatus::BadLevel);
    EXPECT_EQ(emu.receive(shorter.data(), shorter.size()), WireStatus::Short);
    ASSERT_EQ(emu.step(), BackendStatus::Ok);
  }
  EXPECT_FALSE(emu.has_command());
  EXPECT_EQ(emu.controller().mode(), ControlMode::Passive);  // never stood up
  EXPECT_EQ(emu.stats().commands, 0u);
  EXPECT_EQ(emu.stats().bad_packets[static_cast<int>(WireStatus::BadCrc)], 500u);
  EXPECT_EQ(emu.stats().bad_packets[static_cast<int>(WireStatus::BadLevel)], 1000u);
  EXPECT_EQ(emu.stats().bad_packets[static_cast<int>(WireStatus::Short)], 500u);
  EXPECT_EQ(emu.stats().mode_requests, 0u);
}

TEST(Go1SportModeStandIn, ReplyFaults) {
  Go1SportModeOptions o = base_options();
  o.faults.corrupt = 0.3;
  o.faults.seed = 5;
  Go1SportModeStandIn emu(o);
  Client cl{emu};
  const auto b = bytes_of(high_cmd(0));
  int bad = 0;
  for (int k = 0; k < 500; ++k) {
    cl.cycle(b);
    ASSERT_EQ(cl.replies.size(), 1u);
    Go1HighState s;
    if (decode_high_state(cl.replies[0].data(), cl.replies[0].size(), s) != WireStatus::Ok) ++bad;
  }
  EXPECT_EQ(static_cast<uint64_t>(bad), emu.stats().corrupted);
  EXPECT_GT(bad, 100);
  EXPECT_LT(bad, 200);
}

TEST(Go1SportModeStandIn, NoAllocationInTheRealTimeCalls) {
  Go1SportModeStandIn emu(base_options());
  Client cl{emu};
  cl.run(high_cmd(0), 3.0);
  cl.run(high_cmd(2, 1, 0.2f, 0.0f, 0.1f), 1.0);  // warm-up: standing and trotting
  const auto walk = bytes_of(high_cmd(2, 1, 0.2f, 0.0f, 0.1f));
  const auto stand = bytes_of(high_cmd(1));
  std::vector<uint8_t> bad = walk;
  bad[40] ^= 1;
  uint8_t out[kHighStateLength];
  long replies = 0;
  const long before = thread_allocations();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 2000; ++k) {
    const auto& b = k < 1500 ? walk : stand;  // a gait stop on the way
    emu.receive(b.data(), b.size());
    emu.receive(bad.data(), bad.size());
    emu.step();
    emu.step();
    emu.reply();
    while (emu.pop_outgoing(out)) ++replies;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(thread_allocations() - before, 0);
  EXPECT_EQ(replies, 2000);
  std::printf("step() cost: %.1f us per emulated ms (controller + estimator + MuJoCo + HighState)\n",
              wall / 4000.0 * 1e6);
}
