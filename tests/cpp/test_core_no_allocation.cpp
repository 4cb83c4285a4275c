// The core's run-time calls must not allocate once constructed: count every operator new.
#include <gtest/gtest.h>

#include "app/allocation_counter.hpp"
#include "app/model_file.hpp"
#include "app/source_dir.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include <cstdlib>
#include <thread>
#include "core/bezier.hpp"
#include "core/body_controller.hpp"
#include "core/body_kinematics.hpp"
#include "core/gait.hpp"

#include "control/recovery.hpp"
#include "control/velocity_loop.hpp"
#include "core/impedance.hpp"
#include "core/leg_model.hpp"
#include "core/reference_paths.hpp"
#include "core/step_curve.hpp"

using namespace quadctl;

TEST(NoAllocation, CounterSeesAllocations) {
  const long before = thread_allocations();
  std::vector<double>* v = new std::vector<double>(100);
  delete v;
  EXPECT_GE(thread_allocations() - before, 1);
  // Plain C allocations count as well (volatile: the compiler may not elide the pair).
  const long before_c = thread_allocations();
  void* volatile p = std::malloc(64);
  std::free(p);
  EXPECT_EQ(thread_allocations() - before_c, 1);
  // The count is per thread: another thread's allocations are not ours.
  const long before_t = thread_allocations();
  long other = 0;
  std::thread t([&] {
    const long b = thread_allocations();
    for (int i = 0; i < 1000; ++i) {
      void* volatile q = std::calloc(8, 8);
      std::free(q);
    }
    other = thread_allocations() - b;
  });
  t.join();
  EXPECT_EQ(other, 1000);
  EXPECT_LT(thread_allocations() - before_t, 10);  // only std::thread's own start-up state
}

TEST(NoAllocation, RunTimeCoreCallsDoNotAllocate) {
  StepCurve curve(0.6);
  LemniscatePath lemniscate(2.0, 15.0 * M_PI / 180.0);
  CirclePath circle(1.0, 0.2);
  WaypointPath waypoints({Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(1, 1)}, 0.2);
  const BodyControllerGains gains;
  const BodyGeometry geom{0.2535, 0.3762};
  const StepLimits limits;
  const auto offsets = gait_phase_offsets(GaitType::StaticWalk);
  FootReference ref;
  Eigen::Matrix<double, 7, 3> W = Eigen::Matrix<double, 7, 3>::Random();
  Eigen::Vector3d out;
  double sink = 0;

  const long before = thread_allocations();
  for (int tick = 0; tick < 5000; ++tick) {
    const double t = tick * 1e-3;
    const PathSample s = lemniscate.sample(t);
    sink += circle.sample(t).position.x() + waypoints.sample(t).velocity.y();
    const BodyControlOutput o = body_control(gains, {0.0, 0.1, 0.2}, s.position, s.velocity);
    const Eigen::Vector4d sides = body_inverse_kinematics(BodyFrame::FrontShoulders, geom, o.twist);
    sink += body_forward_kinematics(BodyFrame::BodyCentre, geom, sides).sum();
    const LegVelocities lv = leg_velocities(sides);
    const StepPlan plan = plan_steps(lv.speed, limits);
    const double clock = t * plan.frequency;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      curve.set_shape({Eigen::Vector3d(0.0, -0.085, -0.3), plan.length[leg], 0.08, lv.direction[leg]});
      curve.evaluate(leg_phase(clock, offsets[leg]), plan.frequency, 0.8, ref);
      sink += ref.acceleration.sum();
      curve.evaluate_at_time(t, plan.frequency, 0.8, offsets[leg], ref);
      sink += ref.velocity.sum();
    }
    bezier_evaluate(W, 0.37, 2, out);
    sink += out.sum() + step_length_frequency(0.1, limits).frequency;
  }
  const long allocations = thread_allocations() - before;
  EXPECT_EQ(allocations, 0) << "the run-time core allocated " << allocations << " times";
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(NoAllocation, LegModelAndImpedanceDoNotAllocate) {
  const QuadrupedModel model =
      load_quadruped_model(std::string(quadctl::source_dir()) + "/models/go1/go1.urdf");
  ImpedanceSettings joint_pd, task, coupled;
  task.mode = ImpedanceMode::TaskTorque;
  coupled.joint_coupling_feed_forward = true;
  const ImpedanceSettings* settings[3] = {&joint_pd, &task, &coupled};
  std::array<LegWorkspace, kNumLegs> ws;
  ImpedanceOutput out;
  double sink = 0;
  const long before = thread_allocations();
  for (int tick = 0; tick < 2000; ++tick) {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const LegModel& lm = model.legs[leg];
      const LegVector q(0.05 * std::sin(tick * 1e-3), 0.9, -1.8 + 0.1 * std::cos(tick * 1e-3));
      const LegVector qd(0.3, -0.2, 0.5);
      const Vector3 x_d = nominal_foot_position(lm, 0.27) + Vector3(0.01, 0.0, 0.01);
      impedance_control(lm, model.gravity, *settings[tick % 3], q, qd, x_d, Vector3(0.1, 0, 0),
                        Vector3(0, 0, 1), ws[leg], out);
      sink += out.command.tau_ff.sum() + out.command.kp.sum() + out.K_theta.sum();
      // ours: the stance-force feed-forward (weights, shares, J^T f)
      std::array<double, kNumLegs> w, contact{1.0, 1.0, 0.5, 1.0};
      for (int i = 0; i < kNumLegs; ++i)
        w[i] = stance_weight(std::fmod(tick * 1e-3 + 0.25 * i, 1.0), 0.8, 0.05);
      std::array<Vector3, kNumLegs> forces;
      stance_foot_forces(w, contact, model.total_mass, model.gravity, forces);
      impedance_control(lm, model.gravity, *settings[tick % 3], q, qd, x_d, Vector3(0.1, 0, 0),
                        Vector3(0, 0, 1), forces[leg], ws[leg], out);
      sink += out.command.tau_ff.sum() + out.tau_stance.sum();
      // an unreachable target takes the error path, which must not allocate either
      impedance_control(lm, model.gravity, joint_pd, q, qd, Vector3(0, 0, -2), Vector3::Zero(),
                        Vector3::Zero(), ws[leg], out);
      sink += out.command.kd.sum() + leg_inverse_kinematics(lm, x_d).q.sum();
      Eigen::Matrix3d Ji;
      sink += damped_inverse(Eigen::Matrix3d::Identity() * 1e-3, DampedInverseSettings{}, Ji);
      sink += leg_inverse_dynamics(lm, model.gravity, q, qd, qd).sum();
      leg_mass_matrix(lm, q, ws[leg]);  // the CRBA on its own
      sink += ws[leg].M.sum();
    }
  }
  const long allocations = thread_allocations() - before;
  EXPECT_EQ(allocations, 0) << "the leg model / impedance law allocated " << allocations << " times";
  EXPECT_TRUE(std::isfinite(sink));
}

// Ours: the velocity loop of command mode (control/velocity_loop.*): its update on every path
// (inside, limited at the envelope with the back-calculation, frozen, a bad measurement, reset).
TEST(NoAllocation, VelocityLoopDoesNotAllocate) {
  VelocityLoopSettings vs;
  vs.enabled = true;
  vs.filter_time_constant = 0.5;
  vs.kp = Eigen::Vector3d::Constant(0.1);
  vs.ki = Eigen::Vector3d::Ones();
  vs.integrator_limit = Eigen::Vector3d(0.15, 0.15, 0.5);
  vs.heading_gain = 0.3;
  vs.settle_time = 0.1;
  vs.response_time = 0.3;
  const BodyGeometry geom{0.2535, 0.3762};
  VelocityLoop loop(vs, BodyFrame::FrontShoulders, geom, StepLimits{}, Eigen::Vector3d(0.36, 0.3, 0.9));
  BodyEstimate e;
  e.valid = true;
  double sink = 0;
  const long before = thread_allocations();
  for (int tick = 0; tick < 5000; ++tick) {
    e.yaw = 0.01 * std::sin(tick * 1e-2);
    e.orientation = Eigen::AngleAxisd(e.yaw, Eigen::Vector3d::UnitZ());
    e.linear_velocity = Eigen::Vector3d(0.1 + 0.05 * std::sin(tick * 1e-2), 0.0, 0.0);
    const Eigen::Vector3d m = heading_frame_twist(e, Eigen::Vector3d(0.19, 0, 0));
    const Eigen::Vector3d ref = tick % 2 ? Eigen::Vector3d(0.36, 0, 0) : Eigen::Vector3d(0.2, 0.1, 0.3);
    const VelocityLoopOutput o = loop.update(ref, tick % 97 ? m : Eigen::Vector3d::Constant(NAN), e.yaw, true,
                                             1e-3, tick % 500 > 450, 0.5);
    sink += o.planned.sum() + o.limit_scale;
    if (tick % 1000 == 999) loop.reset();
  }
  EXPECT_EQ(thread_allocations() - before, 0) << "the velocity loop allocated";
  EXPECT_TRUE(std::isfinite(sink));
}

// Ours: the recovery features (control/recovery.*): attitude hold and step placement on every
// path (swing, touchdown, stance, clamped, no valid error, reset), the swing clearance and the
// terrain following (contact, early touchdown, no contact in stance).
TEST(NoAllocation, RecoveryDoesNotAllocate) {
  RecoverySettings rs;
  rs.enabled = rs.attitude_hold = rs.step_placement = true;
  rs.attitude_gain = 1.0;
  rs.attitude_limit = 0.2;
  rs.placement_gain = 0.1;
  rs.placement_limit = 0.05;
  rs.swing_clearance = 0.04;
  rs.attitude_swing_height_only = rs.terrain_following = true;
  rs.terrain_time_constant = 0.05;
  rs.terrain_search_depth = 0.03;
  rs.terrain_limit = 0.06;
  Recovery recovery(rs);
  std::array<Vector3, kNumLegs> feet;
  TerrainInputs terrain;
  terrain.valid = true;
  terrain.position = Eigen::Vector3d(0.0, 0.0, 0.3);
  terrain.feet = &feet;
  FootReferences ref;
  double sink = 0;
  const long before = thread_allocations();
  for (int tick = 0; tick < 5000; ++tick) {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      ref.position[leg] = Vector3(leg < 2 ? 0.19 : -0.19, leg % 2 ? 0.13 : -0.13, -0.3);
      ref.velocity[leg] = Vector3(0.1, 0.0, 0.0);
      ref.acceleration[leg].setZero();
    }
    const double s = std::fmod(tick * 1e-3, 1.0);
    const Eigen::Vector2d error =
        tick % 101 ? Eigen::Vector2d(0.5 * std::sin(tick * 1e-2), 0.1) : Eigen::Vector2d::Constant(NAN);
    const std::array<double, kNumLegs> phase = {s, std::fmod(s + 0.5, 1.0), std::fmod(s + 0.5, 1.0), s};
    for (int leg = 0; leg < kNumLegs; ++leg) {
      feet[leg] = ref.position[leg] + Vector3(0.0, 0.0, 0.05 * std::sin(tick * 1e-2 + leg));
      terrain.contact[leg] = (tick + 37 * leg) % 7 != 0;
    }
    recovery.follow_terrain(terrain, phase, 0.8, 1.0, {s, 1.0 - s, 0.5, 1.0}, 1e-3, ref);
    recovery.apply(0.3 * std::sin(tick * 3e-3), -0.2, error, phase, 0.8, 1.0, tick % 2 == 0,
                   {s, 1.0 - s, 0.5, 1.0}, ref);
    for (int leg = 0; leg < kNumLegs; ++leg) sink += ref.position[leg].sum();
    sink += recovery.step_height(0.06, tick % 2000 < 1500, 1e-3, 0.5);
    if (tick % 1000 == 999) recovery.reset();
  }
  EXPECT_EQ(thread_allocations() - before, 0) << "the recovery features allocated";
  EXPECT_TRUE(std::isfinite(sink));
}
