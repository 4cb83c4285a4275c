#include "control/command_inbox.hpp"

#include <cmath>

namespace quadctl {

void CommandInbox::take(const CommandState& c, CommandNews& n) {
  n = CommandNews{};
  n.velocity = c.velocity_seq != seen_velocity_;
  seen_velocity_ = c.velocity_seq;
  n.path = c.path_seq != seen_path_;
  seen_path_ = c.path_seq;
  if (c.params_seq != seen_params_seq_) {
    seen_params_seq_ = c.params_seq;
    n.params = true;
    // The bridge merges every parameter message into one state (so two messages within a tick
    // are both kept): only the fields that changed since the last one seen are news.
    auto fresh = [](double now, double& seen) {
      const bool changed = std::isfinite(now) && !(now == seen);
      seen = now;
      return changed ? now : NAN;
    };
    ParameterUpdate& p = n.params_changed;
    p.stiffness = fresh(c.params.stiffness, seen_params_.stiffness);
    p.damping = fresh(c.params.damping, seen_params_.damping);
    p.step_height = fresh(c.params.step_height, seen_params_.step_height);
    p.occupancy = fresh(c.params.occupancy, seen_params_.occupancy);
    p.k_x = fresh(c.params.k_x, seen_params_.k_x);
    p.k_y = fresh(c.params.k_y, seen_params_.k_y);
    p.k_theta = fresh(c.params.k_theta, seen_params_.k_theta);
  }
  n.estop = c.estop_seq != seen_estop_;
  seen_estop_ = c.estop_seq;
  if (c.mode_seq != seen_mode_) {
    seen_mode_ = c.mode_seq;
    n.mode = c.mode;
  }
}

}  // namespace quadctl
