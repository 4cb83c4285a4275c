// The gait itself (Sec. 2.4): one shared gait clock, the legs' relative phases (moving between
// walk and trot during a switch, ours), the step curves of Eq. 19-20 faded in around P3 when a
// gait starts and out when it stops (ours), and the planned support weight of each leg.
// Its phase (LocomotionPhase) says where a running gait is going; the mode machine reads it.
#pragma once

#include <array>

#include "control/controller_io.hpp"
#include "control/foot_references.hpp"
#include "control/mode_machine.hpp"
#include "core/body_kinematics.hpp"
#include "core/gait.hpp"
#include "core/step_curve.hpp"

namespace quadctl {

struct ControllerSettings;

// The step envelope of a step height: the longest step (max_length) in 8 directions, sampled in u,
// within reach on every leg. `curve` is scratch (its shape is changed).
bool step_envelope_reachable(const QuadrupedModel& model, const std::array<Vector3, kNumLegs>& nominal_feet,
                             double max_length, double h, StepCurve& curve);

class Locomotion {
 public:
  // The settings must outlive it. `nominal_feet`: P3 of each leg (the standing feet).
  Locomotion(const ControllerSettings& settings, const std::array<Vector3, kNumLegs>& nominal_feet);

  void start(GaitType g);                   // the step curves fade in from P3, the clock from 0
  void switch_to(GaitType g, double time);  // the relative phases move to g's (ours)
  void keep();                              // the running gait asked again: a pending stop is cancelled
  // The step curves fade out; then the controller goes to Stand or LieDown (`then`).
  void stop(LocomotionPhase then);

  // One tick of the gait for the step plan (Algorithm 1 / Eq. 21) and leg directions (Eq. 42):
  // the clock advances by f dt, the references of every foot and its planned support weight.
  // `stroke_scale` multiplies the curves' step length (gait.support_stroke_matches_speed).
  // Returns the stop that ended on this tick (StoppingToStand or StoppingToLieDown: the step curves
  // have faded out, the feet are back at P3, the phase is Idle again), else Idle.
  LocomotionPhase update(const StepPlan& plan, const LegVelocities& legs, double dt, double time,
                         double stroke_scale, double step_height, double occupancy, FootReferences& ref,
                         Telemetry& tel);

  // The step envelope (longest step in 8 directions, sampled in u) within reach on every leg.
  // Borrows the first leg's curve: call only when no gait is running.
  bool step_envelope_reachable(const QuadrupedModel& model, double step_height);

  LocomotionPhase phase() const { return phase_; }
  bool stopping() const {
    return phase_ == LocomotionPhase::StoppingToStand || phase_ == LocomotionPhase::StoppingToLieDown;
  }
  GaitType gait() const { return gait_; }
  // How far the step curves are faded in, through the minimum-jerk profile (0: feet at P3).
  double fade() const { return smoothstep(blend_); }
  const std::array<double, kNumLegs>& support_weight() const { return support_weight_; }

 private:
  const ControllerSettings& settings_;
  const std::array<Vector3, kNumLegs>& nominal_feet_;
  GaitType gait_;
  LocomotionPhase phase_ = LocomotionPhase::Idle;
  double clock_phase_ = 0.0;
  std::array<double, kNumLegs> offsets_{}, offsets_from_{}, offsets_to_{};
  double switch_start_ = -1.0;  // < 0: no switch running
  double blend_ = 0.0;          // 0: feet at P3, 1: full step curves
  double blend_target_ = 0.0;   // where blend_ is going
  std::array<StepCurve, kNumLegs> curves_;
  std::array<double, kNumLegs> support_weight_{};
};

}  // namespace quadctl
