// The controller step against a fake robot (unit tests of the loop only): the mode machine,
// the safety checks before and after the step, the watchdog, gait switching, and no allocation.
// The fake "robot" is kinematic: each joint goes where it was commanded (q = q_des).
#include <gtest/gtest.h>

#include "app/allocation_counter.hpp"
#include "app/source_dir.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "app/config.hpp"
#include "app/model_file.hpp"
#include "control/quadruped_controller.hpp"
#include "controller_rig.hpp"
#include "mode_table.hpp"

using namespace quadctl;

namespace {

const std::string kRepo = quadctl::source_dir();

struct Fixture {
  QuadctlConfig config = load_config(kRepo + "/models/go1/quadctl.yaml");
  QuadrupedModel model = load_quadruped_model(config.urdf_path);
  ControllerSettings settings = controller_settings(config);
  RobotState state;
  CommandState command;
  ControllerOutput out;
  double t = 0.0;
  std::string events;  // codes of all events so far, space separated

  Fixture() {
    // The rig's trunk does not move (its ground truth stays put): the velocity loop (ours) would
    // see a robot that never walks. The open-loop chain is tested here; test_velocity_loop.cpp
    // closes the loop on a rig whose trunk moves.
    settings.velocity_loop.enabled = false;
    events.reserve(1 << 16);  // appending event codes must not allocate on the ticking thread
    for (int leg = 0; leg < kNumLegs; ++leg)
      for (int j = 0; j < 3; ++j) state.q[3 * leg + j] = settings.modes.lying_joint_angles[j];
    state.has_ground_truth = true;
    state.base_position = Eigen::Vector3d(0, 0, 0.3);
  }
  // One tick: step, then the fake robot moves its joints to the commanded angles.
  void tick(QuadrupedController& c) {
    state.time = t;
    c.step(state, command, t, out);
    for (int i = 0; i < out.num_events; ++i) events.append(out.events[i].code).append(" ");
    if (!out.commands.damping)
      for (int j = 0; j < kNumJoints; ++j)
        if (out.commands.joint[j].kp > 0) state.q[j] = out.commands.joint[j].q;
    t += 0.001;
  }
  void run(QuadrupedController& c, double seconds) {
    const long n = std::lround(seconds / 0.001);
    for (long k = 0; k < n; ++k) tick(c);
  }
  void request(ModeRequest r) {
    command.mode = r;
    ++command.mode_seq;
  }
};

}  // namespace

TEST(Controller, StandsUpThenWalksAndNeverAllocates) {
  Fixture f;
  f.settings.auto_walk = true;
  f.settings.modes.velocity_source = VelocitySource::Constant;
  f.settings.constant_velocity = Eigen::Vector3d(0.2, 0, 0);
  QuadrupedController c(f.model, f.settings);
  EXPECT_EQ(c.mode(), ControlMode::Passive);
  f.tick(c);  // first tick: function-local statics
  const long before = thread_allocations();
  f.run(c, 1.0);
  EXPECT_EQ(c.mode(), ControlMode::StandUp);
  f.run(c, 1.5);
  EXPECT_EQ(c.mode(), ControlMode::Stand);
  // standing: the feet are at their nominal positions
  for (int leg = 0; leg < kNumLegs; ++leg)
    EXPECT_LT((f.out.telemetry.legs[leg].foot_des - c.nominal_feet()[leg]).norm(), 1e-9);
  f.run(c, 1.5);
  EXPECT_EQ(c.mode(), ControlMode::Trot);
  EXPECT_GT(f.out.telemetry.step_frequency, 1.0);
  f.run(c, 2.0);
  EXPECT_EQ(thread_allocations() - before, 0) << "the controller step allocated";
  // The fake robot's joints jump to q_d with zero velocity, so the motor law's damping term can
  // exceed a limit now and then (torque_limit warnings); the mode changes are exactly these.
  std::string modes;
  for (std::size_t p = f.events.find("mode"); p != std::string::npos; p = f.events.find("mode", p + 1))
    modes += "mode ";
  EXPECT_EQ(modes, "mode mode mode ") << f.events;
  EXPECT_EQ(f.events.find("unsafe"), std::string::npos) << f.events;
  EXPECT_EQ(f.events.find("unreachable"), std::string::npos) << f.events;
  // trot: diagonal legs in phase, the pairs half a cycle apart
  const auto& L = f.out.telemetry.legs;
  EXPECT_NEAR(L[FR].phase, L[RL].phase, 1e-12);
  EXPECT_NEAR(std::fmod(L[FR].phase - L[FL].phase + 2.0, 1.0), 0.5, 1e-9);
  // the step follows Eq. 21: d = v / f on the (equal-speed) legs
  EXPECT_NEAR(L[FR].step_length * f.out.telemetry.step_frequency, f.out.telemetry.leg_speed[FR], 1e-12);
}

TEST(Controller, NonFiniteStateGoesToDamping) {
  Fixture f;
  f.settings.auto_stand = true;
  QuadrupedController c(f.model, f.settings);
  f.run(c, 0.5);
  f.state.dq[4] = NAN;
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Damping);
  EXPECT_TRUE(f.out.commands.damping);
  EXPECT_NE(f.events.find("bad_state"), std::string::npos);
}

TEST(Controller, MeasuredJointBeyondItsLimitGoesToDamping) {
  Fixture f;
  // Lying, passive: the calves may rest past the soft stop; that is no fault.
  for (int leg = 0; leg < kNumLegs; ++leg) f.state.q[3 * leg + 2] = f.model.legs[leg].limits[2].lower - 0.3;
  QuadrupedController passive(f.model, f.settings);
  f.run(passive, 0.1);
  EXPECT_EQ(passive.mode(), ControlMode::Passive);
  EXPECT_EQ(f.events.find("joint_limit"), std::string::npos);

  Fixture g;
  g.settings.auto_stand = true;
  QuadrupedController c(g.model, g.settings);
  g.run(c, 2.5);
  ASSERT_EQ(c.mode(), ControlMode::Stand);
  const JointLimits& lim = g.model.legs[1].limits[2];  // FL calf
  const double margin = g.settings.safety.joint_limit_margin;
  ASSERT_GT(margin, 0.0);
  g.state.q[5] = lim.lower - 0.5 * margin;  // within the margin: still standing
  g.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Stand);
  g.state.q[5] = lim.lower - 1.5 * margin;
  g.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Damping);
  EXPECT_TRUE(g.out.commands.damping);
  EXPECT_NE(g.events.find("joint_limit"), std::string::npos) << g.events;
}

TEST(Controller, TorqueSaturationIsFlaggedAndReportedNotAFault) {
  Fixture f;
  f.settings.auto_stand = true;
  QuadrupedController c(f.model, f.settings);
  f.run(c, 2.5);
  ASSERT_EQ(c.mode(), ControlMode::Stand);
  for (bool s : f.out.telemetry.saturated) EXPECT_FALSE(s);
  f.events.clear();
  // The FR thigh knocked 0.5 rad off its reference: Kp (q_d - q) far beyond 23.7 N m.
  for (int k = 0; k < 1500; ++k) {
    f.state.q[1] += 0.5;
    f.tick(c);
    ASSERT_EQ(c.mode(), ControlMode::Stand) << f.events;
    EXPECT_TRUE(f.out.telemetry.saturated[1]);
    EXPECT_LE(std::abs(f.out.telemetry.tau_cmd[1]), f.model.legs[0].limits[1].effort + 1e-12);
    EXPECT_LE(std::abs(f.out.commands.joint[1].tau), f.model.legs[0].limits[1].effort + 1e-12);
  }
  // once a second at most: 1.5 s of saturation, two warnings
  std::size_t n = 0;
  for (std::size_t p = f.events.find("torque_limit"); p != std::string::npos;
       p = f.events.find("torque_limit", p + 1))
    ++n;
  EXPECT_EQ(n, 2u) << f.events;
}

TEST(Controller, FallGoesToDampingAndResumeReturnsToPassive) {
  Fixture f;
  f.settings.auto_stand = true;
  QuadrupedController c(f.model, f.settings);
  f.run(c, 2.5);
  ASSERT_EQ(c.mode(), ControlMode::Stand);
  f.state.imu.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.9, Eigen::Vector3d::UnitX()));  // rolled
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Damping);
  EXPECT_TRUE(f.out.commands.damping);
  EXPECT_NE(f.events.find("fall"), std::string::npos);
  f.request(ModeRequest::Trot);  // ignored in damping
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Damping);
  EXPECT_NE(f.events.find("ignored"), std::string::npos);
  f.state.imu.orientation = Eigen::Quaterniond::Identity();
  f.request(ModeRequest::Resume);
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Passive);
  EXPECT_FALSE(f.out.commands.damping);
  EXPECT_EQ(f.out.commands.joint[0].kp, 0.0);
  EXPECT_EQ(f.out.commands.joint[0].q, kPosStopF);
}

TEST(Controller, WatchdogStopsTheGaitWithoutCommands) {
  Fixture f;
  f.settings.auto_stand = true;
  f.settings.modes.velocity_source = VelocitySource::Command;
  QuadrupedController c(f.model, f.settings);
  f.run(c, 2.5);
  f.request(ModeRequest::Trot);
  f.command.velocity = Eigen::Vector3d(0.2, 0, 0);
  ++f.command.velocity_seq;
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Trot);
  for (int k = 0; k < 400; ++k) {  // fed at 20 Hz for 0.4 s: keeps trotting
    if (k % 50 == 0) ++f.command.velocity_seq;
    f.tick(c);
  }
  EXPECT_EQ(c.mode(), ControlMode::Trot);
  EXPECT_NEAR(f.out.telemetry.twist_cmd[0], 0.2, 1e-12);
  f.run(c, 0.45);  // silent: still within the 0.5 s timeout
  EXPECT_EQ(f.events.find("watchdog"), std::string::npos);
  f.run(c, 0.1);
  EXPECT_NE(f.events.find("watchdog"), std::string::npos);
  EXPECT_EQ(f.out.telemetry.twist_cmd.norm(), 0.0);
  f.run(c, 1.0);  // the step curves fade out, then it stands
  EXPECT_EQ(c.mode(), ControlMode::Stand);
}

TEST(Controller, GaitSwitchMovesThePhasesSmoothly) {
  Fixture f;
  f.settings.auto_walk = true;
  f.settings.modes.velocity_source = VelocitySource::Constant;
  f.settings.constant_velocity = Eigen::Vector3d(0.1, 0, 0);
  QuadrupedController c(f.model, f.settings);
  f.run(c, 5.0);
  ASSERT_EQ(c.mode(), ControlMode::Trot);
  f.request(ModeRequest::Walk);
  Eigen::Vector3d last = f.out.telemetry.legs[FL].foot_des;
  double worst_jump = 0.0;
  for (int k = 0; k < 1500; ++k) {
    f.tick(c);
    worst_jump = std::max(worst_jump, (f.out.telemetry.legs[FL].foot_des - last).norm());
    last = f.out.telemetry.legs[FL].foot_des;
  }
  EXPECT_EQ(c.mode(), ControlMode::Walk);
  // the walk's relative phases (lateral sequence): RL, FL, RR, FR a quarter apart
  const auto& L = f.out.telemetry.legs;
  auto lag = [&](int a, int b) { return std::fmod(L[a].phase - L[b].phase + 2.0, 1.0); };
  EXPECT_NEAR(lag(RL, FL), 0.25, 1e-6);
  EXPECT_NEAR(lag(FL, RR), 0.25, 1e-6);
  EXPECT_NEAR(lag(RR, FR), 0.25, 1e-6);
  EXPECT_LT(worst_jump, 0.01);  // no jump of the foot reference (1 ms ticks)
}

TEST(Controller, StepHeightChangesWaitForStandAndAreChecked) {
  Fixture f;
  f.settings.auto_walk = true;
  f.settings.modes.velocity_source = VelocitySource::Constant;
  QuadrupedController c(f.model, f.settings);
  f.run(c, 4.0);
  ASSERT_EQ(c.mode(), ControlMode::Trot);
  const double h0 = c.runtime().step_height;
  f.command.params.step_height = 0.3;  // apex at the thigh joint: beyond the knee's range
  ++f.command.params_seq;
  f.run(c, 1.0);
  EXPECT_EQ(c.mode(), ControlMode::Trot);  // not applied mid-stride
  EXPECT_EQ(c.runtime().step_height, h0);
  f.request(ModeRequest::Stand);
  f.run(c, 1.5);
  EXPECT_EQ(c.mode(), ControlMode::Stand);
  EXPECT_NE(f.events.find("bad_parameter"), std::string::npos);  // checked against the reach
  EXPECT_EQ(c.runtime().step_height, h0);
  f.command.params.step_height = 0.08;
  ++f.command.params_seq;
  f.run(c, 0.1);
  EXPECT_EQ(c.runtime().step_height, 0.08);
  // The bridge's merged state still carries the step height when only the gains change: the
  // controller acts on the changed field only (no step-height retry, no "next stand" notice).
  f.events.clear();
  f.request(ModeRequest::Trot);
  f.run(c, 1.0);
  ASSERT_EQ(c.mode(), ControlMode::Trot);
  f.command.params.damping = 30.0;
  f.command.params.k_theta = 4.0;  // Eq. 45's heading gain: at once, mid-gait
  ++f.command.params_seq;
  f.run(c, 0.01);
  EXPECT_EQ(c.runtime().impedance.B(0, 0), 30.0);
  EXPECT_EQ(c.runtime().body_gains.k_theta, 4.0);
  EXPECT_EQ(c.runtime().body_gains.k_x, f.settings.body_gains.k_x);
  EXPECT_EQ(c.runtime().step_height, 0.08);
  const std::size_t at = f.events.find("parameters");
  ASSERT_NE(at, std::string::npos) << f.events;
  f.request(ModeRequest::Stand);
  f.run(c, 1.5);
  EXPECT_EQ(f.events.find("bad_parameter"), std::string::npos) << f.events;
  // The configured settings never change: run-time values live in runtime() only.
  EXPECT_EQ(c.settings().gait.step_height, f.settings.gait.step_height);
  EXPECT_EQ(c.settings().impedance.B(0, 0), f.settings.impedance.B(0, 0));
  EXPECT_EQ(c.settings().body_gains.k_theta, f.settings.body_gains.k_theta);
}

TEST(Controller, StoppingNeverJumpsTheFootReference) {
  Fixture f;
  f.settings.auto_walk = true;
  f.settings.modes.velocity_source = VelocitySource::Constant;
  f.settings.constant_velocity = Eigen::Vector3d(0.35, 0, 0);
  QuadrupedController c(f.model, f.settings);
  f.run(c, 5.0);
  ASSERT_EQ(c.mode(), ControlMode::Trot);
  std::array<Eigen::Vector3d, kNumLegs> last;
  for (int leg = 0; leg < kNumLegs; ++leg) last[leg] = f.out.telemetry.legs[leg].foot_des;
  f.request(ModeRequest::LieDown);  // stop, then lie down
  double worst = 0.0;
  for (int k = 0; k < 1200; ++k) {
    f.tick(c);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      worst = std::max(worst, (f.out.telemetry.legs[leg].foot_des - last[leg]).norm());
      last[leg] = f.out.telemetry.legs[leg].foot_des;
    }
  }
  EXPECT_EQ(c.mode(), ControlMode::LieDown);
  EXPECT_LT(worst, 0.01) << "largest foot reference step in one tick [m]";
}

// Ours (impedance.stance_force_feed_forward): two controllers, off and on, see the same state; the
// on one's torque differs by J^T f on each leg, the f sum to m g along the IMU's gravity, are zero
// on swing legs and on feet without contact, and change smoothly (no jump at any support edge).
TEST(Controller, StanceForceFeedForwardIsJTransposeOfTheWeightShare) {
  Fixture f;
  f.settings.auto_walk = true;
  f.settings.modes.velocity_source = VelocitySource::Constant;
  f.settings.constant_velocity = Eigen::Vector3d(0.15, 0, 0.1);
  // The fixed base with a constant tilt is no terrain: Eq. R4 would learn what Eq. R1 turns (up to
  // its limit, recovery.terrain_limit), as the trunk never levels.
  f.settings.recovery.terrain_following = false;
  ControllerSettings off = f.settings, on = f.settings;
  off.stance_force.feed_forward = false;
  on.stance_force.feed_forward = true;
  QuadrupedController c_off(f.model, off), c_on(f.model, on);
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(-0.03, Eigen::Vector3d::UnitX()));
  f.state.imu.orientation = tilt;
  f.state.base_orientation = tilt;
  f.state.foot_contact.fill(true);
  const Vector3 g = tilt.conjugate() * f.model.gravity;  // trunk frame
  const double m = f.model.total_mass;
  ControllerOutput out_on;
  std::array<LegWorkspace, kNumLegs> ws;
  std::array<LegVector, kNumLegs> last{};
  double worst_step = 0.0, largest = 0.0, worst_sum = 0.0, worst_parallel = 0.0, worst_swing = 0.0,
         worst_edge = 0.0;
  int checked = 0, edges = 0;
  std::array<bool, kNumLegs> last_support{};
  // One tick of both controllers from the same state; the torque difference per leg.
  auto tick = [&]() {
    f.state.time = f.t;
    c_on.step(f.state, f.command, f.t, out_on);
    f.tick(c_off);  // then the fake robot follows the off controller (q_des is the same for both)
    std::array<LegVector, kNumLegs> d;
    for (int leg = 0; leg < kNumLegs; ++leg)
      for (int j = 0; j < 3; ++j) {
        const MotorCommand &a = out_on.commands.joint[3 * leg + j], &b = f.out.commands.joint[3 * leg + j];
        d[leg][j] = a.tau - b.tau;
        EXPECT_TRUE(a.q == b.q && a.dq == b.dq && a.kp == b.kp && a.kd == b.kd);
      }
    return d;
  };
  // J of the state both controllers stepped from (tick() moves the joints after the step).
  auto jacobians = [&]() {
    std::array<Matrix3, kNumLegs> J;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const LegVector q(f.state.q[3 * leg], f.state.q[3 * leg + 1], f.state.q[3 * leg + 2]);
      leg_jacobian(f.model.legs[leg], q, ws[leg]);
      J[leg] = ws[leg].J;
    }
    return J;
  };
  auto check = [&](bool in_gait, bool contact) {
    const auto J = jacobians();
    const auto d = tick();
    Vector3 sum = Vector3::Zero();
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Vector3 fl = J[leg].transpose().fullPivLu().solve(d[leg]);  // f = J^-T (tau_on - tau_off)
      sum += fl;
      worst_parallel = std::max(worst_parallel, fl.cross(g.normalized()).norm());
      EXPECT_GE(fl.dot(g), -1e-9) << "the foot must push along gravity (down)";
      if (checked > 0) worst_step = std::max(worst_step, (d[leg] - last[leg]).cwiseAbs().maxCoeff());
      largest = std::max(largest, d[leg].cwiseAbs().maxCoeff());
      last[leg] = d[leg];
      const bool support = out_on.telemetry.legs[leg].support;
      if (in_gait && !support) worst_swing = std::max(worst_swing, d[leg].cwiseAbs().maxCoeff());
      if (in_gait && support != last_support[leg]) {  // a touchdown or lift-off of the plan
        ++edges;
        worst_edge = std::max(worst_edge, d[leg].cwiseAbs().maxCoeff());
      }
      last_support[leg] = support;
    }
    if (contact) worst_sum = std::max(worst_sum, (sum - m * g).norm());
    ++checked;
  };
  for (int k = 0; k < 2500; ++k) tick();  // stand up, stand
  ASSERT_EQ(c_on.mode(), ControlMode::Stand);
  ASSERT_EQ(c_off.mode(), ControlMode::Stand);
  for (int k = 0; k < 400; ++k) check(false, true);  // standing: each foot m g / 4
  for (int leg = 0; leg < kNumLegs; ++leg) last_support[leg] = true;
  while (c_on.mode() == ControlMode::Stand) check(false, true);
  ASSERT_EQ(c_on.mode(), ControlMode::Trot);
  for (int k = 0; k < 600; ++k) check(false, true);  // the step curves fade in
  for (int leg = 0; leg < kNumLegs; ++leg) last_support[leg] = out_on.telemetry.legs[leg].support;
  const long before_alloc = thread_allocations();
  for (int k = 0; k < 3000; ++k) check(true, true);  // trot: 3 s, several support edges per leg
  EXPECT_EQ(thread_allocations() - before_alloc, 0) << "the stance force allocated";
  EXPECT_EQ(c_on.mode(), ControlMode::Trot);
  EXPECT_LT(worst_sum, 1e-6) << "the foot forces carry m g";
  EXPECT_LT(worst_parallel, 1e-6) << "each foot force is along the IMU's gravity";
  EXPECT_EQ(worst_swing, 0.0) << "a swing leg gets no stance force";
  EXPECT_GE(edges, 8);
  EXPECT_LT(worst_edge, 0.01) << "N m at a support edge (the share fades to 0 there)";
  EXPECT_GT(largest, 3.0) << "N m: the stance force is there";
  EXPECT_LT(worst_step, 0.1 * largest) << "largest change of J^T f in one tick [N m]";
  // The feet lose contact (a suspended robot): the stance force fades out in stance_force_ramp
  // without a jump and is then exactly zero.
  f.state.foot_contact.fill(false);
  for (int k = 0; k < std::lround(on.stance_force.ramp / 0.001); ++k) check(true, false);
  EXPECT_LT(worst_step, 0.1 * largest);
  for (int k = 0; k < 500; ++k) {
    const auto d = tick();
    for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(d[leg].cwiseAbs().maxCoeff(), 0.0);
  }
  std::printf("stance force: %d ticks, %d support edges, largest |J^T f| %.2f N m, worst step %.3f N m, "
              "at an edge %.2e N m, |sum f - m g| %.1e N\n",
              checked, edges, largest, worst_step, worst_edge, worst_sum);
}

// Ours (gait.support_stroke_matches_speed): the curve's d is Eq. 21's d beta_t / 1.4, so the support
// stroke P2 -> P4 (1.4 d) is covered at v; the telemetry's step length stays Eq. 21's. Not for
// --fixed-step (the curve's own d).
TEST(Controller, SupportStrokeOptionScalesTheCurveNotTheStepLength) {
  auto stroke = [](bool option, bool fixed_step, double& step_length) {
    Fixture f;
    f.settings.auto_walk = true;
    f.settings.gait.support_stroke_matches_speed = option;
    if (fixed_step) {
      f.settings.modes.velocity_source = VelocitySource::FixedStep;
      f.settings.fixed_step_length = 0.1;
      f.settings.fixed_step_frequency = 1.0;
    } else {
      f.settings.modes.velocity_source = VelocitySource::Constant;
      f.settings.constant_velocity = Eigen::Vector3d(0.2, 0, 0);
    }
    QuadrupedController c(f.model, f.settings);
    f.run(c, 5.0);
    EXPECT_EQ(c.mode(), ControlMode::Trot);
    double lo = 1e9, hi = -1e9;
    for (int k = 0; k < 1500; ++k) {
      f.tick(c);
      const LegTelemetry& l = f.out.telemetry.legs[FR];
      if (l.support) {
        lo = std::min(lo, l.foot_des.x());
        hi = std::max(hi, l.foot_des.x());
      }
    }
    step_length = f.out.telemetry.legs[FR].step_length;
    return hi - lo;
  };
  double d_paper, d_option, d_fixed, d_fixed_option;
  const double paper = stroke(false, false, d_paper), option = stroke(true, false, d_option);
  EXPECT_EQ(d_paper, d_option);                             // Eq. 21's d in both
  EXPECT_NEAR(paper, kStepSupportStroke * d_paper, 0.002);  // 1 ms samples of the stroke
  const double beta_t = Fixture().settings.gait.occupancy;
  EXPECT_NEAR(option / paper, beta_t / kStepSupportStroke, 1e-3);  // the curve's d = d beta_t / 1.4
  EXPECT_EQ(stroke(true, true, d_fixed_option), stroke(false, true, d_fixed));
  EXPECT_EQ(d_fixed, 0.1);
}

TEST(Controller, EStopIsNotLostBehindALaterModeMessage) {
  Fixture f;
  f.settings.auto_stand = true;
  QuadrupedController c(f.model, f.settings);
  f.run(c, 2.5);
  ++f.command.estop_seq;  // e-stop and then a stand request arrived before this tick
  f.request(ModeRequest::Stand);
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Damping);
  EXPECT_NE(f.events.find("estop"), std::string::npos);
}

TEST(Controller, CancelledLieDownDoesNotHappen) {
  // Lie-down asked while trotting, then the trot asked again: the lie-down is cancelled. What ends
  // the trot afterwards is the watchdog (no more velocity commands), which stops to Stand: had the
  // trot request not cancelled the pending lie-down, the robot would lie down here.
  Fixture f;
  f.settings.auto_stand = true;
  f.settings.modes.velocity_source = VelocitySource::Command;
  QuadrupedController c(f.model, f.settings);
  f.run(c, 2.5);
  f.request(ModeRequest::Trot);
  f.command.velocity = Eigen::Vector3d(0.1, 0, 0);
  ++f.command.velocity_seq;
  f.tick(c);
  ASSERT_EQ(c.mode(), ControlMode::Trot);
  for (int k = 0; k < 1000; ++k) {  // fed at 20 Hz for 1 s: the step curves are fully in
    if (k % 50 == 0) ++f.command.velocity_seq;
    f.tick(c);
  }
  f.request(ModeRequest::LieDown);
  f.tick(c);
  EXPECT_EQ(c.locomotion_phase(), LocomotionPhase::StoppingToLieDown);
  f.request(ModeRequest::Trot);  // changed its mind
  f.tick(c);
  EXPECT_EQ(c.locomotion_phase(), LocomotionPhase::Stepping);
  bool lay_down = false;
  for (int k = 0; k < 2500; ++k) {  // silent: the watchdog trips after 0.5 s
    f.tick(c);
    lay_down = lay_down || c.mode() == ControlMode::LieDown;
  }
  EXPECT_NE(f.events.find("watchdog"), std::string::npos) << f.events;
  EXPECT_FALSE(lay_down);
  EXPECT_EQ(c.mode(), ControlMode::Stand);
}

TEST(Controller, BadGroundTruthIsAFaultNotACrash) {
  Fixture f;
  f.settings.auto_walk = true;  // path follower: uses the ground truth
  QuadrupedController c(f.model, f.settings);
  f.run(c, 4.0);
  ASSERT_EQ(c.mode(), ControlMode::Trot);
  f.state.base_position.x() = NAN;
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Damping);
  EXPECT_TRUE(f.out.commands.damping);
}

TEST(Controller, EStopAndLieDown) {
  Fixture f;
  f.settings.auto_stand = true;
  QuadrupedController c(f.model, f.settings);
  f.run(c, 2.5);
  f.request(ModeRequest::LieDown);
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::LieDown);
  f.run(c, 2.1);
  EXPECT_EQ(c.mode(), ControlMode::Passive);
  f.request(ModeRequest::Stand);
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::StandUp);
  f.request(ModeRequest::EStop);
  f.tick(c);
  EXPECT_EQ(c.mode(), ControlMode::Damping);
  EXPECT_NE(f.events.find("estop"), std::string::npos);
}

TEST(Controller, BadSettingsAreRejected) {
  Fixture f;
  f.settings.gait.occupancy = 1.0;
  EXPECT_THROW(QuadrupedController(f.model, f.settings), std::invalid_argument);
  Fixture g;
  g.settings.gait.base_height = 0.6;  // the feet cannot reach
  EXPECT_THROW(QuadrupedController(g.model, g.settings), std::invalid_argument);
  Fixture h;
  h.settings.gait.step_height = 0.3;  // the swing apex is out of reach
  EXPECT_THROW(QuadrupedController(h.model, h.settings), std::invalid_argument);
  Fixture k;
  k.settings.modes.lying_joint_angles = LegVector(0.0, 1.1, -3.0);  // calf beyond its limit
  EXPECT_THROW(QuadrupedController(k.model, k.settings), std::invalid_argument);
  // The values live in the config only: settings not filled from it are refused, field by field.
  ControllerSettings unset;
  unset.path = f.settings.path;
  EXPECT_THROW(validate(unset), std::invalid_argument);
  const ControllerSettings full = controller_settings(f.config);
  EXPECT_NO_THROW(validate(full));
  for (int field = 0; field < 4; ++field) {
    ControllerSettings s = full;
    if (field == 0) s.safety.max_tilt = ControllerSettings::kUnset;
    if (field == 1) s.safety.command_timeout = ControllerSettings::kUnset;
    if (field == 2) s.modes.lying_joint_angles[1] = ControllerSettings::kUnset;
    if (field == 3) s.safety.joint_limit_margin = ControllerSettings::kUnset;
    EXPECT_THROW(validate(s), std::invalid_argument) << field;
  }
}

TEST(Controller, ModeTableHoldsThroughTheController) {
  // Every (mode, request) of the hand-written table (tests/cpp/mode_table.hpp) on the whole
  // controller: the mode after the tick, the status event it reports (an ignored request says
  // "ignored"; a request that changes nothing reports nothing) and the gait's phase.
  for (const ModeTableRow& row : kModeTable) {
    test::Rig r(row.mode);
    const std::string where =
        std::string(control_mode_name(row.mode)) + " + " + mode_request_name(row.request);
    ASSERT_EQ(r.c->mode(), row.mode) << where << ": could not reach the mode";
    const LocomotionPhase before = r.c->locomotion_phase();
    if (row.request != ModeRequest::None) r.request(row.request);
    r.tick();
    EXPECT_EQ(r.c->mode(), row.next) << where << ": got " << control_mode_name(r.c->mode());
    std::string codes;
    for (int i = 0; i < r.out.num_events; ++i) codes += std::string(r.out.events[i].code) + " ";
    if (row.code[0] != '\0')
      EXPECT_NE(codes.find(std::string(row.code) + " "), std::string::npos) << where << ": events " << codes;
    else EXPECT_EQ(codes, "") << where;
    const LocomotionPhase want = row.phase_after == kPhaseUnchanged ? before : row.phase_after;
    EXPECT_EQ(r.c->locomotion_phase(), want)
        << where << ": got " << locomotion_phase_name(r.c->locomotion_phase());
  }
}

// ---- the step envelope (control/velocity_cap.hpp) ---------------------------------------------

TEST(StepEnvelope, FiguresFollowTheGeometryAndTheGaitLimits) {
  Fixture f;
  QuadrupedController c(f.model, f.settings);
  const double L = c.body_geometry().width, C = c.body_geometry().length;
  const double v = f.settings.gait.step_limits.max_length * f.settings.gait.step_limits.max_frequency;
  EXPECT_DOUBLE_EQ(v, 0.36);  // models/go1/quadctl.yaml: 0.18 m x 2 Hz
  // Hand-derived (Eq. 38): v_x or v_y alone moves every leg at that speed; omega alone moves the
  // rear legs fastest, at omega hypot(C, L/2) (front shoulders) or omega hypot(C/2, L/2) (centre).
  const Eigen::Vector3d fs = c.velocity_cap().per_axis();
  EXPECT_NEAR(fs[0], v, 1e-12);
  EXPECT_NEAR(fs[1], v, 1e-12);
  EXPECT_NEAR(fs[2], v / std::hypot(C, L / 2), 1e-12);
  EXPECT_NEAR(fs[2], 0.9068, 1e-4);  // the Go1's nominal stance: L 0.2535 m, C 0.3762 m
  EXPECT_TRUE(velocity_envelope(f.model, f.settings).isApprox(fs, 1e-15));
  const Eigen::Vector3d bc =
      twist_envelope(BodyFrame::BodyCentre, c.body_geometry(), f.settings.gait.step_limits);
  EXPECT_NEAR(bc[2], v / std::hypot(C / 2, L / 2), 1e-12);
  // The default config is within it, axis by axis.
  for (int i = 0; i < 3; ++i) EXPECT_LE(f.settings.safety.max_velocity[i], fs[i]) << i;
}

TEST(StepEnvelope, MaxVelocityBeyondItIsRefusedNamingKeyValueAndFigure) {
  const std::pair<Eigen::Vector3d, std::string> cases[] = {
      {{0.4, 0.3, 0.9},
       "safety.max_velocity[0]: value 0.4 is beyond the step envelope 0.36 m/s (|v_x| alone"},
      {{0.36, 0.37, 0.9}, "safety.max_velocity[1]: value 0.37 is beyond the step envelope 0.36 m/s"},
      {{0.36, 0.3, 1.0}, "safety.max_velocity[2]: value 1 is beyond the step envelope 0.9068 rad/s"},
      {{5, 5, 5}, "safety.max_velocity[0]: value 5 is beyond the step envelope 0.36 m/s"}};
  for (const auto& [max_velocity, message] : cases) {
    Fixture f;
    f.settings.safety.max_velocity = max_velocity;
    try {
      QuadrupedController c(f.model, f.settings);
      ADD_FAILURE() << "accepted " << max_velocity.transpose();
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
  // A shorter step or a lower frequency shrinks the envelope under the same max_velocity.
  Fixture g;
  g.settings.gait.step_limits.max_frequency = 1.5;  // 0.27 m/s
  EXPECT_THROW(QuadrupedController(g.model, g.settings), std::invalid_argument);
}

TEST(StepEnvelope, CappedTwistKeepsItsDirectionAndIsReportedOnceASecond) {
  Fixture f;
  f.settings.auto_walk = true;
  f.settings.modes.velocity_source = VelocitySource::Constant;
  const Eigen::Vector3d asked(0.36, 0.3, 0.9);  // each axis at its limit: far beyond combined
  f.settings.constant_velocity = asked;
  QuadrupedController c(f.model, f.settings);
  const StepLimits& lim = f.settings.gait.step_limits;
  f.run(c, 3.5);
  ASSERT_EQ(c.mode(), ControlMode::Trot);
  f.events.clear();
  int capped_events = 0, ticks = 0;
  std::string first;
  first.reserve(kStatusTextSize);  // the test's own copy must not allocate on the ticking thread
  const uint64_t capped_before = c.velocity_cap().capped_ticks();
  const long before = thread_allocations();
  for (int k = 0; k < 10000; ++k) {  // 10 s
    f.tick(c);
    const Telemetry& tel = f.out.telemetry;
    for (int i = 0; i < f.out.num_events; ++i)
      if (std::strcmp(f.out.events[i].code, "velocity_capped") == 0) {
        if (capped_events++ == 0) first = f.out.events[i].text;
        EXPECT_EQ(f.out.events[i].severity, Severity::Warning);
      }
    if (tel.mode != ControlMode::Trot) continue;
    ++ticks;
    EXPECT_TRUE(tel.twist_cmd.isApprox(asked, 1e-15));  // the telemetry says what was asked ...
    // ... and what was planned: inside the envelope, the fastest leg at its edge, the direction kept
    const double fastest = fastest_leg_speed(f.settings.body_frame, c.body_geometry(), tel.twist_planned);
    EXPECT_NEAR(fastest, max_leg_speed(lim), 1e-12);
    EXPECT_NEAR(tel.twist_planned[2] / tel.twist_planned[0], asked[2] / asked[0], 1e-12);
    EXPECT_NEAR(tel.twist_planned[1] / tel.twist_planned[0], asked[1] / asked[0], 1e-12);
    for (double v : tel.leg_speed) EXPECT_LE(v, max_leg_speed(lim) * (1 + 1e-12));
  }
  EXPECT_EQ(thread_allocations() - before, 0) << "capping or its report allocated";
  EXPECT_EQ(ticks, 10000);
  // 10 s of capped ticks: one event a second (10 or 11 by the window's phase), not 10000
  EXPECT_GE(capped_events, 10);
  EXPECT_LE(capped_events, 11);
  EXPECT_EQ(c.velocity_cap().capped_ticks() - capped_before, 10000u) << "every tick capped";
  EXPECT_NE(first.find("ticks capped"), std::string::npos) << first;  // later in the run: a count
  EXPECT_NE(first.find("twist [0.360, 0.300, 0.900] planned as"), std::string::npos) << first;
}

TEST(StepEnvelope, TheFirstCappedTickIsReportedVerbatimAndTheLastCountAfterwards) {
  Fixture f;
  f.settings.auto_stand = true;
  f.settings.modes.velocity_source = VelocitySource::Command;
  QuadrupedController c(f.model, f.settings);
  f.run(c, 2.5);
  f.request(ModeRequest::Trot);
  auto send = [&](const Eigen::Vector3d& v) {
    f.command.velocity = v;
    ++f.command.velocity_seq;
  };
  send(Eigen::Vector3d(0.2, 0, 0));  // inside: nothing to report
  std::vector<std::string> texts;
  auto run = [&](double seconds, const Eigen::Vector3d& v) {
    for (long k = 0; k < std::lround(seconds / 0.001); ++k) {
      if (k % 50 == 0) send(v);  // 20 Hz, as an operator's tool
      f.tick(c);
      for (int i = 0; i < f.out.num_events; ++i)
        if (std::strcmp(f.out.events[i].code, "velocity_capped") == 0)
          texts.emplace_back(f.out.events[i].text);
    }
  };
  run(1.0, Eigen::Vector3d(0.2, 0, 0));
  EXPECT_TRUE(texts.empty());
  EXPECT_TRUE(f.out.telemetry.twist_planned.isApprox(f.out.telemetry.twist_cmd, 0.0));
  run(0.3, Eigen::Vector3d(0.3, 0, 0.6));  // beyond combined for 0.3 s
  ASSERT_EQ(texts.size(), 1u);
  EXPECT_EQ(texts[0].rfind("1 tick capped (fastest leg", 0), 0u) << texts[0];
  run(1.5, Eigen::Vector3d(0.2, 0, 0));  // inside again: the rest is counted once, within a second
  ASSERT_EQ(texts.size(), 2u);
  EXPECT_EQ(texts[1].rfind("299 ticks capped", 0), 0u) << texts[1];
  EXPECT_TRUE(f.out.telemetry.twist_planned.isApprox(Eigen::Vector3d(0.2, 0, 0), 1e-15));
}

// Eq. P1 (ours, body_controller.path_time_scaling): on a lemniscate whose lobes ask for more than
// the step envelope, the path's time slows so that the reference the follower is given, read
// from the telemetry alone (its speed |v_ref| and the rate of its direction, both in real time),
// is the twist of a robot facing along it within path_envelope_share of the envelope; off, the
// same reference leaves the envelope on the lobes.
TEST(StepEnvelope, PathTimeScalingKeepsThePathsOwnTwistInsideTheEnvelope) {
  for (bool scaling : {false, true}) {
    Fixture f;
    f.settings.auto_walk = true;
    f.settings.modes.velocity_source = VelocitySource::Path;
    f.settings.path.type = PathType::Lemniscate;
    f.settings.path.p0 = 2.0;
    f.settings.path.p1 = 0.3;  // rad/s: 0.3 m/s at the crossing, 0.9 rad/s at the tips
    f.settings.path.p2 = M_PI / 2;
    f.settings.path_time_scaling = scaling;
    QuadrupedController c(f.model, f.settings);
    const double v_max = max_leg_speed(f.settings.gait.step_limits);
    const double share = f.settings.path_envelope_share;
    ASSERT_GT(share, 0.0);
    f.run(c, 3.5);
    ASSERT_EQ(c.mode(), ControlMode::Trot);
    double worst = 0.0;
    Eigen::Vector2d last_v = f.out.telemetry.ref_velocity, last_p = f.out.telemetry.ref_position;
    const long before = thread_allocations();
    for (int k = 0; k < 24000; ++k) {  // 24 s of controller time
      f.tick(c);
      const Telemetry& tel = f.out.telemetry;
      const Eigen::Vector2d v = tel.ref_velocity;
      const double dt = 0.001;
      const double turn = std::atan2(last_v.x() * v.y() - last_v.y() * v.x(), last_v.dot(v)) / dt;
      // the reference is one: its position moves at its velocity
      EXPECT_NEAR((tel.ref_position - last_p).norm() / dt, 0.5 * (v + last_v).norm(), 2e-3);
      const double fastest =
          fastest_leg_speed(f.settings.body_frame, c.body_geometry(), Eigen::Vector3d(v.norm(), 0.0, turn));
      worst = std::max(worst, fastest / v_max);
      last_v = v;
      last_p = tel.ref_position;
    }
    EXPECT_EQ(thread_allocations() - before, 0);
    if (scaling) {
      EXPECT_LE(worst, share * (1 + 1e-3)) << "within the share of the envelope";
      EXPECT_GE(worst, share * (1 - 1e-2)) << "and at it on the lobes: slowed only as much as needed";
    } else {
      EXPECT_GT(worst, 1.2) << "the unscaled path leaves the envelope on its lobes";
    }
  }
}
