#include "control/mode_machine.hpp"

namespace quadctl {

const char* locomotion_phase_name(LocomotionPhase p) {
  switch (p) {
    case LocomotionPhase::Idle: return "idle";
    case LocomotionPhase::Stepping: return "stepping";
    case LocomotionPhase::StoppingToStand: return "stopping_to_stand";
    case LocomotionPhase::StoppingToLieDown: return "stopping_to_lie_down";
  }
  return "?";
}

const char* mode_action_name(ModeAction a) {
  switch (a) {
    case ModeAction::None: return "none";
    case ModeAction::Ignore: return "ignore";
    case ModeAction::EStop: return "estop";
    case ModeAction::Resume: return "resume";
    case ModeAction::StandUpFromMeasured: return "stand_up_from_measured";
    case ModeAction::StandUpFromReference: return "stand_up_from_reference";
    case ModeAction::LieDown: return "lie_down";
    case ModeAction::StartGait: return "start_gait";
    case ModeAction::SwitchGait: return "switch_gait";
    case ModeAction::KeepGait: return "keep_gait";
    case ModeAction::StopGait: return "stop_gait";
  }
  return "?";
}

ModeTransition next_mode(ControlMode mode, ModeRequest r, LocomotionPhase phase) {
  const ModeTransition none{mode, phase, ModeAction::None, Severity::Info, "", ""};
  auto ignore = [&](Severity sev, const char* why) {
    return ModeTransition{mode, phase, ModeAction::Ignore, sev, "ignored", why};
  };
  if (r == ModeRequest::None) return none;
  if (r == ModeRequest::EStop)
    return mode == ControlMode::Damping ? none : ModeTransition{ControlMode::Damping,
                                                                LocomotionPhase::Idle,
                                                                ModeAction::EStop,
                                                                Severity::Warning,
                                                                "estop",
                                                                "e-stop requested"};
  if (mode == ControlMode::Damping)
    return r == ModeRequest::Resume ? ModeTransition{ControlMode::Passive,
                                                     LocomotionPhase::Idle,
                                                     ModeAction::Resume,
                                                     Severity::Info,
                                                     "resume",
                                                     "resumed from damping"}
                                    : ignore(Severity::Warning, "in damping mode: send resume first");
  switch (r) {
    case ModeRequest::Stand:
      if (mode == ControlMode::Passive)
        return {ControlMode::StandUp,
                LocomotionPhase::Idle,
                ModeAction::StandUpFromMeasured,
                Severity::Info,
                "mode",
                "stand requested"};
      if (mode == ControlMode::LieDown)
        return {ControlMode::StandUp,
                LocomotionPhase::Idle,
                ModeAction::StandUpFromReference,
                Severity::Info,
                "mode",
                "stand requested"};
      if (is_gait_mode(mode))  // also cancels a pending lie-down
        return {mode, LocomotionPhase::StoppingToStand, ModeAction::StopGait, Severity::Info, "", ""};
      return none;  // Stand, StandUp: already there or on the way
    case ModeRequest::Walk:
    case ModeRequest::Trot: {
      const ControlMode wanted = r == ModeRequest::Trot ? ControlMode::Trot : ControlMode::Walk;
      if (mode == ControlMode::Stand)
        return {wanted,        LocomotionPhase::Stepping, ModeAction::StartGait, Severity::Info, "mode",
                "gait started"};
      if (is_gait_mode(mode)) {
        if (wanted != mode)  // a switch also cancels a pending stop
          return {wanted,       LocomotionPhase::Stepping, ModeAction::SwitchGait, Severity::Info, "mode",
                  "gait switch"};
        return {mode, LocomotionPhase::Stepping, ModeAction::KeepGait, Severity::Info, "", ""};
      }
      return ignore(Severity::Warning, "walk/trot needs the robot standing");
    }
    case ModeRequest::LieDown:
      if (mode == ControlMode::Stand || mode == ControlMode::StandUp)
        return {ControlMode::LieDown, LocomotionPhase::Idle, ModeAction::LieDown, Severity::Info, "mode",
                "lie down requested"};
      if (is_gait_mode(mode))
        return {mode, LocomotionPhase::StoppingToLieDown, ModeAction::StopGait, Severity::Info, "", ""};
      return none;  // Passive, LieDown: already there or on the way
    case ModeRequest::Resume: return ignore(Severity::Info, "resume: not in damping mode");
    default: return none;
  }
}

}  // namespace quadctl
