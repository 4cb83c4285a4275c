// The velocity loop (control/velocity_loop.*, ours): Eq. V1-V6 on plants with a gain error, the
// envelope limit and its anti-windup, the heading hold, reset, a bad measurement; then in the
// controller on the kinematic rig, whose trunk is moved by a plant with a gain error.
#include <gtest/gtest.h>

#include "app/allocation_counter.hpp"
#include "app/source_dir.hpp"

#include <cmath>
#include <cstring>
#include <string>

#include "app/config.hpp"
#include "app/model_file.hpp"
#include "control/quadruped_controller.hpp"
#include "control/velocity_loop.hpp"

using namespace quadctl;

namespace {

const std::string kRepo = quadctl::source_dir();

struct Loop {
  QuadctlConfig config = load_config(kRepo + "/models/go1/quadctl.yaml");
  QuadrupedModel model = load_quadruped_model(config.urdf_path);
  ControllerSettings settings = controller_settings(config);
  BodyGeometry geometry;
  Loop() {
    std::array<Vector3, kNumLegs> feet;
    for (int leg = 0; leg < kNumLegs; ++leg)
      feet[leg] = nominal_foot_position(model.legs[leg], settings.gait.base_height);
    geometry = body_geometry_from_feet(feet);
  }
  VelocityLoop make() const {
    return VelocityLoop(settings.velocity_loop, settings.body_frame, geometry, settings.gait.step_limits,
                        settings.safety.max_velocity);
  }
};

// A plant with a gain error per axis and a first-order lag (the gait's response), plus a constant
// disturbance: y' = (g u + d - y) / tau. Its heading integrates y[2].
struct Plant {
  Eigen::Vector3d gain = Eigen::Vector3d::Ones(), disturbance = Eigen::Vector3d::Zero();
  double tau = 0.3;
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  void step(const Eigen::Vector3d& u, double dt) {
    y += (gain.cwiseProduct(u) + disturbance - y) * (dt / tau);
    yaw += y[2] * dt;
  }
};

// Run the loop against the plant for `seconds`; the last output.
VelocityLoopOutput run(VelocityLoop& loop, Plant& p, const Eigen::Vector3d& reference, double seconds) {
  VelocityLoopOutput o;
  for (int k = 0; k < std::lround(seconds / 0.001); ++k) {
    o = loop.update(reference, p.y, p.yaw, true, 0.001);
    p.step(o.planned, 0.001);
  }
  return o;
}

// One controller tick on the kinematic rig: each joint goes where it was commanded.
void rig_step(QuadrupedController& c, RobotState& s, const CommandState& cmd, double t,
              ControllerOutput& out) {
  s.time = t;
  c.step(s, cmd, t, out);
  if (!out.commands.damping)
    for (int j = 0; j < kNumJoints; ++j)
      if (out.commands.joint[j].kp > 0) s.q[j] = out.commands.joint[j].q;
}

RobotState lying(const ControllerSettings& settings) {
  RobotState s;
  for (int leg = 0; leg < kNumLegs; ++leg)
    for (int j = 0; j < 3; ++j) s.q[3 * leg + j] = settings.modes.lying_joint_angles[j];
  return s;
}

}  // namespace

TEST(VelocityLoop, ConvergesOnAPlantWithAGainError) {
  const Loop f;
  VelocityLoop loop = f.make();
  Plant p;
  p.gain = Eigen::Vector3d(1.32, 0.8, 1.2);  // backwards overshoots, sideways falls short (issue 14)
  const Eigen::Vector3d reference(-0.2, 0.15, 0.3);
  const VelocityLoopOutput o = run(loop, p, reference, 15.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.y[i] / reference[i], 1.0, 0.01) << "axis " << i;
  // the correction is what the gain error asks for: u = reference / g
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(o.planned[i], reference[i] / p.gain[i], 2e-3) << "axis " << i;
  EXPECT_DOUBLE_EQ(o.limit_scale, 1.0);
  EXPECT_TRUE(o.measurement_ok);
  EXPECT_FALSE(loop.holding_heading());  // a yaw rate is commanded
}

TEST(VelocityLoop, HeadingHoldRemovesTheDriftNotJustTheRate) {
  const Loop f;
  VelocityLoop loop = f.make();
  Plant p;
  p.disturbance = Eigen::Vector3d(0.0, 0.03, 0.08);  // the robot slides and turns by itself
  p.yaw = 0.7;
  const Eigen::Vector3d reference(0.3, 0.0, 0.0);
  run(loop, p, reference, 0.001);
  ASSERT_TRUE(loop.holding_heading());
  EXPECT_DOUBLE_EQ(loop.held_heading(), 0.7);  // captured at the first zero-rate tick
  const VelocityLoopOutput o = run(loop, p, reference, 40.0);
  EXPECT_NEAR(p.yaw, 0.7, 1e-3) << "the heading came back";
  EXPECT_NEAR(o.heading_error, 0.0, 1e-3);
  EXPECT_NEAR(p.y[1], 0.0, 1e-3) << "no sideways slide";
  EXPECT_NEAR(p.y[0], 0.3, 1e-3);
  // Without the hold (k_psi = 0) the rate loop alone leaves the heading where the drift took it.
  Loop g;
  g.settings.velocity_loop.heading_gain = 0.0;
  g.settings.velocity_loop.ki[2] = 0.0;
  VelocityLoop rate_only = g.make();
  Plant q = Plant();
  q.disturbance = p.disturbance;
  run(rate_only, q, reference, 20.0);
  EXPECT_GT(std::abs(q.yaw), 0.1);
}

// Eq. V3b: at a zero linear command the place of the first such tick is held: a robot that slides
// by itself (a gait's bias) comes back to it, where the rate loop alone stops the slide and leaves
// the robot where it went. The hold acts from the first tick (also while the integrator settles),
// and lets go at a non-zero linear command.
TEST(VelocityLoop, PlaceHoldWalksBackWhatTheGaitDrifted) {
  const Loop f;
  ASSERT_GT(f.settings.velocity_loop.position_gain, 0.0);
  auto hold = [](VelocityLoop& loop, const Eigen::Vector3d& reference, double seconds, Eigen::Vector2d& pos) {
    Plant p;
    p.disturbance = Eigen::Vector3d(-0.02, 0.015, 0.0);  // the gait slides back and to the left
    p.yaw = 0.4;
    VelocityLoopOutput o;
    for (int k = 0; k < std::lround(seconds / 0.001); ++k) {
      o = loop.update(reference, p.y, p.yaw, true, 0.001, false, 1.0, pos);
      p.step(o.planned, 0.001);
      const double c = std::cos(p.yaw), sn = std::sin(p.yaw);
      pos += Eigen::Vector2d(c * p.y[0] - sn * p.y[1], sn * p.y[0] + c * p.y[1]) * 0.001;
    }
    return o;
  };
  const Eigen::Vector2d start(1.0, -2.0);
  Eigen::Vector2d pos = start;
  VelocityLoop loop = f.make();
  // while the integrator settles (1.5 s) the hold alone acts: the planned twist is not zero
  VelocityLoopOutput o = hold(loop, Eigen::Vector3d::Zero(), 1.0, pos);
  ASSERT_TRUE(loop.holding_position());
  EXPECT_EQ(loop.held_position(), start);
  EXPECT_EQ(loop.integrator(), Eigen::Vector3d::Zero());
  EXPECT_GT(o.planned.head<2>().norm(), 1e-4);
  o = hold(loop, Eigen::Vector3d::Zero(), 40.0, pos);
  EXPECT_LT((pos - start).norm(), 2e-3) << "came back to the place it stood";
  EXPECT_LT(o.position_error.norm(), 2e-3);
  // off (k_pos = 0): the slide stops, the robot stays where it went
  Loop g;
  g.settings.velocity_loop.position_gain = 0.0;
  pos = start;
  VelocityLoop rate_only = g.make();
  hold(rate_only, Eigen::Vector3d::Zero(), 41.0, pos);
  EXPECT_FALSE(rate_only.holding_position());
  EXPECT_GT((pos - start).norm(), 0.01);
  // told to stop from 0.2 m/s, the robot stops where it comes to rest: the place moves with it
  // until the filtered speed is at most position_hold_speed, so it does not walk back to the
  // point where it was told (0.2 m/s through the gait's lag and the filter: ~0.15 m further)
  {
    VelocityLoop stopping = f.make();
    Plant p;
    p.y = Eigen::Vector3d(0.2, 0.0, 0.0);
    Eigen::Vector2d at = Eigen::Vector2d::Zero();
    for (int k = 0; k < 30000; ++k) {
      const Eigen::Vector3d reference = k < 10000 ? Eigen::Vector3d(0.2, 0.0, 0.0) : Eigen::Vector3d::Zero();
      const VelocityLoopOutput s = stopping.update(reference, p.y, p.yaw, true, 0.001, false, 1.0, at);
      p.step(s.planned, 0.001);
      at += p.y.head<2>() * 0.001;
      if (k == 9999) pos = at;  // where it was told to stop
    }
    ASSERT_TRUE(stopping.holding_position());
    EXPECT_GT(at.x() - pos.x(), 0.05) << "it went on and stopped; it did not walk back";
    EXPECT_NEAR(p.y.head<2>().norm(), 0.0, 2e-3);
    EXPECT_LT((at - stopping.held_position()).norm(), 5e-3);
  }
  // a linear command lets go (and a yaw rate alone does not)
  pos = start;
  VelocityLoop turning = f.make();
  hold(turning, Eigen::Vector3d(0.0, 0.0, 0.3), 0.01, pos);
  EXPECT_TRUE(turning.holding_position());
  hold(turning, Eigen::Vector3d(0.1, 0.0, 0.0), 0.01, pos);
  EXPECT_FALSE(turning.holding_position());
}

// Eq. V7, V8: trotting at 0.2 m/s on a gait that overshoots by a third, then told to stop (the
// go1-high shutdown, a released joystick): the robot stops. Before the reference model and the
// integrator's scaling it walked backwards at 0.1 m/s for half a second (the filter's lag read as
// a tracking error, on top of the correction learnt at speed).
TEST(VelocityLoop, AStopIsAStopNotABackwardWalk) {
  const Loop f;
  VelocityLoop loop = f.make();
  Plant p;
  p.gain = Eigen::Vector3d(1.33, 1.25, 1.0);
  run(loop, p, Eigen::Vector3d(0.2, 0.1, 0.0), 10.0);
  ASSERT_NEAR(p.y[0], 0.2, 0.004);
  ASSERT_LT(loop.integrator()[0], -0.03) << "the loop took out the overshoot";
  double low_x = 0.0, low_y = 0.0;
  VelocityLoopOutput o;
  for (int k = 0; k < 3000; ++k) {
    o = loop.update(Eigen::Vector3d::Zero(), p.y, p.yaw, true, 0.001);
    p.step(o.planned, 0.001);
    low_x = std::min(low_x, p.y[0]);
    low_y = std::min(low_y, p.y[1]);
  }
  EXPECT_GT(low_x, -0.005) << "walked backwards after the stop";
  EXPECT_GT(low_y, -0.005) << "walked to the right after the stop";
  EXPECT_NEAR(loop.integrator()[0], 0.0, 1e-4) << "a command to zero empties the integrator";
  EXPECT_NEAR(o.planned[0], 0.0, 1e-3);
  // A command that shrinks scales the correction with it. A growing one meets the correction learnt
  // at the lower speed: the gain error shows until the integrator has learnt the rest (before the
  // reference model, the lag wound it up as well: 0.373 m/s here).
  VelocityLoop l2 = f.make();
  Plant q;
  q.gain = Eigen::Vector3d(1.33, 1.0, 1.0);
  run(l2, q, Eigen::Vector3d(0.2, 0.0, 0.0), 10.0);
  const double learnt = l2.integrator()[0];
  l2.update(Eigen::Vector3d(0.1, 0.0, 0.0), q.y, q.yaw, true, 0.001);
  EXPECT_NEAR(l2.integrator()[0], 0.5 * learnt, 1e-3 * std::abs(learnt));
  double low = 1.0, high = 0.0;
  for (const double u : {0.1, 0.25}) {
    for (int k = 0; k < 6000; ++k) {
      const VelocityLoopOutput r = l2.update(Eigen::Vector3d(u, 0.0, 0.0), q.y, q.yaw, true, 0.001);
      q.step(r.planned, 0.001);
      if (u == 0.1) low = std::min(low, q.y[0]);
      if (u == 0.25) high = std::max(high, q.y[0]);
    }
    EXPECT_NEAR(q.y[0], u, 0.003) << u;
  }
  EXPECT_GT(low, 0.1 * 0.97) << "undershoot after a step down";
  EXPECT_LT(high, 0.25 * 1.15) << "overshoot after a step up";
}

TEST(VelocityLoop, StaysInsideTheEnvelopeWithoutWindingUp) {
  const Loop f;
  VelocityLoop loop = f.make();
  Plant p;
  p.gain = Eigen::Vector3d(0.5, 1.0, 1.0);                                  // can never reach 0.36 m/s
  const Eigen::Vector3d edge(f.settings.safety.max_velocity[0], 0.0, 0.0);  // at the envelope
  const long before = thread_allocations();
  VelocityLoopOutput o = run(loop, p, edge, 10.0);
  EXPECT_EQ(thread_allocations() - before, 0) << "the loop allocated";
  EXPECT_LE(o.planned[0], edge[0] + 1e-12);
  EXPECT_GE(envelope_scale(f.settings.body_frame, f.geometry, f.settings.gait.step_limits, o.planned), 1.0);
  // (what the integrator gathers in a tick, it gives back at the next: alpha < 1 there)
  EXPECT_NEAR(loop.integrator()[0], 0.0, 1e-6) << "no wind-up against the envelope";
  // Back inside: the plant is right again, and the loop does not overshoot from a wound integrator.
  p.gain.setOnes();
  const Eigen::Vector3d inside(0.2, 0.0, 0.0);
  double peak = 0.0;
  for (int k = 0; k < 5000; ++k) {
    o = loop.update(inside, p.y, p.yaw, true, 0.001);
    p.step(o.planned, 0.001);
    if (k > 2000) peak = std::max(peak, p.y[0]);
  }
  // A pure integral loop overshoots a little by itself; an integrator wound up to its limit
  // (0.15 m/s) would take the plant towards 0.35 m/s.
  EXPECT_LT(peak, 0.2 * 1.06);
  // The integrator limit holds on a plant that never answers.
  Plant dead;
  dead.gain.setZero();
  VelocityLoop l2 = f.make();
  run(l2, dead, Eigen::Vector3d(0.05, 0.05, 0.1), 30.0);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(std::abs(l2.integrator()[i]), f.settings.velocity_loop.integrator_limit[i], 1e-12) << i;
}

TEST(VelocityLoop, ResetAndABadMeasurementFallBackToTheReference) {
  const Loop f;
  VelocityLoop loop = f.make();
  Plant p;
  p.gain = Eigen::Vector3d(0.8, 0.8, 0.8);
  const Eigen::Vector3d reference(0.2, 0.0, 0.0);
  run(loop, p, reference, 5.0);
  ASSERT_GT(loop.integrator()[0], 0.01);
  const double nan = std::nan("");
  for (const Eigen::Vector3d& bad : {Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, INFINITY, 0)}) {
    const VelocityLoopOutput o = loop.update(reference, bad, 0.0, true, 0.001);
    EXPECT_FALSE(o.measurement_ok);
    EXPECT_EQ(o.planned, reference) << "open loop: the reference itself";
    EXPECT_TRUE(o.planned.allFinite());
    EXPECT_EQ(loop.integrator(), Eigen::Vector3d::Zero());
  }
  run(loop, p, reference, 1.0);
  EXPECT_FALSE(loop.update(reference, p.y, nan, true, 0.001).measurement_ok) << "a NaN yaw";
  EXPECT_FALSE(loop.update(reference, p.y, 0.0, false, 0.001).measurement_ok) << "an invalid estimate";
  run(loop, p, reference, 1.0);
  loop.reset();
  EXPECT_EQ(loop.integrator(), Eigen::Vector3d::Zero());
  EXPECT_FALSE(loop.holding_heading());
  // After a reset the filter starts from the first sample (no lag from zero).
  const VelocityLoopOutput o = loop.update(reference, Eigen::Vector3d(0.15, 0.01, 0.0), 0.0, true, 0.001);
  EXPECT_EQ(o.measured, Eigen::Vector3d(0.15, 0.01, 0.0));
}

TEST(VelocityLoop, MeasuresTheTwistOfTheRobotFramesPointInTheHeadingFrame) {
  BodyEstimate e;
  e.valid = true;
  e.yaw = 0.5;
  e.orientation = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ());
  e.linear_velocity = e.orientation * Eigen::Vector3d(0.2, -0.1, 0.0);  // trunk origin, world
  e.angular_velocity = Eigen::Vector3d(0, 0, 0.4);
  const Eigen::Vector3d r(0.1881, 0.0, 0.0);  // front shoulders
  const Eigen::Vector3d t = heading_frame_twist(e, r);
  EXPECT_NEAR(t[0], 0.2, 1e-12);
  EXPECT_NEAR(t[1], -0.1 + 0.4 * 0.1881, 1e-12);  // omega x r
  EXPECT_NEAR(t[2], 0.4, 1e-12);
  e.linear_velocity.x() = std::nan("");
  EXPECT_FALSE(heading_frame_twist(e, r).allFinite());
}

// Eq. V1's yaw rate is the heading's own rate: under a coning sway (roll and pitch 90 deg apart in
// phase, as the static walk sways sideways) the world frame's (R w)_z has a mean of its own while
// the heading turns at a constant rate. The trunk's angular velocity here is a central difference
// of the orientation, the heading's rate a difference of the yaw: no formula of ours in either.
TEST(VelocityLoop, MeasuresTheHeadingsRateNotTheWorldFramesUnderAConingSway) {
  const double amplitude = 0.15, frequency = 2.0 * M_PI * 1.5, turn = 0.02;  // [rad], [rad/s], [rad/s]
  auto euler = [&](double t) {
    return Eigen::Vector3d(amplitude * std::sin(frequency * t), amplitude * std::cos(frequency * t),
                           0.3 + turn * t);
  };
  auto rotation = [&](double t) {
    const Eigen::Vector3d a = euler(t);  // roll, pitch, yaw (Z-Y-X)
    return Eigen::Quaterniond(Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()));
  };
  const double h = 1e-6, period = 2.0 * M_PI / frequency;
  const int n = 400;
  double heading_rate = 0.0, world_rate = 0.0, worst = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = period * k / n;
    BodyEstimate e;
    e.valid = true;
    e.orientation = rotation(t);
    const Eigen::AngleAxisd step(rotation(t - h).inverse() * rotation(t + h));  // trunk frame
    e.angular_velocity = step.axis() * step.angle() / (2.0 * h);
    const Eigen::Vector3d a = euler(t);
    e.roll = a[0];
    e.pitch = a[1];
    e.yaw = a[2];
    const double rate = heading_frame_twist(e, Eigen::Vector3d(0.1881, 0, 0))[2];
    worst = std::max(worst, std::abs(rate - (euler(t + h)[2] - euler(t - h)[2]) / (2.0 * h)));
    heading_rate += rate / n;
    world_rate += (e.orientation * e.angular_velocity).z() / n;
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_NEAR(heading_rate, turn, 1e-6);
  // what the world frame's z would have read: a drift of its own, which the heading hold balanced
  // with a heading offset
  EXPECT_GT(std::abs(world_rate - turn), 0.05) << world_rate;
}

// The controller on the kinematic rig: the trunk (ground truth) moves at a plant's response to the
// twist the gait plans, with the gain errors; the loop brings the measured twist to the
// command, stays out of the path follower, and never allocates.
TEST(VelocityLoop, InTheControllerTheTrunkReachesTheCommandedTwist) {
  for (const bool enabled : {false, true}) {
    Loop f;
    f.settings.auto_walk = true;
    f.settings.modes.velocity_source = VelocitySource::Constant;
    const Eigen::Vector3d command(-0.2, 0.1, 0.0);
    f.settings.constant_velocity = command;
    f.settings.velocity_loop.enabled = enabled;
    QuadrupedController c(f.model, f.settings);
    RobotState s;
    for (int leg = 0; leg < kNumLegs; ++leg)
      for (int j = 0; j < 3; ++j) s.q[3 * leg + j] = f.settings.modes.lying_joint_angles[j];
    s.has_ground_truth = true;
    s.base_position = Eigen::Vector3d(0, 0, 0.3);
    CommandState cmd;
    ControllerOutput out;
    Plant p;
    p.gain = Eigen::Vector3d(1.32, 0.8, 1.0);
    p.disturbance = Eigen::Vector3d(0, 0, 0.02);
    const Vector3 r = robot_frame_point(f.model, f.settings);
    long before = 0;
    for (int k = 0; k < 25000; ++k) {
      const double t = k * 0.001;
      if (k == 1) before = thread_allocations();
      s.time = t;
      c.step(s, cmd, t, out);
      if (!out.commands.damping)
        for (int j = 0; j < kNumJoints; ++j)
          if (out.commands.joint[j].kp > 0) s.q[j] = out.commands.joint[j].q;
      // the plant moves the robot frame's point; the trunk origin follows, rigidly
      if (out.telemetry.mode == ControlMode::Trot) p.step(out.telemetry.twist_planned, 0.001);
      const Eigen::Matrix3d R = Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      const Eigen::Vector3d w(0, 0, p.y[2]);
      s.base_orientation = Eigen::Quaterniond(R);
      s.imu.orientation = s.base_orientation;
      s.base_angular_velocity = w;
      s.base_linear_velocity = R * (Eigen::Vector3d(p.y[0], p.y[1], 0) - w.cross(r));
      s.base_position += s.base_linear_velocity * 0.001;
    }
    EXPECT_EQ(thread_allocations() - before, 0) << "the controller step allocated";
    ASSERT_EQ(out.telemetry.mode, ControlMode::Trot);
    EXPECT_EQ(out.telemetry.velocity_loop, enabled);
    if (enabled) {
      EXPECT_NEAR(p.y[0] / command[0], 1.0, 0.01);
      EXPECT_NEAR(p.y[1] / command[1], 1.0, 0.01);
      EXPECT_NEAR(p.yaw, 0.0, 0.01) << "heading held";
      EXPECT_TRUE(out.telemetry.twist_correction.isApprox(out.telemetry.twist_planned - command, 1e-12));
      EXPECT_NEAR(out.telemetry.twist_measured[0], p.y[0], 0.01);
    } else {  // the paper: open loop, the plant's gain error stays
      EXPECT_NEAR(p.y[0] / command[0], 1.32, 0.01);
      EXPECT_NEAR(p.y[1] / command[1], 0.8, 0.01);
      EXPECT_GT(std::abs(p.yaw), 0.3);
      EXPECT_EQ(out.telemetry.twist_planned, command);
    }
  }
}

TEST(VelocityLoop, UnderThePathFollowerOnlyWithItsSwitchAndSaysSoWhenTheEstimateIsLost) {
  Loop f;
  f.settings.auto_walk = true;
  f.settings.velocity_loop.enabled = true;
  f.settings.modes.velocity_source = VelocitySource::Path;
  for (bool path_follower : {false, true}) {
    f.settings.velocity_loop.path_follower = path_follower;
    QuadrupedController c(f.model, f.settings);
    RobotState s = lying(f.settings);
    s.has_ground_truth = true;
    s.base_position = Eigen::Vector3d(0, 0, 0.3);
    CommandState cmd;
    ControllerOutput out;
    for (int k = 0; k < 5000; ++k) rig_step(c, s, cmd, k * 0.001, out);
    ASSERT_EQ(out.telemetry.mode, ControlMode::Trot);
    EXPECT_EQ(out.telemetry.velocity_loop, path_follower);
    if (path_follower) {  // an inner loop on Eq. 44's twist: it corrects the (standing) plant's lag
      EXPECT_GT(out.telemetry.twist_correction.norm(), 0.0);
      EXPECT_TRUE(out.telemetry.twist_correction.allFinite());
    } else {
      EXPECT_EQ(out.telemetry.twist_correction, Eigen::Vector3d::Zero());
    }
  }
  f.settings.velocity_loop.path_follower = false;
  // Command mode without a valid estimate (no ground truth): open loop, one warning, not a stop.
  f.settings.modes.velocity_source = VelocitySource::Constant;
  f.settings.constant_velocity = Eigen::Vector3d(0.2, 0, 0);
  QuadrupedController c(f.model, f.settings);
  RobotState s = lying(f.settings);  // has_ground_truth false: the ground-truth estimate is not valid
  CommandState cmd;
  ControllerOutput out;
  int warnings = 0;
  std::string text;
  for (int k = 0; k < 6000; ++k) {
    rig_step(c, s, cmd, k * 0.001, out);
    for (int i = 0; i < out.num_events; ++i)
      if (std::strcmp(out.events[i].code, "velocity_loop") == 0) {
        ++warnings;
        text = out.events[i].text;
      }
  }
  ASSERT_EQ(out.telemetry.mode, ControlMode::Trot);
  EXPECT_EQ(warnings, 1);
  EXPECT_NE(text.find("no valid velocity estimate (controller.pose_source ground_truth)"), std::string::npos)
      << text;
  EXPECT_FALSE(out.telemetry.velocity_loop);
  EXPECT_EQ(out.telemetry.twist_planned, Eigen::Vector3d(0.2, 0, 0));
}
