// The legs: from the foot references to the 12 motor commands through the impedance law
// (Eq. 48-50) of each leg, with the stance-force feed-forward (ours) for the feet that carry the
// robot. Also measures where the feet are (forward kinematics of the measured joints) and how
// far each foot's contact is confirmed.
#pragma once

#include <array>

#include "control/controller_io.hpp"
#include "control/foot_references.hpp"
#include "core/impedance.hpp"
#include "core/leg_model.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

struct ControllerSettings;

class LegDriver {
 public:
  // The model and the settings must outlive it.
  LegDriver(const QuadrupedModel& model, const ControllerSettings& settings);

  // Where the feet are (trunk frame; the measured joints clamped into their limits: a lying robot
  // rests its calves slightly past the soft stop) and each foot's contact ramped over
  // impedance.stance_force_ramp (ours). Fills the telemetry's measured feet (and, until the legs
  // are driven, their references: passive and damping report the foot itself). `contact`: which
  // feet touch the ground (the backend's flag, or the estimator's contact probability > 0.5).
  void measure(const RobotState& s, const std::array<bool, kNumLegs>& contact, double dt, Telemetry& tel);
  const std::array<Vector3, kNumLegs>& measured_feet() const { return measured_feet_; }

  // The motor commands for the references. `support_weight`: the planned support share of each
  // leg, `stance_scale`: the stance force's fade over stand-up / lie-down (ours). Torque clamped
  // at an effort limit is flagged and reported (a "torque_limit" warning at most once a second per
  // joint). Returns false when a reference is out of reach or beyond the joint limits.
  bool drive(const RobotState& s, const FootReferences& ref,
             const std::array<double, kNumLegs>& support_weight, double stance_scale,
             const ImpedanceSettings& impedance, double time, ControlMode mode, ControllerOutput& out);

  // Every motor off: PosStopF, VelStopF, zero gains and torque.
  static void passive(MotorCommands& c);
  // Every motor in damping mode (the per-joint fields off as in passive()).
  static void damping(MotorCommands& c);

 private:
  const QuadrupedModel& model_;
  const ControllerSettings& settings_;
  std::array<LegWorkspace, kNumLegs> ws_;
  std::array<Vector3, kNumLegs> measured_feet_;
  std::array<double, kNumLegs> contact_ramp_{};  // measured contact, ramped in [0, 1] (ours)
  std::array<Vector3, kNumLegs> stance_force_;
  std::array<double, kNumJoints> last_saturation_event_;  // time of the last torque_limit event
};

}  // namespace quadctl
