// The Go1 wire codec (cpp/backends/go1/go1_wire.hpp) against the protocol's figures
// (docs/go1-protocol.md §4 - §7): the quantisation helpers (scales, truncation toward zero after the
// float product, float32 q/dq with the stop sentinels exact, saturation where the real wire would
// wrap), the CRC and its test vectors, LowCmd / LowState round trips, the encoder's clamps, the
// decoders' rejections, and no allocation (of every codec, the sport mode's too). The sport mode's
// HighCmd / HighState (§9): test_go1_wire_high.cpp; the references both share: go1_wire_rig.hpp.
// Byte equality with Unitree's SDK: tests/python/test_go1_sdk.py.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "app/allocation_counter.hpp"
#include "backends/go1/go1_wire.hpp"
#include "go1_wire_rig.hpp"

using namespace quadctl;
using namespace quadctl::test;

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
