#include "control/controller_io.hpp"

#include <cstdarg>
#include <cstdio>

namespace quadctl {

const char* control_mode_name(ControlMode m) {
  switch (m) {
    case ControlMode::Passive: return "passive";
    case ControlMode::StandUp: return "stand_up";
    case ControlMode::Stand: return "stand";
    case ControlMode::Walk: return "walk";
    case ControlMode::Trot: return "trot";
    case ControlMode::LieDown: return "lie_down";
    case ControlMode::Damping: return "damping";
  }
  return "?";
}

const char* mode_request_name(ModeRequest r) {
  switch (r) {
    case ModeRequest::None: return "none";
    case ModeRequest::Stand: return "stand";
    case ModeRequest::Walk: return "walk";
    case ModeRequest::Trot: return "trot";
    case ModeRequest::LieDown: return "lie_down";
    case ModeRequest::EStop: return "estop";
    case ModeRequest::Resume: return "resume";
  }
  return "?";
}

void add_event(ControllerOutput& out, double time, Severity severity, ControlMode mode, const char* code,
               const char* format, ...) {
  if (out.num_events >= (severity == Severity::Fault ? kMaxEventsPerStep : kMaxEventsPerStep - 1)) return;
  StatusEvent& e = out.events[out.num_events++];
  e.time = time;
  e.severity = severity;
  e.mode = mode;
  std::snprintf(e.code, sizeof(e.code), "%s", code);
  va_list args;
  va_start(args, format);
  std::vsnprintf(e.text, sizeof(e.text), format, args);
  va_end(args);
}

}  // namespace quadctl
