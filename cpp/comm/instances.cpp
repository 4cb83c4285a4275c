#include "comm/instances.hpp"

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <exception>
#include <stdexcept>

#include "comm/channels.hpp"
#include "quadctl_lcm/body_estimate_t.hpp"
#include "quadctl_lcm/controller_state_t.hpp"
#include "quadctl_lcm/link_health_t.hpp"
#include "quadctl_lcm/robot_state_t.hpp"
#include "quadctl_lcm/status_t.hpp"
#include "quadctl_lcm/timing_t.hpp"

namespace quadctl {

namespace lcmt = quadctl_lcm;

namespace {

template <class Msg>
int64_t instance_in(const lcm::ReceiveBuffer* rbuf) {
  Msg m{};
  const int n = static_cast<int>(rbuf->data_size);
  try {
    if (m.decode(rbuf->data, 0, n) == n) return m.instance;
  } catch (const std::exception&) {
  }
  return SeenInstance::kUnknownInstance;
}

struct InstanceListener {
  std::vector<SeenInstance> seen;
  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    const int64_t id = channel == channels::kControllerState ? instance_in<lcmt::controller_state_t>(rbuf)
                       : channel == channels::kRobotState    ? instance_in<lcmt::robot_state_t>(rbuf)
                       : channel == channels::kEstimate      ? instance_in<lcmt::body_estimate_t>(rbuf)
                       : channel == channels::kTiming        ? instance_in<lcmt::timing_t>(rbuf)
                       : channel == channels::kStatus        ? instance_in<lcmt::status_t>(rbuf)
                                                             : instance_in<lcmt::link_health_t>(rbuf);
    for (SeenInstance& s : seen)
      if (s.id == id) {
        ++s.messages;
        return;
      }
    seen.push_back({id, 1});
  }
};
}  // namespace

std::vector<SeenInstance> listen_for_instances(const std::string& url, double seconds) {
  lcm::LCM lc(url);
  if (!lc.good()) throw std::runtime_error("cannot open LCM URL '" + url + "' to listen for other instances");
  InstanceListener listener;
  for (const char* ch : channels::kTelemetry) lc.subscribe(ch, &InstanceListener::on_message, &listener);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (auto now = std::chrono::steady_clock::now(); now < end; now = std::chrono::steady_clock::now()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - now).count();
    if (lc.handleTimeout(static_cast<int>(left) + 1) < 0) break;
  }
  return listener.seen;
}

}  // namespace quadctl
