// comm/: the lock-free hand-overs under two threads, the control-thread API's freedom from
// allocation, LcmBridge end to end over the in-process memq:// provider (no network), and the log
// writer (LcmLogWriter) on its own.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "app/allocation_counter.hpp"
#include "comm/channels.hpp"
#include "comm/lcm_bridge.hpp"
#include "comm/lcm_messages.hpp"
#include "comm/lock_free.hpp"

using namespace quadctl;
namespace lcmt = quadctl_lcm;

namespace {

template <class Pred>
bool wait_for(Pred pred, double timeout_s = 30.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return pred();
}

// Retries a push_*() the bridge refused because its ring was full (the publish thread behind)
// until it is taken; a refused push leaves no trace, so the order of the pushes is kept.
template <class Push>
void push_until_taken(Push push) {
  while (!push()) std::this_thread::sleep_for(std::chrono::microseconds(100));
}

// Command messages the bridge has finished with (accepted or rejected; `received` counts a message
// as it comes in, before it is checked).
uint64_t commands_decided(const LcmBridgeStats& s) { return s.accepted + s.rejected; }

// A per-process log file name in the temporary directory.
std::string temp_log_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("quadctl_test_" + name + "_" + std::to_string(::getpid()) + ".lcmlog"))
      .string();
}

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

// ---- LcmBridge over memq:// --------------------------------------------------------------------------

namespace {

// Collects what the bridge publishes (callbacks run on the bridge's receive thread).
struct Sink {
  std::mutex m;
  std::vector<lcmt::status_t> status;
  std::vector<lcmt::controller_state_t> controller;
  std::vector<lcmt::timing_t> timing;
  std::vector<lcmt::robot_state_t> robot;
  std::vector<lcmt::link_health_t> link;
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const lcmt::status_t* msg) {
    std::lock_guard<std::mutex> l(m);
    status.push_back(*msg);
  }
  void on_controller(const lcm::ReceiveBuffer*, const std::string&, const lcmt::controller_state_t* msg) {
    std::lock_guard<std::mutex> l(m);
    controller.push_back(*msg);
  }
  void on_timing(const lcm::ReceiveBuffer*, const std::string&, const lcmt::timing_t* msg) {
    std::lock_guard<std::mutex> l(m);
    timing.push_back(*msg);
  }
  void on_robot(const lcm::ReceiveBuffer*, const std::string&, const lcmt::robot_state_t* msg) {
    std::lock_guard<std::mutex> l(m);
    robot.push_back(*msg);
  }
  void on_link(const lcm::ReceiveBuffer*, const std::string&, const lcmt::link_health_t* msg) {
    std::lock_guard<std::mutex> l(m);
    link.push_back(*msg);
  }
  void subscribe(lcm::LCM& lcm) {
    lcm.subscribe(channels::kLink, &Sink::on_link, this);
    lcm.subscribe(channels::kStatus, &Sink::on_status, this);
    lcm.subscribe(channels::kControllerState, &Sink::on_controller, this);
    lcm.subscribe(channels::kTiming, &Sink::on_timing, this);
    lcm.subscribe(channels::kRobotState, &Sink::on_robot, this);
  }
  std::size_t num_status() {
    std::lock_guard<std::mutex> l(m);
    return status.size();
  }
  lcmt::status_t last_status() {
    std::lock_guard<std::mutex> l(m);
    return status.back();
  }
};

template <class Msg>
std::vector<uint8_t> encode(const Msg& msg) {
  std::vector<uint8_t> b(msg.getEncodedSize());
  EXPECT_EQ(msg.encode(b.data(), 0, int(b.size())), int(b.size()));
  return b;
}

class BridgeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    LcmBridgeOptions opt;
    opt.url = "memq://";
    opt.limits.max_vx = 1.0;
    bridge_ = std::make_unique<LcmBridge>(opt);
    sink_.subscribe(bridge_->lcm());
    bridge_->start();
  }
  void TearDown() override { bridge_->stop(); }

  template <class Msg>
  void send(const char* channel, const Msg& msg) {
    ASSERT_EQ(bridge_->lcm().publish(channel, &msg), 0);
  }
  void send_raw(const char* channel, const std::vector<uint8_t>& bytes) {
    ASSERT_EQ(bridge_->lcm().publish(channel, bytes.data(), unsigned(bytes.size())), 0);
  }
  // Waits until the bridge has accepted or rejected `n` command messages in total.
  void wait_handled(uint64_t n) {
    ASSERT_TRUE(wait_for([&] { return commands_decided(bridge_->stats()) >= n; })) << "message not handled";
  }
  // Sends one bad message: it must be rejected with a bad_command event whose text contains
  // `why`, and the commands must stay as they were.
  void expect_rejected(const std::function<void()>& send_it, const std::string& why) {
    CommandState before, after;
    bridge_->latest_commands(before);
    const LcmBridgeStats s0 = bridge_->stats();
    const std::size_t n0 = sink_.num_status();
    send_it();
    wait_handled(commands_decided(s0) + 1);
    EXPECT_EQ(bridge_->stats().rejected, s0.rejected + 1);
    EXPECT_EQ(bridge_->stats().accepted, s0.accepted);
    ASSERT_TRUE(wait_for([&] { return sink_.num_status() > n0; })) << "no status event";
    const lcmt::status_t st = sink_.last_status();
    EXPECT_EQ(st.code, "bad_command");
    EXPECT_EQ(st.severity, lcmt::status_t::WARNING);
    EXPECT_NE(st.text.find(why), std::string::npos) << "text: " << st.text;
    EXPECT_FALSE(bridge_->latest_commands(after));
    EXPECT_EQ(after.velocity_seq, before.velocity_seq);
    EXPECT_EQ(after.velocity, before.velocity);
    EXPECT_EQ(after.mode_seq, before.mode_seq);
    EXPECT_EQ(after.path_seq, before.path_seq);
    EXPECT_EQ(after.params_seq, before.params_seq);
  }

  std::unique_ptr<LcmBridge> bridge_;
  Sink sink_;
};

lcmt::velocity_command_t velocity(double vx, double vy, double wz) {
  lcmt::velocity_command_t v{};
  v.vx = vx;
  v.vy = vy;
  v.wz = wz;
  return v;
}

lcmt::parameter_command_t no_parameters() {
  lcmt::parameter_command_t p{};
  p.step_height = p.occupancy = p.stiffness = p.damping = p.k_x = p.k_y = p.k_theta = NAN;
  return p;
}

}  // namespace

TEST_F(BridgeTest, ValidVelocityCommandUpdatesCommandState) {
  CommandState c;
  EXPECT_FALSE(bridge_->latest_commands(c));
  EXPECT_EQ(c.velocity_seq, 0u);
  send(channels::kCmdVel, velocity(0.3, -0.1, 0.5));
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.velocity_seq, 1u);
  EXPECT_EQ(c.velocity, Eigen::Vector3d(0.3, -0.1, 0.5));
  EXPECT_EQ(c.mode_seq, 0u);
  send(channels::kCmdVel, velocity(0.2, 0.0, 0.0));
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.velocity_seq, 2u);
  EXPECT_EQ(c.velocity.x(), 0.2);
  EXPECT_EQ(bridge_->stats().accepted, 2u);
  EXPECT_EQ(bridge_->stats().rejected, 0u);
}

TEST_F(BridgeTest, BadVelocityCommandsAreRejected) {
  send(channels::kCmdVel, velocity(0.3, 0.0, 0.0));
  CommandState c;
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  expect_rejected([&] { send(channels::kCmdVel, velocity(NAN, 0.0, 0.0)); }, "vx = nan is not finite");
  expect_rejected([&] { send(channels::kCmdVel, velocity(0.0, 0.0, INFINITY)); }, "wz = inf is not finite");
  expect_rejected([&] { send(channels::kCmdVel, velocity(1.5, 0.0, 0.0)); },
                  "vx = 1.5 m/s exceeds the limit 1 m/s");
  std::vector<uint8_t> bytes = encode(velocity(0.1, 0.0, 0.0));
  std::vector<uint8_t> truncated(bytes.begin(), bytes.end() - 3);
  expect_rejected([&] { send_raw(channels::kCmdVel, truncated); },
                  "cannot decode a velocity_command_t from 45 bytes (truncated");
  bytes.push_back(0);
  expect_rejected([&] { send_raw(channels::kCmdVel, bytes); }, "trailing data");
  // Another type on the channel: the fingerprint does not match.
  lcmt::mode_command_t m{};
  m.mode = lcmt::mode_command_t::STAND;
  expect_rejected([&] { send_raw(channels::kCmdVel, encode(m)); }, "cannot decode");
  bridge_->latest_commands(c);
  EXPECT_EQ(c.velocity, Eigen::Vector3d(0.3, 0.0, 0.0));
}

TEST_F(BridgeTest, AFloodOfIdenticalBadCommandsIsReportedOnceAndCounted) {
  // Issue 13 item 6: every rejected command had its own status event (50,045 in a flood). Now
  // identical rejections within a second are one event verbatim and one with their count.
  const int n = 2000;
  const LcmBridgeStats s0 = bridge_->stats();
  for (int i = 0; i < n; ++i) send(channels::kCmdVel, velocity(NAN, 0, 0));
  send(channels::kCmdVel, velocity(5.0, 0, 0));  // a different reason still gets its own event
  wait_handled(commands_decided(s0) + n + 1);
  std::vector<lcmt::status_t> events;
  uint64_t verbatim = 0, counted = 0;
  bool other = false;
  auto tally = [&] {  // the bad_command events so far: verbatim ones, counted ones, the other reason
    events.clear();
    verbatim = counted = 0;
    other = false;
    std::lock_guard<std::mutex> l(sink_.m);
    for (const auto& e : sink_.status) {
      if (e.code != "bad_command") continue;
      events.push_back(e);
      unsigned long long more = 0;
      if (std::sscanf(e.text.c_str(), "%llu more in", &more) == 1) {
        EXPECT_NE(e.text.find("as QUADCTL_CMD_VEL: "), std::string::npos) << e.text;
        counted += more;
      } else if (e.text.find("exceeds") != std::string::npos) {
        other = true;
      } else {
        ++verbatim;
      }
    }
    return verbatim + counted == uint64_t(n);
  };
  EXPECT_TRUE(wait_for(tally)) << "the count comes once the second is over";  // within wait_for's bound
  const LcmBridgeStats st = bridge_->stats();
  EXPECT_EQ(st.rejected - s0.rejected, uint64_t(n + 1));
  EXPECT_TRUE(other);
  EXPECT_GE(verbatim, 1u);
  EXPECT_LE(events.size(), 10u) << "one verbatim and one count a second, not one event per command";
  EXPECT_EQ(verbatim + counted, uint64_t(n)) << "every rejection reported or counted";
  EXPECT_EQ(st.suppressed_status, counted);
}

TEST_F(BridgeTest, ModeCommands) {
  lcmt::mode_command_t m{};
  m.mode = lcmt::mode_command_t::TROT;
  send(channels::kCmdMode, m);
  CommandState c;
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.mode, ModeRequest::Trot);
  EXPECT_EQ(c.mode_seq, 1u);
  m.mode = 0;
  expect_rejected([&] { send(channels::kCmdMode, m); }, "unknown mode 0");
  m.mode = 7;
  expect_rejected([&] { send(channels::kCmdMode, m); }, "unknown mode 7");
  m.mode = lcmt::mode_command_t::ESTOP;
  send(channels::kCmdMode, m);
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.mode, ModeRequest::EStop);
  EXPECT_EQ(c.mode_seq, 2u);
}

TEST_F(BridgeTest, PathCommands) {
  lcmt::path_command_t p{};
  p.type = lcmt::path_command_t::LEMNISCATE;
  p.p0 = 2.0;
  p.p1 = 15.0 * M_PI / 180.0;
  p.origin[0] = 1.0;
  send(channels::kCmdPath, p);
  CommandState c;
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.path_seq, 1u);
  EXPECT_EQ(c.path.type, PathType::Lemniscate);
  EXPECT_EQ(c.path.p0, 2.0);
  EXPECT_EQ(c.path.origin, Eigen::Vector2d(1.0, 0.0));

  lcmt::path_command_t w{};
  w.type = lcmt::path_command_t::WAYPOINTS;
  w.p0 = 0.2;
  w.num_waypoints = 3;
  w.waypoints_x = {0.0, 1.0, 1.0};
  w.waypoints_y = {0.0, 0.0, 1.0};
  send(channels::kCmdPath, w);
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.path_seq, 2u);
  EXPECT_EQ(c.path.type, PathType::Waypoints);
  EXPECT_EQ(c.path.num_waypoints, 3);
  EXPECT_EQ(c.path.waypoints[2], Eigen::Vector2d(1.0, 1.0));

  lcmt::path_command_t bad = w;
  bad.waypoints_y[1] = NAN;
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "waypoint 1 is not finite");
  bad = w;
  bad.waypoints_x[1] = 0.0;  // coincides with waypoint 0: the core's WaypointPath refuses it
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "coincide");
  bad = w;
  bad.num_waypoints = 1;
  bad.waypoints_x.resize(1);
  bad.waypoints_y.resize(1);
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "at least two waypoints");
  bad = w;
  bad.num_waypoints = kMaxWaypoints + 1;
  bad.waypoints_x.assign(kMaxWaypoints + 1, 0.0);
  bad.waypoints_y.assign(kMaxWaypoints + 1, 0.0);
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "num_waypoints = 65 is outside [0, 64]");
  bad = p;
  bad.type = 9;
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "unknown path type 9");
  bad = p;
  bad.p2 = NAN;  // unused fields must be finite too
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "p2 = nan is not finite");
  bad = p;
  bad.p1 = 3.0;  // a |omega| = 3 m/s at the tips
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "peak speed 3 m/s exceeds");
  bad = p;
  bad.type = lcmt::path_command_t::CIRCLE;
  bad.p0 = -1.0;
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "circle radius must be > 0");
  bad = p;
  bad.type = lcmt::path_command_t::LINE;
  bad.p0 = 0.2;
  bad.num_waypoints = 2;
  bad.waypoints_x = {0.0, 1.0};
  bad.waypoints_y = {0.0, 0.0};
  expect_rejected([&] { send(channels::kCmdPath, bad); }, "takes no waypoints");

  // A forged waypoint count must not make the decoder allocate: it is read from the raw bytes.
  std::vector<uint8_t> bytes = encode(p);  // no waypoints: the count is the last 4 bytes
  const uint32_t forged = 1000000000u;
  for (int i = 0; i < 4; ++i) bytes[bytes.size() - 4 + i] = uint8_t(forged >> (24 - 8 * i));
  expect_rejected([&] { send_raw(channels::kCmdPath, bytes); }, "num_waypoints = 1000000000");
  std::vector<uint8_t> wbytes = encode(w);
  wbytes.resize(wbytes.size() - 8);
  expect_rejected([&] { send_raw(channels::kCmdPath, wbytes); }, "(truncated)");
  expect_rejected([&] { send_raw(channels::kCmdPath, encode(velocity(0, 0, 0))); }, "not a path_command_t");
}

TEST_F(BridgeTest, ParameterCommandsMerge) {
  lcmt::parameter_command_t p = no_parameters();
  p.step_height = 0.08;
  send(channels::kCmdParams, p);
  CommandState c;
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.params_seq, 1u);
  EXPECT_EQ(c.params.step_height, 0.08);
  EXPECT_TRUE(std::isnan(c.params.occupancy));
  p = no_parameters();
  p.occupancy = 0.7;
  send(channels::kCmdParams, p);
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c); }));
  EXPECT_EQ(c.params_seq, 2u);
  EXPECT_EQ(c.params.step_height, 0.08);  // kept: NaN = unchanged
  EXPECT_EQ(c.params.occupancy, 0.7);

  expect_rejected([&] { send(channels::kCmdParams, no_parameters()); }, "nothing to change");
  p = no_parameters();
  p.occupancy = 1.0;
  expect_rejected([&] { send(channels::kCmdParams, p); }, "occupancy = 1 is outside (0, 1)");
  p = no_parameters();
  p.stiffness = INFINITY;
  expect_rejected([&] { send(channels::kCmdParams, p); }, "stiffness = inf is not finite");
  p = no_parameters();
  p.damping = -1.0;
  expect_rejected([&] { send(channels::kCmdParams, p); }, "damping = -1 N s/m is outside [0, 1000]");
  p = no_parameters();
  p.k_theta = 0.0;
  expect_rejected([&] { send(channels::kCmdParams, p); }, "k_theta = 0 1/s is outside (0, 20]");
  p = no_parameters();
  p.k_x = 0.8;
  p.k_y = 0.9;
  send(channels::kCmdParams, p);
  ASSERT_TRUE(wait_for([&] { return bridge_->latest_commands(c) && c.params_seq == 3u; }));
  EXPECT_EQ(c.params.k_x, 0.8);
  EXPECT_EQ(c.params.k_y, 0.9);
  EXPECT_TRUE(std::isnan(c.params.k_theta));
  EXPECT_EQ(c.params.occupancy, 0.7);
}

// The bridge with the limits quadctl sim builds from the default configuration's
// safety.max_velocity (models/go1/quadctl.yaml: 0.4 m/s, 0.3 m/s, 1 rad/s).
class BoundaryTest : public BridgeTest {
 protected:
  void SetUp() override {
    LcmBridgeOptions opt;
    opt.url = "memq://";
    opt.limits = limits_;
    bridge_ = std::make_unique<LcmBridge>(opt);
    sink_.subscribe(bridge_->lcm());
    bridge_->start();
  }
  // Sends one message; "" if the bridge accepted it, else the text of its bad_command event. A
  // rejection identical to one reported within the last second is only counted (suppressed_status):
  // its text is then `expected` if an earlier event said exactly that.
  template <class Msg>
  std::string verdict(const char* channel, const Msg& msg, const std::string& expected) {
    const LcmBridgeStats s0 = bridge_->stats();
    const std::size_t n0 = sink_.num_status();
    send(channel, msg);
    wait_handled(commands_decided(s0) + 1);
    if (bridge_->stats().accepted == s0.accepted + 1) return {};
    if (bridge_->stats().suppressed_status > s0.suppressed_status) {
      std::lock_guard<std::mutex> l(sink_.m);
      for (const lcmt::status_t& st : sink_.status)
        if (st.text == expected) return expected;
      return "(suppressed, but no earlier event said so)";
    }
    EXPECT_TRUE(wait_for([&] { return sink_.num_status() > n0; })) << "no status event";
    return sink_.last_status().text;
  }
  // The bridge refuses `msg` exactly when `inside` is false, with the text of the check the
  // bindings expose (`check`, on the message's fields).
  template <class Msg>
  void expect_verdict(const char* channel, const Msg& msg, bool inside, const std::string& check,
                      const std::string& what) {
    const std::string expected = check.empty() ? std::string() : std::string(channel) + ": " + check;
    const std::string got = verdict(channel, msg, expected);
    EXPECT_EQ(got.empty(), inside) << what << ": " << got;
    EXPECT_EQ(check.empty(), inside) << what << ": " << check;
    EXPECT_EQ(got, expected) << what;
  }
  const CommandLimits limits_ = command_limits(Eigen::Vector3d(0.4, 0.3, 1.0));
};

double above(double v) { return std::nextafter(v, INFINITY); }
double below(double v) { return std::nextafter(v, -INFINITY); }

TEST_F(BoundaryTest, TheBridgeRefusesExactlyWhatTheChecksRefuseAtEachLimit) {
  const CommandLimits& L = limits_;
  EXPECT_EQ(L.max_path_speed, std::hypot(0.4, 0.3));
  // velocity: closed ranges [-max, max]
  const struct {
    double vx, vy, wz;
    bool inside;
  } vel[] = {{0.4, 0, 0, true},          {above(0.4), 0, 0, false}, {-0.4, 0, 0, true},
             {below(-0.4), 0, 0, false}, {0, -0.3, 0, true},        {0, below(-0.3), 0, false},
             {0, 0, 1.0, true},          {0, 0, above(1.0), false}, {0, 0, -1.0, true}};
  for (const auto& c : vel)
    expect_verdict(
        channels::kCmdVel, velocity(c.vx, c.vy, c.wz), c.inside, check_velocity_command(c.vx, c.vy, c.wz, L),
        "velocity " + std::to_string(c.vx) + " " + std::to_string(c.vy) + " " + std::to_string(c.wz));
  // mode: 1 (stand) .. 6 (resume)
  for (int v = -1; v <= 8; ++v) {
    lcmt::mode_command_t m{};
    m.mode = static_cast<int8_t>(v);
    expect_verdict(channels::kCmdMode, m, v >= 1 && v <= 6, check_mode_request(v),
                   "mode " + std::to_string(v));
  }
  // paths: peak speed, radius, half length, waypoint distance and origin, each at its limit and
  // the next double beyond
  auto path = [](int8_t type, double p0, double p1) {
    lcmt::path_command_t m{};
    m.type = type;
    m.p0 = p0;
    m.p1 = p1;
    return m;
  };
  auto two_points = [](double x) {
    lcmt::path_command_t m{};
    m.type = lcmt::path_command_t::WAYPOINTS;
    m.p0 = 0.2;
    m.num_waypoints = 2;
    m.waypoints_x = {0.0, x};
    m.waypoints_y = {0.0, 0.0};
    return m;
  };
  auto placed = [](double x) {
    lcmt::path_command_t m{};
    m.type = lcmt::path_command_t::LINE;
    m.p0 = 0.2;
    m.origin[0] = x;
    return m;
  };
  const struct {
    lcmt::path_command_t m;
    bool inside;
    const char* what;
  } paths[] = {
      {path(lcmt::path_command_t::LINE, L.max_path_speed, 0), true, "line at the peak speed"},
      {path(lcmt::path_command_t::LINE, above(L.max_path_speed), 0), false, "line beyond it"},
      {path(lcmt::path_command_t::CIRCLE, 1.0, -L.max_path_speed), true, "circle at the peak speed"},
      {path(lcmt::path_command_t::CIRCLE, 1.0, below(-L.max_path_speed)), false, "circle beyond it"},
      {path(lcmt::path_command_t::CIRCLE, L.max_path_extent, 0.2), true, "circle of the largest radius"},
      {path(lcmt::path_command_t::CIRCLE, above(L.max_path_extent), 0.2), false, "circle beyond it"},
      // half length 2 m: the peak speed is 2 omega, the turn rate about 3 omega (within 1 rad/s)
      {path(lcmt::path_command_t::LEMNISCATE, 4.0, L.max_path_speed / 2), true,
       "lemniscate at the peak speed"},
      {path(lcmt::path_command_t::LEMNISCATE, 4.0, above(L.max_path_speed / 2)), false,
       "lemniscate beyond it"},
      {path(lcmt::path_command_t::CIRCLE, 0.2, 0.2 * L.max_wz), true, "circle at the turn rate"},
      {path(lcmt::path_command_t::CIRCLE, below(0.2), 0.2 * L.max_wz), false, "circle turning faster"},
      {path(lcmt::path_command_t::LEMNISCATE, 0.5, 0.5), false, "lemniscate turning faster"},
      {path(lcmt::path_command_t::LEMNISCATE, 2.0 * L.max_path_extent, 0.001), true, "longest lemniscate"},
      {path(lcmt::path_command_t::LEMNISCATE, above(2.0 * L.max_path_extent), 0.001), false, "beyond it"},
      {two_points(L.max_path_extent), true, "waypoint at the largest distance"},
      {two_points(above(L.max_path_extent)), false, "waypoint beyond it"},
      {placed(L.max_path_extent), true, "origin at the largest distance"},
      {placed(above(L.max_path_extent)), false, "origin beyond it"},
  };
  for (const auto& c : paths) {
    PathCommand pc;
    pc.type = c.m.type;
    pc.p0 = c.m.p0;
    pc.p1 = c.m.p1;
    pc.p2 = c.m.p2;
    pc.origin << c.m.origin[0], c.m.origin[1];
    pc.rotation = c.m.rotation;
    pc.num_waypoints = c.m.num_waypoints;
    pc.waypoints_x = c.m.waypoints_x;
    pc.waypoints_y = c.m.waypoints_y;
    expect_verdict(channels::kCmdPath, c.m, c.inside, check_path_command(pc, L), c.what);
  }
  // parameters: closed [min, max] step height and damping, open (0, 1) occupancy, (0, max]
  // stiffness and gains
  const struct {
    double lcmt::parameter_command_t::*field;
    double ParameterUpdate::*update;
    double v;
    bool inside;
  } params[] = {
      {&lcmt::parameter_command_t::step_height, &ParameterUpdate::step_height, L.min_step_height, true},
      {&lcmt::parameter_command_t::step_height, &ParameterUpdate::step_height, below(L.min_step_height),
       false},
      {&lcmt::parameter_command_t::step_height, &ParameterUpdate::step_height, L.max_step_height, true},
      {&lcmt::parameter_command_t::step_height, &ParameterUpdate::step_height, above(L.max_step_height),
       false},
      {&lcmt::parameter_command_t::occupancy, &ParameterUpdate::occupancy, L.min_occupancy, false},
      {&lcmt::parameter_command_t::occupancy, &ParameterUpdate::occupancy, above(L.min_occupancy), true},
      {&lcmt::parameter_command_t::occupancy, &ParameterUpdate::occupancy, L.max_occupancy, false},
      {&lcmt::parameter_command_t::occupancy, &ParameterUpdate::occupancy, below(L.max_occupancy), true},
      {&lcmt::parameter_command_t::stiffness, &ParameterUpdate::stiffness, 0.0, false},
      {&lcmt::parameter_command_t::stiffness, &ParameterUpdate::stiffness, L.max_stiffness, true},
      {&lcmt::parameter_command_t::stiffness, &ParameterUpdate::stiffness, above(L.max_stiffness), false},
      {&lcmt::parameter_command_t::damping, &ParameterUpdate::damping, 0.0, true},
      {&lcmt::parameter_command_t::damping, &ParameterUpdate::damping, below(0.0), false},
      {&lcmt::parameter_command_t::damping, &ParameterUpdate::damping, L.max_damping, true},
      {&lcmt::parameter_command_t::damping, &ParameterUpdate::damping, above(L.max_damping), false},
      {&lcmt::parameter_command_t::k_x, &ParameterUpdate::k_x, 0.0, false},
      {&lcmt::parameter_command_t::k_x, &ParameterUpdate::k_x, L.max_body_gain, true},
      {&lcmt::parameter_command_t::k_y, &ParameterUpdate::k_y, above(L.max_body_gain), false},
      {&lcmt::parameter_command_t::k_theta, &ParameterUpdate::k_theta, 0.0, false},
      {&lcmt::parameter_command_t::k_theta, &ParameterUpdate::k_theta, L.max_body_gain, true},
      {&lcmt::parameter_command_t::k_theta, &ParameterUpdate::k_theta, above(L.max_body_gain), false},
  };
  for (const auto& c : params) {
    lcmt::parameter_command_t m = no_parameters();
    m.*c.field = c.v;
    ParameterUpdate u;
    u.*c.update = c.v;
    char what[64];
    std::snprintf(what, sizeof what, "parameter = %.17g", c.v);
    expect_verdict(channels::kCmdParams, m, c.inside, check_parameter_update(u, L), what);
  }
}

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

TEST(LcmBridge, BadUrlAndLogPathAreClearErrors) {
  LcmBridgeOptions opt;
  opt.url = "nosuchprovider://";
  try {
    LcmBridge b(opt);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("nosuchprovider://"), std::string::npos) << e.what();
  }
  opt.url = "memq://";
  opt.log_path = "/nonexistent-dir/x.lcmlog";
  try {
    LcmBridge b(opt);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.lcmlog"), std::string::npos) << e.what();
  }
}

TEST(LcmBridge, LogFileHasEveryMessageAtFullRate) {
  // QUADCTL_TEST_LOG=<file> keeps the log (tests/python/test_lcm_netns.py replays it).
  const char* keep = std::getenv("QUADCTL_TEST_LOG");
  const std::string path = keep && *keep ? std::string(keep) : temp_log_path("comm");
  constexpr int kTicks = 300;
  {
    LcmBridgeOptions opt;
    opt.url = "memq://";
    opt.log_path = path;
    opt.publish_decimation = 10;  // network: every 10th; log: all
    LcmBridge bridge(opt);
    Sink sink;
    sink.subscribe(bridge.lcm());
    bridge.start();
    lcmt::velocity_command_t v = velocity(0.1, 0.0, 0.0);
    bridge.lcm().publish(channels::kCmdVel, &v);
    v.vx = NAN;
    bridge.lcm().publish(channels::kCmdVel, &v);
    ASSERT_TRUE(wait_for([&] { return commands_decided(bridge.stats()) >= 2; }));
    Telemetry t;
    RobotState s;
    for (int i = 0; i < kTicks; ++i) {
      t.tick = i;
      t.time = i * 1e-3;
      s.time = t.time;
      // The publish thread keeps up easily; a full ring would only drop (and count).
      push_until_taken([&] { return bridge.push_telemetry(t); });
      push_until_taken([&] { return bridge.push_robot_state(s); });
    }
    StatusEvent e;
    std::snprintf(e.code, sizeof e.code, "done");
    ASSERT_TRUE(bridge.push_status(e));
    // memq:// delivers on the bridge's receive thread: wait for it before stopping.
    ASSERT_TRUE(wait_for([&] {
      std::lock_guard<std::mutex> l(sink.m);
      return sink.timing.size() == std::size_t(kTicks);
    }));
    bridge.stop();  // drains the rings, flushes and closes the log
    const LcmBridgeStats st = bridge.stats();
    EXPECT_EQ(st.dropped_telemetry, 0u);
    EXPECT_EQ(st.log_errors, 0u);
    std::lock_guard<std::mutex> l(sink.m);
    EXPECT_EQ(sink.controller.size(), std::size_t(kTicks / 10));  // every 10th on the network
    EXPECT_EQ(sink.timing.size(), std::size_t(kTicks));
  }
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good());
  std::map<std::string, int> counts;
  std::vector<int64_t> ticks;
  std::vector<std::string> status_codes;
  int64_t last_eventnum = -1;
  bool eventnums_increase = true;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    ++counts[ev->channel];
    eventnums_increase = eventnums_increase && ev->eventnum > last_eventnum;
    last_eventnum = ev->eventnum;
    if (ev->channel == channels::kControllerState) {
      lcmt::controller_state_t m{};
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      ticks.push_back(m.tick);
    } else if (ev->channel == channels::kStatus) {
      lcmt::status_t m{};
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      status_codes.push_back(m.code);
    }
  }
  if (!(keep && *keep)) std::filesystem::remove(path);
  EXPECT_TRUE(eventnums_increase);
  EXPECT_EQ(counts[channels::kControllerState], kTicks);
  EXPECT_EQ(counts[channels::kTiming], kTicks);
  EXPECT_EQ(counts[channels::kRobotState], kTicks);
  EXPECT_EQ(counts[channels::kCmdVel], 2);  // the commands received, the rejected one too
  ASSERT_EQ(int(ticks.size()), kTicks);
  for (int i = 0; i < kTicks; ++i) EXPECT_EQ(ticks[i], i);
  std::sort(status_codes.begin(), status_codes.end());
  EXPECT_EQ(status_codes, (std::vector<std::string>{"bad_command", "done"}));
}

TEST(LcmBridge, DeterministicLogKeepsTimingOffTheLogButNotOffTheNetwork) {
  const std::string path = temp_log_path("timing");
  constexpr int kTicks = 50;
  {
    LcmBridgeOptions opt;
    opt.url = "memq://";
    opt.log_path = path;
    opt.log_timing = false;
    LcmBridge bridge(opt);
    Sink sink;
    sink.subscribe(bridge.lcm());
    bridge.start();
    Telemetry t;
    for (int i = 0; i < kTicks; ++i) {
      t.tick = i;
      t.time = i * 1e-3;
      t.compute_time = (i + 1) * 1e-6;
      t.period_error = -2e-6;
      push_until_taken([&] { return bridge.push_telemetry(t); });
    }
    ASSERT_TRUE(wait_for([&] {
      std::lock_guard<std::mutex> l(sink.m);
      return sink.timing.size() == std::size_t(kTicks) && sink.controller.size() == std::size_t(kTicks);
    }));
    bridge.stop();
    std::lock_guard<std::mutex> l(sink.m);
    // The network gets the measured values on both channels.
    EXPECT_EQ(sink.timing.back().compute_time, kTicks * 1e-6);
    EXPECT_EQ(sink.controller.back().compute_time, kTicks * 1e-6);
    EXPECT_EQ(sink.controller.back().period_error, -2e-6);
  }
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good());
  int controller = 0, timing = 0;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == channels::kTiming) ++timing;
    if (ev->channel != channels::kControllerState) continue;
    ++controller;
    lcmt::controller_state_t m{};
    ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
    EXPECT_EQ(m.compute_time, 0.0);
    EXPECT_EQ(m.period_error, 0.0);
  }
  std::filesystem::remove(path);
  EXPECT_EQ(controller, kTicks);  // every tick logged once, not twice
  EXPECT_EQ(timing, 0);
}

TEST(LcmBridge, SimulatedTimeLogStampsReceivedCommandsWithControllerTime) {
  const std::string path = temp_log_path("stamps");
  {
    LcmBridgeOptions opt;
    opt.url = "memq://";
    opt.log_path = path;
    opt.log_message_time = true;
    LcmBridge bridge(opt);
    bridge.start();
    Telemetry t;
    t.time = 12.5;
    t.tick = 12500;
    ASSERT_TRUE(bridge.push_telemetry(t));
    ASSERT_TRUE(wait_for([&] { return bridge.stats().logged >= 1; }));
    lcmt::velocity_command_t v = velocity(0.1, 0.0, 0.0);
    bridge.lcm().publish(channels::kCmdVel, &v);
    ASSERT_TRUE(wait_for([&] { return commands_decided(bridge.stats()) >= 1; }));
    bridge.stop();
  }
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good());
  int commands = 0;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel != channels::kCmdVel) continue;
    ++commands;
    EXPECT_EQ(ev->timestamp, 12500000);  // controller time [us], not the wall clock
  }
  std::filesystem::remove(path);
  EXPECT_EQ(commands, 1);
}

TEST(LcmBridge, LogFollowsThePushOrderWhateverThePublishThreadsTiming) {
  // The control thread pushes a tick's status events and robot state before its telemetry; the
  // log must keep that order however the publish thread's wake-ups fall between the pushes
  // (a simulated run's log is compared bit for bit). Pauses longer than the publish thread's
  // idle sleep put its wake-ups between the pushes, the first tick's included.
  const std::string path = temp_log_path("order");
  std::vector<std::string> pushed;
  {
    LcmBridgeOptions opt;
    opt.url = "memq://";
    opt.log_path = path;
    opt.log_timing = false;
    opt.log_message_time = true;
    LcmBridge bridge(opt);
    bridge.start();
    Telemetry t;
    RobotState s;
    StatusEvent e;
    uint32_t lcg = 12345;
    auto pause = [&] {
      lcg = lcg * 1664525u + 1013904223u;
      if ((lcg >> 24) % 3 == 0) std::this_thread::sleep_for(std::chrono::microseconds(300));
    };
    for (int tick = 0; tick < 200; ++tick) {
      const int events = tick == 0 ? 2 : static_cast<int>((lcg >> 20) % 3);
      for (int k = 0; k < events; ++k) {
        e.time = tick * 1e-3;
        std::snprintf(e.code, sizeof e.code, "e%d.%d", tick, k);
        push_until_taken([&] { return bridge.push_status(e); });
        pushed.push_back(std::string("S ") + e.code);
        pause();
      }
      s.time = tick * 1e-3;
      push_until_taken([&] { return bridge.push_robot_state(s); });
      pushed.push_back("R " + std::to_string(tick));
      if (tick == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));  // before any telemetry
      pause();
      t.tick = tick;
      t.time = s.time;
      push_until_taken([&] { return bridge.push_telemetry(t); });
      pushed.push_back("C " + std::to_string(tick));
      pause();
    }
    e.time = 0.2;
    std::snprintf(e.code, sizeof e.code, "after_last_tick");
    push_until_taken([&] { return bridge.push_status(e); });
    pushed.push_back(std::string("S ") + e.code);
    bridge.stop();
  }
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good());
  std::vector<std::string> logged;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == channels::kStatus) {
      lcmt::status_t m{};
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      logged.push_back("S " + m.code);
    } else if (ev->channel == channels::kRobotState) {
      lcmt::robot_state_t m{};
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      logged.push_back("R " + std::to_string(std::llround(m.utime / 1000.0)));
    } else if (ev->channel == channels::kControllerState) {
      lcmt::controller_state_t m{};
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      logged.push_back("C " + std::to_string(m.tick));
    }
  }
  std::filesystem::remove(path);
  ASSERT_EQ(logged.size(), pushed.size());
  for (std::size_t i = 0; i < pushed.size(); ++i) ASSERT_EQ(logged[i], pushed[i]) << "at " << i;
}

// Issue 13, item 5: no received command goes missing from the log uncounted. The largest legal
// command (a full 64-waypoint path) is logged byte for byte; a message over the log's 2048-byte
// slot is counted as unlogged_oversize; a flood through a tiny ring is counted as
// unlogged_ring_full, so that logged + unlogged == received exactly; each loss is reported in a
// command_log_drop status event (published and logged).
TEST(LcmBridge, EveryReceivedCommandIsLoggedOrCountedByCause) {
  const std::string path = temp_log_path("unlogged");
  constexpr int kFlood = 3000;
  std::vector<uint8_t> full_path;
  LcmBridgeStats st;
  {
    LcmBridgeOptions opt;
    opt.url = "memq://";
    opt.log_path = path;
    opt.command_log_capacity = 2;  // the log writer falls behind a flood
    LcmBridge bridge(opt);
    bridge.start();
    lcmt::path_command_t p{};
    p.type = lcmt::path_command_t::WAYPOINTS;
    p.p0 = 0.1;
    p.num_waypoints = lcmt::path_command_t::MAX_WAYPOINTS;
    for (int i = 0; i < p.num_waypoints; ++i) {
      p.waypoints_x.push_back(0.01 * i);
      p.waypoints_y.push_back(0.0);
    }
    full_path = encode(p);
    ASSERT_GT(full_path.size(), 1000u);
    ASSERT_LE(full_path.size(), 2048u);
    bridge.lcm().publish(channels::kCmdPath, full_path.data(), unsigned(full_path.size()));
    ASSERT_TRUE(wait_for([&] { return commands_decided(bridge.stats()) >= 1; }));
    ASSERT_TRUE(wait_for([&] { return bridge.stats().unlogged_ring_full == 0; }));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // logged before the flood
    const std::vector<uint8_t> big(3000, 0x5a);                  // no legal command is this big
    bridge.lcm().publish(channels::kCmdVel, big.data(), unsigned(big.size()));
    lcmt::velocity_command_t v = velocity(0.1, 0.0, 0.0);
    for (int i = 0; i < kFlood; ++i) bridge.lcm().publish(channels::kCmdVel, &v);
    ASSERT_TRUE(wait_for([&] { return commands_decided(bridge.stats()) >= 2u + kFlood; }));
    bridge.stop();
    st = bridge.stats();
  }
  EXPECT_EQ(st.received, 2u + kFlood);
  EXPECT_EQ(st.unlogged_oversize, 1u);
  std::printf("flood of %d through a 2-slot ring: %llu not logged\n", kFlood,
              static_cast<unsigned long long>(st.unlogged_ring_full));
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good());
  int logged_commands = 0, full_paths = 0;
  std::vector<std::string> drops;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == channels::kCmdVel || ev->channel == channels::kCmdPath) ++logged_commands;
    if (ev->channel == channels::kCmdPath && ev->datalen == int(full_path.size()) &&
        std::memcmp(ev->data, full_path.data(), full_path.size()) == 0)
      ++full_paths;
    if (ev->channel == channels::kStatus) {
      lcmt::status_t m{};
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      if (m.code == "command_log_drop") drops.push_back(m.text);
    }
  }
  std::filesystem::remove(path);
  EXPECT_EQ(full_paths, 1) << "the largest legal command is logged as received";
  EXPECT_EQ(uint64_t(logged_commands) + st.unlogged_oversize + st.unlogged_ring_full, st.received);
  ASSERT_FALSE(drops.empty());
  const uint64_t total = st.unlogged_oversize + st.unlogged_ring_full;
  EXPECT_NE(drops.back().find(std::to_string(total) + " so far: 1 over 2048 bytes"), std::string::npos)
      << drops.back();
}

TEST(LcmBridge, TheEstimateFollowsItsControllerStateOnlyWhenThereIsOne) {
  // body_estimate_t on QUADCTL_ESTIMATE: right after the tick's controller_state_t, only for
  // telemetry with has_estimate (controller.pose_source = estimator). Only its integer and boolean
  // fields are read back here: LCM 1.3.1's generated C++ decodes doubles through an int64_t
  // pointer (lcm_coretypes.h, __double_decode_array), which GCC -O2 miscompiles (strict aliasing:
  // some doubles read back as 0). The doubles are checked bit for bit by the Python replay
  // (tests/python/test_estimator_replay.py), whose decoder is not affected.
  const std::string path = temp_log_path("estimate");
  constexpr int kTicks = 100, kWithEstimate = 60;
  {
    LcmBridgeOptions opt;
    opt.url = "memq://";
    opt.log_path = path;
    opt.log_message_time = true;
    LcmBridge bridge(opt);
    bridge.start();
    Telemetry t;
    for (int i = 0; i < kTicks; ++i) {
      t.tick = i;
      t.time = i * 1e-3;
      t.has_estimate = i < kWithEstimate;
      EstimateTelemetry& e = t.estimate;
      e.valid = i % 3 != 0;
      e.status = e.valid ? EstimateStatus::Ok : EstimateStatus::NoContact;
      e.position = Eigen::Vector3d(i, -0.5 * i, 0.3);
      e.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * i, Eigen::Vector3d::UnitZ()));
      e.force_threshold = {NAN, 10.0 + i, NAN, 12.0};
      e.planned_weight = {1.0, 0.25, 0.0, 0.75};
      e.updated = i != 7;
      e.dt = 0.001;
      e.motors_off = i < 10;
      e.yaw_error = -0.001 * i;
      push_until_taken([&] { return bridge.push_telemetry(t); });
    }
    bridge.stop();
    EXPECT_EQ(bridge.stats().log_errors, 0u);
  }
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good());
  std::string previous;
  int64_t previous_tick = -1;
  int estimates = 0;
  while (const lcm::LogEvent* ev = log.readNextEvent()) {
    if (ev->channel == channels::kControllerState) {
      lcmt::controller_state_t m{};
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      previous_tick = m.tick;
    } else if (ev->channel == channels::kEstimate) {
      lcmt::body_estimate_t m{};
      ASSERT_EQ(m.decode(ev->data, 0, ev->datalen), ev->datalen);
      EXPECT_EQ(previous, channels::kControllerState);
      EXPECT_EQ(m.tick, previous_tick);
      const int i = static_cast<int>(m.tick);
      EXPECT_EQ(m.tick, estimates);
      EXPECT_EQ(m.utime, i * 1000);
      EXPECT_EQ(m.valid, i % 3 != 0);
      EXPECT_EQ(m.status,
                i % 3 != 0 ? lcmt::body_estimate_t::STATUS_OK : lcmt::body_estimate_t::STATUS_NO_CONTACT);
      EXPECT_EQ(m.updated, i != 7);
      EXPECT_EQ(m.motors_off, i < 10);
      ++estimates;
    }
    previous = ev->channel;
  }
  std::filesystem::remove(path);
  EXPECT_EQ(estimates, kWithEstimate);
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

// ---- LcmLogWriter (comm/log_writer.hpp) on its own ----------------------------------------------

TEST(LcmLogWriter, CountsTheFilesSizeToTheByteAndReadsBackThroughLcm) {
  const std::string path = temp_log_path("writer");
  const std::vector<uint8_t> data(100, 7);
  {
    LcmLogWriter w(path, 0);
    for (int i = 0; i < 10; ++i)
      ASSERT_EQ(w.write(channels::kStatus, data.data(), int(data.size()), 1000 + i),
                LcmLogWriter::Result::Written);
    EXPECT_EQ(w.logged(), 0u);  // written into the buffer, not yet flushed
    EXPECT_TRUE(w.flush());
    EXPECT_EQ(w.logged(), 10u);
    EXPECT_TRUE(w.close());
    EXPECT_TRUE(w.close());  // idempotent
    EXPECT_EQ(w.bytes(), 10 * LcmLogWriter::event_bytes(channels::kStatus, int(data.size())));
    EXPECT_EQ(std::filesystem::file_size(path), w.bytes());
    EXPECT_STREQ(w.error(), "");
  }
  lcm::LogFile in(path, "r");
  ASSERT_TRUE(in.good());
  int n = 0;
  for (const lcm::LogEvent* ev = in.readNextEvent(); ev; ev = in.readNextEvent(), ++n) {
    EXPECT_EQ(ev->eventnum, n);
    EXPECT_EQ(ev->timestamp, 1000 + n);
    EXPECT_EQ(ev->channel, channels::kStatus);
    ASSERT_EQ(ev->datalen, 100);
  }
  EXPECT_EQ(n, 10);
  std::filesystem::remove(path);
}

TEST(LcmLogWriter, TheSizeLimitStopsLoggingOnceAndLeavesRoomForALastEvent) {
  const std::string path = temp_log_path("writer_limit");
  const std::vector<uint8_t> data(1000, 1);
  const uint64_t per_event = LcmLogWriter::event_bytes(channels::kTiming, 1000);
  LcmLogWriter w(path, 5 * per_event + LcmLogWriter::kReserve);
  for (int i = 0; i < 5; ++i)
    ASSERT_EQ(w.write(channels::kTiming, data.data(), 1000, i), LcmLogWriter::Result::Written);
  EXPECT_EQ(w.write(channels::kTiming, data.data(), 1000, 5), LcmLogWriter::Result::LimitReached);
  EXPECT_TRUE(w.size_limited());
  EXPECT_EQ(w.write(channels::kTiming, data.data(), 1000, 6), LcmLogWriter::Result::Dropped);
  EXPECT_EQ(w.write_last(channels::kStatus, data.data(), 100, 7), LcmLogWriter::Result::Written);
  EXPECT_TRUE(w.close());
  EXPECT_EQ(w.skipped(), 2u);
  EXPECT_EQ(w.logged(), 6u);
  EXPECT_EQ(w.errors(), 0u);
  EXPECT_LE(w.bytes(), w.max_bytes());
  EXPECT_EQ(std::filesystem::file_size(path), w.bytes());
  std::filesystem::remove(path);
}

TEST(LcmLogWriter, TheFirstFailureStopsLoggingAndCountsEveryEventLost) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const std::vector<uint8_t> data(100, 2);
  LcmLogWriter w("/dev/full", 0);
  // The writes go into the stdio buffer; the flush is what fails, and loses them all.
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(w.write(channels::kStatus, data.data(), 100, i), LcmLogWriter::Result::Written);
  EXPECT_FALSE(w.flush());
  EXPECT_NE(std::string(w.error()).find("log '/dev/full': No space left on device"), std::string::npos)
      << w.error();
  EXPECT_EQ(w.write(channels::kStatus, data.data(), 100, 3), LcmLogWriter::Result::Dropped);
  EXPECT_TRUE(w.flush());  // nothing new failed
  EXPECT_TRUE(w.close());
  EXPECT_EQ(w.logged(), 0u);
  EXPECT_EQ(w.errors(), 4u);
}
