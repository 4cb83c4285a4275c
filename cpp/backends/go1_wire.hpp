// The Go1 low-level wire encoding of a motor command (docs/go1-protocol.md §5-6): one piece of code
// for the simulated wire (MujocoBackend --quantize) and, later, the UDP backend's LowCmd encoder.
// q and dq travel as float32; tau, Kp and Kd as int16 counts of 1/256 N m, 1/32 N m/rad and
// 1/16 N m s/rad, the SDK's float product truncated toward zero. The real wire keeps only the low
// 16 bits (so -128.5 N m would arrive as +127.5 N m); these functions saturate at the int16 range
// instead, which the motor limits never reach.
#pragma once

#include <cstdint>

#include "control/robot_io.hpp"

namespace quadctl {

constexpr float kWireTauScale = 256.0f;  // counts per N m
constexpr float kWireKpScale = 32.0f;    // counts per N m/rad
constexpr float kWireKdScale = 16.0f;    // counts per N m s/rad

// x rounded to the nearest float32, as the wire carries it.
double to_float32(double x);
// int16 counts of `value` at `scale` (truncated toward zero after the float product, saturated).
int16_t wire_counts(double value, float scale);
// The value the robot receives for `value` at `scale`.
double wire_quantize(double value, float scale);
// A motor command as it arrives on the robot: q, dq through float32, tau / Kp / Kd quantised.
MotorCommand as_received(const MotorCommand& c);

}  // namespace quadctl
