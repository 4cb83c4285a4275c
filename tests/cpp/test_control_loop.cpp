// The 1 kHz loop (app/control_loop.hpp) against a small fake backend: unit tests of the loop only
// (its lifecycle calls, the stale-state fault, a failing backend). The fake robot is kinematic:
// each joint goes where it was commanded. The scenarios run the real MuJoCo backend.
#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <vector>

#include "app/config.hpp"
#include "app/control_loop.hpp"

using namespace quadctl;

namespace {

const std::string kRepo = QUADCTL_SOURCE_DIR;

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
    const bool stale = tick_ >= stale_from && tick_ < stale_until;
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
  std::vector<std::string> calls;  // lifecycle calls in order
  std::vector<long> damping_at;    // ticks whose command was damping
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

struct Rig {
  QuadctlConfig config = load_config(kRepo + "/models/go1/quadctl.yaml");
  QuadrupedModel model = load_quadruped_model(config.urdf_path);
  ControllerSettings settings = controller_settings(config);
  Rig() { settings.auto_stand = true; }
  LcmBridge bridge{[] {
    LcmBridgeOptions o;
    o.url = "memq://";
    return o;
  }()};
};

}  // namespace

TEST(ControlLoop, RunsTheLifecycleAroundTheTicks) {
  Rig r;
  QuadrupedController controller(r.model, r.settings);
  FakeBackend backend(r.settings.modes.lying_joint_angles);
  ASSERT_EQ(backend.configure(), BackendStatus::Ok);
  r.bridge.start();
  ControlLoopOptions o;
  o.max_ticks = 3000;
  ControlLoop loop(backend, controller, r.bridge, o);
  std::atomic<bool> stop{false};
  EXPECT_EQ(loop.run(stop), 0);
  r.bridge.stop();
  EXPECT_EQ(backend.calls, (std::vector<std::string>{"configure", "activate", "deactivate"}));
  EXPECT_EQ(loop.stats().ticks, 3000);
  EXPECT_EQ(backend.writes, 3000);  // one command per tick
  EXPECT_TRUE(backend.damping_at.empty());  // no damping while it ran
  EXPECT_EQ(controller.mode(), ControlMode::Stand);  // stood up from the lying pose
  EXPECT_EQ(loop.stats().allocations, 0);
  EXPECT_EQ(loop.stats().allocation_ticks, 2999);
  EXPECT_EQ(loop.stats().stale_ticks, 0);
}

TEST(ControlLoop, StaleStateBeyondTheLimitGoesToDamping) {
  for (const int stale : {20, 21, 60}) {  // safety.max_stale_ticks = 20 in the shipped config
    Rig r;
    ASSERT_EQ(r.settings.safety.max_stale_ticks, 20);
    QuadrupedController controller(r.model, r.settings);
    FakeBackend backend(r.settings.modes.lying_joint_angles);
    backend.stale_from = 2600;  // standing
    backend.stale_until = 2600 + stale;
    r.bridge.start();
    ControlLoopOptions o;
    o.max_ticks = 3000;
    ControlLoop loop(backend, controller, r.bridge, o);
    std::atomic<bool> stop{false};
    EXPECT_EQ(loop.run(stop), 0);
    r.bridge.stop();
    EXPECT_EQ(loop.stats().stale_ticks, stale);
    if (stale <= 20) {
      EXPECT_EQ(controller.mode(), ControlMode::Stand) << stale << " stale ticks";
      EXPECT_TRUE(backend.damping_at.empty()) << stale << " stale ticks";
    } else {
      // The 21st stale tick in a row faults: damping from that tick on, until a resume.
      EXPECT_EQ(controller.mode(), ControlMode::Damping) << stale << " stale ticks";
      ASSERT_FALSE(backend.damping_at.empty());
      EXPECT_EQ(backend.damping_at.front(), 2600 + 20) << stale << " stale ticks";
      EXPECT_EQ(backend.damping_at.back(), 2999);
      EXPECT_EQ(static_cast<long>(backend.damping_at.size()), 3000 - 2620);
    }
  }
}

TEST(ControlLoop, StaleStateFaultIsReportedWithItsReason) {
  Rig r;
  QuadrupedController controller(r.model, r.settings);
  RobotState s;
  for (int j = 0; j < kNumJoints; ++j) s.q[j] = r.settings.modes.lying_joint_angles[j % 3];
  s.fresh = false;
  CommandState c;
  ControllerOutput out;
  std::string codes, texts;
  for (int k = 0; k <= r.settings.safety.max_stale_ticks; ++k) {
    controller.step(s, c, k * 0.001, out);
    for (int i = 0; i < out.num_events; ++i) {
      codes += std::string(out.events[i].code) + " ";
      texts += out.events[i].text;
    }
  }
  EXPECT_NE(codes.find("stale_state"), std::string::npos) << codes;
  EXPECT_NE(texts.find("no fresh robot state for 21 ticks"), std::string::npos) << texts;
  EXPECT_EQ(controller.mode(), ControlMode::Damping);
  EXPECT_TRUE(out.commands.damping);
}

TEST(ControlLoop, BackendErrorStopsTheLoopInDamping) {
  Rig r;
  QuadrupedController controller(r.model, r.settings);
  FakeBackend backend(r.settings.modes.lying_joint_angles);
  backend.error_at = 1500;
  r.bridge.start();
  ControlLoopOptions o;
  o.max_ticks = 3000;
  ControlLoop loop(backend, controller, r.bridge, o);
  std::atomic<bool> stop{false};
  EXPECT_EQ(loop.run(stop), 1);
  r.bridge.stop();
  EXPECT_EQ(loop.stats().ticks, 1500);
  EXPECT_EQ(loop.stats().end_status, BackendStatus::Error);
  EXPECT_EQ(backend.calls.back(), "deactivate");  // the motors still get their safe stop
}

TEST(ControlLoop, StopFlagEndsTheRunBeforeTheFirstTick) {
  Rig r;
  QuadrupedController controller(r.model, r.settings);
  FakeBackend backend(r.settings.modes.lying_joint_angles);
  r.bridge.start();
  ControlLoop loop(backend, controller, r.bridge, ControlLoopOptions{});  // max_ticks < 0: until stop
  std::atomic<bool> stop{true};
  EXPECT_EQ(loop.run(stop), 0);
  r.bridge.stop();
  EXPECT_EQ(loop.stats().ticks, 0);
  EXPECT_EQ(backend.calls.back(), "deactivate");
}
