// comm/: LcmBridge's log file (every message at full rate, in push order, timing off a
// deterministic log, commands stamped with controller time, each received command logged or
// counted by cause, the estimate beside its controller state) and its option errors; the log writer
// (LcmLogWriter) on its own.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "comm/channels.hpp"
#include "comm/lcm_bridge.hpp"
#include "comm/log_writer.hpp"

#include "bridge_rig.hpp"

using namespace quadctl;
using namespace quadctl::test;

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
