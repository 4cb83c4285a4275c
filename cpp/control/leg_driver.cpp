#include "control/leg_driver.hpp"

#include "control/controller_settings.hpp"
#include "control/mode_machine.hpp"

#include <algorithm>
#include <cmath>

namespace quadctl {

LegDriver::LegDriver(const QuadrupedModel& model, const ControllerSettings& settings)
    : model_(model), settings_(settings) {
  last_saturation_event_.fill(-INFINITY);
  for (Vector3& f : stance_force_) f.setZero();
  for (Vector3& f : measured_feet_) f.setZero();
}

void LegDriver::passive(MotorCommands& c) {
  c.damping = false;
  for (auto& j : c.joint) j = MotorCommand{};
}

void LegDriver::damping(MotorCommands& c) {
  passive(c);
  c.damping = true;
}

void LegDriver::measure(const RobotState& s, const std::array<bool, kNumLegs>& contact, double dt,
                        Telemetry& tel) {
  for (int leg = 0; leg < kNumLegs; ++leg) {
    LegVector q;
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const JointLimits& lim = model_.legs[leg].limits[j];
      q[j] = std::clamp(s.q[3 * leg + j], lim.lower + 1e-6, lim.upper - 1e-6);
    }
    leg_forward_kinematics(model_.legs[leg], q, ws_[leg]);
    measured_feet_[leg] = ws_[leg].foot;
    tel.legs[leg].foot = measured_feet_[leg];
    tel.legs[leg].foot_des = measured_feet_[leg];
    // Ours (stance force): measured contact, ramped over stance_force_ramp so it never jumps.
    const double step = dt / settings_.stance_force.ramp;
    contact_ramp_[leg] = std::clamp(contact_ramp_[leg] + (contact[leg] ? step : -step), 0.0, 1.0);
  }
}

bool LegDriver::drive(const RobotState& s, const FootReferences& ref,
                      const std::array<double, kNumLegs>& support, double stance_scale,
                      const ImpedanceSettings& impedance, double time, ControlMode mode,
                      ControllerOutput& out) {
  bool ok = true;
  // Gravity in the trunk frame (the legs' dynamics are those of a chain fixed to the trunk): the
  // model's world gravity turned by the IMU's orientation, so g(q) stays right when tilted.
  const Vector3 gravity = s.imu.orientation.conjugate() * model_.gravity;
  // Ours (impedance.stance_force_feed_forward): the support feet push the robot's weight down
  // (along the IMU's gravity), shared by the planned support and confirmed by measured contact.
  if (settings_.stance_force.feed_forward) {
    std::array<double, kNumLegs> confirmed;
    for (int leg = 0; leg < kNumLegs; ++leg) confirmed[leg] = stance_scale * smoothstep(contact_ramp_[leg]);
    stance_foot_forces(support, confirmed, model_.total_mass, gravity, stance_force_);
  } else {
    for (Vector3& f : stance_force_) f.setZero();  // the paper
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegVector q(s.q[3 * leg], s.q[3 * leg + 1], s.q[3 * leg + 2]);
    const LegVector qd(s.dq[3 * leg], s.dq[3 * leg + 1], s.dq[3 * leg + 2]);
    ImpedanceOutput imp;
    impedance_control(model_.legs[leg], gravity, impedance, q, qd, ref.position[leg], ref.velocity[leg],
                      ref.acceleration[leg], stance_force_[leg], ws_[leg], imp);  // Eq. 48-50 (+ ours)
    ok = ok && imp.ok;
    const LegMotorCommand& c = imp.command;
    for (int j = 0; j < kJointsPerLeg; ++j) {
      MotorCommand& m = out.commands.joint[3 * leg + j];
      m.q = c.q_des[j];
      m.dq = c.qd_des[j];
      m.kp = c.kp[j];
      m.kd = c.kd[j];
      m.tau = c.tau_ff[j];
      out.telemetry.tau_cmd[3 * leg + j] = imp.tau_expected[j];
      out.telemetry.saturated[3 * leg + j] = imp.clamped[j];
      // Saturation is reported (status warning, at most once a second per joint), not a fault:
      // the motor clamps the torque and the leg gets less than the impedance law asks for.
      if (imp.clamped[j] && imp.ok && time - last_saturation_event_[3 * leg + j] >= 1.0) {
        last_saturation_event_[3 * leg + j] = time;
        add_event(out, time, Severity::Warning, mode, "torque_limit",
                  "%s: the command asks for more than the %.2f N m effort limit (clamped)",
                  model_.legs[leg].joint_names[j].c_str(), model_.legs[leg].limits[j].effort);
      }
    }
    LegTelemetry& lt = out.telemetry.legs[leg];
    lt.foot_des = ref.position[leg];
    lt.foot_vel_des = ref.velocity[leg];
    lt.foot = imp.foot;
    lt.foot_vel = imp.foot_velocity;
    lt.error = imp.error;
    lt.tau_ff = imp.tau_ff + imp.tau_stance;  // Eq. 48 (+ ours: the stance force J^T f)
    lt.tau_fb = imp.tau_fb;
    lt.q_des = c.q_des;
    lt.qd_des = c.qd_des;
    lt.kp = c.kp;
    lt.kd = c.kd;
  }
  return ok;
}

}  // namespace quadctl
