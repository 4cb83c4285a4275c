// The Go1 wire encoding of a motor command (cpp/backends/go1_wire.hpp) against the protocol's
// figures (docs/go1-protocol.md §6): scales, truncation toward zero after the float product,
// float32 q/dq with the stop sentinels exact, and saturation where the real wire would wrap.
#include <gtest/gtest.h>

#include <cmath>

#include "backends/go1_wire.hpp"

using namespace quadctl;

TEST(Go1Wire, ScalesAndTruncationTowardZero) {
  EXPECT_EQ(wire_counts(1.0, kWireTauScale), 256);
  EXPECT_EQ(wire_counts(1.0, kWireKpScale), 32);
  EXPECT_EQ(wire_counts(1.0, kWireKdScale), 16);
  EXPECT_EQ(wire_counts(-0.65, kWireTauScale), -166);  // -166.4 truncated toward zero
  EXPECT_EQ(wire_counts(0.65, kWireTauScale), 166);
  EXPECT_EQ(wire_counts(0.999 / 256.0, kWireTauScale), 0);
  EXPECT_EQ(wire_counts(-0.999 / 256.0, kWireTauScale), 0);
  EXPECT_DOUBLE_EQ(wire_quantize(-0.65, kWireTauScale), -166.0 / 256.0);
  EXPECT_DOUBLE_EQ(wire_quantize(20.03, kWireKpScale), 640.0 / 32.0);  // 640.96 -> 640
}

TEST(Go1Wire, SaturatesWhereTheRealWireWouldWrap) {
  // On the robot -128.5 N m arrives as +127.5 N m (low 16 bits kept); here it saturates.
  EXPECT_EQ(wire_counts(-128.5, kWireTauScale), -32768);
  EXPECT_EQ(wire_counts(128.5, kWireTauScale), 32767);
  EXPECT_EQ(wire_counts(2100.0, kWireKpScale), 32767);  // the wire would read 52
  EXPECT_EQ(wire_counts(-1e30, kWireKdScale), -32768);
}

TEST(Go1Wire, MotorCommandAsReceived) {
  MotorCommand c;
  c.q = 0.123456789;
  c.dq = -1.23456789;
  c.kp = 20.03;
  c.kd = 0.51;
  c.tau = -0.65;
  const MotorCommand r = as_received(c);
  // float32 of 0.123456789 and -1.23456789 (nearest floats, written out: the compiler must not be
  // the reference for the rounding it once dropped)
  EXPECT_EQ(r.q, 0.12345679104328156);
  EXPECT_EQ(r.dq, -1.2345678806304932);
  EXPECT_DOUBLE_EQ(r.kp, 20.0);
  EXPECT_DOUBLE_EQ(r.kd, 8.0 / 16.0);  // 8.16 -> 8
  EXPECT_DOUBLE_EQ(r.tau, -166.0 / 256.0);
  MotorCommand off;  // PosStopF / VelStopF are exact in float32: the motor still sees "off"
  const MotorCommand r_off = as_received(off);
  EXPECT_EQ(r_off.q, kPosStopF);
  EXPECT_EQ(r_off.dq, kVelStopF);
}
