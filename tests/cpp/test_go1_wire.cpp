// The Go1 wire codec (cpp/backends/go1/go1_wire.hpp) against the protocol's figures
// (docs/go1-protocol.md §4 - §7): the quantisation helpers (scales, truncation toward zero after the
// float product, float32 q/dq with the stop sentinels exact, saturation where the real wire would
// wrap), the CRC and its test vectors, LowCmd / LowState round trips, the encoder's clamps, the
// decoders' rejections, and no allocation; the sport mode's HighCmd / HighState (§9): the test
// vector, round trips, every field at the offset of the protocol's tables (written here by hand,
// not by the encoder), the CRC forms each decoder takes, and that no decoder reads past `length`.
// Byte equality with Unitree's SDK: tests/python/test_go1_sdk.py.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "app/allocation_counter.hpp"
#include "backends/go1/go1_wire.hpp"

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

// ---- CRC (docs/go1-protocol.md §4.2 - §4.4) ---------------------------------------------------

namespace {

// The SDK's algorithm as docs/go1-protocol.md §4.2 states it, bit by bit over LE words.
uint32_t crc_bitwise(const uint8_t* data, std::size_t words) {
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

// CRC-32/MPEG-2 byte-wise (MSB first, init 0xFFFFFFFF, no reflection, no final XOR) over the
// bytes of each word in big-endian order.
uint32_t crc_mpeg2_words_reversed(const uint8_t* data, std::size_t words) {
  uint32_t r = 0xFFFFFFFFu;
  for (std::size_t w = 0; w < words; ++w) {
    for (int k = 3; k >= 0; --k) {
      r ^= static_cast<uint32_t>(data[4 * w + k]) << 24;
      for (int b = 0; b < 8; ++b) r = (r & 0x80000000u) ? (r << 1) ^ 0x04C11DB7u : (r << 1);
    }
  }
  return r;
}

uint32_t le32(const uint8_t* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

}  // namespace

TEST(Go1Crc, ProtocolTestVectors) {
  const uint8_t zero[4] = {0, 0, 0, 0};
  EXPECT_EQ(go1_crc32(zero, 1), 0xC704DD7Bu);
  EXPECT_EQ(crc_bitwise(zero, 1), 0xC704DD7Bu);

  // LowCmd as InitCmdData leaves a zeroed one: our Go1LowCmd's defaults.
  uint8_t buf[kLowCmdLength];
  encode_low_cmd(Go1LowCmd{}, buf);
  EXPECT_EQ(go1_packet_crc(buf, kLowCmdLength), 0x347FF0E2u);
  EXPECT_EQ(buf[610], 0xe2);
  EXPECT_EQ(buf[611], 0xf0);
  EXPECT_EQ(buf[612], 0x7f);
  EXPECT_EQ(buf[613], 0x34);
  EXPECT_EQ(go1_encrypt_crc(0x347FF0E2u), 0x3CD9B549u);
  EXPECT_EQ(go1_decrypt_crc(0x3CD9B549u), 0x347FF0E2u);
  encode_low_cmd(Go1LowCmd{}, buf, nullptr, /*encrypted_crc=*/true);
  EXPECT_EQ(le32(buf + 610), 0x3CD9B549u);
  // PosStopF and VelStopF as the protocol gives their bytes (motor 0 at 22: mode, q, dq).
  const uint8_t stop[8] = {0xb9, 0xd2, 0xff, 0x4e, 0x00, 0x00, 0x7a, 0x46};
  EXPECT_EQ(std::memcmp(buf + 23, stop, 8), 0);

  uint8_t high[129] = {0xFE, 0xEF, 0xEE};
  EXPECT_EQ(go1_packet_crc(high, sizeof high), 0xD8FC0F0Bu);
}

TEST(Go1Crc, EqualsBitwiseAndMpeg2OnRandomData) {
  std::mt19937 rng(12345);
  std::vector<uint8_t> data(1100);
  for (int trial = 0; trial < 200; ++trial) {
    for (auto& b : data) b = static_cast<uint8_t>(rng());
    const std::size_t words = rng() % 275;
    const uint32_t ours = go1_crc32(data.data(), words);
    EXPECT_EQ(ours, crc_bitwise(data.data(), words)) << words;
    EXPECT_EQ(ours, crc_mpeg2_words_reversed(data.data(), words)) << words;
  }
  // the encryption is a bijection and its inverse
  for (int trial = 0; trial < 1000; ++trial) {
    const uint32_t c = static_cast<uint32_t>(rng());
    EXPECT_EQ(go1_decrypt_crc(go1_encrypt_crc(c)), c);
  }
}

// ---- LowCmd ----------------------------------------------------------------------------------

namespace {

float uniform(std::mt19937& rng, float lo, float hi) {
  return std::uniform_real_distribution<float>(lo, hi)(rng);
}

Go1LowCmd random_cmd(std::mt19937& rng) {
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

}  // namespace

TEST(Go1LowCmdCodec, RoundTripGivesTheQuantisedCommand) {
  std::mt19937 rng(7);
  uint8_t buf[kLowCmdLength];
  for (int trial = 0; trial < 500; ++trial) {
    const Go1LowCmd c = random_cmd(rng);
    WireClamps clamps;
    ASSERT_EQ(encode_low_cmd(c, buf, &clamps, trial % 2 == 1), kLowCmdLength);
    EXPECT_EQ(clamps.total(), 0u);
    Go1LowCmd d;
    d.motorCmd[3].mode = 0x55;  // overwritten by the decode
    ASSERT_EQ(decode_low_cmd(buf, kLowCmdLength, d), WireStatus::Ok);
    EXPECT_EQ(d.head, c.head);
    EXPECT_EQ(d.levelFlag, c.levelFlag);
    EXPECT_EQ(d.frameReserve, c.frameReserve);
    EXPECT_EQ(d.SN, c.SN);
    EXPECT_EQ(d.version, c.version);
    EXPECT_EQ(d.bandWidth, c.bandWidth);
    for (int i = 0; i < kWireMotors; ++i) {
      const Go1MotorCmd &a = c.motorCmd[i], &b = d.motorCmd[i];
      EXPECT_EQ(b.mode, a.mode);
      EXPECT_EQ(b.q, a.q);
      EXPECT_EQ(b.dq, a.dq);
      EXPECT_EQ(b.tau, std::trunc(a.tau * 256.0f) / 256.0f);
      EXPECT_EQ(b.Kp, std::trunc(a.Kp * 32.0f) / 32.0f);
      EXPECT_EQ(b.Kd, std::trunc(a.Kd * 16.0f) / 16.0f);
      EXPECT_EQ(b.reserve, a.reserve);
    }
    EXPECT_EQ(d.bms_off, c.bms_off);
    EXPECT_EQ(d.bms_reserve, c.bms_reserve);
    EXPECT_EQ(d.wirelessRemote, c.wirelessRemote);
    EXPECT_EQ(d.reserve, c.reserve);
    // re-encoding the decoded command gives the same bytes
    uint8_t again[kLowCmdLength];
    encode_low_cmd(d, again, nullptr, trial % 2 == 1);
    EXPECT_EQ(std::memcmp(buf, again, kLowCmdLength), 0);
  }
}

TEST(Go1LowCmdCodec, ClampsWhereTheSdkWouldWrapAndCountsEachClamp) {
  Go1LowCmd c;
  c.motorCmd[0].tau = -128.5f;  // the SDK: 0x7F80 = +127.5 N m
  c.motorCmd[1].Kp = 2100.0f;   // the SDK: 52
  c.motorCmd[2].Kd = 4100.0f;   // the SDK: 4
  c.motorCmd[3].Kp = -5.0f;     // the SDK: 0xFF60
  c.motorCmd[4].tau = std::nanf("");
  c.motorCmd[5].Kd = -std::numeric_limits<float>::infinity();
  c.motorCmd[6].tau = 200.0f;
  c.motorCmd[7].Kp = std::nanf("");
  c.bms_off = 0xA5;  // never sent
  uint8_t buf[kLowCmdLength];
  WireClamps clamps;
  clamps.tau = 10;  // running totals: added to
  encode_low_cmd(c, buf, &clamps);
  EXPECT_EQ(clamps.tau, 13u);
  EXPECT_EQ(clamps.kp, 3u);
  EXPECT_EQ(clamps.kd, 2u);
  EXPECT_EQ(clamps.total(), 18u);
  Go1LowCmd d;
  ASSERT_EQ(decode_low_cmd(buf, kLowCmdLength, d), WireStatus::Ok);
  auto counts = [&](int motor, int field) {  // field 0 tau, 1 Kp, 2 Kd
    const uint8_t* p = buf + 22 + 27 * motor + 9 + 2 * field;
    return static_cast<int16_t>(p[0] | (p[1] << 8));
  };
  EXPECT_EQ(counts(0, 0), -32768);
  EXPECT_EQ(d.motorCmd[0].tau, -128.0f);
  EXPECT_EQ(counts(1, 1), 32767);
  EXPECT_EQ(d.motorCmd[1].Kp, kWireKpMax);
  EXPECT_EQ(counts(2, 2), 32767);
  EXPECT_EQ(d.motorCmd[2].Kd, kWireKdMax);
  EXPECT_EQ(counts(3, 1), 0);
  EXPECT_EQ(counts(4, 0), 0);
  EXPECT_EQ(counts(5, 2), 0);
  EXPECT_EQ(counts(6, 0), 32767);
  EXPECT_EQ(counts(7, 1), 0);
  EXPECT_EQ(buf[562], 0);
  EXPECT_EQ(d.bms_off, 0);
  // the limits themselves are not clamps
  Go1LowCmd edge;
  edge.motorCmd[0].tau = kWireTauMin;
  edge.motorCmd[1].tau = kWireTauMax;
  edge.motorCmd[2].Kp = kWireKpMax;
  edge.motorCmd[3].Kd = kWireKdMax;
  WireClamps none;
  encode_low_cmd(edge, buf, &none);
  EXPECT_EQ(none.total(), 0u);
  EXPECT_EQ(counts(1, 0), 32767);
}

TEST(Go1LowCmdCodec, DecodeRejections) {
  uint8_t buf[kLowCmdLength + 10] = {};
  encode_low_cmd(Go1LowCmd{}, buf);
  Go1LowCmd d;
  d.reserve = 77;
  EXPECT_EQ(decode_low_cmd(buf, kLowCmdLength - 1, d), WireStatus::Short);
  EXPECT_EQ(decode_low_cmd(nullptr, 0, d), WireStatus::Short);
  EXPECT_EQ(decode_low_cmd(buf, kLowCmdLength + 10, d), WireStatus::Ok);  // longer: first 614
  d.reserve = 77;
  uint8_t bad[kLowCmdLength];
  std::memcpy(bad, buf, kLowCmdLength);
  bad[1] = 0xEE;
  EXPECT_EQ(decode_low_cmd(bad, kLowCmdLength, d), WireStatus::BadHead);
  std::memcpy(bad, buf, kLowCmdLength);
  bad[2] = kHighLevel;
  EXPECT_EQ(decode_low_cmd(bad, kLowCmdLength, d), WireStatus::BadLevel);
  std::memcpy(bad, buf, kLowCmdLength);
  bad[300] ^= 0x01;
  EXPECT_EQ(decode_low_cmd(bad, kLowCmdLength, d), WireStatus::BadCrc);
  std::memcpy(bad, buf, kLowCmdLength);
  bad[608] ^= 0xFF;  // not covered by the CRC (docs/go1-protocol.md §4.2)
  EXPECT_EQ(decode_low_cmd(bad, kLowCmdLength, d), WireStatus::Ok);
  EXPECT_EQ(d.reserve, 0xFFu << 16);
}

// ---- LowState --------------------------------------------------------------------------------

namespace {

Go1LowState random_state(std::mt19937& rng) {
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

void expect_state_eq(const Go1LowState& a, const Go1LowState& b) {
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

}  // namespace

TEST(Go1LowStateCodec, RoundTripIsExactForWireRepresentableStates) {
  std::mt19937 rng(11);
  uint8_t buf[kLowStateLength];
  for (int trial = 0; trial < 300; ++trial) {
    const Go1LowState s = random_state(rng);
    ASSERT_EQ(encode_low_state(s, buf), kLowStateLength);
    EXPECT_EQ(le32(buf + 803), go1_packet_crc(buf, kLowStateLength));
    Go1LowState d;
    ASSERT_EQ(decode_low_state(buf, kLowStateLength, d), WireStatus::Ok);
    expect_state_eq(s, d);
  }
}

TEST(Go1LowStateCodec, EncodeSaturatesWhatDoesNotFit) {
  Go1LowState s;
  s.motorState[0].tauEst = 200.0f;
  s.motorState[1].tauEst = -0.999f / 256.0f;  // toward zero
  s.motorState[2].ddq = -1e9f;
  s.motorState[3].ddq_raw = std::nanf("");
  s.bms.cell_vol[0] = 65535;
  s.bms.cell_vol[1] = 4031;  // 125.97 -> 125
  uint8_t buf[kLowStateLength];
  encode_low_state(s, buf);
  Go1LowState d;
  ASSERT_EQ(decode_low_state(buf, kLowStateLength, d), WireStatus::Ok);
  EXPECT_EQ(d.motorState[0].tauEst, 32767.0f / 256.0f);
  EXPECT_EQ(d.motorState[1].tauEst, 0.0f);
  EXPECT_EQ(d.motorState[2].ddq, -32768.0f);
  EXPECT_EQ(d.motorState[3].ddq_raw, 0.0f);
  EXPECT_EQ(d.bms.cell_vol[0], 255 * 32);
  EXPECT_EQ(d.bms.cell_vol[1], 125 * 32);
}

TEST(Go1LowStateCodec, DecodeRejectionsLeaveTheStateUntouched) {
  std::mt19937 rng(3);
  uint8_t buf[820] = {};
  encode_low_state(random_state(rng), buf);
  const Go1LowState before = random_state(rng);
  Go1LowState d = before;
  EXPECT_EQ(decode_low_state(buf, kLowStateLength - 1, d), WireStatus::Short);
  EXPECT_EQ(decode_low_state(nullptr, 0, d), WireStatus::Short);
  uint8_t bad[820];
  std::memcpy(bad, buf, sizeof bad);
  bad[0] = 0x00;
  EXPECT_EQ(decode_low_state(bad, kLowStateLength, d), WireStatus::BadHead);
  std::memcpy(bad, buf, sizeof bad);
  bad[2] = kHighLevel;
  EXPECT_EQ(decode_low_state(bad, kLowStateLength, d), WireStatus::BadLevel);
  for (int k = 0; k < 50; ++k) {
    std::memcpy(bad, buf, sizeof bad);
    bad[3 + rng() % 797] ^= static_cast<uint8_t>(1u << (rng() % 8));  // inside 0..799
    EXPECT_EQ(decode_low_state(bad, kLowStateLength, d), WireStatus::BadCrc);
  }
  std::memcpy(bad, buf, sizeof bad);
  bad[803] ^= 0x10;  // the CRC itself
  EXPECT_EQ(decode_low_state(bad, kLowStateLength, d), WireStatus::BadCrc);
  std::memcpy(bad, buf, sizeof bad);  // the encrypted CRC is not accepted on a LowState
  const uint32_t enc = go1_encrypt_crc(le32(buf + 803));
  for (int k = 0; k < 4; ++k) bad[803 + k] = static_cast<uint8_t>(enc >> (8 * k));
  EXPECT_EQ(decode_low_state(bad, kLowStateLength, d), WireStatus::BadCrc);
  expect_state_eq(d, before);
  // An 820-byte datagram, zero-padded after byte 807 (docs/go1-protocol.md §3.1): accepted.
  EXPECT_EQ(decode_low_state(buf, sizeof buf, d), WireStatus::Ok);
  std::memcpy(bad, buf, sizeof bad);
  bad[815] = 0x5A;  // whatever follows byte 807 is not looked at
  EXPECT_EQ(decode_low_state(bad, sizeof bad, d), WireStatus::Ok);
}

// ---- HighCmd / HighState (docs/go1-protocol.md §9; PROTOCOL.md §6) -------------------------------

namespace {

// Little-endian writers of our own (not the codec's) for the hand-made datagrams.
void w8(uint8_t* p, std::size_t off, uint8_t v) { p[off] = v; }
void w16(uint8_t* p, std::size_t off, uint16_t v) {
  p[off] = static_cast<uint8_t>(v);
  p[off + 1] = static_cast<uint8_t>(v >> 8);
}
void w32(uint8_t* p, std::size_t off, uint32_t v) {
  for (int k = 0; k < 4; ++k) p[off + k] = static_cast<uint8_t>(v >> (8 * k));
}
void wf(uint8_t* p, std::size_t off, float v) {
  uint32_t b;
  std::memcpy(&b, &v, 4);
  w32(p, off, b);
}
uint32_t bits(float v) {
  uint32_t b;
  std::memcpy(&b, &v, 4);
  return b;
}
// The CRC stored at length - 4, over the first length / 4 - 1 words, by the bitwise reference;
// "encrypted": rotr8(crc ^ 0xEDCAB9DE) (PROTOCOL.md §7), written out here.
void store_crc(uint8_t* p, std::size_t length, bool encrypted) {
  const uint32_t crc = crc_bitwise(p, length / 4 - 1);
  const uint32_t v = crc ^ 0xEDCAB9DEu;
  w32(p, length - 4, encrypted ? ((v >> 8) | (v << 24)) : crc);
}

float any_float(std::mt19937& rng) {  // any bit pattern but NaN (compared with ==)
  for (;;) {
    const uint32_t b = static_cast<uint32_t>(rng());
    float f;
    std::memcpy(&f, &b, 4);
    if (!std::isnan(f)) return f;
  }
}

Go1HighCmd random_high_cmd(std::mt19937& rng) {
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

void expect_high_cmd_eq(const Go1HighCmd& a, const Go1HighCmd& b) {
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

Go1HighState random_high_state(std::mt19937& rng) {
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
void expect_floats_eq(const std::array<float, N>& a, const std::array<float, N>& b, const char* what) {
  for (std::size_t k = 0; k < N; ++k) EXPECT_EQ(bits(a[k]), bits(b[k])) << what << "[" << k << "]";
}

void expect_high_state_eq(const Go1HighState& a, const Go1HighState& b) {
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

// `n` bytes that end exactly where an inaccessible page begins: a decoder reading past them faults.
class GuardedBytes {
 public:
  explicit GuardedBytes(std::size_t n) : page_(static_cast<std::size_t>(sysconf(_SC_PAGESIZE))) {
    total_ = ((n + page_ - 1) / page_ + 1) * page_;
    void* m = mmap(nullptr, total_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    EXPECT_NE(m, MAP_FAILED);
    base_ = static_cast<uint8_t*>(m);
    EXPECT_EQ(mprotect(base_ + total_ - page_, page_, PROT_NONE), 0);
    data_ = base_ + total_ - page_ - n;
  }
  ~GuardedBytes() { munmap(base_, total_); }
  GuardedBytes(const GuardedBytes&) = delete;
  GuardedBytes& operator=(const GuardedBytes&) = delete;
  uint8_t* data() { return data_; }

 private:
  std::size_t page_, total_;
  uint8_t* base_;
  uint8_t* data_;
};

}  // namespace

TEST(Go1HighCmdCodec, ProtocolTestVector) {
  // Only FE EF EE set (InitCmdData on a zeroed HighCmd): CRC 0xD8FC0F0B, bytes 0b 0f fc d8 at 125.
  uint8_t buf[kHighCmdLength];
  std::memset(buf, 0x77, sizeof buf);
  EXPECT_EQ(encode_high_cmd(Go1HighCmd{}, buf), kHighCmdLength);
  EXPECT_EQ(buf[0], 0xFE);
  EXPECT_EQ(buf[1], 0xEF);
  EXPECT_EQ(buf[2], 0xEE);
  for (std::size_t k = 3; k < 125; ++k) EXPECT_EQ(buf[k], 0) << k;
  const uint8_t crc[4] = {0x0b, 0x0f, 0xfc, 0xd8};
  EXPECT_EQ(std::memcmp(buf + 125, crc, 4), 0);
  EXPECT_EQ(go1_packet_crc(buf, kHighCmdLength), 0xD8FC0F0Bu);
}

TEST(Go1HighCmdCodec, RoundTripOnRandomCommands) {
  std::mt19937 rng(11);
  uint8_t buf[kHighCmdLength], again[kHighCmdLength];
  for (int trial = 0; trial < 500; ++trial) {
    const Go1HighCmd c = random_high_cmd(rng);
    ASSERT_EQ(encode_high_cmd(c, buf), kHighCmdLength);
    EXPECT_EQ(le32(buf + 125), crc_bitwise(buf, 31));  // plain, as SetSend(HighCmd&)
    Go1HighCmd d;
    ASSERT_EQ(decode_high_cmd(buf, kHighCmdLength, d), WireStatus::Ok);
    expect_high_cmd_eq(c, d);
    encode_high_cmd(d, again);
    EXPECT_EQ(std::memcmp(buf, again, kHighCmdLength), 0);
  }
}

TEST(Go1HighCmdCodec, EachFieldAtItsDocumentedOffset) {
  // PROTOCOL.md §6 HighCmd table, written byte by byte here.
  uint8_t buf[kHighCmdLength] = {};
  w8(buf, 0, 0xFE), w8(buf, 1, 0xEF), w8(buf, 2, 0xEE), w8(buf, 3, 0x13);
  w32(buf, 4, 0x04030201u), w32(buf, 8, 0x08070605u), w32(buf, 12, 0x0C0B0A09u), w32(buf, 16, 0x100F0E0Du);
  w16(buf, 20, 0xBEEF);
  w8(buf, 22, 2), w8(buf, 23, 1), w8(buf, 24, 0x42);
  wf(buf, 25, -0.05f), wf(buf, 29, 0.025f), wf(buf, 33, 1.25f), wf(buf, 37, -2.5f);
  wf(buf, 41, 0.1f), wf(buf, 45, -0.2f), wf(buf, 49, 0.3f);
  wf(buf, 53, 1.5f), wf(buf, 57, -1.0f), wf(buf, 61, 3.75f);
  w8(buf, 65, 0x5A), w8(buf, 66, 0xA1), w8(buf, 67, 0xA2), w8(buf, 68, 0xA3);
  for (int k = 0; k < 12; ++k) w8(buf, 69 + k, static_cast<uint8_t>(0xC0 + k));
  for (int k = 0; k < 40; ++k) w8(buf, 81 + k, static_cast<uint8_t>(k * 3 + 1));
  w32(buf, 121, 0xCAFEF00Du);
  store_crc(buf, kHighCmdLength, false);
  Go1HighCmd c;
  ASSERT_EQ(decode_high_cmd(buf, kHighCmdLength, c), WireStatus::Ok);
  EXPECT_EQ(c.frameReserve, 0x13);
  EXPECT_EQ(c.SN, (std::array<uint32_t, 2>{0x04030201u, 0x08070605u}));
  EXPECT_EQ(c.version, (std::array<uint32_t, 2>{0x0C0B0A09u, 0x100F0E0Du}));
  EXPECT_EQ(c.bandWidth, 0xBEEF);
  EXPECT_EQ(c.mode, 2);
  EXPECT_STREQ(go1_high_mode_name(c.mode), "velocity_walk");
  EXPECT_EQ(c.gaitType, 1);
  EXPECT_EQ(c.speedLevel, 0x42);
  EXPECT_EQ(c.footRaiseHeight, -0.05f);
  EXPECT_EQ(c.bodyHeight, 0.025f);
  EXPECT_EQ(c.position, (std::array<float, 2>{1.25f, -2.5f}));
  EXPECT_EQ(c.euler, (std::array<float, 3>{0.1f, -0.2f, 0.3f}));
  EXPECT_EQ(c.velocity, (std::array<float, 2>{1.5f, -1.0f}));
  EXPECT_EQ(c.yawSpeed, 3.75f);
  EXPECT_EQ(c.bms_off, 0x5A);
  EXPECT_EQ(c.bms_reserve, (std::array<uint8_t, 3>{0xA1, 0xA2, 0xA3}));
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 3; ++j) EXPECT_EQ(c.led[k][j], 0xC0 + 3 * k + j);
  for (int k = 0; k < 40; ++k) EXPECT_EQ(c.wirelessRemote[k], k * 3 + 1);
  EXPECT_EQ(c.reserve, 0xCAFEF00Du);
  // and the encoder puts every field back where it was
  uint8_t out[kHighCmdLength];
  encode_high_cmd(c, out);
  EXPECT_EQ(std::memcmp(out, buf, kHighCmdLength), 0);
}

TEST(Go1HighCmdCodec, DecodeTakesBothCrcFormsAndNeverSendsBatteryOff) {
  std::mt19937 rng(12);
  uint8_t buf[kHighCmdLength];
  const Go1HighCmd c = random_high_cmd(rng);
  encode_high_cmd(c, buf);
  Go1HighCmd d;
  store_crc(buf, kHighCmdLength, true);  // the "encrypted" form
  EXPECT_EQ(decode_high_cmd(buf, kHighCmdLength, d), WireStatus::Ok);
  expect_high_cmd_eq(c, d);
  store_crc(buf, kHighCmdLength, false);
  EXPECT_EQ(decode_high_cmd(buf, kHighCmdLength, d), WireStatus::Ok);
  buf[60] ^= 0x01;  // covered
  EXPECT_EQ(decode_high_cmd(buf, kHighCmdLength, d), WireStatus::BadCrc);
  buf[60] ^= 0x01;
  buf[124] ^= 0xFF;  // the byte before the CRC is not covered (part of reserve)
  EXPECT_EQ(decode_high_cmd(buf, kHighCmdLength, d), WireStatus::Ok);
  EXPECT_EQ(d.reserve >> 24, static_cast<uint32_t>(buf[124]));
  buf[2] = kLowLevel;
  store_crc(buf, kHighCmdLength, false);
  EXPECT_EQ(decode_high_cmd(buf, kHighCmdLength, d), WireStatus::BadLevel);
  buf[2] = kHighLevel;
  buf[1] = 0x00;
  store_crc(buf, kHighCmdLength, false);
  EXPECT_EQ(decode_high_cmd(buf, kHighCmdLength, d), WireStatus::BadHead);

  Go1HighCmd battery = c;
  battery.bms_off = 0xA5;  // switches the battery off: never sent
  encode_high_cmd(battery, buf);
  EXPECT_EQ(buf[65], 0);
  ASSERT_EQ(decode_high_cmd(buf, kHighCmdLength, d), WireStatus::Ok);
  EXPECT_EQ(d.bms_off, 0);
  // the robot's side reads what arrives, 0xA5 included (a datagram not of our making)
  buf[65] = 0xA5;
  store_crc(buf, kHighCmdLength, false);
  ASSERT_EQ(decode_high_cmd(buf, kHighCmdLength, d), WireStatus::Ok);
  EXPECT_EQ(d.bms_off, 0xA5);
}

TEST(Go1HighStateCodec, RoundTripOnRandomStates) {
  std::mt19937 rng(13);
  std::vector<uint8_t> buf(kHighStateLength), again(kHighStateLength);
  for (int trial = 0; trial < 300; ++trial) {
    const Go1HighState s = random_high_state(rng);
    ASSERT_EQ(encode_high_state(s, buf.data()), kHighStateLength);
    const uint32_t crc = crc_bitwise(buf.data(), 270);
    const uint32_t v = crc ^ 0xEDCAB9DEu;
    EXPECT_EQ(le32(buf.data() + 1083), (v >> 8) | (v << 24));  // "encrypted"
    Go1HighState d;
    ASSERT_EQ(decode_high_state(buf.data(), kHighStateLength, d), WireStatus::Ok);
    expect_high_state_eq(s, d);
    encode_high_state(d, again.data());
    EXPECT_EQ(buf, again);
  }
}

TEST(Go1HighStateCodec, EachFieldAtItsDocumentedOffset) {
  // PROTOCOL.md §6 HighState table (and §5b for the 38-byte motor state), written by hand; every
  // value distinct so that a field read from a neighbour's bytes shows.
  std::vector<uint8_t> buf(kHighStateLength, 0);
  uint8_t* p = buf.data();
  w8(p, 0, 0xFE), w8(p, 1, 0xEF), w8(p, 2, 0xEE), w8(p, 3, 0x31);
  w32(p, 4, 0x00000304u), w32(p, 8, 0x11u), w32(p, 12, 0x22u), w32(p, 16, 0x33u), w16(p, 20, 0x4455);
  float f = 1.0f;
  auto next = [&f] { return f += 0.5f; };  // 1.5, 2.0, 2.5, ...: exact and distinct
  std::vector<std::pair<std::size_t, float>> floats;
  auto put_float = [&](std::size_t off) {
    const float v = next();
    wf(p, off, v);
    floats.emplace_back(off, v);
    return v;
  };
  float quat[4], gyro[3], acc[3], rpy[3];
  for (int k = 0; k < 4; ++k) quat[k] = put_float(22 + 4 * k);
  for (int k = 0; k < 3; ++k) gyro[k] = put_float(38 + 4 * k);
  for (int k = 0; k < 3; ++k) acc[k] = put_float(50 + 4 * k);
  for (int k = 0; k < 3; ++k) rpy[k] = put_float(62 + 4 * k);
  w8(p, 74, static_cast<uint8_t>(-7));
  float motor[20][7];
  for (int i = 0; i < 20; ++i) {
    const std::size_t m = 75 + 38 * i;
    w8(p, m + 0, static_cast<uint8_t>(i + 100));
    for (int k = 0; k < 7; ++k)
      motor[i][k] = put_float(m + 1 + 4 * k);  // q dq ddq tauEst q_raw dq_raw ddq_raw
    w8(p, m + 29, static_cast<uint8_t>(-i));
    w32(p, m + 30, 0xA0000000u + i), w32(p, m + 34, 0xB0000000u + i);
  }
  w8(p, 835, 1), w8(p, 836, 2), w8(p, 837, 3), w8(p, 838, 87);
  w32(p, 839, static_cast<uint32_t>(-1200)), w16(p, 843, 345);
  w8(p, 845, static_cast<uint8_t>(-5)), w8(p, 846, 6), w8(p, 847, 7), w8(p, 848, static_cast<uint8_t>(-8));
  for (int k = 0; k < 10; ++k) w16(p, 849 + 2 * k, static_cast<uint16_t>(4001 + k));  // not multiples of 32
  for (int k = 0; k < 4; ++k) w16(p, 869 + 2 * k, static_cast<uint16_t>(-100 - k));
  for (int k = 0; k < 4; ++k) w16(p, 877 + 2 * k, static_cast<uint16_t>(200 + k));
  w8(p, 885, 8);
  const float progress = put_float(886);
  w8(p, 890, 3);
  const float foot_raise = put_float(891);
  float position[3], velocity[3], range[4], foot_pos[4][3], foot_speed[4][3];
  for (int k = 0; k < 3; ++k) position[k] = put_float(895 + 4 * k);
  const float body_height = put_float(907);
  for (int k = 0; k < 3; ++k) velocity[k] = put_float(911 + 4 * k);
  const float yaw_speed = put_float(923);
  for (int k = 0; k < 4; ++k) range[k] = put_float(927 + 4 * k);
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 3; ++j) foot_pos[k][j] = put_float(943 + 12 * k + 4 * j);
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 3; ++j) foot_speed[k][j] = put_float(991 + 12 * k + 4 * j);
  for (int k = 0; k < 40; ++k) w8(p, 1039 + k, static_cast<uint8_t>(0x80 + k));
  w32(p, 1079, 0x9ABCDEF0u);
  store_crc(p, kHighStateLength, true);

  Go1HighState s;
  ASSERT_EQ(decode_high_state(p, kHighStateLength, s), WireStatus::Ok);
  EXPECT_EQ(s.frameReserve, 0x31);
  EXPECT_EQ(s.SN, (std::array<uint32_t, 2>{0x304u, 0x11u}));
  EXPECT_EQ(s.version, (std::array<uint32_t, 2>{0x22u, 0x33u}));
  EXPECT_EQ(s.bandWidth, 0x4455);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(s.imu.quaternion[k], quat[k]);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(s.imu.gyroscope[k], gyro[k]);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(s.imu.accelerometer[k], acc[k]);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(s.imu.rpy[k], rpy[k]);
  EXPECT_EQ(s.imu.temperature, -7);
  for (int i = 0; i < 20; ++i) {
    const Go1MotorState& m = s.motorState[i];
    EXPECT_EQ(m.mode, i + 100);
    const float got[7] = {m.q, m.dq, m.ddq, m.tauEst, m.q_raw, m.dq_raw, m.ddq_raw};
    for (int k = 0; k < 7; ++k) EXPECT_EQ(got[k], motor[i][k]) << "motor " << i << " float " << k;
    EXPECT_EQ(m.temperature, -i);
    EXPECT_EQ(m.reserve, (std::array<uint32_t, 2>{0xA0000000u + i, 0xB0000000u + i}));
  }
  EXPECT_EQ(s.bms.version_h, 1);
  EXPECT_EQ(s.bms.version_l, 2);
  EXPECT_EQ(s.bms.bms_status, 3);
  EXPECT_EQ(s.bms.SOC, 87);
  EXPECT_EQ(s.bms.current, -1200);
  EXPECT_EQ(s.bms.cycle, 345);
  EXPECT_EQ(s.bms.BQ_NTC, (std::array<int8_t, 2>{-5, 6}));
  EXPECT_EQ(s.bms.MCU_NTC, (std::array<int8_t, 2>{7, -8}));
  for (int k = 0; k < 10; ++k) EXPECT_EQ(s.bms.cell_vol[k], 4001 + k);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(s.footForce[k], -100 - k);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(s.footForceEst[k], 200 + k);
  EXPECT_EQ(s.mode, 8);
  EXPECT_STREQ(go1_high_mode_name(s.mode), "recovery_stand");
  EXPECT_EQ(s.progress, progress);
  EXPECT_EQ(s.gaitType, 3);
  EXPECT_EQ(s.footRaiseHeight, foot_raise);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(s.position[k], position[k]);
  EXPECT_EQ(s.bodyHeight, body_height);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(s.velocity[k], velocity[k]);
  EXPECT_EQ(s.yawSpeed, yaw_speed);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(s.rangeObstacle[k], range[k]);
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 3; ++j) {
      EXPECT_EQ(s.footPosition2Body[k][j], foot_pos[k][j]) << k << j;
      EXPECT_EQ(s.footSpeed2Body[k][j], foot_speed[k][j]) << k << j;
    }
  for (int k = 0; k < 40; ++k) EXPECT_EQ(s.wirelessRemote[k], 0x80 + k);
  EXPECT_EQ(s.reserve, 0x9ABCDEF0u);
  EXPECT_EQ(floats.size(), 13u + 140u + 1u + 1u + 3u + 1u + 3u + 1u + 4u + 24u);  // every f32 field
  std::vector<uint8_t> out(kHighStateLength);
  encode_high_state(s, out.data());
  EXPECT_EQ(out, buf);
}

TEST(Go1HighStateCodec, OnlyTheEncryptedCrcAsTheSdk) {
  std::mt19937 rng(14);
  std::vector<uint8_t> buf(kHighStateLength + 40);
  const Go1HighState s = random_high_state(rng);
  encode_high_state(s, buf.data());
  const Go1HighState before = random_high_state(rng);
  Go1HighState d = before;
  store_crc(buf.data(), kHighStateLength, false);  // plain: what the SDK refuses on a HighState
  EXPECT_EQ(decode_high_state(buf.data(), kHighStateLength, d), WireStatus::BadCrc);
  store_crc(buf.data(), kHighStateLength, true);
  std::vector<uint8_t> bad = buf;
  for (int k = 0; k < 50; ++k) {
    bad = buf;
    bad[3 + rng() % 1077] ^= static_cast<uint8_t>(1u << (rng() % 8));  // inside 0..1079
    EXPECT_EQ(decode_high_state(bad.data(), kHighStateLength, d), WireStatus::BadCrc);
  }
  bad = buf;
  bad[1085] ^= 0x04;
  EXPECT_EQ(decode_high_state(bad.data(), kHighStateLength, d), WireStatus::BadCrc);
  bad = buf;
  bad[0] = 0xEF;
  store_crc(bad.data(), kHighStateLength, true);
  EXPECT_EQ(decode_high_state(bad.data(), kHighStateLength, d), WireStatus::BadHead);
  for (const bool encrypted : {false, true}) {  // another level byte, the CRC right in either form
    bad = buf;
    bad[2] = kLowLevel;
    store_crc(bad.data(), kHighStateLength, encrypted);
    EXPECT_EQ(decode_high_state(bad.data(), kHighStateLength, d), WireStatus::BadLevel);
  }
  expect_high_state_eq(d, before);  // untouched by every rejection
  ASSERT_EQ(decode_high_state(buf.data(), kHighStateLength, d), WireStatus::Ok);
  expect_high_state_eq(d, s);
  // bytes 1080..1082 (reserve's upper three) are outside the CRC: accepted, read as they are
  bad = buf;
  bad[1080] ^= 0x11;
  bad[1082] ^= 0x80;
  ASSERT_EQ(decode_high_state(bad.data(), kHighStateLength, d), WireStatus::Ok);
  EXPECT_EQ(d.reserve, s.reserve ^ 0x80001100u);
  // a longer datagram: its first 1087 bytes
  for (std::size_t k = kHighStateLength; k < buf.size(); ++k) buf[k] = static_cast<uint8_t>(rng());
  ASSERT_EQ(decode_high_state(buf.data(), buf.size(), d), WireStatus::Ok);
  expect_high_state_eq(d, s);
}

TEST(Go1HighWire, DecodersNeverReadPastLength) {
  // Every length short of the message, at the end of a readable page: a read past `length` faults.
  std::mt19937 rng(15);
  std::vector<uint8_t> state(kHighStateLength);
  encode_high_state(random_high_state(rng), state.data());
  uint8_t cmd[kHighCmdLength];
  encode_high_cmd(random_high_cmd(rng), cmd);
  const Go1HighState s_before = random_high_state(rng);
  const Go1HighCmd c_before = random_high_cmd(rng);
  for (std::size_t n = 0; n <= kHighStateLength; ++n) {
    GuardedBytes g(n);
    std::memcpy(g.data(), state.data(), n);
    Go1HighState s = s_before;
    EXPECT_EQ(decode_high_state(g.data(), n, s), n < kHighStateLength ? WireStatus::Short : WireStatus::Ok)
        << n;
    if (n < kHighStateLength) expect_high_state_eq(s, s_before);
  }
  for (std::size_t n = 0; n <= kHighCmdLength; ++n) {
    GuardedBytes g(n);
    std::memcpy(g.data(), cmd, n);
    Go1HighCmd c = c_before;
    EXPECT_EQ(decode_high_cmd(g.data(), n, c), n < kHighCmdLength ? WireStatus::Short : WireStatus::Ok) << n;
    if (n < kHighCmdLength) expect_high_cmd_eq(c, c_before);
  }
  Go1HighState s;
  Go1HighCmd c;
  EXPECT_EQ(decode_high_state(nullptr, 0, s), WireStatus::Short);
  EXPECT_EQ(decode_high_cmd(nullptr, 0, c), WireStatus::Short);
  // a longer HighCmd datagram: its first 129 bytes
  uint8_t longer[kHighCmdLength + 31];
  std::memcpy(longer, cmd, kHighCmdLength);
  for (std::size_t k = kHighCmdLength; k < sizeof longer; ++k) longer[k] = static_cast<uint8_t>(rng());
  Go1HighCmd a, b;
  ASSERT_EQ(decode_high_cmd(cmd, kHighCmdLength, a), WireStatus::Ok);
  ASSERT_EQ(decode_high_cmd(longer, sizeof longer, b), WireStatus::Ok);
  expect_high_cmd_eq(a, b);
}

TEST(Go1HighWire, ModeNames) {
  const char* names[] = {"idle",       "force_stand", "velocity_walk", "position_walk", "path",
                         "stand_down", "stand_up",    "damping",       "recovery_stand"};
  for (uint8_t m = 0; m < 9; ++m) EXPECT_STREQ(go1_high_mode_name(m), names[m]);
  EXPECT_STREQ(go1_high_mode_name(9), "unknown");
  EXPECT_STREQ(go1_high_mode_name(255), "unknown");
}

TEST(Go1Wire, StatusNames) {
  EXPECT_STREQ(wire_status_name(WireStatus::Ok), "ok");
  EXPECT_STREQ(wire_status_name(WireStatus::Short), "short");
  EXPECT_STREQ(wire_status_name(WireStatus::BadHead), "bad_head");
  EXPECT_STREQ(wire_status_name(WireStatus::BadLevel), "bad_level");
  EXPECT_STREQ(wire_status_name(WireStatus::BadCrc), "bad_crc");
}

TEST(Go1Wire, EncodeAndDecodeDoNotAllocate) {
  std::mt19937 rng(5);
  const Go1LowCmd c = random_cmd(rng);
  const Go1LowState s = random_state(rng);
  uint8_t cmd_buf[kLowCmdLength], state_buf[kLowStateLength];
  Go1LowCmd c2;
  Go1LowState s2;
  WireClamps clamps;
  const Go1HighCmd hc = random_high_cmd(rng);
  const Go1HighState hs = random_high_state(rng);
  uint8_t high_cmd_buf[kHighCmdLength], high_state_buf[kHighStateLength];
  Go1HighCmd hc2;
  Go1HighState hs2;
  const long before = thread_allocations();
  for (int i = 0; i < 1000; ++i) {
    encode_low_cmd(c, cmd_buf, &clamps, i % 2 == 0);
    EXPECT_EQ(decode_low_cmd(cmd_buf, kLowCmdLength, c2), WireStatus::Ok);
    encode_low_state(s, state_buf);
    EXPECT_EQ(decode_low_state(state_buf, kLowStateLength, s2), WireStatus::Ok);
    state_buf[100] ^= 1;
    EXPECT_EQ(decode_low_state(state_buf, kLowStateLength, s2), WireStatus::BadCrc);
    encode_high_cmd(hc, high_cmd_buf);
    EXPECT_EQ(decode_high_cmd(high_cmd_buf, kHighCmdLength, hc2), WireStatus::Ok);
    encode_high_state(hs, high_state_buf);
    EXPECT_EQ(decode_high_state(high_state_buf, kHighStateLength, hs2), WireStatus::Ok);
  }
  EXPECT_EQ(thread_allocations() - before, 0);
}
