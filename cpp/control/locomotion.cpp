#include "control/locomotion.hpp"

#include "control/controller_settings.hpp"
#include "control/mode_machine.hpp"

#include <algorithm>
#include <cmath>

namespace quadctl {

namespace {
double wrap01(double x) {
  x -= std::floor(x);
  return x >= 1.0 ? 0.0 : x;
}
}  // namespace

Locomotion::Locomotion(const ControllerSettings& s, const std::array<Vector3, kNumLegs>& nominal_feet)
    : settings_(s),
      nominal_feet_(nominal_feet),
      gait_(s.gait.type),
      curves_{StepCurve(s.gait.curve_support_share), StepCurve(s.gait.curve_support_share),
              StepCurve(s.gait.curve_support_share), StepCurve(s.gait.curve_support_share)} {
  offsets_ = offsets_to_ = offsets_from_ = gait_phase_offsets(gait_);
}

void Locomotion::start(GaitType g) {
  gait_ = g;
  offsets_ = offsets_from_ = offsets_to_ = gait_phase_offsets(g);
  switch_start_ = -1.0;
  clock_phase_ = 0.0;
  blend_ = 0.0;  // the step curves fade in from P3
  blend_target_ = 1.0;
  phase_ = LocomotionPhase::Stepping;
}

void Locomotion::switch_to(GaitType g, double time) {
  gait_ = g;
  offsets_from_ = offsets_;
  offsets_to_ = gait_phase_offsets(g);
  switch_start_ = time;
  keep();
}

void Locomotion::keep() {
  phase_ = LocomotionPhase::Stepping;
  blend_target_ = 1.0;
}

void Locomotion::stop(LocomotionPhase then) {
  phase_ = then;
  blend_target_ = 0.0;
}

LocomotionPhase Locomotion::update(const StepPlan& plan, const LegVelocities& lv, double dt, double time,
                                   double stroke_scale, double step_height, double occupancy,
                                   FootReferences& ref, Telemetry& tel) {
  // The shared gait clock and the relative phases (moving between gaits during a switch).
  clock_phase_ = wrap01(clock_phase_ + plan.frequency * dt);
  if (switch_start_ >= 0.0) {
    const double w = smoothstep((time - switch_start_) / settings_.modes.gait_switch_duration);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      double d = offsets_to_[leg] - offsets_from_[leg];
      d -= std::round(d);  // shortest way round the cycle
      offsets_[leg] = wrap01(offsets_from_[leg] + w * d);
    }
    if (w >= 1.0) {
      offsets_ = offsets_to_;
      switch_start_ = -1.0;
    }
  }
  // Fade the step curves in (gait start) or out (stop) around P3.
  const double rate = 1.0 / settings_.modes.gait_blend_duration;
  double dblend = 0.0;
  if (blend_ < blend_target_) {
    blend_ = std::min(blend_target_, blend_ + rate * dt);
    dblend = blend_ < blend_target_ ? rate : 0.0;
  } else if (blend_ > blend_target_) {
    blend_ = std::max(blend_target_, blend_ - rate * dt);
    dblend = blend_ > blend_target_ ? -rate : 0.0;
  }
  const double b = smoothstep(blend_), db = smoothstep_rate(blend_) * dblend,
               ddb = smoothstep_accel(blend_) * dblend * dblend;

  // Step curves (Eq. 19, 15, 20) per leg, in the trunk frame.
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vector3& p3 = nominal_feet_[leg];
    curves_[leg].set_shape({p3, plan.length[leg] * stroke_scale, step_height, lv.direction[leg]});
    const double s_leg = leg_phase(clock_phase_, offsets_[leg]);
    FootReference r;
    curves_[leg].evaluate(s_leg, plan.frequency, occupancy, r);
    const Vector3 rel = r.position - p3;
    ref.position[leg] = p3 + b * rel;
    ref.velocity[leg] = b * r.velocity + db * rel;
    ref.acceleration[leg] = b * r.acceleration + 2.0 * db * r.velocity + ddb * rel;
    // Ours (stance force): standing weight 1 blended into the gait's support window with the curves.
    support_weight_[leg] =
        (1.0 - b) + b * stance_weight(s_leg, occupancy, plan.frequency * settings_.stance_force.ramp);
    LegTelemetry& lt = tel.legs[leg];
    lt.phase = s_leg;
    lt.support = r.support;
    lt.step_length = plan.length[leg];
    lt.step_direction = lv.direction[leg];
  }
  if (stopping() && blend_ <= 0.0) {
    const LocomotionPhase ended = phase_;
    phase_ = LocomotionPhase::Idle;
    return ended;
  }
  return LocomotionPhase::Idle;
}

bool step_envelope_reachable(const QuadrupedModel& model, const std::array<Vector3, kNumLegs>& nominal_feet,
                             double max_length, double h, StepCurve& curve) {
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int k = 0; k < 8; ++k) {
      curve.set_shape({nominal_feet[leg], max_length, h, k * M_PI / 4.0});
      for (int i = 0; i <= 40; ++i)
        if (leg_inverse_kinematics(model.legs[leg], curve.position_at(i / 40.0)).status != IkStatus::Ok)
          return false;
    }
  }
  return true;
}

bool Locomotion::step_envelope_reachable(const QuadrupedModel& model, double h) {
  return quadctl::step_envelope_reachable(model, nominal_feet_, settings_.gait.step_limits.max_length, h,
                                          curves_[0]);
}

}  // namespace quadctl
