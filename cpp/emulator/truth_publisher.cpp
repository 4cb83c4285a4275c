#include "emulator/truth_publisher.hpp"

#include <chrono>
#include <stdexcept>

#include "comm/lcm_messages.hpp"
#include "quadctl_lcm/robot_state_t.hpp"

namespace quadctl {

TruthPublisher::TruthPublisher(const std::string& url) : ring_(4096) {
  lcm_ = std::make_unique<lcm::LCM>(url);
  if (!lcm_->good()) throw std::runtime_error("--lcm-url '" + url + "': LCM could not start");
  thread_ = std::thread([this] { run(); });
}

void TruthPublisher::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void TruthPublisher::run() {
  RobotState s;
  quadctl_lcm::robot_state_t m{};  // instance 0: the emulator is no controller (docs/design.md, "Instances")
  for (;;) {
    bool any = false;
    while (ring_.try_pop(s)) {
      any = true;
      to_message(s, m);
      if (lcm_->publish(kTruthChannel, &m) == 0) ++published_;
    }
    if (stop_.load() && !any) return;
    if (!any) std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
}

}  // namespace quadctl
