// The expected mode machine, written out by hand: what each request does in each mode. Shared by
// the pure-function table test (test_mode_machine.cpp) and the controller-level one
// (test_controller.cpp).
#pragma once

#include "control/mode_machine.hpp"

namespace quadctl {

constexpr LocomotionPhase kPhaseUnchanged = static_cast<LocomotionPhase>(255);

struct ModeTableRow {
  ControlMode mode;
  ModeRequest request;
  ControlMode next;
  ModeAction action;
  const char* code;  // status code of the event ("" = no event)
  LocomotionPhase phase_after;
};

using M = ControlMode;
using R = ModeRequest;
using A = ModeAction;
using P = LocomotionPhase;
inline constexpr ModeTableRow kModeTable[] = {
    // Passive: motors off, lying
    {M::Passive, R::None, M::Passive, A::None, "", kPhaseUnchanged},
    {M::Passive, R::Stand, M::StandUp, A::StandUpFromMeasured, "mode", P::Idle},
    {M::Passive, R::Walk, M::Passive, A::Ignore, "ignored", kPhaseUnchanged},
    {M::Passive, R::Trot, M::Passive, A::Ignore, "ignored", kPhaseUnchanged},
    {M::Passive, R::LieDown, M::Passive, A::None, "", kPhaseUnchanged},
    {M::Passive, R::EStop, M::Damping, A::EStop, "estop", P::Idle},
    {M::Passive, R::Resume, M::Passive, A::Ignore, "ignored", kPhaseUnchanged},
    // StandUp: on the way up; a gait must wait for Stand
    {M::StandUp, R::None, M::StandUp, A::None, "", kPhaseUnchanged},
    {M::StandUp, R::Stand, M::StandUp, A::None, "", kPhaseUnchanged},
    {M::StandUp, R::Walk, M::StandUp, A::Ignore, "ignored", kPhaseUnchanged},
    {M::StandUp, R::Trot, M::StandUp, A::Ignore, "ignored", kPhaseUnchanged},
    {M::StandUp, R::LieDown, M::LieDown, A::LieDown, "mode", P::Idle},
    {M::StandUp, R::EStop, M::Damping, A::EStop, "estop", P::Idle},
    {M::StandUp, R::Resume, M::StandUp, A::Ignore, "ignored", kPhaseUnchanged},
    // Stand
    {M::Stand, R::None, M::Stand, A::None, "", kPhaseUnchanged},
    {M::Stand, R::Stand, M::Stand, A::None, "", kPhaseUnchanged},
    {M::Stand, R::Walk, M::Walk, A::StartGait, "mode", P::Stepping},
    {M::Stand, R::Trot, M::Trot, A::StartGait, "mode", P::Stepping},
    {M::Stand, R::LieDown, M::LieDown, A::LieDown, "mode", P::Idle},
    {M::Stand, R::EStop, M::Damping, A::EStop, "estop", P::Idle},
    {M::Stand, R::Resume, M::Stand, A::Ignore, "ignored", kPhaseUnchanged},
    // Walk: a stop fades the steps out first (the mode changes once they have)
    {M::Walk, R::None, M::Walk, A::None, "", kPhaseUnchanged},
    {M::Walk, R::Stand, M::Walk, A::StopGait, "", P::StoppingToStand},
    {M::Walk, R::Walk, M::Walk, A::KeepGait, "", P::Stepping},
    {M::Walk, R::Trot, M::Trot, A::SwitchGait, "mode", P::Stepping},
    {M::Walk, R::LieDown, M::Walk, A::StopGait, "", P::StoppingToLieDown},
    {M::Walk, R::EStop, M::Damping, A::EStop, "estop", P::Idle},
    {M::Walk, R::Resume, M::Walk, A::Ignore, "ignored", kPhaseUnchanged},
    // Trot
    {M::Trot, R::None, M::Trot, A::None, "", kPhaseUnchanged},
    {M::Trot, R::Stand, M::Trot, A::StopGait, "", P::StoppingToStand},
    {M::Trot, R::Walk, M::Walk, A::SwitchGait, "mode", P::Stepping},
    {M::Trot, R::Trot, M::Trot, A::KeepGait, "", P::Stepping},
    {M::Trot, R::LieDown, M::Trot, A::StopGait, "", P::StoppingToLieDown},
    {M::Trot, R::EStop, M::Damping, A::EStop, "estop", P::Idle},
    {M::Trot, R::Resume, M::Trot, A::Ignore, "ignored", kPhaseUnchanged},
    // LieDown: on the way down; stand turns it round from where the feet are
    {M::LieDown, R::None, M::LieDown, A::None, "", kPhaseUnchanged},
    {M::LieDown, R::Stand, M::StandUp, A::StandUpFromReference, "mode", P::Idle},
    {M::LieDown, R::Walk, M::LieDown, A::Ignore, "ignored", kPhaseUnchanged},
    {M::LieDown, R::Trot, M::LieDown, A::Ignore, "ignored", kPhaseUnchanged},
    {M::LieDown, R::LieDown, M::LieDown, A::None, "", kPhaseUnchanged},
    {M::LieDown, R::EStop, M::Damping, A::EStop, "estop", P::Idle},
    {M::LieDown, R::Resume, M::LieDown, A::Ignore, "ignored", kPhaseUnchanged},
    // Damping: only resume leaves it
    {M::Damping, R::None, M::Damping, A::None, "", kPhaseUnchanged},
    {M::Damping, R::Stand, M::Damping, A::Ignore, "ignored", kPhaseUnchanged},
    {M::Damping, R::Walk, M::Damping, A::Ignore, "ignored", kPhaseUnchanged},
    {M::Damping, R::Trot, M::Damping, A::Ignore, "ignored", kPhaseUnchanged},
    {M::Damping, R::LieDown, M::Damping, A::Ignore, "ignored", kPhaseUnchanged},
    {M::Damping, R::EStop, M::Damping, A::None, "", kPhaseUnchanged},
    {M::Damping, R::Resume, M::Passive, A::Resume, "resume", P::Idle},
};

}  // namespace quadctl
