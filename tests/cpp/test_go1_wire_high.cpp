// The Go1 sport mode's wire codec (cpp/backends/go1/go1_wire.hpp; docs/go1-protocol.md §9):
// HighCmd / HighState: the test vector, round trips, every field at the offset of the protocol's
// tables (written here by hand, not by the encoder), the CRC forms each decoder takes, that no
// decoder reads past `length`, and the mode names. LowCmd / LowState: test_go1_wire.cpp.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "backends/go1/go1_wire.hpp"
#include "go1_wire_rig.hpp"

using namespace quadctl;
using namespace quadctl::test;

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
// The CRC stored at length - 4, over the first length / 4 - 1 words, by the bitwise reference;
// "encrypted": rotr8(crc ^ 0xEDCAB9DE) (PROTOCOL.md §7), written out here.
void store_crc(uint8_t* p, std::size_t length, bool encrypted) {
  const uint32_t crc = crc_bitwise(p, length / 4 - 1);
  const uint32_t v = crc ^ 0xEDCAB9DEu;
  w32(p, length - 4, encrypted ? ((v >> 8) | (v << 24)) : crc);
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
