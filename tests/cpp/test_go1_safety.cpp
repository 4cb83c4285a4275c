// The SDK's Safety class re-implemented (cpp/backends/go1/go1_safety.hpp): the semantics measured on
// Unitree's compiled binding (docs/go1-protocol.md §12.1), pinned here on hand-made cases; the
// random comparison against the SDK itself is tests/python/test_go1_sdk.py.
#include <gtest/gtest.h>

#include <cmath>

#include "app/allocation_counter.hpp"
#include "backends/go1/go1_safety.hpp"

using namespace quadctl;

namespace {

Go1LowCmd servo_cmd() {
  Go1LowCmd c;
  for (int i = 0; i < kWireMotors; ++i) {
    Go1MotorCmd& m = c.motorCmd[i];
    m.q = 0.1f * i;
    m.dq = 3.0f;
    m.tau = 6.0f;
    m.Kp = 4.0f;
    m.Kd = 5.0f;
  }
  return c;
}

Go1LowState standing_state() {  // inside every limit and margin
  Go1LowState s;
  for (int i = 0; i < 12; ++i) s.motorState[i].q = (i % 3 == 0) ? 0.0f : (i % 3 == 1) ? 1.0f : -1.5f;
  return s;
}

// Only the modes of motors 0..11 went to damping; everything else as before.
void expect_damped(const Go1LowCmd& c, const Go1LowCmd& before) {
  for (int i = 0; i < kWireMotors; ++i) {
    const Go1MotorCmd &m = c.motorCmd[i], &b = before.motorCmd[i];
    EXPECT_EQ(m.mode, i < 12 ? kMotorDamping : b.mode) << i;
    EXPECT_EQ(m.q, b.q);
    EXPECT_EQ(m.dq, b.dq);
    EXPECT_EQ(m.tau, b.tau);
    EXPECT_EQ(m.Kp, b.Kp);
    EXPECT_EQ(m.Kd, b.Kd);
  }
}

}  // namespace

TEST(Go1Safety, PositionLimitClampsMotors0To11Only) {
  const Go1Safety safety;
  Go1LowCmd c = servo_cmd();
  for (auto& m : c.motorCmd) m.q = 100.0f;
  safety.position_limit(c);
  const float hi[3] = {1.047f, 2.966f, -0.837f}, lo[3] = {-1.047f, -0.663f, -2.721f};
  for (int i = 0; i < 12; ++i) EXPECT_EQ(c.motorCmd[i].q, hi[i % 3]) << i;
  for (int i = 12; i < kWireMotors; ++i) EXPECT_EQ(c.motorCmd[i].q, 100.0f);
  for (auto& m : c.motorCmd) m.q = kPosStopF32;  // unconditional: PosStopF becomes a finite angle
  safety.position_limit(c);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(c.motorCmd[i].q, hi[i % 3]) << i;
  EXPECT_EQ(c.motorCmd[12].q, kPosStopF32);
  for (auto& m : c.motorCmd) m.q = -100.0f;
  safety.position_limit(c);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(c.motorCmd[i].q, lo[i % 3]) << i;
  for (auto& m : c.motorCmd) m.q = std::nanf("");  // NaN passes through, as in the SDK
  safety.position_limit(c);
  EXPECT_TRUE(std::isnan(c.motorCmd[0].q));
  Go1LowCmd inside = servo_cmd();
  for (int i = 0; i < 12; ++i) inside.motorCmd[i].q = standing_state().motorState[i].q;
  Go1LowCmd copy = inside;
  safety.position_limit(copy);
  for (int i = 0; i < kWireMotors; ++i) EXPECT_EQ(copy.motorCmd[i].q, inside.motorCmd[i].q);
}

TEST(Go1Safety, PowerProtectTripsOnTheSixthNetOverLimitCall) {
  Go1Safety safety;
  Go1LowState over, under;
  over.motorState[0].tauEst = 1.0f;
  over.motorState[0].dq = 100.5f;  // 100.5 W > 100 W (factor 1)
  const char* sequence = "HHHHHHHHHHHHLLLLLLLLHLHLHHL";
  const int expected[] = {1,  1,  1, 1, 1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
                          -1, -1, 1, 1, 1, 1,  1,  1,  1,  1,  1,  1,  1};
  const int counters[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 10, 10, 9, 8, 7, 6, 5, 4, 3, 2, 3, 2, 3, 2, 3, 4, 3};
  for (int k = 0; sequence[k] != '\0'; ++k) {
    Go1LowCmd c = servo_cmd();
    const Go1LowCmd before = c;
    const int r = safety.power_protect(c, sequence[k] == 'H' ? over : under, 1);
    EXPECT_EQ(r, expected[k]) << k;
    EXPECT_EQ(safety.power_counter(), counters[k]) << k;
    if (r == -1) {
      expect_damped(c, before);
    } else {
      for (int i = 0; i < kWireMotors; ++i) EXPECT_EQ(c.motorCmd[i].mode, kMotorServo);
    }
  }
}

TEST(Go1Safety, PowerProtectLimitFactorAndSum) {
  auto trips = [](const Go1LowState& s, int factor) {
    Go1Safety safety;
    Go1LowCmd c;
    int r = 0;
    for (int k = 0; k < 6; ++k) r = safety.power_protect(c, s, factor);
    return r == -1;
  };
  Go1LowState s;
  s.motorState[0].tauEst = 1.0f;
  s.motorState[0].dq = 100.0f;  // exactly the limit: not over (strict)
  EXPECT_FALSE(trips(s, 1));
  s.motorState[0].dq = std::nextafter(100.0f, 200.0f);
  EXPECT_TRUE(trips(s, 1));
  s.motorState[0].dq = 1000.5f;
  EXPECT_TRUE(trips(s, 10));
  EXPECT_TRUE(trips(s, 11));  // factor clamped to 10
  EXPECT_TRUE(trips(s, 100));
  s.motorState[0].dq = 999.0f;
  EXPECT_FALSE(trips(s, 11));
  s.motorState[0].dq = 101.0f;
  EXPECT_TRUE(trips(s, 0));  // factor clamped to 1
  EXPECT_TRUE(trips(s, -5));
  EXPECT_FALSE(trips(s, 2));
  // sum of |tauEst dq|, not |sum|: 60 W and -50 W make 110 W
  Go1LowState mixed;
  mixed.motorState[0].tauEst = 1.0f;
  mixed.motorState[0].dq = 60.0f;
  mixed.motorState[1].tauEst = 1.0f;
  mixed.motorState[1].dq = -50.0f;
  EXPECT_TRUE(trips(mixed, 1));
  // summed in double: 100 W + 1e-6 W is over (a float sum would round it back to 100)
  Go1LowState tiny;
  tiny.motorState[0].tauEst = 1.0f;
  tiny.motorState[0].dq = 100.0f;
  tiny.motorState[1].tauEst = 1.0f;
  tiny.motorState[1].dq = 1e-6f;
  EXPECT_TRUE(trips(tiny, 1));
  // motors 12..19 do not count; a NaN power is not over
  Go1LowState extra;
  extra.motorState[15].tauEst = 10.0f;
  extra.motorState[15].dq = 100.0f;
  EXPECT_FALSE(trips(extra, 1));
  Go1LowState nan;
  nan.motorState[0].tauEst = 1.0f;
  nan.motorState[0].dq = std::nanf("");
  EXPECT_FALSE(trips(nan, 1));
  Go1Safety safety;
  Go1LowCmd c;
  safety.power_protect(c, mixed, 1);
  EXPECT_DOUBLE_EQ(safety.last_power(), 110.0);
}

TEST(Go1Safety, PositionProtectNarrowsTheRangeByTheMargin) {
  const Go1Safety safety;
  const double lo[3] = {-1.047, -0.663, -2.721}, hi[3] = {1.047, 2.966, -0.837};
  for (double margin : {0.0, 0.087, 0.2, -0.05}) {
    for (int i = 0; i < 12; ++i) {
      const int j = i % 3;
      // the float just above max - margin trips, the one at or below it does not
      const float t_hi = static_cast<float>(hi[j] - margin);
      const float above = static_cast<double>(t_hi) > hi[j] - margin ? t_hi : std::nextafter(t_hi, 10.0f);
      const float inside_hi = std::nextafter(above, -10.0f);
      const float t_lo = static_cast<float>(lo[j] + margin);
      const float below = static_cast<double>(t_lo) < lo[j] + margin ? t_lo : std::nextafter(t_lo, -10.0f);
      const float inside_lo = std::nextafter(below, 10.0f);
      for (const auto& [q, out] : {std::pair{above, true}, std::pair{inside_hi, false},
                                   std::pair{below, true}, std::pair{inside_lo, false}}) {
        Go1LowState s = standing_state();
        s.motorState[i].q = q;
        Go1LowCmd c = servo_cmd();
        const Go1LowCmd before = c;
        int joint = 99;
        const int r = safety.position_protect(c, s, margin, &joint);
        EXPECT_EQ(r, out ? -1 : 1) << "motor " << i << " margin " << margin << " q " << q;
        EXPECT_EQ(joint, out ? i : -1);
        if (out) expect_damped(c, before);
      }
    }
  }
  // the default margin is 0.087 rad, inward: a hip at 1.0 rad (inside its limit of 1.047) trips
  Go1LowState s = standing_state();
  s.motorState[3].q = 1.0f;
  Go1LowCmd c = servo_cmd();
  EXPECT_EQ(safety.position_protect(c, s), -1);
  // motors 12..19 and NaN angles are not looked at
  s = standing_state();
  s.motorState[15].q = 100.0f;
  s.motorState[4].q = std::nanf("");
  EXPECT_EQ(safety.position_protect(c, s), 1);
  // the first joint out of range is reported
  s = standing_state();
  s.motorState[7].q = 5.0f;
  s.motorState[10].q = 5.0f;
  int joint = -1;
  EXPECT_EQ(safety.position_protect(c, s, 0.087, &joint), -1);
  EXPECT_EQ(joint, 7);
}

TEST(Go1Safety, ChecksDoNotAllocate) {
  Go1Safety safety;
  Go1LowCmd c = servo_cmd();
  Go1LowState s = standing_state();
  s.motorState[0].tauEst = 2.0f;
  s.motorState[0].dq = 60.0f;
  const long before = thread_allocations();
  int sum = 0;
  for (int k = 0; k < 1000; ++k) {
    safety.position_limit(c);
    sum += safety.power_protect(c, s, 1) + safety.position_protect(c, s);
  }
  EXPECT_EQ(thread_allocations() - before, 0);
  EXPECT_NE(sum, 0);
}
