// The Go1 wire tests' own references, shared by test_go1_wire.cpp (LowCmd / LowState, the CRC)
// and test_go1_wire_high.cpp (HighCmd / HighState): the CRC bit by bit as docs/go1-protocol.md §4.2
// states it, random messages of each kind and field-by-field comparisons (floats by their bits).
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>

#include "backends/go1/go1_wire.hpp"

namespace quadctl {
namespace test {

// The SDK's algorithm as docs/go1-protocol.md §4.2 states it, bit by bit over LE words.
inline uint32_t crc_bitwise(const uint8_t* data, std::size_t words) {
  uint32_t r = 0xFFFFFFFFu;
  for (std::size_t w = 0; w < words; ++w) {
    const uint32_t word = data[4 * w] | (data[4 * w + 1] << 8) | (data[4 * w + 2] << 16) |
                          (static_cast<uint32_t>(data[4 * w + 3]) << 24);
    for (int b = 31; b >= 0; --b) {
      const bool top = (r & 0x80000000u) != 0;
      r <<= 1;
      if (top != (((word >> b) & 1u) != 0)) r ^= 0x04C11DB7u;
    }
  }
  return r;
}

inline uint32_t le32(const uint8_t* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

inline float uniform(std::mt19937& rng, float lo, float hi) {
  return std::uniform_real_distribution<float>(lo, hi)(rng);
}

inline Go1LowCmd random_cmd(std::mt19937& rng) {
  Go1LowCmd c;
  c.SN = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  c.version = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  c.bandWidth = static_cast<uint16_t>(rng());
  c.frameReserve = static_cast<uint8_t>(rng());
  for (auto& m : c.motorCmd) {
    m.mode = (rng() % 2) ? kMotorServo : kMotorDamping;
    m.q = (rng() % 5 == 0) ? kPosStopF32 : uniform(rng, -3.0f, 3.0f);
    m.dq = (rng() % 5 == 0) ? kVelStopF32 : uniform(rng, -30.0f, 30.0f);
    m.tau = uniform(rng, -100.0f, 100.0f);
    m.Kp = uniform(rng, 0.0f, 1000.0f);
    m.Kd = uniform(rng, 0.0f, 2000.0f);
    m.reserve = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  }
  c.bms_off = static_cast<uint8_t>(rng() % 0xA5);
  for (auto& b : c.bms_reserve) b = static_cast<uint8_t>(rng());
  for (auto& b : c.wirelessRemote) b = static_cast<uint8_t>(rng());
  c.reserve = static_cast<uint32_t>(rng());
  return c;
}

inline Go1LowState random_state(std::mt19937& rng) {
  Go1LowState s;
  s.SN = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  s.version = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  s.bandWidth = static_cast<uint16_t>(rng());
  s.frameReserve = static_cast<uint8_t>(rng());
  for (auto& v : s.imu.quaternion) v = uniform(rng, -1, 1);
  for (auto& v : s.imu.gyroscope) v = uniform(rng, -10, 10);
  for (auto& v : s.imu.accelerometer) v = uniform(rng, -30, 30);
  for (auto& v : s.imu.rpy) v = uniform(rng, -3, 3);
  s.imu.temperature = static_cast<int8_t>(rng());
  for (auto& m : s.motorState) {
    m.mode = static_cast<uint8_t>(rng());
    m.q = uniform(rng, -3, 3);
    m.dq = uniform(rng, -30, 30);
    m.ddq = static_cast<float>(static_cast<int16_t>(rng()));
    m.tauEst = static_cast<int16_t>(rng()) / 256.0f;
    m.q_raw = uniform(rng, -3, 3);
    m.dq_raw = uniform(rng, -30, 30);
    m.ddq_raw = static_cast<float>(static_cast<int16_t>(rng()));
    m.temperature = static_cast<int8_t>(rng());
    m.reserve = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  }
  s.bms.version_h = static_cast<uint8_t>(rng());
  s.bms.version_l = static_cast<uint8_t>(rng());
  s.bms.bms_status = static_cast<uint8_t>(rng());
  s.bms.SOC = static_cast<uint8_t>(rng());
  s.bms.current = static_cast<int32_t>(rng());
  s.bms.cycle = static_cast<uint16_t>(rng());
  s.bms.BQ_NTC = {static_cast<int8_t>(rng()), static_cast<int8_t>(rng())};
  s.bms.MCU_NTC = {static_cast<int8_t>(rng()), static_cast<int8_t>(rng())};
  for (auto& v : s.bms.cell_vol) v = static_cast<uint16_t>((rng() % 256) * 32);
  for (auto& v : s.footForce) v = static_cast<int16_t>(rng());
  for (auto& v : s.footForceEst) v = static_cast<int16_t>(rng());
  s.tick = static_cast<uint32_t>(rng());
  for (auto& b : s.wirelessRemote) b = static_cast<uint8_t>(rng());
  s.reserve = static_cast<uint32_t>(rng());
  return s;
}

inline void expect_state_eq(const Go1LowState& a, const Go1LowState& b) {
  EXPECT_EQ(a.head, b.head);
  EXPECT_EQ(a.levelFlag, b.levelFlag);
  EXPECT_EQ(a.frameReserve, b.frameReserve);
  EXPECT_EQ(a.SN, b.SN);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.bandWidth, b.bandWidth);
  EXPECT_EQ(a.imu.quaternion, b.imu.quaternion);
  EXPECT_EQ(a.imu.gyroscope, b.imu.gyroscope);
  EXPECT_EQ(a.imu.accelerometer, b.imu.accelerometer);
  EXPECT_EQ(a.imu.rpy, b.imu.rpy);
  EXPECT_EQ(a.imu.temperature, b.imu.temperature);
  for (int i = 0; i < kWireMotors; ++i) {
    const Go1MotorState &x = a.motorState[i], &y = b.motorState[i];
    EXPECT_EQ(x.mode, y.mode);
    EXPECT_EQ(x.q, y.q);
    EXPECT_EQ(x.dq, y.dq);
    EXPECT_EQ(x.ddq, y.ddq);
    EXPECT_EQ(x.tauEst, y.tauEst);
    EXPECT_EQ(x.q_raw, y.q_raw);
    EXPECT_EQ(x.dq_raw, y.dq_raw);
    EXPECT_EQ(x.ddq_raw, y.ddq_raw);
    EXPECT_EQ(x.temperature, y.temperature);
    EXPECT_EQ(x.reserve, y.reserve);
  }
  EXPECT_EQ(a.bms.version_h, b.bms.version_h);
  EXPECT_EQ(a.bms.version_l, b.bms.version_l);
  EXPECT_EQ(a.bms.bms_status, b.bms.bms_status);
  EXPECT_EQ(a.bms.SOC, b.bms.SOC);
  EXPECT_EQ(a.bms.current, b.bms.current);
  EXPECT_EQ(a.bms.cycle, b.bms.cycle);
  EXPECT_EQ(a.bms.BQ_NTC, b.bms.BQ_NTC);
  EXPECT_EQ(a.bms.MCU_NTC, b.bms.MCU_NTC);
  EXPECT_EQ(a.bms.cell_vol, b.bms.cell_vol);
  EXPECT_EQ(a.footForce, b.footForce);
  EXPECT_EQ(a.footForceEst, b.footForceEst);
  EXPECT_EQ(a.tick, b.tick);
  EXPECT_EQ(a.wirelessRemote, b.wirelessRemote);
  EXPECT_EQ(a.reserve, b.reserve);
}

inline uint32_t bits(float v) {
  uint32_t b;
  std::memcpy(&b, &v, 4);
  return b;
}

inline float any_float(std::mt19937& rng) {  // any bit pattern but NaN (compared with ==)
  for (;;) {
    const uint32_t b = static_cast<uint32_t>(rng());
    float f;
    std::memcpy(&f, &b, 4);
    if (!std::isnan(f)) return f;
  }
}

inline Go1HighCmd random_high_cmd(std::mt19937& rng) {
  Go1HighCmd c;
  c.frameReserve = static_cast<uint8_t>(rng());
  c.SN = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  c.version = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  c.bandWidth = static_cast<uint16_t>(rng());
  c.mode = static_cast<uint8_t>(rng());
  c.gaitType = static_cast<uint8_t>(rng());
  c.speedLevel = static_cast<uint8_t>(rng());
  c.footRaiseHeight = any_float(rng);
  c.bodyHeight = uniform(rng, -0.13f, 0.03f);
  for (auto& v : c.position) v = any_float(rng);
  for (auto& v : c.euler) v = uniform(rng, -0.75f, 0.75f);
  for (auto& v : c.velocity) v = any_float(rng);
  c.yawSpeed = uniform(rng, -4.0f, 4.0f);
  c.bms_off = static_cast<uint8_t>(rng() % 0xA5);
  for (auto& b : c.bms_reserve) b = static_cast<uint8_t>(rng());
  for (auto& led : c.led)
    for (auto& b : led) b = static_cast<uint8_t>(rng());
  for (auto& b : c.wirelessRemote) b = static_cast<uint8_t>(rng());
  c.reserve = static_cast<uint32_t>(rng());
  return c;
}

inline void expect_high_cmd_eq(const Go1HighCmd& a, const Go1HighCmd& b) {
  EXPECT_EQ(a.head, b.head);
  EXPECT_EQ(a.levelFlag, b.levelFlag);
  EXPECT_EQ(a.frameReserve, b.frameReserve);
  EXPECT_EQ(a.SN, b.SN);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.bandWidth, b.bandWidth);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(a.gaitType, b.gaitType);
  EXPECT_EQ(a.speedLevel, b.speedLevel);
  EXPECT_EQ(bits(a.footRaiseHeight), bits(b.footRaiseHeight));
  EXPECT_EQ(bits(a.bodyHeight), bits(b.bodyHeight));
  for (int k = 0; k < 2; ++k) EXPECT_EQ(bits(a.position[k]), bits(b.position[k]));
  for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(a.euler[k]), bits(b.euler[k]));
  for (int k = 0; k < 2; ++k) EXPECT_EQ(bits(a.velocity[k]), bits(b.velocity[k]));
  EXPECT_EQ(bits(a.yawSpeed), bits(b.yawSpeed));
  EXPECT_EQ(a.bms_off, b.bms_off);
  EXPECT_EQ(a.bms_reserve, b.bms_reserve);
  EXPECT_EQ(a.led, b.led);
  EXPECT_EQ(a.wirelessRemote, b.wirelessRemote);
  EXPECT_EQ(a.reserve, b.reserve);
}

inline Go1HighState random_high_state(std::mt19937& rng) {
  Go1HighState s;
  s.frameReserve = static_cast<uint8_t>(rng());
  s.SN = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  s.version = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  s.bandWidth = static_cast<uint16_t>(rng());
  for (auto& v : s.imu.quaternion) v = any_float(rng);
  for (auto& v : s.imu.gyroscope) v = any_float(rng);
  for (auto& v : s.imu.accelerometer) v = any_float(rng);
  for (auto& v : s.imu.rpy) v = any_float(rng);
  s.imu.temperature = static_cast<int8_t>(rng());
  for (auto& m : s.motorState) {
    m.mode = static_cast<uint8_t>(rng());
    m.q = any_float(rng);
    m.dq = any_float(rng);
    m.ddq = any_float(rng);  // f32 on this wire: no whole-number steps
    m.tauEst = any_float(rng);
    m.q_raw = any_float(rng);
    m.dq_raw = any_float(rng);
    m.ddq_raw = any_float(rng);
    m.temperature = static_cast<int8_t>(rng());
    m.reserve = {static_cast<uint32_t>(rng()), static_cast<uint32_t>(rng())};
  }
  Go1Bms& b = s.bms;
  b.version_h = static_cast<uint8_t>(rng());
  b.version_l = static_cast<uint8_t>(rng());
  b.bms_status = static_cast<uint8_t>(rng());
  b.SOC = static_cast<uint8_t>(rng());
  b.current = static_cast<int32_t>(rng());
  b.cycle = static_cast<uint16_t>(rng());
  b.BQ_NTC = {static_cast<int8_t>(rng()), static_cast<int8_t>(rng())};
  b.MCU_NTC = {static_cast<int8_t>(rng()), static_cast<int8_t>(rng())};
  for (auto& v : b.cell_vol) v = static_cast<uint16_t>(rng());  // any u16 here
  for (auto& v : s.footForce) v = static_cast<int16_t>(rng());
  for (auto& v : s.footForceEst) v = static_cast<int16_t>(rng());
  s.mode = static_cast<uint8_t>(rng());
  s.progress = any_float(rng);
  s.gaitType = static_cast<uint8_t>(rng());
  s.footRaiseHeight = any_float(rng);
  for (auto& v : s.position) v = any_float(rng);
  s.bodyHeight = any_float(rng);
  for (auto& v : s.velocity) v = any_float(rng);
  s.yawSpeed = any_float(rng);
  for (auto& v : s.rangeObstacle) v = any_float(rng);
  for (auto& f : s.footPosition2Body)
    for (auto& v : f) v = any_float(rng);
  for (auto& f : s.footSpeed2Body)
    for (auto& v : f) v = any_float(rng);
  for (auto& v : s.wirelessRemote) v = static_cast<uint8_t>(rng());
  s.reserve = static_cast<uint32_t>(rng());
  return s;
}

template <std::size_t N>
inline void expect_floats_eq(const std::array<float, N>& a, const std::array<float, N>& b, const char* what) {
  for (std::size_t k = 0; k < N; ++k) EXPECT_EQ(bits(a[k]), bits(b[k])) << what << "[" << k << "]";
}

inline void expect_high_state_eq(const Go1HighState& a, const Go1HighState& b) {
  EXPECT_EQ(a.head, b.head);
  EXPECT_EQ(a.levelFlag, b.levelFlag);
  EXPECT_EQ(a.frameReserve, b.frameReserve);
  EXPECT_EQ(a.SN, b.SN);
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.bandWidth, b.bandWidth);
  expect_floats_eq(a.imu.quaternion, b.imu.quaternion, "quaternion");
  expect_floats_eq(a.imu.gyroscope, b.imu.gyroscope, "gyroscope");
  expect_floats_eq(a.imu.accelerometer, b.imu.accelerometer, "accelerometer");
  expect_floats_eq(a.imu.rpy, b.imu.rpy, "rpy");
  EXPECT_EQ(a.imu.temperature, b.imu.temperature);
  for (int i = 0; i < kWireMotors; ++i) {
    const Go1MotorState &x = a.motorState[i], &y = b.motorState[i];
    EXPECT_EQ(x.mode, y.mode) << i;
    const std::array<float, 7> fx{x.q, x.dq, x.ddq, x.tauEst, x.q_raw, x.dq_raw, x.ddq_raw};
    const std::array<float, 7> fy{y.q, y.dq, y.ddq, y.tauEst, y.q_raw, y.dq_raw, y.ddq_raw};
    expect_floats_eq(fx, fy, "motor floats");
    EXPECT_EQ(x.temperature, y.temperature) << i;
    EXPECT_EQ(x.reserve, y.reserve) << i;
  }
  EXPECT_EQ(a.bms.version_h, b.bms.version_h);
  EXPECT_EQ(a.bms.version_l, b.bms.version_l);
  EXPECT_EQ(a.bms.bms_status, b.bms.bms_status);
  EXPECT_EQ(a.bms.SOC, b.bms.SOC);
  EXPECT_EQ(a.bms.current, b.bms.current);
  EXPECT_EQ(a.bms.cycle, b.bms.cycle);
  EXPECT_EQ(a.bms.BQ_NTC, b.bms.BQ_NTC);
  EXPECT_EQ(a.bms.MCU_NTC, b.bms.MCU_NTC);
  EXPECT_EQ(a.bms.cell_vol, b.bms.cell_vol);
  EXPECT_EQ(a.footForce, b.footForce);
  EXPECT_EQ(a.footForceEst, b.footForceEst);
  EXPECT_EQ(a.mode, b.mode);
  EXPECT_EQ(bits(a.progress), bits(b.progress));
  EXPECT_EQ(a.gaitType, b.gaitType);
  EXPECT_EQ(bits(a.footRaiseHeight), bits(b.footRaiseHeight));
  expect_floats_eq(a.position, b.position, "position");
  EXPECT_EQ(bits(a.bodyHeight), bits(b.bodyHeight));
  expect_floats_eq(a.velocity, b.velocity, "velocity");
  EXPECT_EQ(bits(a.yawSpeed), bits(b.yawSpeed));
  expect_floats_eq(a.rangeObstacle, b.rangeObstacle, "rangeObstacle");
  for (int f = 0; f < 4; ++f) {
    expect_floats_eq(a.footPosition2Body[f], b.footPosition2Body[f], "footPosition2Body");
    expect_floats_eq(a.footSpeed2Body[f], b.footSpeed2Body[f], "footSpeed2Body");
  }
  EXPECT_EQ(a.wirelessRemote, b.wirelessRemote);
  EXPECT_EQ(a.reserve, b.reserve);
}

}  // namespace test
}  // namespace quadctl
