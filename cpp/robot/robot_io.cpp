#include "robot/robot_io.hpp"

namespace quadctl {

const char* backend_status_name(BackendStatus s) {
  switch (s) {
    case BackendStatus::Ok: return "ok";
    case BackendStatus::Timeout: return "timeout";
    case BackendStatus::Error: return "error";
  }
  return "?";
}

const char* robot_fault_name(RobotFault f) {
  switch (f) {
    case RobotFault::None: return "none";
    case RobotFault::LinkLost: return "link_lost";
    case RobotFault::PowerProtect: return "power_protect";
    case RobotFault::PositionProtect: return "position_protect";
    case RobotFault::MotorOverheat: return "motor_overheat";
    case RobotFault::MotorOff: return "motor_off";
  }
  return "?";
}

}  // namespace quadctl
