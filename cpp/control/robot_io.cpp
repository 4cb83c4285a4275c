#include "control/robot_io.hpp"

namespace quadctl {

const char* backend_status_name(BackendStatus s) {
  switch (s) {
    case BackendStatus::Ok: return "ok";
    case BackendStatus::Timeout: return "timeout";
    case BackendStatus::Error: return "error";
  }
  return "?";
}

}  // namespace quadctl
