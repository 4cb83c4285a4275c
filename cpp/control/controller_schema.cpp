// The schema of the controller's config sections (common/settings_schema.hpp): one row per key,
// in the order of models/go1/quadctl.yaml. The keys an operator may also change over LCM take the
// range of the parameter command (parameter_ranges), so a value is accepted or refused the same
// way from the file and from the network.
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "control/command_checks.hpp"
#include "control/controller_settings.hpp"

namespace quadctl {

namespace {

using C = ControllerSettings;
using schema::choice;
using schema::number;
using schema::plain;

Range parameter_range(const char* name) {
  for (const ParameterRange& r : parameter_ranges(CommandLimits{}))
    if (std::strcmp(r.name, name) == 0) return {r.lo, r.hi, r.lo_open, r.hi_open};
  throw std::logic_error(std::string("no parameter range named ") + name);
}

// The velocity sources a config may name (the others are run options: --velocity, --fixed-step).
const char* config_velocity_source_name(VelocitySource v) {
  return v == VelocitySource::Path ? "path" : "command";
}
VelocitySource config_velocity_source(const std::string& v) {
  if (v == "path") return VelocitySource::Path;
  if (v == "command") return VelocitySource::Command;
  throw std::invalid_argument("unknown velocity source '" + v + "' (expected path or command)");
}

std::vector<schema::Section<C>> make_schema() {
  return {
      {"gait",
       {
           choice<gait_name, gait_from_name, &C::gait, &GaitSettings::type>(
               "type", "walk | trot", "walk (the static walk, lateral sequence) or trot"),
           number<&C::gait, &GaitSettings::occupancy>("occupancy", parameter_range("occupancy"), "",
                                                      "beta_t: each foot's duty factor (Sec. 2.4, Fig. 4)"),
           number<&C::gait, &GaitSettings::curve_support_share>(
               "curve_support_share", open(0.0, 1.0), "",
               "beta_u: the support share of the Bezier parameter"),
           number<&C::gait, &GaitSettings::step_height>("step_height", parameter_range("step_height"), "m",
                                                        "h of Eq. 19: the step height"),
           number<&C::gait, &GaitSettings::base_height>("base_height", closed(0.05, 1.0), "m",
                                                        "the trunk's height above the feet (Sec. 4.1)"),
           number<&C::gait, &GaitSettings::step_limits, &StepLimits::max_length>(
               "max_step_length", open_closed(0.0, 1.0), "m", "cp_max of Algorithm 1"),
           number<&C::gait, &GaitSettings::step_limits, &StepLimits::min_frequency>(
               "min_frequency", open_closed(0.0, 10.0), "Hz", "Algorithm 1's lowest step frequency"),
           number<&C::gait, &GaitSettings::step_limits, &StepLimits::max_frequency>(
               "max_frequency", open_closed(0.0, 10.0), "Hz",
               "Algorithm 1's highest step frequency (>= min_frequency)"),
           plain<&C::gait, &GaitSettings::support_stroke_matches_speed>(
               "support_stroke_matches_speed",
               "ours: the step curve takes d beta_t / 1.4, so the support stroke moves at v (false = paper)"),
       }},
      {"body_controller",
       {
           choice<body_frame_name, body_frame_from_name, &C::body_frame>(
               "frame", "front_shoulders | body_centre", "the robot frame: Eq. 33/38 (Fig. 6) or Eq. 39/40"),
           number<&C::body_gains, &BodyControllerGains::k_x>("k_x", parameter_range("k_x"), "1/s", "Eq. 45"),
           number<&C::body_gains, &BodyControllerGains::k_y>("k_y", parameter_range("k_y"), "1/s", "Eq. 45"),
           number<&C::body_gains, &BodyControllerGains::k_theta>("k_theta", parameter_range("k_theta"), "1/s",
                                                                 "Eq. 45"),
           number<&C::body_gains, &BodyControllerGains::min_speed_for_heading>(
               "min_speed_for_heading", closed(0.0, 1.0), "m/s",
               "ours: below this |u_a| theta_d fades to the heading (Eq. 46)"),
           plain<&C::path_time_scaling>(
               "path_time_scaling",
               "ours: the path's time slows where its own twist would leave the step envelope (Eq. P1)"),
           number<&C::path_envelope_share>(
               "path_envelope_share", open_closed(0.0, 1.0), "1",
               "ours: the share of the step envelope the path's own twist may take "
               "(Eq. P1)"),
       }},
      {"impedance",
       {
           choice<impedance_mode_name, impedance_mode_from_name, &C::impedance, &ImpedanceSettings::mode>(
               "mode", "joint_pd | task_torque", "Eq. 50 (the paper's) or tau_ff + tau_fb as torque"),
           number<&C::impedance, &ImpedanceSettings::K>(
               "stiffness", parameter_range("stiffness"), "N/m",
               "K_xd: a diagonal (3 numbers) or a symmetric 3x3 matrix"),
           number<&C::impedance, &ImpedanceSettings::B>(
               "damping", parameter_range("damping"), "N s/m",
               "B_xd: a diagonal (3 numbers) or a symmetric 3x3 matrix"),
           plain<&C::impedance, &ImpedanceSettings::feed_forward>("feed_forward", "tau_ff of Eq. 48"),
           plain<&C::impedance, &ImpedanceSettings::joint_coupling_feed_forward>(
               "joint_coupling_feed_forward",
               "ours: joint_pd also sends Eq. 50's off-diagonal part as feed-forward (false = paper)"),
           plain<&C::stance_force, &StanceForceSettings::feed_forward>(
               "stance_force_feed_forward",
               "ours: support legs add J^T f, their share of the weight, to tau_ff (false = paper)"),
           number<&C::stance_force, &StanceForceSettings::ramp>(
               "stance_force_ramp", open_closed(0.0, 1.0), "s",
               "ours: the stance force's fade at touchdown, lift-off and contact"),
           number<&C::impedance, &ImpedanceSettings::inverse, &DampedInverseSettings::epsilon>(
               "inverse_epsilon", open_closed(0.0, 1.0), "m/rad",
               "ours: J^-1 is damped below this smallest singular value"),
           number<&C::impedance, &ImpedanceSettings::inverse, &DampedInverseSettings::lambda_max>(
               "inverse_lambda_max", open_closed(0.0, 1.0), "m/rad",
               "ours: the damped inverse's largest damping"),
       }},
      {"controller",
       {
           number<&C::modes, &ModeSettings::stand_up_duration>("stand_up_duration", closed(0.1, 60.0), "s",
                                                               "ours: lying -> standing feet (minimum jerk)"),
           number<&C::modes, &ModeSettings::lie_down_duration>("lie_down_duration", closed(0.1, 60.0), "s",
                                                               "ours: standing -> lying"),
           number<&C::modes, &ModeSettings::gait_blend_duration>(
               "gait_blend_duration", closed(0.01, 10.0), "s",
               "ours: step curves fade in/out around P3 at gait start and stop"),
           number<&C::modes, &ModeSettings::gait_switch_duration>(
               "gait_switch_duration", closed(0.01, 10.0), "s",
               "ours: the relative phases move between walk and trot"),
           number<&C::modes, &ModeSettings::lying_joint_angles>(
               "lying_joint_angles", closed(-M_PI, M_PI), "rad",
               "ours: the lie-down's foot targets, per leg (hip, thigh, calf)"),
           choice<config_velocity_source_name, config_velocity_source, &C::modes,
                  &ModeSettings::velocity_source>(
               "velocity_source", "path | command",
               "the built-in path follower or body velocity commands over LCM"),
           choice<pose_source_name, pose_source_from_name, &C::modes, &ModeSettings::pose_source>(
               "pose_source", "ground_truth | estimator",
               "the simulator's exact pose (sim only) or the estimator (docs/estimation.md)"),
           number<&C::modes, &ModeSettings::auto_walk_delay>(
               "auto_walk_delay", closed(0.0, 60.0), "s",
               "ours: with --start walk, standing time before the gait"),
       }},
      {"safety",
       {
           number<&C::safety, &SafetySettings::max_tilt>(
               "max_tilt", open(0.0, M_PI / 2), "rad",
               "ours: roll or pitch beyond this is a fall -> damping"),
           number<&C::safety, &SafetySettings::joint_limit_margin>(
               "joint_limit_margin", closed(0.0, 0.5), "rad",
               "ours: a measured joint angle this far past its URDF limit -> damping"),
           number<&C::safety, &SafetySettings::command_timeout>(
               "command_timeout", open_closed(0.0, 60.0), "s", "no velocity command for this long -> stand"),
           number<&C::safety, &SafetySettings::max_stale_ticks>(
               "max_stale_ticks", closed(0, 1000), "ticks",
               "ours: ticks without a fresh robot state -> damping"),
           number<&C::safety, &SafetySettings::max_velocity>(
               "max_velocity", closed(0.0, 5.0), "m/s, m/s, rad/s",
               "ours: |v_x|, |v_y|, |omega_z| accepted, each within the gait limits' step envelope"),
       }},
      {"velocity_loop",
       {
           plain<&C::velocity_loop, &VelocityLoopSettings::enabled>(
               "enabled", "ours: the twist held closed-loop, in command mode (false = paper)"),
           plain<&C::velocity_loop, &VelocityLoopSettings::static_walk>(
               "static_walk", "also in the static walk (false: trot only)"),
           plain<&C::velocity_loop, &VelocityLoopSettings::path_follower>(
               "path_follower",
               "also under the path follower, inside Eq. 45's pose loop (false: command mode only)"),
           number<&C::velocity_loop, &VelocityLoopSettings::filter_time_constant>(
               "filter_time_constant", closed(0.0, 5.0), "s", "tau_f: low-pass of the measured twist"),
           number<&C::velocity_loop, &VelocityLoopSettings::kp>("kp", closed(0.0, 5.0), "1", "k_p per axis"),
           number<&C::velocity_loop, &VelocityLoopSettings::ki>("ki", closed(0.0, 20.0), "1/s",
                                                                "k_i per axis"),
           number<&C::velocity_loop, &VelocityLoopSettings::integrator_limit>(
               "integrator_limit", closed(0.0, 1.0), "m/s, m/s, rad/s", "|I| per axis"),
           number<&C::velocity_loop, &VelocityLoopSettings::heading_gain>(
               "heading_gain", closed(0.0, 10.0), "1/s",
               "k_psi: yaw rate per rad of heading error at zero omega_z"),
           number<&C::velocity_loop, &VelocityLoopSettings::position_gain>(
               "position_gain", closed(0.0, 10.0), "1/s",
               "Eq. V3b k_pos: velocity per m of position error at a zero linear command; 0 = off"),
           number<&C::velocity_loop, &VelocityLoopSettings::position_hold_speed>(
               "position_hold_speed", closed(0.0, 0.5), "m/s",
               "Eq. V3b: the place is taken once the filtered speed is at most this"),
           number<&C::velocity_loop, &VelocityLoopSettings::settle_time>(
               "settle_time", closed(0.0, 10.0), "s", "after a gait start or switch before integrating"),
           number<&C::velocity_loop, &VelocityLoopSettings::response_time>(
               "response_time", closed(0.0, 5.0), "s",
               "tau_r: the gait's lag from a planned to an achieved twist"),
       }},
      {"recovery",
       {
           plain<&C::recovery, &RecoverySettings::enabled>(
               "enabled", "ours: on a step, a slope, after a push; command mode, trot only (false = paper)"),
           plain<&C::recovery, &RecoverySettings::attitude_hold>(
               "attitude_hold", "Eq. R1: the feet's references turned against the IMU's roll and pitch"),
           number<&C::recovery, &RecoverySettings::attitude_gain>("attitude_gain", closed(0.0, 2.0), "1",
                                                                  "k_a: the fraction of the tilt turned"),
           number<&C::recovery, &RecoverySettings::attitude_limit>("attitude_limit", closed(0.0, 0.3), "rad",
                                                                   "the attitude hold's limit per axis"),
           plain<&C::recovery, &RecoverySettings::attitude_swing_height_only>(
               "attitude_swing_height_only",
               "Eq. R1a: a swing foot's height turned with the tilt, not its landing point"),
           plain<&C::recovery, &RecoverySettings::step_placement>(
               "step_placement", "Eq. R2: the landing point moved by k_r (v_measured - v_planned)"),
           number<&C::recovery, &RecoverySettings::placement_gain>("placement_gain", closed(0.0, 1.0), "s",
                                                                   "k_r"),
           number<&C::recovery, &RecoverySettings::placement_limit>("placement_limit", closed(0.0, 0.1), "m",
                                                                    "the step placement's limit per axis"),
           number<&C::recovery, &RecoverySettings::placement_decided_at>(
               "placement_decided_at", closed(0.05, 1.0), "1",
               "Eq. R2a, stepping in place: the swing's progress from which the landing point stays"),
           number<&C::recovery, &RecoverySettings::swing_clearance>(
               "swing_clearance", closed(0.0, 0.06), "m", "Eq. R3: added to gait.step_height; 0 = off"),
           plain<&C::recovery, &RecoverySettings::terrain_following>(
               "terrain_following", "Eq. R4: each foot's stance height follows the ground it stands on"),
           number<&C::recovery, &RecoverySettings::terrain_time_constant>(
               "terrain_time_constant", open_closed(0.0, 1.0), "s",
               "tau_g of Eq. R4: the low-pass of a foot's ground height while in contact"),
           number<&C::recovery, &RecoverySettings::terrain_search_depth>(
               "terrain_search_depth", closed(0.0, 0.1), "m",
               "d_s of Eq. R4b: how far below itself a stance foot without contact reaches"),
           number<&C::recovery, &RecoverySettings::terrain_limit>(
               "terrain_limit", closed(0.0, 0.1), "m",
               "Eq. R4: the largest height change of a foot's reference, g_i - mean(g) clamped"),
       }},
  };
}

}  // namespace

const std::vector<schema::Section<ControllerSettings>>& controller_schema() {
  static const std::vector<schema::Section<ControllerSettings>> sections = make_schema();
  return sections;
}

}  // namespace quadctl
