// A controller on the kinematic fake robot (each joint goes where it was commanded), brought into
// any mode the way an operator would: shared by the controller tests that need a mode to start
// from (the mode table, the safety edges).
#pragma once

#include <cmath>
#include <functional>
#include <memory>
#include <string>

#include "app/config.hpp"
#include "app/model_file.hpp"
#include "app/source_dir.hpp"
#include "control/quadruped_controller.hpp"

namespace quadctl {
namespace test {

constexpr double kDt = 0.001;

inline const QuadctlConfig& config() {
  static const QuadctlConfig c = load_config(std::string(quadctl::source_dir()) + "/models/go1/quadctl.yaml");
  return c;
}
inline const QuadrupedModel& model() {  // outlives every controller
  static const QuadrupedModel m = load_quadruped_model(config().urdf_path);
  return m;
}

// A controller brought into `target` on the kinematic fake robot, lying at the start.
struct Rig {
  ControllerSettings settings = controller_settings(config());
  RobotState state;
  CommandState command;
  ControllerOutput out;
  double t = 0.0;
  std::unique_ptr<QuadrupedController> c;

  // `setup` may change the settings and the fake's state before the controller is built.
  explicit Rig(ControlMode target, const std::function<void(Rig&)>& setup = {}) {
    for (int leg = 0; leg < kNumLegs; ++leg)
      for (int j = 0; j < kJointsPerLeg; ++j) state.q[3 * leg + j] = settings.modes.lying_joint_angles[j];
    state.has_ground_truth = true;
    state.base_position = Eigen::Vector3d(0, 0, 0.3);
    settings.auto_stand = target != ControlMode::Passive;
    settings.modes.velocity_source = VelocitySource::Constant;  // no path, no watchdog: the gait keeps going
    settings.constant_velocity = Eigen::Vector3d(0.1, 0.0, 0.0);
    if (setup) setup(*this);
    c = std::make_unique<QuadrupedController>(model(), settings);
    // Mid-way through the 2 s stand-up and lie-down; a gait 1 s in (past the 0.5 s fade-in).
    const double stand_up = settings.modes.stand_up_duration, lie_down = settings.modes.lie_down_duration;
    switch (target) {
      case ControlMode::Passive: run(0.1); break;
      case ControlMode::StandUp: run(0.5 * stand_up); break;
      case ControlMode::Stand: run(stand_up + 0.5); break;
      case ControlMode::Walk:
      case ControlMode::Trot:
        run(stand_up + 0.5);
        request(target == ControlMode::Walk ? ModeRequest::Walk : ModeRequest::Trot);
        run(1.0);
        break;
      case ControlMode::LieDown:
        run(stand_up + 0.5);
        request(ModeRequest::LieDown);
        run(0.5 * lie_down);
        break;
      case ControlMode::Damping:
        run(0.5);
        request(ModeRequest::EStop);
        tick();
        break;
    }
  }
  // One tick: step, then the fake robot moves its joints to the commanded angles.
  void tick() {
    state.time = t;
    c->step(state, command, t, out);
    if (!out.commands.damping)
      for (int j = 0; j < kNumJoints; ++j)
        if (out.commands.joint[j].kp > 0) state.q[j] = out.commands.joint[j].q;
    t += kDt;
  }
  void run(double seconds) {
    for (long k = 0, n = std::lround(seconds / kDt); k < n; ++k) tick();
  }
  void request(ModeRequest r) {
    command.mode = r;
    ++command.mode_seq;
  }
  // The codes of this tick's events of a severity, space separated.
  std::string codes(Severity sev) const {
    std::string s;
    for (int i = 0; i < out.num_events; ++i)
      if (out.events[i].severity == sev) s.append(out.events[i].code).append(" ");
    return s;
  }
  const StatusEvent* event(const char* code) const {
    for (int i = 0; i < out.num_events; ++i)
      if (std::string(out.events[i].code) == code) return &out.events[i];
    return nullptr;
  }
};

}  // namespace test
}  // namespace quadctl
