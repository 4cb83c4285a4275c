#include "app/high_level_loop.hpp"

#include <cmath>

namespace quadctl {

void to_robot_state(const HighLevelState& s, RobotState& out) {
  out.time = s.time;
  out.fresh = s.fresh;
  out.fault = s.fault == HighLevelFault::LinkLost ? RobotFault::LinkLost : RobotFault::None;
  out.q = s.q;
  out.dq = s.dq;
  out.tau = s.tau;
  for (int j = 0; j < kNumJoints; ++j) out.tau_peak[j] = std::abs(s.tau[j]);
  out.imu = s.imu;
  out.foot_force = s.foot_force;
  out.foot_contact.fill(false);
  out.has_ground_truth = false;
}

template class TickLoop<HighLevel>;

}  // namespace quadctl
