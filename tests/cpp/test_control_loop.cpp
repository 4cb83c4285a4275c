// The 1 kHz loop (app/control_loop.hpp) against a small fake backend: unit tests of the loop only
// (its lifecycle calls, the stale-state fault, a failing backend). The fake robot is kinematic:
// each joint goes where it was commanded. The scenarios run the real MuJoCo backend.
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "app/config.hpp"
#include "app/control_loop.hpp"
#include "app/source_dir.hpp"

using namespace quadctl;

namespace {

const std::string kRepo = quadctl::source_dir();

class FakeBackend final : public RobotBackend {
 public:
  explicit FakeBackend(const LegVector& lying) {
    for (int j = 0; j < kNumJoints; ++j) state_.q[j] = lying[j % 3];
    state_.has_ground_truth = true;
    state_.base_position = Eigen::Vector3d(0, 0, 0.3);
    state_.foot_contact.fill(true);
    calls.reserve(64);
    damping_at.reserve(1 << 16);
  }
  const char* name() const override { return "fake"; }
  double control_period() const override { return 0.001; }
  BackendStatus configure() override { return note("configure"); }
  BackendStatus activate() override { return note("activate"); }
  BackendStatus deactivate() override { return note("deactivate"); }  // a robot goes to damping here
  BackendStatus read(RobotState& s) override {
    if (tick_ == error_at) {
      error_ = "the fake link broke";
      return BackendStatus::Error;
    }
    bool stale = tick_ >= stale_from && tick_ < stale_until;
    for (const auto& [from, until] : stale_windows) stale = stale || (tick_ >= from && tick_ < until);
    state_.time = tick_ * 0.001;
    state_.fresh = !stale;
    s = state_;  // a stale read hands the last state again, marked not fresh
    return stale ? BackendStatus::Timeout : BackendStatus::Ok;
  }
  BackendStatus write(const MotorCommands& c) override {
    if (c.damping && tick_ < (1 << 16)) damping_at.push_back(tick_);
    if (!c.damping)
      for (int j = 0; j < kNumJoints; ++j)
        if (c.joint[j].kp > 0) state_.q[j] = c.joint[j].q;
    ++writes;
    return BackendStatus::Ok;
  }
  BackendStatus wait_next_tick() override {
    ++tick_;
    return BackendStatus::Ok;
  }
  const char* error_message() const override { return error_; }

  long error_at = -1, stale_from = -1, stale_until = -1;
  std::vector<std::pair<long, long>> stale_windows;  // more [from, until) ticks without a fresh state
  std::vector<std::string> calls;                    // lifecycle calls in order
  std::vector<long> damping_at;                      // ticks whose command was damping
  long writes = 0;

 private:
  BackendStatus note(const char* what) {
    calls.emplace_back(what);
    return BackendStatus::Ok;
  }
  RobotState state_;
  long tick_ = 0;
  const char* error_ = "";
};

// The controller, the fake robot and the loop between them, with a real in-process LCM bridge.
struct Rig {
  QuadctlConfig config = load_config(kRepo + "/models/go1/quadctl.yaml");
  ControllerSettings settings = controller_settings(config);
  LcmBridge bridge{[] {
    LcmBridgeOptions o;
    o.url = "memq://";
    return o;
  }()};
  std::unique_ptr<QuadrupedController> controller;
  std::unique_ptr<FakeBackend> backend;
  std::unique_ptr<ControlLoop> loop;

  Rig() {
    settings.auto_stand = true;
    controller = std::make_unique<QuadrupedController>(*config.model, settings);
    backend = std::make_unique<FakeBackend>(settings.modes.lying_joint_angles);
  }
  // max_ticks < 0: until the stop flag, which `stop_at_once` raises before the first tick.
  int run(long max_ticks, bool stop_at_once = false) {
    bridge.start();
    ControlLoopOptions o;
    o.max_ticks = max_ticks;
    loop = std::make_unique<ControlLoop>(*backend, *controller, bridge, o);
    std::atomic<bool> stop{stop_at_once};
    const int rc = loop->run(stop);
    bridge.stop();
    return rc;
  }
  const ControlLoopStats& stats() const { return loop->stats(); }
};

}  // namespace

TEST(ControlLoop, RunsTheLifecycleAroundTheTicks) {
  Rig r;
  ASSERT_EQ(r.backend->configure(), BackendStatus::Ok);
  EXPECT_EQ(r.run(3000), 0);
  EXPECT_EQ(r.backend->calls, (std::vector<std::string>{"configure", "activate", "deactivate"}));
  EXPECT_EQ(r.stats().ticks, 3000);
  EXPECT_EQ(r.backend->writes, 3000);                   // one command per tick
  EXPECT_TRUE(r.backend->damping_at.empty());           // no damping while it ran
  EXPECT_EQ(r.controller->mode(), ControlMode::Stand);  // stood up from the lying pose
  EXPECT_EQ(r.stats().allocations, 0);
  EXPECT_EQ(r.stats().allocation_ticks, 2999);
  EXPECT_EQ(r.stats().stale_ticks, 0);
}

TEST(ControlLoop, StaleStateBeyondTheLimitGoesToDamping) {
  for (const int stale : {20, 21, 60}) {  // safety.max_stale_ticks = 20 in the shipped config
    Rig r;
    ASSERT_EQ(r.settings.safety.max_stale_ticks, 20);
    r.backend->stale_from = 2600;  // standing
    r.backend->stale_until = 2600 + stale;
    EXPECT_EQ(r.run(3000), 0);
    EXPECT_EQ(r.stats().stale_ticks, stale);
    const std::vector<long>& damping = r.backend->damping_at;
    if (stale <= 20) {
      EXPECT_EQ(r.controller->mode(), ControlMode::Stand) << stale << " stale ticks";
      EXPECT_TRUE(damping.empty()) << stale << " stale ticks";
    } else {
      // The 21st stale tick in a row faults: damping from that tick on, until a resume.
      EXPECT_EQ(r.controller->mode(), ControlMode::Damping) << stale << " stale ticks";
      ASSERT_FALSE(damping.empty());
      EXPECT_EQ(damping.front(), 2600 + 20) << stale << " stale ticks";
      EXPECT_EQ(damping.back(), 2999);
      EXPECT_EQ(static_cast<long>(damping.size()), 3000 - 2620);
    }
  }
}

TEST(ControlLoop, OneFreshStateRestartsTheStaleCount) {
  // safety.max_stale_ticks counts stale ticks IN A ROW: 20 stale, one fresh, 20 stale again is
  // no fault; then 21 in a row is (from the 21st on, damping).
  Rig r;
  const long n = r.settings.safety.max_stale_ticks;
  ASSERT_EQ(n, 20);
  r.backend->stale_windows = {{2600, 2600 + n}, {2600 + n + 1, 2600 + 2 * n + 1}, {2700, 2700 + n + 1}};
  EXPECT_EQ(r.run(2700), 0);
  EXPECT_EQ(r.stats().stale_ticks, 2 * n);
  EXPECT_EQ(r.controller->mode(), ControlMode::Stand) << "20 stale, 1 fresh, 20 stale";
  EXPECT_TRUE(r.backend->damping_at.empty());
  Rig again;
  again.backend->stale_windows = r.backend->stale_windows;
  EXPECT_EQ(again.run(3000), 0);
  EXPECT_EQ(again.controller->mode(), ControlMode::Damping) << "21 stale in a row";
  ASSERT_FALSE(again.backend->damping_at.empty());
  EXPECT_EQ(again.backend->damping_at.front(), 2700 + n);
}

TEST(ControlLoop, StaleStateFaultIsReportedWithItsReason) {
  Rig r;
  RobotState s;
  for (int j = 0; j < kNumJoints; ++j) s.q[j] = r.settings.modes.lying_joint_angles[j % 3];
  s.fresh = false;
  CommandState c;
  ControllerOutput out;
  std::string codes, texts;
  for (int k = 0; k <= r.settings.safety.max_stale_ticks; ++k) {
    r.controller->step(s, c, k * 0.001, out);
    for (int i = 0; i < out.num_events; ++i) {
      codes += std::string(out.events[i].code) + " ";
      texts += out.events[i].text;
    }
  }
  EXPECT_NE(codes.find("stale_state"), std::string::npos) << codes;
  EXPECT_NE(texts.find("no fresh robot state for 21 ticks"), std::string::npos) << texts;
  EXPECT_EQ(r.controller->mode(), ControlMode::Damping);
  EXPECT_TRUE(out.commands.damping);
}

TEST(ControlLoop, BackendErrorStopsTheLoopInDamping) {
  Rig r;
  r.backend->error_at = 1500;
  EXPECT_EQ(r.run(3000), 1);
  EXPECT_EQ(r.stats().ticks, 1500);
  EXPECT_EQ(r.stats().end_status, BackendStatus::Error);
  EXPECT_EQ(r.backend->calls.back(), "deactivate");  // the motors still get their safe stop
}

TEST(ControlLoop, StopFlagEndsTheRunBeforeTheFirstTick) {
  Rig r;
  EXPECT_EQ(r.run(-1, true), 0);  // until stopped
  EXPECT_EQ(r.stats().ticks, 0);
  EXPECT_EQ(r.backend->calls.back(), "deactivate");
}
