// The LcmBridge test rig over the in-process memq:// provider (no network), shared by the comm
// tests (test_comm.cpp, test_comm_commands.cpp, test_comm_log.cpp): waits, a per-process log file
// name, a sink of what the bridge publishes, and the BridgeTest fixture of a started bridge.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "comm/channels.hpp"
#include "comm/lcm_bridge.hpp"
#include "comm/lcm_messages.hpp"

namespace lcmt = quadctl_lcm;

namespace quadctl {
namespace test {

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
inline uint64_t commands_decided(const LcmBridgeStats& s) { return s.accepted + s.rejected; }

// A per-process log file name in the temporary directory.
inline std::string temp_log_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("quadctl_test_" + name + "_" + std::to_string(::getpid()) + ".lcmlog"))
      .string();
}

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

inline lcmt::velocity_command_t velocity(double vx, double vy, double wz) {
  lcmt::velocity_command_t v{};
  v.vx = vx;
  v.vy = vy;
  v.wz = wz;
  return v;
}

inline lcmt::parameter_command_t no_parameters() {
  lcmt::parameter_command_t p{};
  p.step_height = p.occupancy = p.stiffness = p.damping = p.k_x = p.k_y = p.k_theta = NAN;
  return p;
}
}  // namespace test
}  // namespace quadctl
