#include "backends/go1/go1_wire.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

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

// ---- little-endian fields (docs/go1-protocol.md §4.1), by bytes: no aliasing, no alignment -------
namespace {

inline void put_u8(uint8_t* p, uint8_t v) { p[0] = v; }
inline void put_u16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void put_u32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
  p[2] = static_cast<uint8_t>(v >> 16);
  p[3] = static_cast<uint8_t>(v >> 24);
}
inline void put_i16(uint8_t* p, int16_t v) { put_u16(p, static_cast<uint16_t>(v)); }
inline void put_i32(uint8_t* p, int32_t v) { put_u32(p, static_cast<uint32_t>(v)); }
inline void put_i8(uint8_t* p, int8_t v) { p[0] = static_cast<uint8_t>(v); }
inline void put_f32(uint8_t* p, float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put_u32(p, bits);
}

inline uint16_t get_u16(const uint8_t* p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }
inline uint32_t get_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}
inline int16_t get_i16(const uint8_t* p) { return static_cast<int16_t>(get_u16(p)); }
inline int32_t get_i32(const uint8_t* p) { return static_cast<int32_t>(get_u32(p)); }
inline int8_t get_i8(const uint8_t* p) { return static_cast<int8_t>(p[0]); }
inline float get_f32(const uint8_t* p) {
  const uint32_t bits = get_u32(p);
  float v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

// ---- CRC tables: T[k][b] = the register b << 24 after 8 (k + 1) zero bits (slice-by-4) ---------
constexpr uint32_t kCrcPoly = 0x04C11DB7u;

struct CrcTables {
  uint32_t t[4][256];
};

constexpr CrcTables make_crc_tables() {
  CrcTables tables{};
  for (uint32_t b = 0; b < 256; ++b) {
    uint32_t r = b << 24;
    for (int k = 0; k < 4; ++k) {
      for (int bit = 0; bit < 8; ++bit) r = (r & 0x80000000u) ? (r << 1) ^ kCrcPoly : (r << 1);
      tables.t[k][b] = r;
    }
  }
  return tables;
}

constexpr CrcTables kCrc = make_crc_tables();

// Wire layout (docs/go1-protocol.md §5, §7).
constexpr std::size_t kCmdMotorOffset = 22, kCmdMotorBytes = 27;  // after the 22-byte header
constexpr std::size_t kCmdBmsOffset = 562, kCmdRemoteOffset = 566, kCmdReserveOffset = 606;
constexpr std::size_t kCmdCrcOffset = 610;
constexpr std::size_t kStateImuOffset = 22, kStateMotorOffset = 75, kStateMotorBytes = 32;
constexpr std::size_t kStateBmsOffset = 715, kStateFootForceOffset = 739;
constexpr std::size_t kStateFootForceEstOffset = 747, kStateTickOffset = 755;
static_assert(kStateFootForceOffset + 8 == kStateFootForceEstOffset, "LowState layout: put_foot_forces");
constexpr std::size_t kStateRemoteOffset = 759, kStateReserveOffset = 799, kStateCrcOffset = 803;
static_assert(kCmdMotorOffset + kWireMotors * kCmdMotorBytes == kCmdBmsOffset, "LowCmd layout");
static_assert(kCmdCrcOffset + 4 == kLowCmdLength, "LowCmd layout");
static_assert(kStateMotorOffset + kWireMotors * kStateMotorBytes == kStateBmsOffset, "LowState layout");
static_assert(kStateCrcOffset + 4 == kLowStateLength, "LowState layout");

// A gain or torque clamped into [lo, hi] (NaN -> 0), counting a clamp; then the SDK's
// trunc(value * scale) in float (docs/go1-protocol.md §6.1). In range, the product is within the
// int16 counts, so the SDK's low-16-bit store keeps it whole.
inline int16_t clamped_counts(float value, float lo, float hi, float scale, uint64_t& count) {
  float v = value;
  if (std::isnan(v)) {
    v = 0.0f;
    ++count;
  } else if (v < lo) {
    v = lo;
    ++count;
  } else if (v > hi) {
    v = hi;
    ++count;
  }
  const float product = v * scale;  // float, as the SDK's refineCmd
  return static_cast<int16_t>(static_cast<int32_t>(product));
}

// A float to a saturated int16 (trunc toward zero, NaN -> 0): LowState fields the emulator fills.
inline int16_t saturated_i16(float v) {
  if (std::isnan(v)) return 0;
  if (v <= -32768.0f) return -32768;
  if (v >= 32767.0f) return 32767;
  return static_cast<int16_t>(v);
}

void put_header(uint8_t* p, const std::array<uint8_t, 2>& head, uint8_t levelFlag, uint8_t frameReserve,
                const std::array<uint32_t, 2>& SN, const std::array<uint32_t, 2>& version,
                uint16_t bandWidth) {
  put_u8(p + 0, head[0]);
  put_u8(p + 1, head[1]);
  put_u8(p + 2, levelFlag);
  put_u8(p + 3, frameReserve);
  put_u32(p + 4, SN[0]);
  put_u32(p + 8, SN[1]);
  put_u32(p + 12, version[0]);
  put_u32(p + 16, version[1]);
  put_u16(p + 20, bandWidth);
}

template <typename Msg>
void get_header(const uint8_t* p, Msg& m) {
  m.head = {p[0], p[1]};
  m.levelFlag = p[2];
  m.frameReserve = p[3];
  m.SN = {get_u32(p + 4), get_u32(p + 8)};
  m.version = {get_u32(p + 12), get_u32(p + 16)};
  m.bandWidth = get_u16(p + 20);
}

// docs/go1-protocol.md §8: head, level, then the CRC.
WireStatus check_identity(const uint8_t* data, std::size_t length, std::size_t wire_length,
                          uint8_t level = kLowLevel) {
  if (data == nullptr || length < wire_length) return WireStatus::Short;
  if (data[0] != kWireHead0 || data[1] != kWireHead1) return WireStatus::BadHead;
  if (data[2] != level) return WireStatus::BadLevel;
  return WireStatus::Ok;
}

// The IMU block (53 bytes), the same in LowState and HighState.
void put_imu(uint8_t* p, const Go1Imu& imu) {
  for (int k = 0; k < 4; ++k) put_f32(p + 4 * k, imu.quaternion[k]);
  for (int k = 0; k < 3; ++k) put_f32(p + 16 + 4 * k, imu.gyroscope[k]);
  for (int k = 0; k < 3; ++k) put_f32(p + 28 + 4 * k, imu.accelerometer[k]);
  for (int k = 0; k < 3; ++k) put_f32(p + 40 + 4 * k, imu.rpy[k]);
  put_i8(p + 52, imu.temperature);
}

void get_imu(const uint8_t* p, Go1Imu& imu) {
  for (int k = 0; k < 4; ++k) imu.quaternion[k] = get_f32(p + 4 * k);
  for (int k = 0; k < 3; ++k) imu.gyroscope[k] = get_f32(p + 16 + 4 * k);
  for (int k = 0; k < 3; ++k) imu.accelerometer[k] = get_f32(p + 28 + 4 * k);
  for (int k = 0; k < 3; ++k) imu.rpy[k] = get_f32(p + 40 + 4 * k);
  imu.temperature = get_i8(p + 52);
}

// The BMS's first 14 bytes, the same in LowState and HighState (cell_vol follows: 10 x uint8 of
// 32 mV in LowState, 10 x uint16 mV in HighState).
void put_bms_head(uint8_t* p, const Go1Bms& b) {
  put_u8(p + 0, b.version_h);
  put_u8(p + 1, b.version_l);
  put_u8(p + 2, b.bms_status);
  put_u8(p + 3, b.SOC);
  put_i32(p + 4, b.current);
  put_u16(p + 8, b.cycle);
  put_i8(p + 10, b.BQ_NTC[0]);
  put_i8(p + 11, b.BQ_NTC[1]);
  put_i8(p + 12, b.MCU_NTC[0]);
  put_i8(p + 13, b.MCU_NTC[1]);
}

void get_bms_head(const uint8_t* p, Go1Bms& b) {
  b.version_h = p[0];
  b.version_l = p[1];
  b.bms_status = p[2];
  b.SOC = p[3];
  b.current = get_i32(p + 4);
  b.cycle = get_u16(p + 8);
  b.BQ_NTC = {get_i8(p + 10), get_i8(p + 11)};
  b.MCU_NTC = {get_i8(p + 12), get_i8(p + 13)};
}

// footForce then footForceEst, 4 x int16 each, consecutive in both states.
template <typename State>
void put_foot_forces(uint8_t* p, const State& state) {
  for (int k = 0; k < 4; ++k) put_i16(p + 2 * k, state.footForce[k]);
  for (int k = 0; k < 4; ++k) put_i16(p + 8 + 2 * k, state.footForceEst[k]);
}

template <typename State>
void get_foot_forces(const uint8_t* p, State& state) {
  for (int k = 0; k < 4; ++k) state.footForce[k] = get_i16(p + 2 * k);
  for (int k = 0; k < 4; ++k) state.footForceEst[k] = get_i16(p + 8 + 2 * k);
}

}  // namespace

// ---- CRC (docs/go1-protocol.md §4.2) ----------------------------------------------------------
uint32_t go1_crc32(const uint8_t* data, std::size_t words) {
  // Per little-endian word: XOR it into the register, then 32 zero bits through the polynomial,
  // a byte at a time from the tables (equal to the SDK's bit loop, tests/cpp/test_go1_wire.cpp).
  uint32_t r = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < words; ++i) {
    r ^= get_u32(data + 4 * i);
    r = kCrc.t[3][r >> 24] ^ kCrc.t[2][(r >> 16) & 0xFFu] ^ kCrc.t[1][(r >> 8) & 0xFFu] ^
        kCrc.t[0][r & 0xFFu];
  }
  return r;
}

uint32_t go1_packet_crc(const uint8_t* packet, std::size_t length) {
  return go1_crc32(packet, length < 4 ? 0 : length / 4 - 1);
}

// docs/go1-protocol.md §4.3
uint32_t go1_encrypt_crc(uint32_t crc) {
  const uint32_t v = crc ^ 0xEDCAB9DEu;
  return (v >> 8) | (v << 24);
}

uint32_t go1_decrypt_crc(uint32_t stored) { return ((stored << 8) | (stored >> 24)) ^ 0xEDCAB9DEu; }

bool count_received(WireStatus s, LinkHealth& health) {
  switch (s) {
    case WireStatus::Ok: ++health.valid; return true;
    case WireStatus::BadCrc: ++health.crc_errors; return false;
    case WireStatus::Short: ++health.short_packets; return false;
    case WireStatus::BadHead:
    case WireStatus::BadLevel: break;
  }
  ++health.bad_packets;
  return false;
}

const char* wire_status_name(WireStatus s) {
  switch (s) {
    case WireStatus::Ok: return "ok";
    case WireStatus::Short: return "short";
    case WireStatus::BadHead: return "bad_head";
    case WireStatus::BadLevel: return "bad_level";
    case WireStatus::BadCrc: return "bad_crc";
  }
  return "unknown";
}

// ---- LowCmd (docs/go1-protocol.md §5) ---------------------------------------------------------
std::size_t encode_low_cmd(const Go1LowCmd& cmd, uint8_t* out, WireClamps* clamps, bool encrypted_crc) {
  WireClamps local;
  WireClamps& c = clamps != nullptr ? *clamps : local;
  put_header(out, cmd.head, cmd.levelFlag, cmd.frameReserve, cmd.SN, cmd.version, cmd.bandWidth);
  for (int i = 0; i < kWireMotors; ++i) {
    const Go1MotorCmd& m = cmd.motorCmd[i];
    uint8_t* p = out + kCmdMotorOffset + kCmdMotorBytes * i;
    put_u8(p + 0, m.mode);
    put_f32(p + 1, m.q);
    put_f32(p + 5, m.dq);
    put_i16(p + 9, clamped_counts(m.tau, kWireTauMin, kWireTauMax, kWireTauScale, c.tau));
    put_i16(p + 11, clamped_counts(m.Kp, 0.0f, kWireKpMax, kWireKpScale, c.kp));
    put_i16(p + 13, clamped_counts(m.Kd, 0.0f, kWireKdMax, kWireKdScale, c.kd));
    put_u32(p + 15, m.reserve[0]);
    put_u32(p + 19, m.reserve[1]);
    put_u32(p + 23, m.reserve[2]);
  }
  // 0xA5 in bms.off switches the battery off (docs/go1-protocol.md §5): never sent.
  put_u8(out + kCmdBmsOffset, cmd.bms_off == 0xA5 ? 0 : cmd.bms_off);
  std::memcpy(out + kCmdBmsOffset + 1, cmd.bms_reserve.data(), cmd.bms_reserve.size());
  std::memcpy(out + kCmdRemoteOffset, cmd.wirelessRemote.data(), cmd.wirelessRemote.size());
  put_u32(out + kCmdReserveOffset, cmd.reserve);
  const uint32_t crc = go1_packet_crc(out, kLowCmdLength);
  put_u32(out + kCmdCrcOffset, encrypted_crc ? go1_encrypt_crc(crc) : crc);
  return kLowCmdLength;
}

WireStatus decode_low_cmd(const uint8_t* data, std::size_t length, Go1LowCmd& cmd) {
  const WireStatus identity = check_identity(data, length, kLowCmdLength);
  if (identity != WireStatus::Ok) return identity;
  const uint32_t crc = go1_packet_crc(data, kLowCmdLength);
  const uint32_t stored = get_u32(data + kCmdCrcOffset);
  if (stored != crc && stored != go1_encrypt_crc(crc)) return WireStatus::BadCrc;
  get_header(data, cmd);
  for (int i = 0; i < kWireMotors; ++i) {
    Go1MotorCmd& m = cmd.motorCmd[i];
    const uint8_t* p = data + kCmdMotorOffset + kCmdMotorBytes * i;
    m.mode = p[0];
    m.q = get_f32(p + 1);
    m.dq = get_f32(p + 5);
    m.tau = get_i16(p + 9) / kWireTauScale;
    m.Kp = get_i16(p + 11) / kWireKpScale;  // signed: docs/go1-protocol.md §6.2
    m.Kd = get_i16(p + 13) / kWireKdScale;
    m.reserve = {get_u32(p + 15), get_u32(p + 19), get_u32(p + 23)};
  }
  cmd.bms_off = data[kCmdBmsOffset];
  std::memcpy(cmd.bms_reserve.data(), data + kCmdBmsOffset + 1, cmd.bms_reserve.size());
  std::memcpy(cmd.wirelessRemote.data(), data + kCmdRemoteOffset, cmd.wirelessRemote.size());
  cmd.reserve = get_u32(data + kCmdReserveOffset);
  return WireStatus::Ok;
}

// ---- LowState (docs/go1-protocol.md §7) -------------------------------------------------------
std::size_t encode_low_state(const Go1LowState& state, uint8_t* out) {
  put_header(out, state.head, state.levelFlag, state.frameReserve, state.SN, state.version, state.bandWidth);
  put_imu(out + kStateImuOffset, state.imu);
  for (int i = 0; i < kWireMotors; ++i) {
    const Go1MotorState& m = state.motorState[i];
    uint8_t* s = out + kStateMotorOffset + kStateMotorBytes * i;
    put_u8(s + 0, m.mode);
    put_f32(s + 1, m.q);
    put_f32(s + 5, m.dq);
    put_i16(s + 9, saturated_i16(m.ddq));
    put_i16(s + 11, saturated_i16(m.tauEst * kWireTauScale));
    put_f32(s + 13, m.q_raw);
    put_f32(s + 17, m.dq_raw);
    put_i16(s + 21, saturated_i16(m.ddq_raw));
    put_i8(s + 23, m.temperature);
    put_u32(s + 24, m.reserve[0]);
    put_u32(s + 28, m.reserve[1]);
  }
  put_bms_head(out + kStateBmsOffset, state.bms);
  for (int k = 0; k < 10; ++k)
    put_u8(out + kStateBmsOffset + 14 + k,
           static_cast<uint8_t>(std::min<int>(state.bms.cell_vol[k] / 32, 255)));
  put_foot_forces(out + kStateFootForceOffset, state);
  put_u32(out + kStateTickOffset, state.tick);
  std::memcpy(out + kStateRemoteOffset, state.wirelessRemote.data(), state.wirelessRemote.size());
  put_u32(out + kStateReserveOffset, state.reserve);
  put_u32(out + kStateCrcOffset, go1_packet_crc(out, kLowStateLength));  // plain
  return kLowStateLength;
}

WireStatus decode_low_state(const uint8_t* data, std::size_t length, Go1LowState& state) {
  const WireStatus identity = check_identity(data, length, kLowStateLength);
  if (identity != WireStatus::Ok) return identity;
  // The first 807 bytes only (a longer, padded datagram: docs/go1-protocol.md §3.1); plain CRC.
  if (get_u32(data + kStateCrcOffset) != go1_packet_crc(data, kLowStateLength)) return WireStatus::BadCrc;
  get_header(data, state);
  get_imu(data + kStateImuOffset, state.imu);
  for (int i = 0; i < kWireMotors; ++i) {
    Go1MotorState& m = state.motorState[i];
    const uint8_t* s = data + kStateMotorOffset + kStateMotorBytes * i;
    m.mode = s[0];
    m.q = get_f32(s + 1);
    m.dq = get_f32(s + 5);
    m.ddq = get_i16(s + 9);  // unscaled
    m.tauEst = get_i16(s + 11) / kWireTauScale;
    m.q_raw = get_f32(s + 13);
    m.dq_raw = get_f32(s + 17);
    m.ddq_raw = get_i16(s + 21);
    m.temperature = get_i8(s + 23);
    m.reserve = {get_u32(s + 24), get_u32(s + 28)};
  }
  get_bms_head(data + kStateBmsOffset, state.bms);
  for (int k = 0; k < 10; ++k)
    state.bms.cell_vol[k] = static_cast<uint16_t>(data[kStateBmsOffset + 14 + k] * 32);  // mV
  get_foot_forces(data + kStateFootForceOffset, state);
  state.tick = get_u32(data + kStateTickOffset);
  std::memcpy(state.wirelessRemote.data(), data + kStateRemoteOffset, state.wirelessRemote.size());
  state.reserve = get_u32(data + kStateReserveOffset);
  return WireStatus::Ok;
}

// ---- HighCmd / HighState (docs/go1-protocol.md §9) ------------------------------------------------
namespace {
constexpr std::size_t kHighCmdCrcOffset = 125;
constexpr std::size_t kHsImu = 22, kHsMotor = 75, kHsMotorBytes = 38, kHsBms = 835, kHsFootForce = 869;
constexpr std::size_t kHsFootForceEst = 877, kHsMode = 885, kHsProgress = 886, kHsGait = 890;
constexpr std::size_t kHsFootRaise = 891, kHsPosition = 895, kHsBodyHeight = 907, kHsVelocity = 911;
constexpr std::size_t kHsYawSpeed = 923, kHsRange = 927, kHsFootPos = 943, kHsFootSpeed = 991;
constexpr std::size_t kHsRemote = 1039, kHsReserve = 1079, kHsCrc = 1083;
static_assert(kHsMotor + kWireMotors * kHsMotorBytes == kHsBms, "HighState layout");
static_assert(kHsBms + 34 == kHsFootForce, "HighState layout");
static_assert(kHsFootForce + 8 == kHsFootForceEst, "HighState layout: put_foot_forces");
static_assert(kHsCrc + 4 == kHighStateLength, "HighState layout");
static_assert(kHighCmdCrcOffset + 4 == kHighCmdLength, "HighCmd layout");

template <std::size_t N>
void put_f32s(uint8_t* p, const std::array<float, N>& v) {
  for (std::size_t k = 0; k < N; ++k) put_f32(p + 4 * k, v[k]);
}
template <std::size_t N>
void get_f32s(const uint8_t* p, std::array<float, N>& v) {
  for (std::size_t k = 0; k < N; ++k) v[k] = get_f32(p + 4 * k);
}
}  // namespace

const char* go1_high_mode_name(uint8_t mode) {
  switch (static_cast<Go1HighMode>(mode)) {
    case Go1HighMode::Idle: return "idle";
    case Go1HighMode::ForceStand: return "force_stand";
    case Go1HighMode::VelocityWalk: return "velocity_walk";
    case Go1HighMode::PositionWalk: return "position_walk";
    case Go1HighMode::Path: return "path";
    case Go1HighMode::StandDown: return "stand_down";
    case Go1HighMode::StandUp: return "stand_up";
    case Go1HighMode::Damping: return "damping";
    case Go1HighMode::RecoveryStand: return "recovery_stand";
  }
  return "unknown";
}

std::size_t encode_high_cmd(const Go1HighCmd& cmd, uint8_t* out) {
  put_header(out, cmd.head, cmd.levelFlag, cmd.frameReserve, cmd.SN, cmd.version, cmd.bandWidth);
  put_u8(out + 22, cmd.mode);
  put_u8(out + 23, cmd.gaitType);
  put_u8(out + 24, cmd.speedLevel);
  put_f32(out + 25, cmd.footRaiseHeight);
  put_f32(out + 29, cmd.bodyHeight);
  put_f32s(out + 33, cmd.position);
  put_f32s(out + 41, cmd.euler);
  put_f32s(out + 53, cmd.velocity);
  put_f32(out + 61, cmd.yawSpeed);
  put_u8(out + 65, cmd.bms_off == 0xA5 ? 0 : cmd.bms_off);  // 0xA5 switches the battery off
  std::memcpy(out + 66, cmd.bms_reserve.data(), 3);
  for (int k = 0; k < 4; ++k) std::memcpy(out + 69 + 3 * k, cmd.led[k].data(), 3);
  std::memcpy(out + 81, cmd.wirelessRemote.data(), cmd.wirelessRemote.size());
  put_u32(out + 121, cmd.reserve);
  put_u32(out + kHighCmdCrcOffset, go1_packet_crc(out, kHighCmdLength));  // plain, as SetSend(HighCmd&)
  return kHighCmdLength;
}

WireStatus decode_high_cmd(const uint8_t* data, std::size_t length, Go1HighCmd& cmd) {
  const WireStatus identity = check_identity(data, length, kHighCmdLength, kHighLevel);
  if (identity != WireStatus::Ok) return identity;
  const uint32_t crc = go1_packet_crc(data, kHighCmdLength);
  const uint32_t stored = get_u32(data + kHighCmdCrcOffset);
  if (stored != crc && stored != go1_encrypt_crc(crc)) return WireStatus::BadCrc;
  get_header(data, cmd);
  cmd.mode = data[22];
  cmd.gaitType = data[23];
  cmd.speedLevel = data[24];
  cmd.footRaiseHeight = get_f32(data + 25);
  cmd.bodyHeight = get_f32(data + 29);
  get_f32s(data + 33, cmd.position);
  get_f32s(data + 41, cmd.euler);
  get_f32s(data + 53, cmd.velocity);
  cmd.yawSpeed = get_f32(data + 61);
  cmd.bms_off = data[65];
  std::memcpy(cmd.bms_reserve.data(), data + 66, 3);
  for (int k = 0; k < 4; ++k) std::memcpy(cmd.led[k].data(), data + 69 + 3 * k, 3);
  std::memcpy(cmd.wirelessRemote.data(), data + 81, cmd.wirelessRemote.size());
  cmd.reserve = get_u32(data + 121);
  return WireStatus::Ok;
}

std::size_t encode_high_state(const Go1HighState& state, uint8_t* out) {
  put_header(out, state.head, state.levelFlag, state.frameReserve, state.SN, state.version, state.bandWidth);
  put_imu(out + kHsImu, state.imu);
  for (int i = 0; i < kWireMotors; ++i) {
    const Go1MotorState& m = state.motorState[i];
    uint8_t* s = out + kHsMotor + kHsMotorBytes * i;
    put_u8(s + 0, m.mode);
    put_f32(s + 1, m.q);
    put_f32(s + 5, m.dq);
    put_f32(s + 9, m.ddq);
    put_f32(s + 13, m.tauEst);
    put_f32(s + 17, m.q_raw);
    put_f32(s + 21, m.dq_raw);
    put_f32(s + 25, m.ddq_raw);
    put_i8(s + 29, m.temperature);
    put_u32(s + 30, m.reserve[0]);
    put_u32(s + 34, m.reserve[1]);
  }
  put_bms_head(out + kHsBms, state.bms);
  for (int k = 0; k < 10; ++k) put_u16(out + kHsBms + 14 + 2 * k, state.bms.cell_vol[k]);
  put_foot_forces(out + kHsFootForce, state);
  put_u8(out + kHsMode, state.mode);
  put_f32(out + kHsProgress, state.progress);
  put_u8(out + kHsGait, state.gaitType);
  put_f32(out + kHsFootRaise, state.footRaiseHeight);
  put_f32s(out + kHsPosition, state.position);
  put_f32(out + kHsBodyHeight, state.bodyHeight);
  put_f32s(out + kHsVelocity, state.velocity);
  put_f32(out + kHsYawSpeed, state.yawSpeed);
  put_f32s(out + kHsRange, state.rangeObstacle);
  for (int k = 0; k < 4; ++k) put_f32s(out + kHsFootPos + 12 * k, state.footPosition2Body[k]);
  for (int k = 0; k < 4; ++k) put_f32s(out + kHsFootSpeed + 12 * k, state.footSpeed2Body[k]);
  std::memcpy(out + kHsRemote, state.wirelessRemote.data(), state.wirelessRemote.size());
  put_u32(out + kHsReserve, state.reserve);
  put_u32(out + kHsCrc, go1_encrypt_crc(go1_packet_crc(out, kHighStateLength)));  // "encrypted"
  return kHighStateLength;
}

WireStatus decode_high_state(const uint8_t* data, std::size_t length, Go1HighState& state) {
  const WireStatus identity = check_identity(data, length, kHighStateLength, kHighLevel);
  if (identity != WireStatus::Ok) return identity;
  if (go1_decrypt_crc(get_u32(data + kHsCrc)) != go1_packet_crc(data, kHighStateLength))
    return WireStatus::BadCrc;
  get_header(data, state);
  get_imu(data + kHsImu, state.imu);
  for (int i = 0; i < kWireMotors; ++i) {
    Go1MotorState& m = state.motorState[i];
    const uint8_t* s = data + kHsMotor + kHsMotorBytes * i;
    m.mode = s[0];
    m.q = get_f32(s + 1);
    m.dq = get_f32(s + 5);
    m.ddq = get_f32(s + 9);
    m.tauEst = get_f32(s + 13);
    m.q_raw = get_f32(s + 17);
    m.dq_raw = get_f32(s + 21);
    m.ddq_raw = get_f32(s + 25);
    m.temperature = get_i8(s + 29);
    m.reserve = {get_u32(s + 30), get_u32(s + 34)};
  }
  get_bms_head(data + kHsBms, state.bms);
  for (int k = 0; k < 10; ++k) state.bms.cell_vol[k] = get_u16(data + kHsBms + 14 + 2 * k);
  get_foot_forces(data + kHsFootForce, state);
  state.mode = data[kHsMode];
  state.progress = get_f32(data + kHsProgress);
  state.gaitType = data[kHsGait];
  state.footRaiseHeight = get_f32(data + kHsFootRaise);
  get_f32s(data + kHsPosition, state.position);
  state.bodyHeight = get_f32(data + kHsBodyHeight);
  get_f32s(data + kHsVelocity, state.velocity);
  state.yawSpeed = get_f32(data + kHsYawSpeed);
  get_f32s(data + kHsRange, state.rangeObstacle);
  for (int k = 0; k < 4; ++k) get_f32s(data + kHsFootPos + 12 * k, state.footPosition2Body[k]);
  for (int k = 0; k < 4; ++k) get_f32s(data + kHsFootSpeed + 12 * k, state.footSpeed2Body[k]);
  std::memcpy(state.wirelessRemote.data(), data + kHsRemote, state.wirelessRemote.size());
  state.reserve = get_u32(data + kHsReserve);
  return WireStatus::Ok;
}

}  // namespace quadctl
