// The Go1 UDP wire format (unitree_legged_sdk v3.8, go1 branch; docs/go1-protocol.md): at the low
// level the 614-byte LowCmd the PC sends, the 807-byte LowState the robot answers with and the
// quantisation of a motor command on the way; at the high level (Unitree's sport mode) the
// 129-byte HighCmd and the 1087-byte HighState; and their CRC. Our own code, checked byte for byte against
// Unitree's compiled SDK binding in tests/python/test_go1_sdk.py (the SDK is never linked here).
//
// Two levels:
//   - the messages: LowCmd / LowState, the SDK's in-memory fields with the SDK's names and types
//     (float, int16 counts), encoded / decoded to the wire layout with encode_*/decode_*;
//   - the quantisation helpers the MuJoCo backend's --quantize uses (as_received()).
// q and dq travel as float32; tau, Kp and Kd as 16-bit counts of 1/256 N m, 1/32 N m/rad and
// 1/16 N m s/rad, the SDK's float product truncated toward zero. The real wire keeps only the low
// 16 bits (-128.5 N m would arrive as +127.5 N m), so encode_low_cmd() clamps tau, Kp and Kd to
// the representable range first and counts every clamp (WireClamps).
//
// Nothing here allocates, throws or does I/O: the control thread encodes and decodes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "robot/robot_io.hpp"

namespace quadctl {

// ---- quantisation ---------------------------------------------------------------------------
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

// ---- packet identity ------------------------------------------------------------------------
constexpr std::size_t kLowCmdLength = 614;    // wire bytes (the SDK's in-memory struct is 734)
constexpr std::size_t kLowStateLength = 807;  // wire bytes (in memory 937); longer datagrams are
                                              // accepted and their first 807 bytes parsed
constexpr uint8_t kWireHead0 = 0xFE, kWireHead1 = 0xEF;
constexpr uint8_t kLowLevel = 0xFF;   // levelFlag of LowCmd / LowState
constexpr uint8_t kHighLevel = 0xEE;  // levelFlag of HighCmd / HighState
constexpr int kWireMotors = 20;       // motor slots on the wire; the Go1 uses 0..11 (kNumJoints)

// Motor modes (MotorCmd.mode / MotorState.mode).
constexpr uint8_t kMotorServo = 0x0A;     // the motor runs tau_ff + Kp (q - q_m) + Kd (dq - dq_m)
constexpr uint8_t kMotorDamping = 0x00;   // the motor's own damping
constexpr uint8_t kMotorOverheat = 0x08;  // state only: the motor is protecting itself

// The SDK's stop sentinels as float32 (kPosStopF / kVelStopF of robot_io.hpp, exact in float).
constexpr float kPosStopF32 = 2.146e9f;
constexpr float kVelStopF32 = 16000.0f;

// The representable range of tau, Kp and Kd: int16 counts. Kp and Kd are kept non-negative and
// below 2^15 counts so that the robot reads them the same whether it takes the field as signed or
// unsigned (which it does is not documented).
constexpr float kWireTauMin = -32768.0f / kWireTauScale;  // -128 N m
constexpr float kWireTauMax = 32767.0f / kWireTauScale;   // 127.996 N m
constexpr float kWireKpMax = 32767.0f / kWireKpScale;     // 1023.97 N m/rad
constexpr float kWireKdMax = 32767.0f / kWireKdScale;     // 2047.94 N m s/rad

// ---- CRC (docs/go1-protocol.md §7) -----------------------------------------------------------
// The SDK's CRC-32 (the STM32 CRC unit: polynomial 0x04C11DB7, register 0xFFFFFFFF, no
// reflection, no final XOR) over `words` little-endian 32-bit words starting at `data`.
uint32_t go1_crc32(const uint8_t* data, std::size_t words);
// The CRC a packet of `length` bytes carries in its last 4 bytes: over (length / 4 - 1) words.
uint32_t go1_packet_crc(const uint8_t* packet, std::size_t length);
// The "encrypted" form (HighState; optional on LowCmd): rotr8(crc ^ 0xEDCAB9DE), and back.
uint32_t go1_encrypt_crc(uint32_t crc);
uint32_t go1_decrypt_crc(uint32_t stored);

enum class WireStatus : uint8_t {
  Ok = 0,
  Short,     // fewer bytes than the message's wire length
  BadHead,   // head is not FE EF
  BadLevel,  // levelFlag is not the message's (LOWLEVEL 0xFF, HIGHLEVEL 0xEE)
  BadCrc,    // the stored CRC does not match (plain, or encrypted where accepted; HighState:
             // only the encrypted form, as the SDK)
};
const char* wire_status_name(WireStatus s);
// Counts a received datagram's decoding into the link's health (valid, crc_errors, short_packets
// or bad_packets); true when it was valid.
bool count_received(WireStatus s, LinkHealth& health);

// ---- LowCmd ---------------------------------------------------------------------------------
struct Go1MotorCmd {  // the SDK's MotorCmd
  uint8_t mode = kMotorServo;
  float q = kPosStopF32;   // [rad]
  float dq = kVelStopF32;  // [rad/s]
  float tau = 0.0f;        // [N m]
  float Kp = 0.0f;         // [N m/rad]
  float Kd = 0.0f;         // [N m s/rad]
  std::array<uint32_t, 3> reserve{};
};

// The SDK's LowCmd as InitCmdData() leaves a zeroed one: head FE EF, LOWLEVEL, every one of the 20
// slots in servo mode with q = PosStopF, dq = VelStopF and zero tau / Kp / Kd.
struct Go1LowCmd {
  std::array<uint8_t, 2> head{kWireHead0, kWireHead1};
  uint8_t levelFlag = kLowLevel;
  uint8_t frameReserve = 0;
  std::array<uint32_t, 2> SN{};
  std::array<uint32_t, 2> version{};
  uint16_t bandWidth = 0;
  std::array<Go1MotorCmd, kWireMotors> motorCmd{};
  uint8_t bms_off = 0;  // never 0xA5: that switches the battery off (encode_low_cmd refuses it)
  std::array<uint8_t, 3> bms_reserve{};
  std::array<uint8_t, 40> wirelessRemote{};
  uint32_t reserve = 0;
};

// How many fields encode_low_cmd() clamped into the representable range (running totals).
struct WireClamps {
  uint64_t tau = 0, kp = 0, kd = 0;
  uint64_t total() const { return tau + kp + kd; }
};

// The 614 wire bytes of `cmd`, plain CRC (encrypted_crc: the "encrypted" form). tau, Kp, Kd out of
// range (or NaN: clamped to 0) are clamped and counted in `clamps` (may be null). bms_off = 0xA5 is
// sent as 0. Returns kLowCmdLength.
std::size_t encode_low_cmd(const Go1LowCmd& cmd, uint8_t* out, WireClamps* clamps = nullptr,
                           bool encrypted_crc = false);
// The robot's side (the emulator): a received datagram back into a Go1LowCmd with the values the
// motors apply (tau, Kp, Kd as the counts / scale, Kp and Kd read as signed). Accepts the plain or
// the encrypted CRC. Parses the first kLowCmdLength bytes of a longer datagram.
WireStatus decode_low_cmd(const uint8_t* data, std::size_t length, Go1LowCmd& cmd);

// ---- LowState -------------------------------------------------------------------------------
struct Go1Imu {
  std::array<float, 4> quaternion{1.0f, 0.0f, 0.0f, 0.0f};  // w, x, y, z
  std::array<float, 3> gyroscope{};                         // [rad/s] body
  std::array<float, 3> accelerometer{};                     // [m/s^2] body, specific force
  std::array<float, 3> rpy{};                               // [rad]
  int8_t temperature = 0;                                   // [deg C]
};

struct Go1MotorState {  // the SDK's MotorState, values as GetRecv() gives them
  uint8_t mode = kMotorServo;
  float q = 0.0f, dq = 0.0f;
  float ddq = 0.0f;     // int16 on the wire, unscaled (whole rad/s^2)
  float tauEst = 0.0f;  // int16 on the wire, 1/256 N m
  float q_raw = 0.0f, dq_raw = 0.0f;
  float ddq_raw = 0.0f;  // int16, unscaled
  int8_t temperature = 0;
  std::array<uint32_t, 2> reserve{};
};

struct Go1Bms {
  uint8_t version_h = 0, version_l = 0, bms_status = 0, SOC = 0;
  int32_t current = 0;  // [mA]
  uint16_t cycle = 0;
  std::array<int8_t, 2> BQ_NTC{}, MCU_NTC{};
  std::array<uint16_t, 10> cell_vol{};  // [mV]; one byte on the wire, x 32 (so multiples of 32)
};

struct Go1LowState {
  std::array<uint8_t, 2> head{kWireHead0, kWireHead1};
  uint8_t levelFlag = kLowLevel;
  uint8_t frameReserve = 0;
  std::array<uint32_t, 2> SN{};  // byte 0: robot type (4 = Go1), byte 1: model (3 = EDU)
  std::array<uint32_t, 2> version{};
  uint16_t bandWidth = 0;
  Go1Imu imu;
  std::array<Go1MotorState, kWireMotors> motorState{};
  Go1Bms bms;
  std::array<int16_t, 4> footForce{};     // raw sensor counts, FR FL RR RL
  std::array<int16_t, 4> footForceEst{};  // reserved
  uint32_t tick = 0;                      // [ms]
  std::array<uint8_t, 40> wirelessRemote{};
  uint32_t reserve = 0;
};

// The robot's side (the emulator): the 807 wire bytes of `state`, plain CRC. Values that do not
// fit their wire field (ddq, tauEst, cell_vol) are saturated. Returns kLowStateLength.
std::size_t encode_low_state(const Go1LowState& state, uint8_t* out);
// A received datagram (>= 807 bytes; the first 807 are parsed) into `state`: head, LOWLEVEL flag
// and the plain CRC are checked first, and `state` is left untouched unless the result is Ok.
WireStatus decode_low_state(const uint8_t* data, std::size_t length, Go1LowState& state);

// ---- HighCmd / HighState: Unitree's sport mode (docs/go1-protocol.md §9) -----------------------
constexpr std::size_t kHighCmdLength = 129;
constexpr std::size_t kHighStateLength = 1087;

// HighCmd.mode (and HighState.mode): what the sport mode does.
enum class Go1HighMode : uint8_t {
  Idle = 0,           // idle / the default stand
  ForceStand = 1,     // stand, body attitude from euler and bodyHeight
  VelocityWalk = 2,   // walk at velocity / yawSpeed with gaitType
  PositionWalk = 3,   // reserved
  Path = 4,           // reserved
  StandDown = 5,      // lower the body to the ground
  StandUp = 6,        // rise from the ground to the stand
  Damping = 7,        // every motor in damping: the robot sinks down
  RecoveryStand = 8,  // get up from a fall
};
const char* go1_high_mode_name(uint8_t mode);  // "idle", "force_stand", ..., "unknown"

// HighCmd.gaitType.
enum class Go1Gait : uint8_t { Idle = 0, Trot = 1, TrotRunning = 2, ClimbStair = 3, TrotObstacle = 4 };

// The ranges the sport mode accepts in velocity walking with the trot (the SDK header's comments).
struct Go1HighRanges {
  static constexpr float kVxMin = -1.1f, kVxMax = 1.5f;                  // [m/s] body x
  static constexpr float kVyMax = 1.0f;                                  // |vy| [m/s]
  static constexpr float kYawSpeedMax = 4.0f;                            // |yawSpeed| [rad/s]
  static constexpr float kFootRaiseMin = -0.06f, kFootRaiseMax = 0.03f;  // delta [m]
  static constexpr float kBodyHeightMin = -0.13f, kBodyHeightMax = 0.03f;
  static constexpr float kEulerMax = 0.75f;  // roll, pitch [rad] (force stand)
  static constexpr float kEulerYawMax = 0.6f;
};

// The SDK's HighCmd (InitCmdData leaves a zeroed one with head FE EF and HIGHLEVEL).
struct Go1HighCmd {
  std::array<uint8_t, 2> head{kWireHead0, kWireHead1};
  uint8_t levelFlag = kHighLevel;
  uint8_t frameReserve = 0;
  std::array<uint32_t, 2> SN{};
  std::array<uint32_t, 2> version{};
  uint16_t bandWidth = 0;
  uint8_t mode = 0;                 // Go1HighMode
  uint8_t gaitType = 0;             // Go1Gait
  uint8_t speedLevel = 0;           // reserved
  float footRaiseHeight = 0.0f;     // delta from the sport mode's default [m]
  float bodyHeight = 0.0f;          // delta [m]
  std::array<float, 2> position{};  // reserved
  std::array<float, 3> euler{};     // roll, pitch, yaw [rad] (force stand)
  std::array<float, 2> velocity{};  // vx, vy [m/s], body frame
  float yawSpeed = 0.0f;            // [rad/s]
  uint8_t bms_off = 0;              // never 0xA5 (encode_high_cmd sends it as 0)
  std::array<uint8_t, 3> bms_reserve{};
  std::array<std::array<uint8_t, 3>, 4> led{};  // r, g, b
  std::array<uint8_t, 40> wirelessRemote{};
  uint32_t reserve = 0;
};

// The SDK's HighState: the in-memory layout, which is also the wire's.
struct Go1HighState {
  std::array<uint8_t, 2> head{kWireHead0, kWireHead1};
  uint8_t levelFlag = kHighLevel;
  uint8_t frameReserve = 0;
  std::array<uint32_t, 2> SN{};
  std::array<uint32_t, 2> version{};
  uint16_t bandWidth = 0;
  Go1Imu imu;
  std::array<Go1MotorState, kWireMotors> motorState{};  // 38 bytes each on this wire (all f32)
  Go1Bms bms;                                           // cell_vol u16 on this wire
  std::array<int16_t, 4> footForce{};
  std::array<int16_t, 4> footForceEst{};
  uint8_t mode = 0;       // the sport mode's current Go1HighMode
  float progress = 0.0f;  // reserved
  uint8_t gaitType = 0;
  float footRaiseHeight = 0.0f;     // [m]
  std::array<float, 3> position{};  // odometry, inertial frame [m]; drifts
  float bodyHeight = 0.0f;          // [m]
  std::array<float, 3> velocity{};  // forward, side [m/s], rotate [rad/s]; body frame
  float yawSpeed = 0.0f;            // [rad/s]
  std::array<float, 4> rangeObstacle{};
  std::array<std::array<float, 3>, 4> footPosition2Body{};  // [m], trunk frame
  std::array<std::array<float, 3>, 4> footSpeed2Body{};     // [m/s]
  std::array<uint8_t, 40> wirelessRemote{};
  uint32_t reserve = 0;
};

// The 129 wire bytes of `cmd`, plain CRC (as the SDK's SetSend(HighCmd&)). bms_off 0xA5 is sent as
// 0. Returns kHighCmdLength.
std::size_t encode_high_cmd(const Go1HighCmd& cmd, uint8_t* out);
// The robot's side (the emulator): a received datagram into `cmd`; the plain or the encrypted CRC.
WireStatus decode_high_cmd(const uint8_t* data, std::size_t length, Go1HighCmd& cmd);
// The robot's side: the 1087 wire bytes of `state` with the "encrypted" CRC the sport mode sends.
std::size_t encode_high_state(const Go1HighState& state, uint8_t* out);
// A received datagram (>= 1087 bytes; the first 1087 parsed) into `state`: head, HIGHLEVEL, then
// the stored CRC decrypted must match (a plain CRC is BadCrc). It refuses whatever the SDK refuses
// (docs/go1-protocol.md §9.4) and, unlike the SDK, a level byte other than 0xEE even with a plain
// CRC. `state` is left untouched unless Ok.
WireStatus decode_high_state(const uint8_t* data, std::size_t length, Go1HighState& state);

}  // namespace quadctl
