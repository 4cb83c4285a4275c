#include "backends/go1_wire.hpp"

#include <algorithm>
#include <cmath>

namespace quadctl {

double to_float32(double x) {
  // Through a volatile float on purpose: Debian 12's GCC 12.2 at -O2/-O3 vectorises two adjacent
  // double -> float -> double round trips (q and dq of one command) into a pair and then drops
  // the rounding altogether (measured: the q of as_received() came back unrounded; a plain
  // static_cast<float> of one value alone is kept). tests/cpp/test_go1_wire.cpp catches it.
  volatile float f = static_cast<float>(x);
  return f;
}

int16_t wire_counts(double value, float scale) {
  const double counts = std::trunc(static_cast<double>(static_cast<float>(value) * scale));
  return static_cast<int16_t>(std::clamp(counts, -32768.0, 32767.0));
}

double wire_quantize(double value, float scale) {
  return wire_counts(value, scale) / static_cast<double>(scale);
}

MotorCommand as_received(const MotorCommand& c) {
  MotorCommand r;
  r.q = to_float32(c.q);  // f32 on the wire (PosStopF / VelStopF are exact in f32)
  r.dq = to_float32(c.dq);
  r.tau = wire_quantize(c.tau, kWireTauScale);
  r.kp = wire_quantize(c.kp, kWireKpScale);
  r.kd = wire_quantize(c.kd, kWireKdScale);
  return r;
}

}  // namespace quadctl
