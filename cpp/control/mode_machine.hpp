// The mode machine as a pure function: what a mode request does in each mode (and, in a gait,
// in each locomotion phase). The controller applies the transition; the table of every
// (mode, request, phase) is tested in tests/cpp/test_mode_machine.cpp.
//   Passive -> StandUp -> Stand -> Walk/Trot -> (stop) -> Stand -> LieDown -> Passive;
//   Damping on e-stop or fault, left only by Resume (to Passive).
#pragma once

#include <cstdint>

#include "control/controller_io.hpp"

namespace quadctl {

// Where a running gait is going (Locomotion holds it; outside Walk/Trot it is Idle).
enum class LocomotionPhase : uint8_t {
  Idle = 0,               // no gait: standing, lying, in transition or off
  Stepping = 1,           // the step curves run (fading in after a start)
  StoppingToStand = 2,    // the step curves fade out around P3, then Stand
  StoppingToLieDown = 3,  // the same, then LieDown
};
const char* locomotion_phase_name(LocomotionPhase p);

// What the controller does to carry a transition out.
enum class ModeAction : uint8_t {
  None = 0,              // nothing changes and nothing is reported (e.g. stand while standing)
  Ignore,                // nothing changes; an "ignored" status event says why
  EStop,                 // -> Damping (every motor in damping mode)
  Resume,                // Damping -> Passive
  StandUpFromMeasured,   // Passive -> StandUp, from the measured feet
  StandUpFromReference,  // LieDown -> StandUp, from the current foot reference (no jump)
  LieDown,               // Stand/StandUp -> LieDown, from the current foot reference
  StartGait,             // Stand -> Walk/Trot
  SwitchGait,            // Walk <-> Trot while stepping: the relative phases move (ours)
  KeepGait,              // the running gait asked again: a pending stop is cancelled
  StopGait,              // the step curves fade out; phase says what follows
};
const char* mode_action_name(ModeAction a);

struct ModeTransition {
  ControlMode mode;       // the mode after the request (StopGait: unchanged until stopped)
  LocomotionPhase phase;  // the locomotion phase after the request
  ModeAction action;
  Severity severity;  // of the status event (None: no event)
  const char* code;   // status code ("mode", "estop", "resume", "ignored"; "" for None)
  const char* text;   // status text
};

// The outcome of `request` in `mode` with the gait in `phase` (phase matters in Walk/Trot only).
// ModeRequest::None gives ModeAction::None. Pure, total, no allocation.
ModeTransition next_mode(ControlMode mode, ModeRequest request, LocomotionPhase phase);

inline bool is_gait_mode(ControlMode m) { return m == ControlMode::Walk || m == ControlMode::Trot; }
inline ControlMode gait_mode_of(GaitType g) {
  return g == GaitType::Trot ? ControlMode::Trot : ControlMode::Walk;
}
// The legs carry the robot (fall and joint-limit checks apply).
inline bool legs_loaded(ControlMode m) {
  return m == ControlMode::Stand || is_gait_mode(m) || m == ControlMode::StandUp || m == ControlMode::LieDown;
}

}  // namespace quadctl
