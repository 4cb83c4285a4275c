// libFuzzer target: the Go1 wire codec (backends/go1/go1_wire.hpp) on the bytes. The first byte is
// for the harness: bit 0 set, the LowCmd CRC of the datagram (the rest of the bytes) is made right
// before decoding (bit 2: in the "encrypted" form), bit 1 set, the LowState CRC; bit 3 the HighCmd
// CRC (bit 5: encrypted), bit 4 the HighState CRC (encrypted, the only form its decoder takes); so
// that mutations of a valid packet get past the CRC to the fields (a random byte string never does).
//   1. decode_low_state and decode_low_cmd of the bytes as a datagram. An Ok LowState re-encodes
//      to the same 807 bytes and decodes to the same fields; an Ok LowCmd re-encodes (plain CRC)
//      and decodes to the same fields, except what the encoder refuses to send: negative Kp / Kd
//      (clamped to 0 and counted) and bms_off = 0xA5 (sent as 0). A status other than Ok leaves
//      the LowState untouched.
//   2. decode_high_state and decode_high_cmd of the same bytes: an Ok HighState re-encodes to the
//      same 1087 bytes (it accepts only the encrypted CRC, which the encoder writes) and decodes
//      to the same fields; an Ok HighCmd re-encodes (plain CRC) to the same bytes but for the CRC
//      form and bms_off = 0xA5 (sent as 0), and decodes to the same fields; a status other than
//      Ok leaves the message untouched. decode(encode(decode(x))) == decode(x) throughout.
//   3. The bytes as the fields of a LowCmd (any float: NaN, infinities, out of range): the
//      encoder's output decodes Ok, q and dq bit for bit, tau / Kp / Kd finite, within the wire's
//      range and equal to the encoder's clamp and truncation, the clamps counted. The same bytes
//      as the fields of a HighCmd and a HighState (any float): they decode to exactly those fields.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "backends/go1/go1_wire.hpp"
#include "fuzz_check.hpp"

namespace {

using namespace quadctl;
using fuzz::same_bits;

// Reads the input as a stream of field values; zeros once it runs out.
class Fields {
 public:
  Fields(const uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  template <typename T>
  T next() {
    uint8_t b[sizeof(T)] = {};
    for (std::size_t i = 0; i < sizeof(T) && pos_ < size_; ++i) b[i] = data_[pos_++];
    T v;
    std::memcpy(&v, b, sizeof v);
    return v;
  }

 private:
  const uint8_t* data_;
  std::size_t size_, pos_ = 0;
};

bool same_fields(const Go1LowState& a, const Go1LowState& b) {
  // Field by field (the struct has padding).
  if (a.head != b.head || a.levelFlag != b.levelFlag || a.frameReserve != b.frameReserve || a.SN != b.SN ||
      a.version != b.version || a.bandWidth != b.bandWidth)
    return false;
  if (!same_bits(a.imu.quaternion, b.imu.quaternion) || !same_bits(a.imu.gyroscope, b.imu.gyroscope) ||
      !same_bits(a.imu.accelerometer, b.imu.accelerometer) || !same_bits(a.imu.rpy, b.imu.rpy) ||
      a.imu.temperature != b.imu.temperature)
    return false;
  for (int i = 0; i < kWireMotors; ++i) {
    const Go1MotorState &x = a.motorState[i], &y = b.motorState[i];
    if (x.mode != y.mode || !same_bits(x.q, y.q) || !same_bits(x.dq, y.dq) || !same_bits(x.ddq, y.ddq) ||
        !same_bits(x.tauEst, y.tauEst) || !same_bits(x.q_raw, y.q_raw) || !same_bits(x.dq_raw, y.dq_raw) ||
        !same_bits(x.ddq_raw, y.ddq_raw) || x.temperature != y.temperature || x.reserve != y.reserve)
      return false;
  }
  const Go1Bms &p = a.bms, &q = b.bms;
  if (p.version_h != q.version_h || p.version_l != q.version_l || p.bms_status != q.bms_status ||
      p.SOC != q.SOC || p.current != q.current || p.cycle != q.cycle || p.BQ_NTC != q.BQ_NTC ||
      p.MCU_NTC != q.MCU_NTC || p.cell_vol != q.cell_vol)
    return false;
  return a.footForce == b.footForce && a.footForceEst == b.footForceEst && a.tick == b.tick &&
         a.wirelessRemote == b.wirelessRemote && a.reserve == b.reserve;
}

bool same_imu(const Go1Imu& a, const Go1Imu& b) {
  return same_bits(a.quaternion, b.quaternion) && same_bits(a.gyroscope, b.gyroscope) &&
         same_bits(a.accelerometer, b.accelerometer) && same_bits(a.rpy, b.rpy) &&
         a.temperature == b.temperature;
}

bool same_fields(const Go1HighState& a, const Go1HighState& b) {
  if (a.head != b.head || a.levelFlag != b.levelFlag || a.frameReserve != b.frameReserve || a.SN != b.SN ||
      a.version != b.version || a.bandWidth != b.bandWidth || !same_imu(a.imu, b.imu))
    return false;
  for (int i = 0; i < kWireMotors; ++i) {
    const Go1MotorState &x = a.motorState[i], &y = b.motorState[i];
    if (x.mode != y.mode || !same_bits(x.q, y.q) || !same_bits(x.dq, y.dq) || !same_bits(x.ddq, y.ddq) ||
        !same_bits(x.tauEst, y.tauEst) || !same_bits(x.q_raw, y.q_raw) || !same_bits(x.dq_raw, y.dq_raw) ||
        !same_bits(x.ddq_raw, y.ddq_raw) || x.temperature != y.temperature || x.reserve != y.reserve)
      return false;
  }
  const Go1Bms &p = a.bms, &q = b.bms;
  if (p.version_h != q.version_h || p.version_l != q.version_l || p.bms_status != q.bms_status ||
      p.SOC != q.SOC || p.current != q.current || p.cycle != q.cycle || p.BQ_NTC != q.BQ_NTC ||
      p.MCU_NTC != q.MCU_NTC || p.cell_vol != q.cell_vol)
    return false;
  return a.footForce == b.footForce && a.footForceEst == b.footForceEst && a.mode == b.mode &&
         same_bits(a.progress, b.progress) && a.gaitType == b.gaitType &&
         same_bits(a.footRaiseHeight, b.footRaiseHeight) && same_bits(a.position, b.position) &&
         same_bits(a.bodyHeight, b.bodyHeight) && same_bits(a.velocity, b.velocity) &&
         same_bits(a.yawSpeed, b.yawSpeed) && same_bits(a.rangeObstacle, b.rangeObstacle) &&
         same_bits(a.footPosition2Body, b.footPosition2Body) &&
         same_bits(a.footSpeed2Body, b.footSpeed2Body) && a.wirelessRemote == b.wirelessRemote &&
         a.reserve == b.reserve;
}

// All but bms_off, which the encoder may refuse.
bool same_fields_but_bms_off(const Go1HighCmd& a, const Go1HighCmd& b) {
  return a.head == b.head && a.levelFlag == b.levelFlag && a.frameReserve == b.frameReserve && a.SN == b.SN &&
         a.version == b.version && a.bandWidth == b.bandWidth && a.mode == b.mode &&
         a.gaitType == b.gaitType && a.speedLevel == b.speedLevel &&
         same_bits(a.footRaiseHeight, b.footRaiseHeight) && same_bits(a.bodyHeight, b.bodyHeight) &&
         same_bits(a.position, b.position) && same_bits(a.euler, b.euler) &&
         same_bits(a.velocity, b.velocity) && same_bits(a.yawSpeed, b.yawSpeed) &&
         a.bms_reserve == b.bms_reserve && a.led == b.led && a.wirelessRemote == b.wirelessRemote &&
         a.reserve == b.reserve;
}

bool same_header(const Go1LowCmd& a, const Go1LowCmd& b) {
  return a.head == b.head && a.levelFlag == b.levelFlag && a.frameReserve == b.frameReserve && a.SN == b.SN &&
         a.version == b.version && a.bandWidth == b.bandWidth && a.bms_reserve == b.bms_reserve &&
         a.wirelessRemote == b.wirelessRemote && a.reserve == b.reserve;
}

// What the encoder sends for a gain or torque: clamped into [lo, hi] (NaN: 0), trunc(v * scale).
float expected_wire_value(float v, float lo, float hi, float scale, bool& clamped) {
  clamped = std::isnan(v) || v < lo || v > hi;
  const float c = std::isnan(v) ? 0.0f : std::clamp(v, lo, hi);
  return static_cast<float>(static_cast<int16_t>(static_cast<int32_t>(c * scale))) / scale;
}

// The datagram with the CRC of a `length`-byte packet made right (when it is long enough).
std::vector<uint8_t> with_crc(const uint8_t* data, std::size_t size, std::size_t length, bool fix,
                              bool encrypt) {
  std::vector<uint8_t> d(data, data + size);
  if (fix && size >= length) {
    const uint32_t crc = go1_packet_crc(d.data(), length);
    const uint32_t v = encrypt ? go1_encrypt_crc(crc) : crc;
    for (int k = 0; k < 4; ++k) d[length - 4 + k] = static_cast<uint8_t>(v >> (8 * k));
  }
  return d;
}

void check_decoders(uint8_t flags, const uint8_t* datagram, std::size_t size) {
  const std::vector<uint8_t> state_bytes = with_crc(datagram, size, kLowStateLength, flags & 2, false);
  const std::vector<uint8_t> cmd_bytes = with_crc(datagram, size, kLowCmdLength, flags & 1, flags & 4);
  // LowState: untouched unless Ok; Ok: the same bytes and fields after a round trip.
  Go1LowState s, untouched;
  const uint8_t* data = state_bytes.data();
  const WireStatus ss = decode_low_state(data, size, s);
  if (ss != WireStatus::Ok) {
    FUZZ_CHECK(same_fields(s, untouched));
  } else {
    FUZZ_CHECK(size >= kLowStateLength);
    uint8_t buf[kLowStateLength];
    FUZZ_CHECK(encode_low_state(s, buf) == kLowStateLength);
    FUZZ_CHECK(std::memcmp(buf, data, kLowStateLength) == 0);
    Go1LowState again;
    FUZZ_CHECK(decode_low_state(buf, kLowStateLength, again) == WireStatus::Ok);
    FUZZ_CHECK(same_fields(s, again));
  }

  data = cmd_bytes.data();
  Go1LowCmd c;
  const WireStatus cs = decode_low_cmd(data, size, c);
  if (cs == WireStatus::Ok) {
    FUZZ_CHECK(size >= kLowCmdLength);
    uint8_t buf[kLowCmdLength];
    WireClamps clamps;
    FUZZ_CHECK(encode_low_cmd(c, buf, &clamps) == kLowCmdLength);
    Go1LowCmd again;
    FUZZ_CHECK(decode_low_cmd(buf, kLowCmdLength, again) == WireStatus::Ok);
    FUZZ_CHECK(same_header(c, again));
    FUZZ_CHECK(again.bms_off == (c.bms_off == 0xA5 ? 0 : c.bms_off));
    uint64_t negative_kp = 0, negative_kd = 0;
    for (int i = 0; i < kWireMotors; ++i) {
      const Go1MotorCmd &m = c.motorCmd[i], &r = again.motorCmd[i];
      FUZZ_CHECK(std::isfinite(m.tau) && std::isfinite(m.Kp) && std::isfinite(m.Kd));  // counts / scale
      FUZZ_CHECK(r.mode == m.mode && same_bits(r.q, m.q) && same_bits(r.dq, m.dq) && r.reserve == m.reserve);
      FUZZ_CHECK(same_bits(r.tau, m.tau));
      negative_kp += m.Kp < 0.0f;
      negative_kd += m.Kd < 0.0f;
      FUZZ_CHECK(m.Kp < 0.0f ? r.Kp == 0.0f : same_bits(r.Kp, m.Kp));
      FUZZ_CHECK(m.Kd < 0.0f ? r.Kd == 0.0f : same_bits(r.Kd, m.Kd));
    }
    FUZZ_CHECK(clamps.tau == 0 && clamps.kp == negative_kp && clamps.kd == negative_kd);
    // The bytes themselves, where nothing was refused: equal but for an encrypted CRC.
    if (clamps.total() == 0 && c.bms_off != 0xA5) {
      FUZZ_CHECK(std::memcmp(buf, data, kLowCmdLength - 4) == 0);
      uint32_t stored, sent;
      std::memcpy(&stored, data + kLowCmdLength - 4, 4);
      std::memcpy(&sent, buf + kLowCmdLength - 4, 4);
      FUZZ_CHECK(stored == sent || stored == go1_encrypt_crc(sent));
    }
  }
}

void check_high_decoders(uint8_t flags, const uint8_t* datagram, std::size_t size) {
  const std::vector<uint8_t> state_bytes = with_crc(datagram, size, kHighStateLength, flags & 16, true);
  const std::vector<uint8_t> cmd_bytes = with_crc(datagram, size, kHighCmdLength, flags & 8, flags & 32);
  Go1HighState s, untouched;
  const uint8_t* data = state_bytes.data();
  const WireStatus ss = decode_high_state(data, size, s);
  if (ss != WireStatus::Ok) {
    FUZZ_CHECK(same_fields(s, untouched));
  } else {
    FUZZ_CHECK(size >= kHighStateLength);
    std::vector<uint8_t> buf(kHighStateLength);
    FUZZ_CHECK(encode_high_state(s, buf.data()) == kHighStateLength);
    FUZZ_CHECK(std::memcmp(buf.data(), data, kHighStateLength) == 0);
    Go1HighState again;
    FUZZ_CHECK(decode_high_state(buf.data(), kHighStateLength, again) == WireStatus::Ok);
    FUZZ_CHECK(same_fields(s, again));
  }

  data = cmd_bytes.data();
  Go1HighCmd c, c_untouched;
  const WireStatus cs = decode_high_cmd(data, size, c);
  if (cs != WireStatus::Ok) {
    FUZZ_CHECK(same_fields_but_bms_off(c, c_untouched) && c.bms_off == c_untouched.bms_off);
    return;
  }
  FUZZ_CHECK(size >= kHighCmdLength);
  uint8_t buf[kHighCmdLength];
  FUZZ_CHECK(encode_high_cmd(c, buf) == kHighCmdLength);
  Go1HighCmd again;
  FUZZ_CHECK(decode_high_cmd(buf, kHighCmdLength, again) == WireStatus::Ok);
  FUZZ_CHECK(same_fields_but_bms_off(c, again));
  FUZZ_CHECK(again.bms_off == (c.bms_off == 0xA5 ? 0 : c.bms_off));
  if (c.bms_off != 0xA5) {  // the bytes: equal but for an encrypted CRC
    FUZZ_CHECK(std::memcmp(buf, data, kHighCmdLength - 4) == 0);
    uint32_t stored, sent;
    std::memcpy(&stored, data + kHighCmdLength - 4, 4);
    std::memcpy(&sent, buf + kHighCmdLength - 4, 4);
    FUZZ_CHECK(stored == sent || stored == go1_encrypt_crc(sent));
  }
}

void check_high_encoders(const uint8_t* data, std::size_t size) {
  Fields in(data, size);
  Go1HighCmd c;
  c.frameReserve = in.next<uint8_t>();
  c.SN = {in.next<uint32_t>(), in.next<uint32_t>()};
  c.mode = in.next<uint8_t>();
  c.gaitType = in.next<uint8_t>();
  c.speedLevel = in.next<uint8_t>();
  c.footRaiseHeight = in.next<float>();
  c.bodyHeight = in.next<float>();
  for (float& v : c.position) v = in.next<float>();
  for (float& v : c.euler) v = in.next<float>();
  for (float& v : c.velocity) v = in.next<float>();
  c.yawSpeed = in.next<float>();
  c.bms_off = in.next<uint8_t>();
  for (auto& led : c.led)
    for (uint8_t& b : led) b = in.next<uint8_t>();
  c.reserve = in.next<uint32_t>();
  uint8_t cbuf[kHighCmdLength];
  FUZZ_CHECK(encode_high_cmd(c, cbuf) == kHighCmdLength);
  FUZZ_CHECK(cbuf[65] != 0xA5);
  Go1HighCmd rc;
  FUZZ_CHECK(decode_high_cmd(cbuf, kHighCmdLength, rc) == WireStatus::Ok);
  FUZZ_CHECK(same_fields_but_bms_off(c, rc) && rc.bms_off == (c.bms_off == 0xA5 ? 0 : c.bms_off));

  Go1HighState s;
  for (float& v : s.imu.quaternion) v = in.next<float>();
  s.imu.temperature = in.next<int8_t>();
  for (Go1MotorState& m : s.motorState) {
    m.mode = in.next<uint8_t>();
    m.q = in.next<float>();
    m.dq = in.next<float>();
    m.ddq = in.next<float>();
    m.tauEst = in.next<float>();
  }
  for (uint16_t& v : s.bms.cell_vol) v = in.next<uint16_t>();
  s.mode = in.next<uint8_t>();
  s.progress = in.next<float>();
  for (float& v : s.position) v = in.next<float>();
  for (float& v : s.velocity) v = in.next<float>();
  for (auto& f : s.footPosition2Body)
    for (float& v : f) v = in.next<float>();
  s.reserve = in.next<uint32_t>();
  std::vector<uint8_t> sbuf(kHighStateLength);
  FUZZ_CHECK(encode_high_state(s, sbuf.data()) == kHighStateLength);
  Go1HighState rs;
  FUZZ_CHECK(decode_high_state(sbuf.data(), kHighStateLength, rs) == WireStatus::Ok);
  FUZZ_CHECK(same_fields(s, rs));
}

void check_encoder(const uint8_t* data, std::size_t size) {
  Fields in(data, size);
  Go1LowCmd c;
  c.head = {in.next<uint8_t>(), in.next<uint8_t>()};  // any head: the decoder checks it
  const bool valid_identity = c.head[0] == kWireHead0 && c.head[1] == kWireHead1;
  c.levelFlag = kLowLevel;
  c.frameReserve = in.next<uint8_t>();
  c.SN = {in.next<uint32_t>(), in.next<uint32_t>()};
  c.bandWidth = in.next<uint16_t>();
  for (Go1MotorCmd& m : c.motorCmd) {
    m.mode = in.next<uint8_t>();
    m.q = in.next<float>();
    m.dq = in.next<float>();
    m.tau = in.next<float>();
    m.Kp = in.next<float>();
    m.Kd = in.next<float>();
  }
  c.bms_off = in.next<uint8_t>();
  const bool encrypted = in.next<uint8_t>() & 1;
  uint8_t buf[kLowCmdLength];
  WireClamps clamps;
  FUZZ_CHECK(encode_low_cmd(c, buf, &clamps, encrypted) == kLowCmdLength);
  Go1LowCmd r;
  const WireStatus st = decode_low_cmd(buf, kLowCmdLength, r);
  if (!valid_identity) {
    FUZZ_CHECK(st == WireStatus::BadHead);
    return;
  }
  FUZZ_CHECK(st == WireStatus::Ok);
  FUZZ_CHECK(same_header(c, r));
  FUZZ_CHECK(r.bms_off != 0xA5 && r.bms_off == (c.bms_off == 0xA5 ? 0 : c.bms_off));
  uint64_t n_tau = 0, n_kp = 0, n_kd = 0;
  for (int i = 0; i < kWireMotors; ++i) {
    const Go1MotorCmd &m = c.motorCmd[i], &d = r.motorCmd[i];
    FUZZ_CHECK(d.mode == m.mode && same_bits(d.q, m.q) && same_bits(d.dq, m.dq));
    bool k;
    FUZZ_CHECK(std::isfinite(d.tau) && d.tau >= kWireTauMin && d.tau <= kWireTauMax);
    FUZZ_CHECK(d.tau == expected_wire_value(m.tau, kWireTauMin, kWireTauMax, kWireTauScale, k));
    n_tau += k;
    FUZZ_CHECK(std::isfinite(d.Kp) && d.Kp >= 0.0f && d.Kp <= kWireKpMax);
    FUZZ_CHECK(d.Kp == expected_wire_value(m.Kp, 0.0f, kWireKpMax, kWireKpScale, k));
    n_kp += k;
    FUZZ_CHECK(std::isfinite(d.Kd) && d.Kd >= 0.0f && d.Kd <= kWireKdMax);
    FUZZ_CHECK(d.Kd == expected_wire_value(m.Kd, 0.0f, kWireKdMax, kWireKdScale, k));
    n_kd += k;
  }
  FUZZ_CHECK(clamps.tau == n_tau && clamps.kp == n_kp && clamps.kd == n_kd);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  check_decoders(data[0], data + 1, size - 1);
  check_high_decoders(data[0], data + 1, size - 1);
  check_encoder(data + 1, size - 1);
  check_high_encoders(data + 1, size - 1);
  return 0;
}
