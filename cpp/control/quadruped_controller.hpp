// The whole control stack as one deterministic step (Pedro et al. 2024, Fig. 7):
//   step(robot state, latest command, time) -> 12 motor commands + telemetry + status events,
// read as its pipeline: safety before (SafetyMonitor) -> estimate (StateEstimator) -> commands
// (CommandInbox, next_mode) -> body motion (BodyMotion: Eq. 43-47) -> gait (Locomotion:
// Eq. 38/40-42, Algorithm 1 / Eq. 21, step curves Eq. 19-20) or foot transitions (FootTransition)
// -> legs (LegDriver: Eq. 48-50) -> safety after -> telemetry. No allocation, no I/O.
#pragma once

#include <array>
#include <limits>
#include <memory>

#include "control/body_motion.hpp"
#include "control/command_inbox.hpp"
#include "control/controller_io.hpp"
#include "control/controller_settings.hpp"
#include "control/foot_transition.hpp"
#include "control/leg_driver.hpp"
#include "control/locomotion.hpp"
#include "control/mode_machine.hpp"
#include "control/safety_monitor.hpp"
#include "control/velocity_cap.hpp"
#include "control/velocity_loop.hpp"
#include "core/body_controller.hpp"
#include "core/body_kinematics.hpp"
#include "core/gait.hpp"
#include "core/impedance.hpp"
#include "core/leg_model.hpp"
#include "core/reference_paths.hpp"
#include "core/step_curve.hpp"
#include "estimation/state_estimator.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

// What LCM may change while the controller runs (the settings stay as configured): the gains at
// once, the step shape and timing at the next stand (they are checked against the leg's reach).
struct RuntimeParameters {
  BodyControllerGains body_gains;  // k_x, k_y, k_theta of Eq. 45
  ImpedanceSettings impedance;     // K_xd, B_xd of Eq. 49
  double step_height = 0.0;        // h of Eq. 19 [m]
  double occupancy = 0.0;          // beta_t
};

// The settings against a robot, without building a controller: validate(), and the nominal
// stance, the lying pose and the step envelope within the legs' reach and joint limits. Throws
// std::invalid_argument saying which. The controller's constructor makes the same checks.
void check_settings_reachable(const QuadrupedModel& model, const ControllerSettings& settings);
// The step envelope of the settings' gait limits and body geometry (the nominal stance): per axis,
// the largest |v_x|, |v_y|, |omega_z| alone whose fastest leg (Eq. 38/40-41) reaches
// gait.max_step_length x gait.max_frequency (core/body_kinematics: twist_envelope).
Eigen::Vector3d velocity_envelope(const QuadrupedModel& model, const ControllerSettings& settings);
// safety.max_velocity within velocity_envelope, axis by axis. Throws std::invalid_argument naming
// the key, the value and the envelope figure ("safety.max_velocity[0]: value 0.4 is beyond the
// step envelope 0.36 m/s ..."). The controller's constructor makes the same check.
void check_velocity_envelope(const QuadrupedModel& model, const ControllerSettings& settings);
// The robot frame of the planar model (settings.body_frame: between the front shoulders, Eq. 33,
// or at the body centre, Eq. 39) in the trunk frame, from the nominal stance.
Vector3 robot_frame_point(const QuadrupedModel& model, const ControllerSettings& settings);

class QuadrupedController {
 public:
  // The model must outlive the controller. Throws std::invalid_argument for bad settings.
  QuadrupedController(const QuadrupedModel& model, const ControllerSettings& settings);

  // One 1 kHz step. Deterministic: the same inputs give the same outputs. Never allocates.
  // Safety: if a core computation throws on bad input, the step catches it and goes to Damping.
  void step(const RobotState& state, const CommandState& command, double time,
            ControllerOutput& out) noexcept;

  ControlMode mode() const { return mode_; }
  GaitType gait() const { return locomotion_.gait(); }
  const ControllerSettings& settings() const { return settings_; }  // as configured, never changed
  const RuntimeParameters& runtime() const { return runtime_; }     // as changed over LCM
  VelocitySource velocity_source() const { return body_.source(); }
  LocomotionPhase locomotion_phase() const {
    return is_gait_mode(mode_) ? locomotion_.phase() : LocomotionPhase::Idle;
  }
  const BodyEstimate& estimate() const { return estimate_; }   // this tick's
  const Vector3& frame_point() const { return frame_point_; }  // the robot frame, in the trunk frame
  // What the estimator was given this tick besides the robot state (the log carries it, so a
  // replay through the estimator reproduces the estimate), and the estimator itself.
  const LegContacts& estimator_contacts() const { return contacts_; }
  const StateEstimator& estimator() const { return *estimator_; }
  // Nominal (standing) foot positions in the trunk frame, legs FR, FL, RR, RL.
  const std::array<Vector3, kNumLegs>& nominal_feet() const { return nominal_feet_; }
  const BodyGeometry& body_geometry() const { return geometry_; }
  const VelocityCap& velocity_cap() const { return cap_; }
  const VelocityLoop& velocity_loop() const { return vloop_; }

 private:
  void enter(ControlMode mode, double time, ControllerOutput& out, Severity sev, const char* code,
             const char* text);
  void fault(const SafetyFault& f, double time, ControllerOutput& out);
  void step_unchecked(const RobotState& state, const CommandState& command, double time,
                      ControllerOutput& out);
  // The stages of the step, in their order.
  void update_estimate(const RobotState& s, double time, double dt, ControllerOutput& out);
  void read_commands(const CommandState& c, double time, ControllerOutput& out);
  void request_mode(ModeRequest r, double time, ControllerOutput& out);
  void apply_parameters(const ParameterUpdate& p, double time, ControllerOutput& out);
  void apply_pending_parameters(double time, ControllerOutput& out);
  void start_gait(GaitType g, double time, ControllerOutput& out, const char* text);
  void run_mode(const RobotState& s, double time, double dt, ControllerOutput& out);
  void run_gait(const RobotState& s, double time, double dt, ControllerOutput& out);
  void drive_legs(const RobotState& s, double stance_scale, const std::array<double, kNumLegs>& support,
                  double time, ControllerOutput& out);
  void fill_telemetry(const RobotState& s, ControllerOutput& out) const;
  void fill_estimate_telemetry(const RobotState& s, ControllerOutput& out) const;

  const QuadrupedModel& model_;
  const ControllerSettings settings_;
  std::array<Vector3, kNumLegs> nominal_feet_;
  std::array<Vector3, kNumLegs> lying_feet_;
  BodyGeometry geometry_;
  Vector3 frame_point_ = Vector3::Zero();  // robot frame of the planar model, in the trunk frame
  RuntimeParameters runtime_;
  ParameterUpdate pending_params_;  // step height / occupancy wait for the robot to stand
  bool params_pending_ = false;

  // the parts
  SafetyMonitor safety_;
  std::unique_ptr<StateEstimator> estimator_;
  CommandInbox inbox_;
  BodyMotion body_;
  Locomotion locomotion_;
  FootTransition transition_;  // stand-up, lie-down, settle into the stance
  LegDriver legs_;
  VelocityCap cap_;          // the twist within the step envelope (velocity_capped)
  VelocityLoop vloop_;       // ours: the commanded twist held closed-loop (velocity_loop)
  Recovery recovery_;        // ours: attitude hold and step placement (recovery)
  bool vloop_lost_ = false;  // the loop has no measurement (reported once until it is back)

  ControlMode mode_ = ControlMode::Passive;
  double mode_start_ = 0.0;
  double last_time_ = 0.0;
  bool have_time_ = false;
  uint64_t tick_ = 0;
  bool auto_stand_pending_ = false;  // --start stand / walk: stand up at the first passive tick
  bool auto_walk_pending_ = false;   // --start walk: start the gait once standing

  // this tick
  BodyEstimate estimate_;
  LegContacts contacts_;
  std::array<bool, kNumLegs> contact_{};  // the feet on the ground (the stance force's, Eq. R4's)
  bool estimate_updated_ = false;         // the estimator ran this tick (not on a bad robot state)
  double estimate_dt_ = 0.0;              // [s] it was given
  PlanarPose pose_;                       // the robot frame's, from estimate_ (when valid)
  CommandNews news_;
  FootReferences ref_;
  std::array<double, kNumLegs> all_support_;  // every foot carries its share (standing)
};

}  // namespace quadctl
