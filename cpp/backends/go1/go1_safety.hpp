// The Go1 SDK's PC-side safety helpers (the SDK's `Safety` class, docs/go1-protocol.md §12.1),
// re-implemented on our Go1LowCmd / Go1LowState with the same semantics, arithmetic and return
// codes, and proven equal to the SDK's compiled class on random states and commands
// (tests/python/test_go1_sdk.py). The Go1 low-level backend runs them on every command it sends,
// after the controller's own checks.
//   position_limit   clamps the commanded q of motors 0..11 into the joint limits (the SDK does
//                    this unconditionally: PosStopF becomes a finite angle; position mode only)
//   power_protect    damping on motors 0..11 once the measured mechanical power sum |tauEst dq|
//                    has been over the limit (100 W x factor) for more than 5 net calls
//   position_protect damping on motors 0..11 when a measured angle is past a limit NARROWED by the
//                    margin: outside [min + margin, max - margin] (what the SDK does, measured)
// "Damping" changes only `mode` (0x00) of motors 0..11; q, dq, tau, Kp, Kd and slots 12..19 keep
// their values, as in the SDK. The SDK's joint limits and margin are doubles and its comparisons
// are done in double (strict > and <); the power products are float, summed in double.
// No allocation, no I/O (the SDK prints; we return the code and say which joint in the result).
#pragma once

#include <array>

#include "backends/go1/go1_wire.hpp"

namespace quadctl {

// Joint limits [rad] of the SDK's Safety(LeggedType::Go1) (go1_const.h; equal to the 2022 URDF):
// hip, thigh, calf, as the SDK's double constants (its comparisons are in double). The hip range
// is for the left legs; the right legs (FR, RR) use it mirrored, [-max, -min] (identical for the
// Go1's symmetric range).
struct Go1SafetyLimits {
  std::array<double, 3> min{-1.047, -0.663, -2.721};
  std::array<double, 3> max{1.047, 2.966, -0.837};
};

class Go1Safety {
 public:
  static constexpr double kWattLimit = 1000.0;  // [W] at factor 10
  static constexpr int kPowerCounterMax = 10, kPowerCounterTrip = 5;

  explicit Go1Safety(const Go1SafetyLimits& limits = Go1SafetyLimits{});

  // SDK PositionLimit(cmd).
  void position_limit(Go1LowCmd& cmd) const;
  // SDK PowerProtect(cmd, state, factor): factor clamped to 1..10, limit 100 W x factor; the
  // counter goes up (to 10) when sum |tauEst dq| > limit (strict; NaN counts as not over), else
  // down (to 0); then 1, or -1 after setting damping on motors 0..11 when the counter is > 5.
  int power_protect(Go1LowCmd& cmd, const Go1LowState& state, int factor);
  // SDK PositionProtect(cmd, state, limit): 1, or -1 after setting damping on motors 0..11 when a
  // measured q of motors 0..11 is > max - limit or < min + limit (a NaN q passes, as in the SDK);
  // `joint` (may be null) gets the first joint out of range (-1 when none).
  int position_protect(Go1LowCmd& cmd, const Go1LowState& state, double limit = 0.087,
                       int* joint = nullptr) const;

  int power_counter() const { return power_counter_; }
  double last_power() const { return last_power_; }  // [W] of the last power_protect call
  const Go1SafetyLimits& limits() const { return limits_; }

 private:
  Go1SafetyLimits limits_;
  int power_counter_ = 0;
  double last_power_ = 0.0;
};

}  // namespace quadctl
