// comm/: the lock-free hand-overs under two threads, the control-thread API's freedom from
// allocation, and what LcmBridge publishes (telemetry, link health, the instance id) over the
// in-process memq:// provider (no network). Commands in: test_comm_commands.cpp; the log file:
// test_comm_log.cpp; the rig they share: bridge_rig.hpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "app/allocation_counter.hpp"
#include "comm/channels.hpp"
#include "comm/lcm_bridge.hpp"
#include "comm/lcm_messages.hpp"
#include "comm/lock_free.hpp"

#include "bridge_rig.hpp"

using namespace quadctl;
using namespace quadctl::test;

namespace {

// A payload that shows tearing: every word must equal the sequence number.
struct Payload {
  uint64_t seq = 0;
  uint64_t words[61] = {};
  void fill(uint64_t s) {
    seq = s;
    for (auto& w : words) w = s;
  }
  bool intact() const {
    for (auto w : words)
      if (w != seq) return false;
    return true;
  }
};

}  // namespace

// ---- lock-free structures -------------------------------------------------------------------------

// Found by tests/fuzz/fuzz_lcm_commands: a default PathSpec (Eigen vectors in `waypoints{}`) left
// its waypoints uninitialised, so every CommandState the bridge handed over carried garbage there.
TEST(CommandState, DefaultPathHasZeroWaypoints) {
  alignas(CommandState) unsigned char storage[sizeof(CommandState)];
  std::memset(storage, 0xAB, sizeof storage);
  auto* s = new (storage) CommandState;
  EXPECT_EQ(s->path.num_waypoints, 0);
  for (const Eigen::Vector2d& w : s->path.waypoints) EXPECT_EQ(w, Eigen::Vector2d::Zero());
  s->~CommandState();
}

TEST(LatestValue, SingleThreadSemantics) {
  LatestValue<Payload> slot;
  Payload p;
  EXPECT_FALSE(slot.read(p));  // nothing written: the initial value
  EXPECT_EQ(p.seq, 0u);
  for (uint64_t s = 1; s <= 3; ++s) {
    slot.write_buffer().fill(s);
    slot.publish();
  }
  EXPECT_TRUE(slot.read(p));
  EXPECT_EQ(p.seq, 3u);  // the latest wins, 1 and 2 skipped
  EXPECT_FALSE(slot.read(p));
  EXPECT_EQ(p.seq, 3u);  // unchanged value again
}

TEST(LatestValue, TwoThreadsNeverTornLatestWins) {
  // The writer starts once the reader is reading and goes on until it has written kWrites values
  // and the reader has taken kFreshReads of them, so the two threads overlap however the machine
  // schedules them (a writer finishing before the reader's first read would test nothing).
  LatestValue<Payload> slot;
  constexpr uint64_t kWrites = 200000, kFreshReads = 1000;
  std::atomic<bool> reading{false}, done{false};
  std::atomic<uint64_t> fresh_reads{0}, last_written{0};
  std::thread writer([&] {
    while (!reading.load()) std::this_thread::yield();
    Payload p;
    uint64_t s = 0;
    while (s < kWrites || fresh_reads.load(std::memory_order_relaxed) < kFreshReads) {
      p.fill(++s);
      slot.write(p);
    }
    last_written = s;
    done = true;
  });
  Payload p;
  uint64_t last = 0, torn = 0, backwards = 0;
  reading = true;
  while (!done.load()) {
    if (slot.read(p)) fresh_reads.fetch_add(1, std::memory_order_relaxed);
    if (!p.intact()) ++torn;
    if (p.seq < last) ++backwards;
    last = p.seq;
  }
  writer.join();
  slot.read(p);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GE(fresh_reads.load(), kFreshReads);
  EXPECT_EQ(p.seq, last_written.load());  // after the writer stops the reader sees its last value
  EXPECT_TRUE(p.intact());
}

TEST(SpscRing, FifoAndDropsWhenFull) {
  SpscRing<int> ring(4);
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(ring.try_push(i), i < 4);
  EXPECT_EQ(ring.dropped(), 2u);
  EXPECT_EQ(ring.size_approx(), 4u);
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.try_pop(v));
  // Wraps around.
  for (int round = 0; round < 10; ++round) {
    EXPECT_TRUE(ring.try_push(100 + round));
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, 100 + round);
  }
}

// A push the caller will retry (a simulation waiting for the log writer) is no loss: not counted.
TEST(SpscRing, ARetriedPushIsNotCountedAsADrop) {
  SpscRing<int> r(2);
  EXPECT_TRUE(r.try_push(1));
  EXPECT_TRUE(r.try_push(2));
  EXPECT_FALSE(r.try_push(3, false));
  EXPECT_EQ(r.dropped(), 0u);
  EXPECT_FALSE(r.try_push(3));
  EXPECT_EQ(r.dropped(), 1u);
  int v = 0;
  EXPECT_TRUE(r.try_pop(v));
  EXPECT_TRUE(r.try_push(3, false));
  EXPECT_EQ(r.dropped(), 1u);
}

TEST(SpscRing, TwoThreadsInOrderIntactDropsCounted) {
  SpscRing<Payload> ring(64);
  constexpr uint64_t kPushes = 200000;
  std::atomic<bool> done{false};
  uint64_t failed = 0;
  std::thread producer([&] {
    Payload p;
    for (uint64_t s = 1; s <= kPushes; ++s) {
      p.fill(s);
      if (!ring.try_push(p)) ++failed;  // never blocks
    }
    done = true;
  });
  Payload p;
  uint64_t popped = 0, last = 0, torn = 0, out_of_order = 0, spins = 0;
  for (;;) {
    const bool finished = done.load();
    while (ring.try_pop(p)) {
      ++popped;
      if (!p.intact()) ++torn;
      if (p.seq <= last) ++out_of_order;
      last = p.seq;
      // Slow consumer now and then, so the producer hits a full ring.
      if (popped % 1000 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    if (finished) break;
    ++spins;
  }
  producer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(ring.dropped(), failed);
  EXPECT_EQ(popped + failed, kPushes);
  EXPECT_GT(failed, 0u) << "the consumer pauses should have filled the ring";
}

// ---- the control thread's API does not allocate -----------------------------------------------------

TEST(LcmBridgeNoAllocation, CounterSeesAllocations) {
  const long before = thread_allocations();
  auto* v = new std::vector<double>(100);
  delete v;
  EXPECT_GE(thread_allocations() - before, 1);
}

TEST(LcmBridgeNoAllocation, ControlThreadCallsDoNotAllocate) {
  LcmBridgeOptions opt;
  opt.url = "memq://";
  opt.telemetry_capacity = 8;  // small: the full-ring (drop) path runs too
  opt.robot_state_capacity = 8;
  opt.status_capacity = 4;
  LcmBridge bridge(opt);
  bridge.start();
  lcmt::velocity_command_t v{};
  v.vx = 0.1;
  bridge.lcm().publish(channels::kCmdVel, &v);
  CommandState cmd;
  ASSERT_TRUE(wait_for([&] { return bridge.latest_commands(cmd); }));

  Telemetry t;
  RobotState s;
  StatusEvent e;
  std::snprintf(e.code, sizeof e.code, "test");
  LinkHealth link;
  long pushed = 0;
  const long before = thread_allocations();
  for (int i = 0; i < 2000; ++i) {
    t.tick = i;
    pushed += bridge.push_telemetry(t);
    pushed += bridge.push_robot_state(s);
    pushed += bridge.push_status(e);
    if (i % 100 == 0) bridge.push_link_health(t.time, "go1-low", link);  // as the loop does
    bridge.latest_commands(cmd);
  }
  const long allocations = thread_allocations() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(pushed, 0);
  bridge.stop();
  const LcmBridgeStats st = bridge.stats();
  EXPECT_EQ(st.dropped_telemetry + st.dropped_robot_state + st.dropped_status + pushed, 3u * 2000u);
}

// ---- what the bridge publishes ---------------------------------------------------------------------

TEST_F(BridgeTest, TelemetryComesOutAsControllerState) {
  Telemetry t;
  t.time = 1.25;
  t.tick = 1250;
  t.mode = ControlMode::Trot;
  t.gait = GaitType::Trot;
  t.velocity_source = VelocitySource::Command;
  t.x = 0.5;
  t.yaw = 0.1;
  t.twist_cmd << 0.2, 0.0, 0.3;
  t.legs[2].phase = 0.4;
  t.legs[2].support = true;
  t.legs[2].foot_des << 0.1, 0.2, -0.3;
  t.legs[3].kp << 1.0, 2.0, 3.0;
  t.q[7] = 0.7;
  t.compute_time = 40e-6;
  t.overruns = 3;
  RobotState s;
  s.time = 1.25;
  s.q[5] = -1.2;
  s.imu.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()));
  s.foot_contact[1] = true;
  s.foot_force[1] = 42.0;
  StatusEvent e;
  e.time = 1.25;
  e.severity = Severity::Fault;
  e.mode = ControlMode::Damping;
  std::snprintf(e.code, sizeof e.code, "fall");
  std::snprintf(e.text, sizeof e.text, "roll 1.2 rad");
  ASSERT_TRUE(bridge_->push_telemetry(t));
  ASSERT_TRUE(bridge_->push_robot_state(s));
  ASSERT_TRUE(bridge_->push_status(e));
  ASSERT_TRUE(wait_for([&] {
    std::lock_guard<std::mutex> l(sink_.m);
    return !sink_.controller.empty() && !sink_.timing.empty() && !sink_.robot.empty() &&
           !sink_.status.empty();
  }));
  std::lock_guard<std::mutex> l(sink_.m);
  const lcmt::controller_state_t& m = sink_.controller.front();
  EXPECT_EQ(m.utime, 1250000);
  EXPECT_EQ(m.tick, 1250);
  EXPECT_EQ(m.mode, lcmt::controller_state_t::MODE_TROT);
  EXPECT_EQ(m.gait, lcmt::controller_state_t::GAIT_TROT);
  EXPECT_EQ(m.velocity_source, lcmt::controller_state_t::SOURCE_COMMAND);
  EXPECT_EQ(m.x, 0.5);
  EXPECT_EQ(m.yaw, 0.1);
  EXPECT_EQ(m.twist_cmd[2], 0.3);
  EXPECT_EQ(m.phase[2], 0.4);
  EXPECT_TRUE(m.support[2]);
  EXPECT_FALSE(m.support[1]);
  EXPECT_EQ(m.foot_des[2][2], -0.3);
  EXPECT_EQ(m.kp[3 * 3 + 1], 2.0);
  EXPECT_EQ(m.q[7], 0.7);
  EXPECT_EQ(m.compute_time, 40e-6);
  EXPECT_EQ(m.overruns, 3);
  EXPECT_EQ(sink_.timing.front().tick, 1250);
  EXPECT_EQ(sink_.timing.front().overruns, 3);
  const lcmt::robot_state_t& r = sink_.robot.front();
  EXPECT_EQ(r.q[5], -1.2);
  EXPECT_NEAR(r.imu_quaternion[0], std::cos(0.1), 1e-15);
  EXPECT_NEAR(r.imu_quaternion[3], std::sin(0.1), 1e-15);
  EXPECT_TRUE(r.foot_contact[1]);
  EXPECT_EQ(r.foot_force[1], 42.0);
  const lcmt::status_t& st = sink_.status.front();
  EXPECT_EQ(st.code, "fall");
  EXPECT_EQ(st.text, "roll 1.2 rad");
  EXPECT_EQ(st.severity, lcmt::status_t::FAULT);
  EXPECT_EQ(st.mode, lcmt::controller_state_t::MODE_DAMPING);
}

// A robot backend's link health goes out as link_health_t on QUADCTL_LINK, every counter kept.
TEST_F(BridgeTest, LinkHealthComesOutOnItsChannel) {
  LinkHealth h;
  h.sent = 1000;
  h.send_errors = 1;
  h.datagrams = 990;
  h.valid = 980;
  h.crc_errors = 4;
  h.short_packets = 3;
  h.bad_packets = 2;
  h.old_states = 5;
  h.stale_ticks = 20;
  h.tick_gaps = 6;
  h.max_tick_gap = 7;
  h.link_lost = 1;
  h.damping_forced = 8;
  h.power_trips = 9;
  h.position_trips = 10;
  h.clamped = 11;
  h.latency_sum = 0.02;
  h.latency_n = 100;
  h.latency_max = 0.0015;
  h.last_state_age = 0.003;
  ASSERT_TRUE(bridge_->push_link_health(2.5, "go1-low", h));
  ASSERT_TRUE(wait_for([&] {
    std::lock_guard<std::mutex> l(sink_.m);
    return !sink_.link.empty();
  }));
  std::lock_guard<std::mutex> l(sink_.m);
  const lcmt::link_health_t& m = sink_.link.front();
  EXPECT_EQ(m.utime, 2500000);
  EXPECT_EQ(m.backend, "go1-low");
  EXPECT_EQ(m.sent, 1000);
  EXPECT_EQ(m.send_errors, 1);
  EXPECT_EQ(m.datagrams, 990);
  EXPECT_EQ(m.valid, 980);
  EXPECT_EQ(m.crc_errors, 4);
  EXPECT_EQ(m.short_packets, 3);
  EXPECT_EQ(m.bad_packets, 2);
  EXPECT_EQ(m.old_states, 5);
  EXPECT_EQ(m.stale_ticks, 20);
  EXPECT_EQ(m.tick_gaps, 6);
  EXPECT_EQ(m.max_tick_gap, 7);
  EXPECT_EQ(m.link_lost, 1);
  EXPECT_EQ(m.damping_forced, 8);
  EXPECT_EQ(m.power_trips, 9);
  EXPECT_EQ(m.position_trips, 10);
  EXPECT_EQ(m.clamped, 11);
  EXPECT_DOUBLE_EQ(m.latency_mean, 0.0002);
  EXPECT_EQ(m.latency_max, 0.0015);
  EXPECT_EQ(m.last_state_age, 0.003);
}

// ---- instances (docs/design.md, "Instances") ----------------------------------------------------

namespace {
// The `instance` of every message on the channels a controller publishes on, by channel.
struct InstanceSink {
  std::mutex m;
  std::map<std::string, std::vector<int64_t>> ids;
  template <class Msg>
  void add(const std::string& channel, const lcm::ReceiveBuffer* rbuf) {
    Msg msg{};
    const int n = static_cast<int>(rbuf->data_size);
    std::lock_guard<std::mutex> l(m);
    ids[channel].push_back(msg.decode(rbuf->data, 0, n) == n ? msg.instance : -999);
  }
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& ch) {
    if (ch == channels::kControllerState) add<lcmt::controller_state_t>(ch, rbuf);
    else if (ch == channels::kRobotState) add<lcmt::robot_state_t>(ch, rbuf);
    else if (ch == channels::kEstimate) add<lcmt::body_estimate_t>(ch, rbuf);
    else if (ch == channels::kTiming) add<lcmt::timing_t>(ch, rbuf);
    else if (ch == channels::kStatus) add<lcmt::status_t>(ch, rbuf);
    else if (ch == channels::kLink) add<lcmt::link_health_t>(ch, rbuf);
  }
  std::size_t channels_seen() {
    std::lock_guard<std::mutex> l(m);
    return ids.size();
  }
};
}  // namespace

TEST(LcmBridgeInstance, EveryPublishedMessageCarriesTheInstanceId) {
  LcmBridgeOptions opt;
  opt.url = "memq://";
  opt.instance_id = 4242;
  opt.limits.max_vx = 1.0;
  LcmBridge bridge(opt);
  InstanceSink sink;
  bridge.lcm().subscribe("QUADCTL_.*", &InstanceSink::on_message, &sink);
  bridge.start();
  Telemetry t;
  t.has_estimate = true;
  ASSERT_TRUE(bridge.push_telemetry(t));  // controller_state_t, body_estimate_t, timing_t
  ASSERT_TRUE(bridge.push_robot_state(RobotState{}));
  StatusEvent e;
  std::snprintf(e.code, sizeof e.code, "test");
  ASSERT_TRUE(bridge.push_status(e));
  ASSERT_TRUE(bridge.push_link_health(0.0, "go1-low", LinkHealth{}));
  // and a status event of the bridge's own: a rejected command
  lcmt::velocity_command_t bad{};
  bad.vx = NAN;
  ASSERT_EQ(bridge.lcm().publish(channels::kCmdVel, &bad), 0);
  ASSERT_TRUE(wait_for([&] {
    std::lock_guard<std::mutex> l(sink.m);
    return sink.ids.size() == 6 && sink.ids[channels::kStatus].size() >= 2;
  })) << "channels seen: "
      << sink.channels_seen();
  bridge.stop();
  std::lock_guard<std::mutex> l(sink.m);
  for (const auto& [channel, ids] : sink.ids)
    for (int64_t id : ids) EXPECT_EQ(id, 4242) << channel;
}

TEST(LcmBridgeInstance, CommandsForAnotherInstanceAreIgnoredAndCounted) {
  LcmBridgeOptions opt;
  opt.url = "memq://";
  opt.instance_id = 7;
  opt.limits.max_vx = 1.0;
  LcmBridge bridge(opt);
  bridge.start();
  auto vel = [&](double vx, int64_t target) {
    lcmt::velocity_command_t v{};
    v.vx = vx;
    v.target = target;
    ASSERT_EQ(bridge.lcm().publish(channels::kCmdVel, &v), 0);
  };
  auto mode = [&](int8_t m, int64_t target) {
    lcmt::mode_command_t c{};
    c.mode = m;
    c.target = target;
    ASSERT_EQ(bridge.lcm().publish(channels::kCmdMode, &c), 0);
  };
  vel(0.1, 0);  // any
  vel(0.2, 7);  // this one
  vel(0.3, 8);  // another
  mode(lcmt::mode_command_t::TROT, 8);
  lcmt::path_command_t p{};
  p.type = lcmt::path_command_t::LINE;
  p.p0 = 0.1;
  p.target = 9;
  ASSERT_EQ(bridge.lcm().publish(channels::kCmdPath, &p), 0);
  lcmt::parameter_command_t q = no_parameters();
  q.step_height = 0.05;
  q.target = 9;
  ASSERT_EQ(bridge.lcm().publish(channels::kCmdParams, &q), 0);
  vel(NAN, 8);  // another's, bad or not: not ours to judge
  ASSERT_TRUE(wait_for([&] { return bridge.stats().received == 7; }));
  ASSERT_TRUE(wait_for([&] { return bridge.stats().other_instance_commands == 5; }));
  const LcmBridgeStats s = bridge.stats();
  EXPECT_EQ(s.accepted, 2u);
  EXPECT_EQ(s.rejected, 0u);
  CommandState c;
  bridge.latest_commands(c);
  EXPECT_EQ(c.velocity_seq, 2u);
  EXPECT_EQ(c.velocity.x(), 0.2);
  EXPECT_EQ(c.mode_seq, 0u);
  EXPECT_EQ(c.path_seq, 0u);
  EXPECT_EQ(c.params_seq, 0u);
}

TEST(LcmBridgeInstance, TheIdMustBePositive) {
  LcmBridgeOptions opt;
  opt.url = "memq://";
  opt.instance_id = 0;
  EXPECT_THROW(LcmBridge{opt}, std::invalid_argument);
}

// robot_state_from_message inverts to_message: every field the message carries comes back.
TEST(RobotStateMessage, RoundTrip) {
  RobotState s;
  s.time = 12.345678;
  for (int j = 0; j < kNumJoints; ++j) {
    s.q[j] = 0.1 * j - 0.5;
    s.dq[j] = -0.2 * j;
    s.tau[j] = 0.3 * j - 1.0;
  }
  s.imu.orientation = Eigen::Quaterniond(0.9, 0.1, -0.2, 0.3).normalized();
  s.imu.gyro = Eigen::Vector3d(0.01, -0.02, 0.03);
  s.imu.accelerometer = Eigen::Vector3d(0.1, 0.2, 9.8);
  s.base_position = Eigen::Vector3d(1.0, -2.0, 0.3);
  s.base_linear_velocity = Eigen::Vector3d(0.2, 0.0, -0.01);
  s.base_angular_velocity = Eigen::Vector3d(0.0, 0.1, 0.2);
  s.base_orientation = Eigen::Quaterniond(0.8, -0.1, 0.2, 0.1).normalized();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    s.foot_contact[leg] = leg % 2 == 0;
    s.foot_force[leg] = 10.0 * leg;
  }
  s.has_ground_truth = true;
  quadctl_lcm::robot_state_t m;
  to_message(s, m);
  const RobotState r = robot_state_from_message(m);
  EXPECT_DOUBLE_EQ(r.time, s.time);
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(r.q[j], s.q[j]);
    EXPECT_EQ(r.dq[j], s.dq[j]);
    EXPECT_EQ(r.tau[j], s.tau[j]);
    EXPECT_EQ(r.tau_peak[j], std::abs(s.tau[j]));
  }
  EXPECT_TRUE(r.imu.orientation.coeffs().isApprox(s.imu.orientation.coeffs(), 0.0));
  EXPECT_EQ(r.imu.gyro, s.imu.gyro);
  EXPECT_EQ(r.imu.accelerometer, s.imu.accelerometer);
  EXPECT_EQ(r.base_position, s.base_position);
  EXPECT_EQ(r.base_linear_velocity, s.base_linear_velocity);
  EXPECT_EQ(r.base_angular_velocity, s.base_angular_velocity);
  EXPECT_TRUE(r.base_orientation.coeffs().isApprox(s.base_orientation.coeffs(), 0.0));
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_EQ(r.foot_contact[leg], s.foot_contact[leg]);
    EXPECT_EQ(r.foot_force[leg], s.foot_force[leg]);
  }
  EXPECT_TRUE(r.has_ground_truth);
}
