// Instance discovery (docs/design.md, "Instances"): who else publishes quadctl telemetry on an LCM
// URL, by instance id. A controller listens before it starts, so that two do not share a URL unseen.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace quadctl {

// A quadctl seen on the URL by listen_for_instances.
struct SeenInstance {
  int64_t id = 0;  // its instance id; kUnknownInstance: its messages did not decode (another build)
  uint64_t messages = 0;
  static constexpr int64_t kUnknownInstance = -1;
};

// Listens on `url` for `seconds` for the telemetry of a quadctl (any QUADCTL_* telemetry channel)
// and returns who publishes there, by instance id, in the order first heard (empty: nobody). Throws
// std::runtime_error if the URL cannot be opened. Run before a bridge opens its log (a refused
// start leaves an earlier log alone).
std::vector<SeenInstance> listen_for_instances(const std::string& url, double seconds);

}  // namespace quadctl
