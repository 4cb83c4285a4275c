// What is new in the operator's commands this tick. The LCM bridge hands over the latest accepted
// commands with one sequence number per kind (CommandState); the inbox remembers which it has
// seen, so the controller acts on each message once.
#pragma once

#include "control/controller_io.hpp"

namespace quadctl {

struct CommandNews {
  bool velocity = false;  // a new body twist (CommandState::velocity)
  bool path = false;      // a new path (CommandState::path)
  bool params = false;    // a parameter message; `params` holds only the fields that changed
  ParameterUpdate params_changed;
  bool estop = false;  // an e-stop (latched: a later mode message in the same tick cannot hide it)
  ModeRequest mode = ModeRequest::None;  // a new mode request
};

class CommandInbox {
 public:
  void take(const CommandState& c, CommandNews& news);

 private:
  uint64_t seen_estop_ = 0, seen_velocity_ = 0, seen_mode_ = 0, seen_path_ = 0, seen_params_seq_ = 0;
  ParameterUpdate seen_params_;  // the merged parameter state last seen (fields NaN = never sent)
};

}  // namespace quadctl
