// The Go1 backends' own guards, each with the layer above bypassed: the test is the controller,
// one that keeps asking to walk (or to move the joints) whatever the backend reports, and the
// robot, a UDP peer on 127.0.0.1 in a private network namespace (go1_link_rig.hpp) that sends
// the states a test needs, one at a time, with the real wire codec. The controllers above
// (QuadrupedController, HighLevelController) stop the robot on the same faults, so the tests
// through them (tests/python/test_go1_low.py, test_go1_high.py) cannot tell whether the backend's
// second line of defence works: these can.
//
//   go1-low:  a lost link forces damping; PositionLimit clamps the targets; PositionProtect and
//             PowerProtect damp on the measured state; motor_off only after more than 10
//             mismatched states IN A ROW; the link timeout and the start-up's run of fresh states
//             restart after an interruption.
//   go1-high: no walking on a stale or lost state; the twist clamped into the sport mode's
//             ranges; fresh again only after 10 timely refreshes IN A ROW; the link timeout
//             restarts with every valid datagram.
//
// Every "N in a row" counter is tested with interruptions: N-1 bad, one good, N-1 bad must not
// trip; N bad must. Spans of time are long against the timeouts (a loaded machine may stall this
// process for a while); counts are of states and commands, not of time.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <ostream>
#include <thread>
#include <vector>

#include "backends/go1/go1_high_backend.hpp"
#include "backends/go1/go1_low_backend.hpp"
#include "go1_link_rig.hpp"

namespace quadctl {
// Faults by name in a failure's message.
void PrintTo(RobotFault f, std::ostream* os) { *os << robot_fault_name(f); }
void PrintTo(HighLevelFault f, std::ostream* os) { *os << high_level_fault_name(f); }
}  // namespace quadctl

using namespace quadctl;
using quadctl::test::read_new;
using quadctl::test::RobotPeer;

namespace {

constexpr int kRobotLowPort = 8007, kRobotHighPort = 8082, kLocalPort = 8090;
constexpr std::array<double, 3> kLying = {0.0, 1.14, -2.7};  // hip, thigh, calf

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class Go1Link : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = quadctl::test::enter_private_network();
    ASSERT_TRUE(why.empty()) << "cannot make a private network namespace: " << why;
  }
};

// ---- go1-low -------------------------------------------------------------------------------------

// A lying Go1 at rest, every motor in servo mode (as the state echoes the commanded mode).
Go1LowState lying_state() {
  Go1LowState s;
  s.tick = 1000;
  for (int j = 0; j < kNumJoints; ++j) s.motorState[j].q = static_cast<float>(kLying[j % 3]);
  return s;
}

// What a controller that wants to move sends: servo targets near the lying pose, with gains.
MotorCommands walk_commands() {
  MotorCommands c;
  for (int j = 0; j < kNumJoints; ++j) {
    MotorCommand& m = c.joint[j];
    m.q = kLying[j % 3] + 0.1;
    m.dq = 0.0;
    m.kp = 20.0;
    m.kd = 0.5;
    m.tau = 0.5;
  }
  return c;
}

bool all_damping(const Go1LowCmd& c) {
  for (int j = 0; j < kNumJoints; ++j)
    if (c.motorCmd[j].mode != kMotorDamping || c.motorCmd[j].Kp != 0.0f) return false;
  return true;
}

bool all_servo_with_gains(const Go1LowCmd& c) {
  for (int j = 0; j < kNumJoints; ++j)
    if (c.motorCmd[j].mode != kMotorServo || c.motorCmd[j].Kp != 20.0f) return false;
  return true;
}

Go1LowBackendOptions low_options() {
  Go1LowBackendOptions o;
  o.robot_ip = "127.0.0.1";
  o.robot_port = kRobotLowPort;
  o.local_port = kLocalPort;
  o.start_timeout = 30.0;
  o.start_fresh_states = 1;
  o.link_timeout = 1.0;  // the longest it takes: a stalled test process is no lost link
  o.lying_joints = kLying;
  return o;
}

// go1-low configured and activated against the peer, which then sends `state` one tick at a time.
struct LowRig {
  Go1LowBackendOptions options;
  Go1LowState state = lying_state();
  RobotPeer peer{kRobotLowPort, kLocalPort};
  std::unique_ptr<Go1LowBackend> backend;
  RobotState read_state;

  explicit LowRig(const Go1LowBackendOptions& o = low_options()) : options(o) {
    EXPECT_TRUE(peer.ok()) << peer.error();
    backend = std::make_unique<Go1LowBackend>(options);
    EXPECT_EQ(backend->configure(), BackendStatus::Ok) << backend->error_message();
  }
  // The one state the start-up needs (start_fresh_states = 1), queued before it.
  void activate() {
    peer.send_low(state);
    ASSERT_EQ(backend->activate(), BackendStatus::Ok) << backend->error_message();
    peer.drain();  // the start-up's zero-torque commands
  }
  // A new state (the next tick) in, read.
  const RobotState& read() {
    ++state.tick;
    peer.send_low(state);
    EXPECT_TRUE(read_new(*backend, read_state)) << "no state read";
    return read_state;
  }
  // `c` written; what the robot received.
  Go1LowCmd write(const MotorCommands& c) {
    EXPECT_EQ(backend->write(c), BackendStatus::Ok) << backend->error_message();
    Go1LowCmd got;
    EXPECT_TRUE(peer.newest_low(got)) << "no command received";
    return got;
  }
  // One tick: a state, then the controller's command; what the robot received.
  Go1LowCmd tick(const MotorCommands& c) {
    read();
    return write(c);
  }
  const LinkHealth& stats() const { return backend->link_stats(); }
};

TEST_F(Go1Link, LowMotorOffNeedsMoreThanTenMismatchedStatesInARow) {
  // docs/real-robot.md: motor_off when motors driven in servo mode report another mode for more
  // than 10 states. A state may lag the command by a tick or two; a motor board that resets stays
  // off. So 10 mismatched states, one that agrees, 10 mismatched again: no fault (the counter
  // starts again); the 11th in a row: motor_off, naming the joint.
  constexpr int kTrip = 10;
  LowRig r;
  r.activate();
  const MotorCommands walk = walk_commands();
  r.tick(walk);  // from now on the motors are driven in servo mode
  auto with_fl_thigh = [&](uint8_t mode) {
    r.state.motorState[4].mode = mode;
    const RobotState s = r.read();
    r.write(walk);
    return s;
  };
  for (int round = 0; round < 2; ++round) {
    for (int k = 1; k <= kTrip; ++k)
      EXPECT_EQ(with_fl_thigh(kMotorDamping).fault, RobotFault::None)
          << "round " << round << ", mismatch " << k;
    EXPECT_EQ(with_fl_thigh(kMotorServo).fault, RobotFault::None) << "round " << round << ": the modes agree";
  }
  for (int k = 1; k <= kTrip; ++k)
    ASSERT_EQ(with_fl_thigh(kMotorDamping).fault, RobotFault::None) << "mismatch " << k;
  const RobotState off = with_fl_thigh(kMotorDamping);
  EXPECT_EQ(off.fault, RobotFault::MotorOff) << "the 11th mismatched state in a row";
  EXPECT_EQ(off.fault_joint, 4);
  EXPECT_EQ(with_fl_thigh(kMotorServo).fault, RobotFault::None) << "the modes agree again";

  // Motors the controller puts in damping may report damping: that is no mismatch.
  MotorCommands damping;
  damping.damping = true;
  r.write(damping);
  for (int k = 0; k < 3 * kTrip; ++k) {
    r.state.motorState[4].mode = kMotorDamping;
    ASSERT_EQ(r.read().fault, RobotFault::None) << "commanded damping, state " << k;
    r.write(damping);
  }
  // Overheat (mode 0x08) is reported at once, by the motor's own word.
  r.state.motorState[4].mode = kMotorServo;
  r.tick(walk);
  r.state.motorState[7].mode = kMotorOverheat;
  const RobotState hot = r.read();
  EXPECT_EQ(hot.fault, RobotFault::MotorOverheat);
  EXPECT_EQ(hot.fault_joint, 7);
}

TEST_F(Go1Link, LowLinkLossForcesDampingWhateverTheControllerAsks) {
  // The controller damps on link_lost too; the backend damps by itself, so a controller that
  // keeps commanding motion (a bug, a future caller) cannot move a robot it does not hear. The
  // link timeout restarts with every valid state: 0.6 s of silence, one state, 0.6 s again is no
  // loss (1 s timeout); a silence of more than 1 s is.
  LowRig r;
  r.activate();
  const MotorCommands walk = walk_commands();
  ASSERT_TRUE(all_servo_with_gains(r.tick(walk)));
  auto silence = [&](double seconds) {  // the controller's ticks without a state: the link's faults
    const auto t0 = std::chrono::steady_clock::now();
    RobotFault worst = RobotFault::None;
    while (seconds_since(t0) < seconds) {
      RobotState s;
      r.backend->read(s);
      if (s.fault != RobotFault::None) worst = s.fault;
      r.backend->write(walk);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return worst;
  };
  EXPECT_EQ(silence(0.6), RobotFault::None);
  EXPECT_EQ(r.read().fault, RobotFault::None);
  EXPECT_EQ(silence(0.6), RobotFault::None) << "the timeout did not restart with the state in between";
  EXPECT_EQ(r.stats().link_lost, 0u);
  EXPECT_EQ(r.stats().damping_forced, 0u);
  Go1LowCmd last;
  ASSERT_TRUE(r.peer.newest_low(last));
  EXPECT_TRUE(all_servo_with_gains(last)) << "motion was commanded while the link was alive";

  // Silent until the backend calls the link lost.
  RobotState s;
  const auto t0 = std::chrono::steady_clock::now();
  while (s.fault != RobotFault::LinkLost && seconds_since(t0) < 30.0) {
    r.backend->read(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_EQ(s.fault, RobotFault::LinkLost);
  EXPECT_GT(r.stats().last_state_age, r.options.link_timeout);
  r.peer.drain();
  for (int k = 0; k < 5; ++k) {
    const Go1LowCmd sent = r.write(walk);
    EXPECT_TRUE(all_damping(sent)) << "command " << k << " after the link was lost";
    EXPECT_EQ(sent.motorCmd[0].Kd, static_cast<float>(r.options.damping_kd));
  }
  EXPECT_EQ(r.stats().link_lost, 1u);
  EXPECT_EQ(r.stats().damping_forced, 5u);
  // States again: the link is back and the backend no longer forces damping (the controller keeps
  // the robot in damping until an operator's resume: tests/cpp/test_controller_safety.cpp).
  EXPECT_EQ(r.read().fault, RobotFault::None);
  EXPECT_TRUE(all_servo_with_gains(r.write(walk)));
}

TEST_F(Go1Link, LowPositionLimitClampsTheTargetsTheControllerSends) {
  // The SDK's PositionLimit, below the controller's own unsafe_command check: a target past a
  // joint's range is sent at the range's end; PosStopF (no position target) stays the sentinel.
  LowRig r;
  r.activate();
  const Go1SafetyLimits lim;
  MotorCommands c = walk_commands();
  const double past[kNumJoints] = {2.0, 4.0, 0.0, -2.0, -1.0, -3.5, 1.0471, 2.9659, -0.8371, 9.0, 1.0, -9.0};
  for (int j = 0; j < kNumJoints; ++j) c.joint[j].q = past[j];
  c.joint[10].q = kPosStopF;
  const Go1LowCmd sent = r.tick(c);
  for (int j = 0; j < kNumJoints; ++j) {
    const float want =
        j == 10 ? kPosStopF32 : static_cast<float>(std::clamp(past[j], lim.min[j % 3], lim.max[j % 3]));
    EXPECT_EQ(sent.motorCmd[j].q, want) << "joint " << j << " asked for " << past[j];
    EXPECT_EQ(sent.motorCmd[j].mode, kMotorServo) << "joint " << j;
  }
}

TEST_F(Go1Link, LowPositionProtectDampsOnAMeasuredAngleBeyondItsLimit) {
  // The SDK's PositionProtect on the measured state, past the limits + margin (0.087 rad): damping
  // whatever the controller asks, the fault reported at the next read; within the margin, nothing.
  LowRig r;
  r.activate();
  const MotorCommands walk = walk_commands();
  const double hi = Go1SafetyLimits{}.max[1] + r.options.position_protect_margin;  // RL_thigh's
  r.state.motorState[10].q = static_cast<float>(hi - 0.005);
  EXPECT_TRUE(all_servo_with_gains(r.tick(walk))) << "within the margin";
  EXPECT_EQ(r.read().fault, RobotFault::None);
  r.state.motorState[10].q = static_cast<float>(hi + 0.005);
  r.read();
  EXPECT_TRUE(all_damping(r.write(walk))) << "past the limit + margin";
  r.state.motorState[10].q = static_cast<float>(kLying[1]);
  const RobotState s = r.read();
  EXPECT_EQ(s.fault, RobotFault::PositionProtect);
  EXPECT_EQ(s.fault_joint, 10);
  EXPECT_EQ(r.stats().position_trips, 1u);
  EXPECT_TRUE(all_servo_with_gains(r.write(walk))) << "back within its range";
  EXPECT_EQ(r.read().fault, RobotFault::None);
}

TEST_F(Go1Link, LowPowerProtectDampsAfterMoreThanFiveNetCommandsOverTheLimit) {
  // The SDK's PowerProtect (level 6: 600 W of sum |tau dq|): its counter goes up on every command
  // sent while the measured power is over the limit and down on every one under it; more than 5
  // (net) trips damping. 5 over, 1 under, 1 over: 5, no trip; one more over: damping.
  LowRig r;
  r.activate();
  const MotorCommands walk = walk_commands();
  auto power = [&](float tau, float dq) {
    for (int j = 0; j < kNumJoints; ++j) {
      r.state.motorState[j].tauEst = tau;
      r.state.motorState[j].dq = dq;
    }
    r.read();
  };
  power(10.0f, 10.0f);  // 1200 W
  for (int k = 1; k <= 5; ++k)
    EXPECT_TRUE(all_servo_with_gains(r.write(walk))) << "over the limit, command " << k;
  power(10.0f, 4.0f);  // 480 W
  EXPECT_TRUE(all_servo_with_gains(r.write(walk))) << "under the limit";
  power(10.0f, 10.0f);
  EXPECT_TRUE(all_servo_with_gains(r.write(walk))) << "net 5 over";
  EXPECT_TRUE(all_damping(r.write(walk))) << "net 6 over";
  const RobotState s = r.read();
  EXPECT_EQ(s.fault, RobotFault::PowerProtect);
  EXPECT_EQ(r.stats().power_trips, 1u);
}

TEST_F(Go1Link, LowStartUpNeedsARunOfFreshStatesThatASilenceRestarts) {
  // docs/real-robot.md: the start-up waits for a run of start_fresh_states states, none more than
  // link_timeout after the one before. The robot answers 9 of the 10 needed, is silent for 1.5 s
  // (link timeout 1 s), then answers every command: the run starts again, so the start-up ends
  // only after 10 more states.
  constexpr int kRun = 10;
  Go1LowBackendOptions o = low_options();
  o.start_fresh_states = kRun;
  LowRig r(o);
  std::atomic<bool> activated{false};
  int before = 0, after = 0;
  bool activated_in_silence = false;
  std::thread robot([&] {
    auto silent_since = std::chrono::steady_clock::time_point{};
    while (!activated) {
      Go1LowCmd c;
      if (!r.peer.newest_low(c, 0.05)) continue;
      if (before < kRun - 1) {
        r.peer.send_low(r.state);
        ++r.state.tick;
        if (++before == kRun - 1) silent_since = std::chrono::steady_clock::now();
      } else if (seconds_since(silent_since) < 1.5) {
        continue;  // silent
      } else {
        if (after == 0) activated_in_silence = activated;
        r.peer.send_low(r.state);
        ++r.state.tick;
        ++after;
      }
    }
  });
  const BackendStatus status = r.backend->activate();
  activated = true;
  robot.join();
  ASSERT_EQ(status, BackendStatus::Ok) << r.backend->error_message();
  EXPECT_FALSE(activated_in_silence);
  EXPECT_EQ(before, kRun - 1);
  EXPECT_GE(after, kRun) << "the start-up ended " << after << " states after the silence";
}

// ---- go1-high ------------------------------------------------------------------------------------

Go1HighBackendOptions high_options() {
  Go1HighBackendOptions o;
  o.robot_ip = "127.0.0.1";
  o.robot_port = kRobotHighPort;
  o.local_port = kLocalPort;
  o.start_timeout = 30.0;
  o.start_states = 2;
  o.link_timeout = 2.0;   // the longest it takes: the tests of staleness never lose the link
  o.state_timeout = 1.0;  // long against a stalled test process
  return o;
}

HighLevelCommand walk(double vx, double vy, double wz) {
  HighLevelCommand c;
  c.mode = SportCommand::Walk;
  c.twist = Eigen::Vector3d(vx, vy, wz);
  return c;
}

// go1-high configured and activated against the peer; the peer's HighState is `state`, refreshed
// (its content changed) or repeated one datagram at a time.
struct HighRig {
  Go1HighBackendOptions options;
  Go1HighState state;
  RobotPeer peer{kRobotHighPort, kLocalPort};
  std::unique_ptr<Go1HighBackend> backend;
  HighLevelState read_state;

  explicit HighRig(const Go1HighBackendOptions& o = high_options()) : options(o) {
    EXPECT_TRUE(peer.ok()) << peer.error();
    state.mode = static_cast<uint8_t>(Go1HighMode::ForceStand);
    backend = std::make_unique<Go1HighBackend>(options);
    EXPECT_EQ(backend->configure(), BackendStatus::Ok) << backend->error_message();
  }
  // The start-up: the robot answers every command with a refreshed state until it ends.
  void activate() {
    std::atomic<bool> done{false};
    std::thread robot([&] {
      while (!done) {
        Go1HighCmd c;
        if (!peer.newest_high(c, 0.05)) continue;
        state.position[0] += 1e-4f;
        peer.send_high(state);
      }
    });
    const BackendStatus status = backend->activate();
    done = true;
    robot.join();
    ASSERT_EQ(status, BackendStatus::Ok) << backend->error_message();
    peer.drain();
  }
  const HighLevelState& refresh() {
    state.position[0] += 1e-4f;
    return repeat();
  }
  const HighLevelState& repeat() {
    peer.send_high(state);
    EXPECT_TRUE(read_new(*backend, read_state)) << "no state read";
    return read_state;
  }
  Go1HighCmd write(const HighLevelCommand& c) {
    EXPECT_EQ(backend->write(c), BackendStatus::Ok) << backend->error_message();
    Go1HighCmd got;
    EXPECT_TRUE(peer.newest_high(got)) << "no command received";
    return got;
  }
  // Repeats the state (valid datagrams, content unchanged) for `seconds`, the controller asking
  // to walk at every tick; the faults seen.
  std::vector<HighLevelFault> hold(double seconds, const HighLevelCommand& c) {
    std::vector<HighLevelFault> seen;
    const auto t0 = std::chrono::steady_clock::now();
    while (seconds_since(t0) < seconds) {
      const HighLevelFault f = repeat().fault;
      if (seen.empty() || seen.back() != f) seen.push_back(f);
      write(c);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return seen;
  }
  LinkHealth stats() const {
    LinkHealth h;
    backend->link_health(h);
    return h;
  }
};

bool walks_at(const Go1HighCmd& h, float vx, float vy, float wz) {
  return h.mode == static_cast<uint8_t>(Go1HighMode::VelocityWalk) &&
         h.gaitType == static_cast<uint8_t>(Go1Gait::Trot) && h.velocity[0] == vx && h.velocity[1] == vy &&
         h.yawSpeed == wz;
}

TEST_F(Go1Link, HighNoWalkingOnAStaleStateWhateverTheControllerAsks) {
  // HighStates keep coming (the link is alive) with their content unchanged: stale after the state
  // timeout. The HighLevelController stops on stale_state; this controller does not, and the
  // backend sends the walk with zero velocity (counted as forced), other modes unchanged.
  HighRig r;
  r.activate();
  const HighLevelCommand ask = walk(0.3, 0.1, 0.5);
  EXPECT_EQ(r.refresh().fault, HighLevelFault::None);
  EXPECT_TRUE(walks_at(r.write(ask), 0.3f, 0.1f, 0.5f));
  const auto seen = r.hold(1.5 * r.options.state_timeout, ask);
  EXPECT_EQ(seen, (std::vector<HighLevelFault>{HighLevelFault::None, HighLevelFault::StaleState}));
  const uint64_t forced = r.stats().damping_forced;
  EXPECT_GT(forced, 0u);
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(r.repeat().fault, HighLevelFault::StaleState);
    EXPECT_TRUE(walks_at(r.write(ask), 0.0f, 0.0f, 0.0f)) << "a walk sent on a stale state, command " << k;
  }
  EXPECT_EQ(r.stats().damping_forced, forced + 5);
  EXPECT_TRUE(walks_at(r.write(walk(0, 0, 0)), 0.0f, 0.0f, 0.0f));
  EXPECT_EQ(r.stats().damping_forced, forced + 5) << "a zero twist is not forced";
  HighLevelCommand stand;
  stand.mode = SportCommand::Stand;
  EXPECT_EQ(r.write(stand).mode, static_cast<uint8_t>(Go1HighMode::ForceStand));
  EXPECT_EQ(r.stats().link_lost, 0u);
}

TEST_F(Go1Link, HighFreshAgainOnlyAfterTenTimelyRefreshesInARow) {
  // docs/real-robot.md: stale_state ends only after 10 timely refreshes in a row (each within the
  // state timeout of the one before): 9 timely, a late one, 9 timely is still stale (no walk); the
  // 10th timely in a row ends it.
  constexpr int kRun = 10;
  HighRig r;
  r.activate();
  const HighLevelCommand ask = walk(0.3, 0.1, 0.5);
  r.refresh();
  r.hold(1.5 * r.options.state_timeout, ask);
  ASSERT_EQ(r.repeat().fault, HighLevelFault::StaleState);
  auto refreshes = [&](int n, const char* what) {
    for (int k = 1; k <= n; ++k) {
      EXPECT_EQ(r.refresh().fault, HighLevelFault::StaleState) << what << ", refresh " << k;
      EXPECT_TRUE(walks_at(r.write(ask), 0.0f, 0.0f, 0.0f)) << what << ", refresh " << k;
    }
  };
  refreshes(1 + (kRun - 1), "the first refresh (late: the state was stale) and 9 timely ones");
  r.hold(1.3 * r.options.state_timeout, ask);  // then a late refresh: the run starts again
  refreshes(1 + (kRun - 1), "a late refresh and 9 timely ones");
  EXPECT_EQ(r.refresh().fault, HighLevelFault::None) << "the 10th timely refresh in a row";
  EXPECT_TRUE(walks_at(r.write(ask), 0.3f, 0.1f, 0.5f));
  EXPECT_EQ(r.stats().link_lost, 0u);
}

TEST_F(Go1Link, HighLinkLossStopsTheWalkAndItsTimeoutRestartsWithEachDatagram) {
  // No valid datagram for the link timeout (1 s here): link_lost, and the walk is sent with zero
  // velocity whatever is asked. 0.6 s of silence, a datagram, 0.6 s again is no loss.
  Go1HighBackendOptions o = high_options();
  o.link_timeout = 1.0;
  o.state_timeout = 2.0;  // (the longest: a silence here is the link's, not staleness)
  HighRig r(o);
  r.activate();
  const HighLevelCommand ask = walk(0.3, 0.1, 0.5);
  auto silence = [&](double seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    HighLevelFault worst = HighLevelFault::None;
    while (seconds_since(t0) < seconds) {
      HighLevelState s;
      r.backend->read(s);
      if (s.fault != HighLevelFault::None) worst = s.fault;
      r.backend->write(ask);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return worst;
  };
  EXPECT_EQ(r.refresh().fault, HighLevelFault::None);
  EXPECT_EQ(silence(0.6), HighLevelFault::None);
  EXPECT_EQ(r.refresh().fault, HighLevelFault::None);
  EXPECT_EQ(silence(0.6), HighLevelFault::None) << "the timeout did not restart with the datagram in between";
  EXPECT_EQ(r.stats().link_lost, 0u);
  r.peer.drain();
  EXPECT_TRUE(walks_at(r.write(ask), 0.3f, 0.1f, 0.5f));
  HighLevelState s;
  const auto t0 = std::chrono::steady_clock::now();
  while (s.fault != HighLevelFault::LinkLost && seconds_since(t0) < 30.0) {
    r.backend->read(s);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_EQ(s.fault, HighLevelFault::LinkLost);
  const uint64_t forced = r.stats().damping_forced;
  for (int k = 0; k < 5; ++k)
    EXPECT_TRUE(walks_at(r.write(ask), 0.0f, 0.0f, 0.0f)) << "a walk sent on a lost link, command " << k;
  EXPECT_EQ(r.stats().damping_forced, forced + 5);
  EXPECT_EQ(r.stats().link_lost, 1u);
}

TEST_F(Go1Link, HighTwistIsClampedIntoTheSportModesRangesOnTheWire) {
  // The HighLevelController keeps the twist within safety.max_velocity; the backend clamps what
  // it sends into the sport mode's own ranges whatever it is given (NaN: 0), and counts it.
  HighRig r;
  r.activate();
  r.refresh();
  using R = Go1HighRanges;
  const struct {
    Eigen::Vector3d twist;
    float vx, vy, wz;
    bool clamped;
  } rows[] = {
      {{R::kVxMax, R::kVyMax, R::kYawSpeedMax}, R::kVxMax, R::kVyMax, R::kYawSpeedMax, false},
      {{R::kVxMin, -R::kVyMax, -R::kYawSpeedMax}, R::kVxMin, -R::kVyMax, -R::kYawSpeedMax, false},
      {{5.0, 0.0, 0.0}, R::kVxMax, 0.0f, 0.0f, true},
      {{-5.0, 0.0, 0.0}, R::kVxMin, 0.0f, 0.0f, true},
      {{0.0, 5.0, 0.0}, 0.0f, R::kVyMax, 0.0f, true},
      {{0.0, -5.0, 0.0}, 0.0f, -R::kVyMax, 0.0f, true},
      {{0.0, 0.0, 10.0}, 0.0f, 0.0f, R::kYawSpeedMax, true},
      {{0.0, 0.0, -10.0}, 0.0f, 0.0f, -R::kYawSpeedMax, true},
      {{NAN, 0.2, 0.0}, 0.0f, 0.2f, 0.0f, true},
  };
  for (const auto& row : rows) {
    const uint64_t before = r.backend->refresh_stats().velocity_clamps;
    const Go1HighCmd sent = r.write(walk(row.twist[0], row.twist[1], row.twist[2]));
    EXPECT_TRUE(walks_at(sent, row.vx, row.vy, row.wz))
        << row.twist.transpose() << " sent as " << sent.velocity[0] << " " << sent.velocity[1] << " "
        << sent.yawSpeed;
    EXPECT_EQ(r.backend->refresh_stats().velocity_clamps - before, row.clamped ? 1u : 0u)
        << row.twist.transpose();
  }
}

}  // namespace

namespace {

TEST_F(Go1Link, UnderTestBothBackendsRefuseEveryRobotAddressButLoopback) {
  // docs/design.md §8: this machine never sends to a robot. The link refuses, before it opens a
  // socket, any robot address outside 127.0.0.0/8 while QUADCTL_TEST or CI is set (the rig sets
  // QUADCTL_TEST); the command line has no check of its own. Both ends of 127/8 and one past each.
  ASSERT_TRUE(test_environment());
  EXPECT_TRUE(is_loopback_ipv4("127.255.255.255"));  // (loopback's broadcast: connect refuses it)
  const struct {
    const char* ip;
    bool loopback;
  } rows[] = {{"127.0.0.1", true},        {"127.0.0.0", true},  {"127.255.255.254", true},
              {"126.255.255.255", false}, {"128.0.0.0", false}, {"192.168.123.10", false},
              {"192.168.123.161", false}, {"0.0.0.0", false},   {"255.255.255.255", false}};
  for (const auto& row : rows) {
    EXPECT_EQ(is_loopback_ipv4(row.ip), row.loopback) << row.ip;
    Go1LowBackendOptions lo = low_options();
    lo.robot_ip = row.ip;
    Go1HighBackendOptions hi = high_options();
    hi.robot_ip = row.ip;
    Go1LowBackend low(lo);
    Go1HighBackend high(hi);
    if (row.loopback) {
      EXPECT_EQ(low.configure(), BackendStatus::Ok) << row.ip << ": " << low.error_message();
      EXPECT_EQ(low.link_stats().sent, 0u);  // (configured only; the socket closes with it)
    } else {
      EXPECT_EQ(low.configure(), BackendStatus::Error) << row.ip;
      EXPECT_NE(std::string(low.error_message()).find("refused: QUADCTL_TEST or CI is set"),
                std::string::npos)
          << low.error_message();
      EXPECT_EQ(high.configure(), BackendStatus::Error) << row.ip;
      EXPECT_NE(std::string(high.error_message()).find("refused: QUADCTL_TEST or CI is set"),
                std::string::npos)
          << high.error_message();
      EXPECT_EQ(low.link_stats().sent, 0u);
    }
  }
}

}  // namespace
