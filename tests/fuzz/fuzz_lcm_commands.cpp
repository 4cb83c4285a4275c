// libFuzzer target: the LCM command path as the controller runs it. The first byte picks the
// command channel (velocity, mode, path, parameters, push), the rest is the message's bytes; they are
// published on a real LcmBridge over memq:// and handled on this thread (no bridge threads), so
// the bridge's own decode, bounds and checks decide what reaches the controller.
// Invariants (a failed one aborts: a finding):
//   - every message is counted once, as accepted or rejected;
//   - a rejected message leaves the commands the controller reads unchanged;
//   - an accepted one changes only its own kind (its sequence number + 1), and what it sets is
//     finite and within the limits of the checks (control/command_checks.hpp); an accepted push
//     changes no command state and queues exactly one push, finite and within its limits;
//   - the bridge accepts exactly what the generated decoder decodes whole and check_command passes.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <memory>
#include <string>

#include "comm/channels.hpp"
#include "comm/lcm_bridge.hpp"
#include "comm/lcm_messages.hpp"
#include "fuzz_check.hpp"

namespace {

using namespace quadctl;
namespace lcmt = quadctl_lcm;

bool same(double a, double b) { return fuzz::same_bits(a, b); }  // NaN-safe

bool same(const PathSpec& a, const PathSpec& b) {
  if (a.type != b.type || !same(a.p0, b.p0) || !same(a.p1, b.p1) || !same(a.p2, b.p2) ||
      !same(a.origin[0], b.origin[0]) || !same(a.origin[1], b.origin[1]) || !same(a.rotation, b.rotation) ||
      a.num_waypoints != b.num_waypoints)
    return false;
  for (int i = 0; i < kMaxWaypoints; ++i)
    if (!same(a.waypoints[i][0], b.waypoints[i][0]) || !same(a.waypoints[i][1], b.waypoints[i][1]))
      return false;
  return true;
}

bool same(const ParameterUpdate& a, const ParameterUpdate& b) {
  return same(a.step_height, b.step_height) && same(a.occupancy, b.occupancy) &&
         same(a.stiffness, b.stiffness) && same(a.damping, b.damping) && same(a.k_x, b.k_x) &&
         same(a.k_y, b.k_y) && same(a.k_theta, b.k_theta);
}

bool same_velocity(const CommandState& a, const CommandState& b) {
  return a.velocity_seq == b.velocity_seq && same(a.velocity[0], b.velocity[0]) &&
         same(a.velocity[1], b.velocity[1]) && same(a.velocity[2], b.velocity[2]);
}
bool same_mode(const CommandState& a, const CommandState& b) {
  return a.mode_seq == b.mode_seq && a.mode == b.mode && a.estop_seq == b.estop_seq;
}
bool same_path(const CommandState& a, const CommandState& b) {
  return a.path_seq == b.path_seq && same(a.path, b.path);
}
bool same_params(const CommandState& a, const CommandState& b) {
  return a.params_seq == b.params_seq && same(a.params, b.params);
}

// What the bridge should decide, from the generated decoder and check_command alone.
template <class Msg, class Check>
bool decodes_and_passes(const uint8_t* data, std::size_t n, Check check) {
  Msg m{};
  int used = -1;
  try {
    used = m.decode(data, 0, static_cast<int>(n));
  } catch (const std::exception&) {
    return false;
  }
  return used >= 0 && static_cast<std::size_t>(used) == n && check(m).empty();
}

struct Harness {
  CommandLimits limits;
  std::unique_ptr<LcmBridge> bridge;
  CommandState state;  // what the controller last read

  Harness() {
    LcmBridgeOptions o;
    o.url = "memq://";
    limits = o.limits;
    bridge = std::make_unique<LcmBridge>(o);
    bridge->latest_commands(state);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  static Harness h;
  if (size < 1) return 0;
  const int kind = data[0] % std::size(channels::kCommands);
  const uint8_t* msg = data + 1;
  const std::size_t n = size - 1;

  const LcmBridgeStats before = h.bridge->stats();
  const CommandState old = h.state;
  FUZZ_CHECK(h.bridge->lcm().publish(channels::kCommands[kind], msg, static_cast<unsigned int>(n)) == 0);
  FUZZ_CHECK(h.bridge->lcm().handleTimeout(0) > 0);  // memq://: delivered on this thread, now
  const LcmBridgeStats after = h.bridge->stats();
  FUZZ_CHECK(after.received == before.received + 1);
  const bool accepted = after.accepted == before.accepted + 1;
  const bool rejected = after.rejected == before.rejected + 1;
  // addressed to another controller on the URL (a target that is neither 0 nor ours): ignored
  const bool ignored = after.other_instance_commands == before.other_instance_commands + 1;
  FUZZ_CHECK(int(accepted) + int(rejected) + int(ignored) == 1);

  CommandState now = old;
  const bool changed = h.bridge->latest_commands(now);
  FUZZ_CHECK(changed == (accepted && kind != 4));  // a push is no command state
  PushRequest push;
  const bool pushed = h.bridge->next_push(push);
  FUZZ_CHECK(pushed == (accepted && kind == 4));
  if (ignored) {
    FUZZ_CHECK(same_velocity(now, old) && same_mode(now, old) && same_path(now, old) &&
               same_params(now, old));
    return 0;
  }
  if (rejected) {
    FUZZ_CHECK(same_velocity(now, old) && same_mode(now, old) && same_path(now, old) &&
               same_params(now, old));
  }

  const CommandLimits& lim = h.limits;
  bool expect = false;
  switch (kind) {
    case 0:
      expect = decodes_and_passes<lcmt::velocity_command_t>(
          msg, n, [&](const lcmt::velocity_command_t& m) { return check_command(m, lim); });
      if (accepted) {
        FUZZ_CHECK(now.velocity_seq == old.velocity_seq + 1);
        FUZZ_CHECK(now.velocity.allFinite());
        FUZZ_CHECK(std::abs(now.velocity[0]) <= lim.max_vx && std::abs(now.velocity[1]) <= lim.max_vy &&
                   std::abs(now.velocity[2]) <= lim.max_wz);
        FUZZ_CHECK(same_mode(now, old) && same_path(now, old) && same_params(now, old));
      }
      break;
    case 1:
      expect = decodes_and_passes<lcmt::mode_command_t>(
          msg, n, [](const lcmt::mode_command_t& m) { return check_command(m); });
      if (accepted) {
        FUZZ_CHECK(now.mode_seq == old.mode_seq + 1);
        FUZZ_CHECK(now.mode >= ModeRequest::Stand && now.mode <= ModeRequest::Resume);
        FUZZ_CHECK(now.estop_seq == old.estop_seq + (now.mode == ModeRequest::EStop ? 1 : 0));
        FUZZ_CHECK(same_velocity(now, old) && same_path(now, old) && same_params(now, old));
      }
      break;
    case 2: {
      // The generated decoder sizes its vectors from num_waypoints: bound it first (as the bridge
      // does), or a forged count makes this harness, not the bridge, allocate gigabytes.
      const int fixed = lcmt::path_command_t{}.getEncodedSize();
      bool bounded = n >= static_cast<std::size_t>(fixed);
      if (bounded) {
        const uint8_t* c = msg + fixed - 4;
        const int32_t count = static_cast<int32_t>((uint32_t(c[0]) << 24) | (uint32_t(c[1]) << 16) |
                                                   (uint32_t(c[2]) << 8) | uint32_t(c[3]));
        bounded = count >= 0 && count <= kMaxWaypoints;
      }
      expect = bounded && decodes_and_passes<lcmt::path_command_t>(
                              msg, n, [&](const lcmt::path_command_t& m) { return check_command(m, lim); });
      if (accepted) {
        FUZZ_CHECK(now.path_seq == old.path_seq + 1);
        FUZZ_CHECK(check_path_spec(now.path, lim).empty());
        FUZZ_CHECK(std::isfinite(now.path.p0) && std::isfinite(now.path.p1) && std::isfinite(now.path.p2) &&
                   now.path.origin.allFinite() && std::isfinite(now.path.rotation));
        FUZZ_CHECK(now.path.num_waypoints >= 0 && now.path.num_waypoints <= kMaxWaypoints);
        FUZZ_CHECK(same_velocity(now, old) && same_mode(now, old) && same_params(now, old));
      }
      break;
    }
    case 3:
      expect = decodes_and_passes<lcmt::parameter_command_t>(
          msg, n, [&](const lcmt::parameter_command_t& m) { return check_command(m, lim); });
      if (accepted) {
        FUZZ_CHECK(now.params_seq == old.params_seq + 1);
        // Every field set so far (NaN: never set) is finite and in its range.
        const double values[kNumParameters] = {
            now.params.step_height, now.params.occupancy, now.params.stiffness, now.params.damping,
            now.params.k_x,         now.params.k_y,       now.params.k_theta};
        const auto ranges = parameter_ranges(lim);
        for (int i = 0; i < kNumParameters; ++i) {
          const double v = values[i];
          if (std::isnan(v)) continue;
          const ParameterRange& r = ranges[i];
          FUZZ_CHECK(std::isfinite(v));
          FUZZ_CHECK(r.lo_open ? v > r.lo : v >= r.lo);
          FUZZ_CHECK(r.hi_open ? v < r.hi : v <= r.hi);
        }
        FUZZ_CHECK(same_velocity(now, old) && same_mode(now, old) && same_path(now, old));
      }
      break;
    case 4:
      expect = decodes_and_passes<lcmt::push_command_t>(
          msg, n, [](const lcmt::push_command_t& m) { return check_command(m); });
      if (accepted) {
        for (double f : push.force) FUZZ_CHECK(std::isfinite(f) && std::abs(f) <= kMaxPushForce);
        FUZZ_CHECK(push.duration > 0.0 && push.duration <= kMaxPushDuration);
        FUZZ_CHECK(same_velocity(now, old) && same_mode(now, old) && same_path(now, old) &&
                   same_params(now, old));
      }
      break;
  }
  FUZZ_CHECK(expect == accepted);
  h.state = now;
  return 0;
}
