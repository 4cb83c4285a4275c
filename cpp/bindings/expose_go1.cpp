// The Go1 wire codec (low level and the sport mode's HighCmd / HighState) and the SDK-equivalent Safety
// (backends/go1/go1_wire.hpp, backends/go1/go1_safety.hpp), so that tests/python/test_go1_sdk.py can hold our
// bytes against Unitree's compiled SDK binding, and tools can read and write Go1 datagrams. Fixed-size arrays
// of numbers are numpy views into the object (writes go through: cmd.SN[0] = 5 works); arrays of motors are
// lists of references (cmd.motorCmd[3].q = 0.5 works). Assigning a whole array takes any sequence of the
// right length.
#include <pybind11/numpy.h>

#include "backends/go1/go1_safety.hpp"
#include "backends/go1/go1_wire.hpp"
#include "bindings/expose.hpp"

namespace quadctl::bindings {

namespace {

// A std::array<number, N> member as a numpy view into the object (kept alive by it).
template <typename C, typename T, std::size_t N>
void def_numbers(py::class_<C>& cls, const char* name, std::array<T, N> C::*field, const char* doc) {
  cls.def_property(
      name,
      [field](py::object self) {
        C& c = self.cast<C&>();
        return py::array_t<T>({static_cast<py::ssize_t>(N)}, {static_cast<py::ssize_t>(sizeof(T))},
                              (c.*field).data(), self);
      },
      [field](C& c, const std::array<T, N>& v) { c.*field = v; }, doc);
}

// A std::array<struct, N> member as a list of references into the object.
template <typename C, typename T, std::size_t N>
void def_structs(py::class_<C>& cls, const char* name, std::array<T, N> C::*field, const char* doc) {
  cls.def_property(
      name,
      [field](py::object self) {
        C& c = self.cast<C&>();
        py::list out;
        for (auto& item : c.*field)
          out.append(py::cast(&item, py::return_value_policy::reference_internal, self));
        return out;
      },
      [field](C& c, const std::array<T, N>& v) { c.*field = v; }, doc);
}

// A std::array<std::array<T, M>, N> member as an N x M numpy view into the object.
template <typename C, typename T, std::size_t N, std::size_t M>
void def_matrix(py::class_<C>& cls, const char* name, std::array<std::array<T, M>, N> C::*field,
                const char* doc) {
  static_assert(sizeof(std::array<std::array<T, M>, N>) == N * M * sizeof(T), "contiguous rows");
  cls.def_property(
      name,
      [field](py::object self) {
        C& c = self.cast<C&>();
        return py::array_t<T>({static_cast<py::ssize_t>(N), static_cast<py::ssize_t>(M)},
                              {static_cast<py::ssize_t>(M * sizeof(T)), static_cast<py::ssize_t>(sizeof(T))},
                              (c.*field)[0].data(), self);
      },
      [field](C& c, const std::array<std::array<T, M>, N>& v) { c.*field = v; }, doc);
}

// A struct member (imu, bms) as a reference into the object; assigning copies.
template <typename C, typename T>
void def_struct(py::class_<C>& cls, const char* name, T C::*field, const char* doc) {
  cls.def_property(
      name,
      [field](py::object self) {
        return py::cast(&(self.cast<C&>().*field), py::return_value_policy::reference_internal, self);
      },
      [field](C& c, const T& v) { c.*field = v; }, doc);
}

py::bytes as_bytes(const uint8_t* data, std::size_t n) {
  return py::bytes(reinterpret_cast<const char*>(data), n);
}

std::string_view view_of(const py::bytes& b) { return std::string_view(b); }

const uint8_t* data_of(std::string_view v) { return reinterpret_cast<const uint8_t*>(v.data()); }

}  // namespace

void expose_go1(py::module_& m) {
  m.attr("GO1_LOW_CMD_LENGTH") = kLowCmdLength;
  m.attr("GO1_LOW_STATE_LENGTH") = kLowStateLength;
  m.attr("GO1_HIGH_CMD_LENGTH") = kHighCmdLength;
  m.attr("GO1_HIGH_STATE_LENGTH") = kHighStateLength;
  m.attr("GO1_LOW_LEVEL") = kLowLevel;
  m.attr("GO1_HIGH_LEVEL") = kHighLevel;
  m.attr("GO1_MOTORS") = kWireMotors;
  m.attr("GO1_POS_STOP_F") = kPosStopF32;
  m.attr("GO1_VEL_STOP_F") = kVelStopF32;
  m.attr("GO1_MOTOR_SERVO") = kMotorServo;
  m.attr("GO1_MOTOR_DAMPING") = kMotorDamping;
  m.attr("GO1_MOTOR_OVERHEAT") = kMotorOverheat;
  m.attr("WIRE_TAU_MIN") = kWireTauMin;
  m.attr("WIRE_TAU_MAX") = kWireTauMax;
  m.attr("WIRE_KP_MAX") = kWireKpMax;
  m.attr("WIRE_KD_MAX") = kWireKdMax;

  py::enum_<WireStatus>(m, "WireStatus", "Why a received Go1 datagram was accepted or not.")
      .value("Ok", WireStatus::Ok)
      .value("Short", WireStatus::Short)
      .value("BadHead", WireStatus::BadHead)
      .value("BadLevel", WireStatus::BadLevel)
      .value("BadCrc", WireStatus::BadCrc);
  m.def("wire_status_name", &wire_status_name, py::arg("status"),
        "The short name of a WireStatus ('ok', 'bad_crc', ...).");

  py::class_<WireClamps>(m, "WireClamps",
                         "How many tau, Kp, Kd values encode_low_cmd clamped (running totals).")
      .def(py::init<>())
      .def_readwrite("tau", &WireClamps::tau)
      .def_readwrite("kp", &WireClamps::kp)
      .def_readwrite("kd", &WireClamps::kd)
      .def("total", &WireClamps::total, "tau + kp + kd.");

  py::class_<Go1MotorCmd> motor_cmd(m, "Go1MotorCmd",
                                    "The SDK's MotorCmd (defaults: servo, PosStopF, VelStopF).");
  motor_cmd.def(py::init<>())
      .def_readwrite("mode", &Go1MotorCmd::mode)
      .def_readwrite("q", &Go1MotorCmd::q, "[rad]")
      .def_readwrite("dq", &Go1MotorCmd::dq, "[rad/s]")
      .def_readwrite("tau", &Go1MotorCmd::tau, "[N m]")
      .def_readwrite("Kp", &Go1MotorCmd::Kp, "[N m/rad]")
      .def_readwrite("Kd", &Go1MotorCmd::Kd, "[N m s/rad]");
  def_numbers(motor_cmd, "reserve", &Go1MotorCmd::reserve, "u32[3]");

  py::class_<Go1LowCmd> low_cmd(m, "Go1LowCmd", "The SDK's LowCmd as InitCmdData leaves a zeroed one.");
  low_cmd.def(py::init<>())
      .def_readwrite("levelFlag", &Go1LowCmd::levelFlag)
      .def_readwrite("frameReserve", &Go1LowCmd::frameReserve)
      .def_readwrite("bandWidth", &Go1LowCmd::bandWidth)
      .def_readwrite("bms_off", &Go1LowCmd::bms_off, "never 0xA5 (battery off): sent as 0")
      .def_readwrite("reserve", &Go1LowCmd::reserve);
  def_numbers(low_cmd, "head", &Go1LowCmd::head, "u8[2], FE EF");
  def_numbers(low_cmd, "SN", &Go1LowCmd::SN, "u32[2]");
  def_numbers(low_cmd, "version", &Go1LowCmd::version, "u32[2]");
  def_structs(low_cmd, "motorCmd", &Go1LowCmd::motorCmd, "20 Go1MotorCmd (0..11 drive the legs)");
  def_numbers(low_cmd, "bms_reserve", &Go1LowCmd::bms_reserve, "u8[3]");
  def_numbers(low_cmd, "wirelessRemote", &Go1LowCmd::wirelessRemote, "u8[40]");

  py::class_<Go1Imu> imu(m, "Go1Imu", "The SDK's IMU block of a LowState.");
  imu.def(py::init<>()).def_readwrite("temperature", &Go1Imu::temperature, "[deg C]");
  def_numbers(imu, "quaternion", &Go1Imu::quaternion, "w, x, y, z");
  def_numbers(imu, "gyroscope", &Go1Imu::gyroscope, "[rad/s]");
  def_numbers(imu, "accelerometer", &Go1Imu::accelerometer, "[m/s^2]");
  def_numbers(imu, "rpy", &Go1Imu::rpy, "[rad]");

  py::class_<Go1MotorState> motor_state(m, "Go1MotorState",
                                        "The SDK's MotorState, values as GetRecv gives them.");
  motor_state.def(py::init<>())
      .def_readwrite("mode", &Go1MotorState::mode)
      .def_readwrite("q", &Go1MotorState::q)
      .def_readwrite("dq", &Go1MotorState::dq)
      .def_readwrite("ddq", &Go1MotorState::ddq, "whole rad/s^2 (int16 on the wire)")
      .def_readwrite("tauEst", &Go1MotorState::tauEst, "[N m], 1/256 steps")
      .def_readwrite("q_raw", &Go1MotorState::q_raw)
      .def_readwrite("dq_raw", &Go1MotorState::dq_raw)
      .def_readwrite("ddq_raw", &Go1MotorState::ddq_raw)
      .def_readwrite("temperature", &Go1MotorState::temperature);
  def_numbers(motor_state, "reserve", &Go1MotorState::reserve, "u32[2]");

  py::class_<Go1Bms> bms(m, "Go1Bms", "The SDK's battery state (BmsState) of a LowState.");
  bms.def(py::init<>())
      .def_readwrite("version_h", &Go1Bms::version_h)
      .def_readwrite("version_l", &Go1Bms::version_l)
      .def_readwrite("bms_status", &Go1Bms::bms_status)
      .def_readwrite("SOC", &Go1Bms::SOC)
      .def_readwrite("current", &Go1Bms::current, "[mA]")
      .def_readwrite("cycle", &Go1Bms::cycle);
  def_numbers(bms, "BQ_NTC", &Go1Bms::BQ_NTC, "i8[2] [deg C]");
  def_numbers(bms, "MCU_NTC", &Go1Bms::MCU_NTC, "i8[2] [deg C]");
  def_numbers(bms, "cell_vol", &Go1Bms::cell_vol, "u16[10] [mV], multiples of 32 on the wire");

  py::class_<Go1LowState> low_state(m, "Go1LowState", "The SDK's LowState.");
  low_state.def(py::init<>())
      .def_readwrite("levelFlag", &Go1LowState::levelFlag)
      .def_readwrite("frameReserve", &Go1LowState::frameReserve)
      .def_readwrite("bandWidth", &Go1LowState::bandWidth)
      .def_readwrite("tick", &Go1LowState::tick, "[ms]")
      .def_readwrite("reserve", &Go1LowState::reserve);
  def_struct(low_state, "imu", &Go1LowState::imu, "Go1Imu");
  def_struct(low_state, "bms", &Go1LowState::bms, "Go1Bms");
  def_numbers(low_state, "head", &Go1LowState::head, "u8[2], FE EF");
  def_numbers(low_state, "SN", &Go1LowState::SN, "u32[2]");
  def_numbers(low_state, "version", &Go1LowState::version, "u32[2]");
  def_structs(low_state, "motorState", &Go1LowState::motorState, "20 Go1MotorState");
  def_numbers(low_state, "footForce", &Go1LowState::footForce, "i16[4], raw counts, FR FL RR RL");
  def_numbers(low_state, "footForceEst", &Go1LowState::footForceEst, "i16[4], reserved");
  def_numbers(low_state, "wirelessRemote", &Go1LowState::wirelessRemote, "u8[40]");

  m.def(
      "go1_crc32",
      [](const py::bytes& data, std::size_t words) {
        const std::string_view v = view_of(data);
        if (words > v.size() / 4) throw std::invalid_argument("go1_crc32: more words than the data holds");
        return go1_crc32(data_of(v), words);
      },
      py::arg("data"), py::arg("words"), "The SDK's CRC-32 over `words` little-endian 32-bit words.");
  m.def(
      "go1_packet_crc",
      [](const py::bytes& data) {
        const std::string_view v = view_of(data);
        return go1_packet_crc(data_of(v), v.size());
      },
      py::arg("packet"), "The CRC a packet carries in its last 4 bytes (over len // 4 - 1 words).");
  m.def("go1_encrypt_crc", &go1_encrypt_crc, py::arg("crc"),
        "The \"encrypted\" CRC form: rotr8(crc ^ 0xEDCAB9DE).");
  m.def("go1_decrypt_crc", &go1_decrypt_crc, py::arg("stored"), "The inverse of go1_encrypt_crc.");
  m.def(
      "encode_low_cmd",
      [](const Go1LowCmd& cmd, bool encrypted_crc) {
        uint8_t buf[kLowCmdLength];
        WireClamps clamps;
        encode_low_cmd(cmd, buf, &clamps, encrypted_crc);
        return py::make_tuple(as_bytes(buf, kLowCmdLength), clamps);
      },
      py::arg("cmd"), py::arg("encrypted_crc") = false,
      "(the 614 wire bytes, the WireClamps of this command): tau, Kp, Kd clamped into the wire's range.");
  m.def(
      "decode_low_cmd",
      [](const py::bytes& data) {
        const std::string_view v = view_of(data);
        Go1LowCmd cmd;
        const WireStatus s = decode_low_cmd(data_of(v), v.size(), cmd);
        return py::make_tuple(s, cmd);
      },
      py::arg("data"), "(WireStatus, Go1LowCmd): a datagram as the robot would read it.");
  m.def(
      "encode_low_state",
      [](const Go1LowState& state) {
        uint8_t buf[kLowStateLength];
        encode_low_state(state, buf);
        return as_bytes(buf, kLowStateLength);
      },
      py::arg("state"), "The 807 wire bytes of a LowState (plain CRC).");
  m.def(
      "decode_low_state",
      [](const py::bytes& data) {
        const std::string_view v = view_of(data);
        Go1LowState state;
        const WireStatus s = decode_low_state(data_of(v), v.size(), state);
        return py::make_tuple(s, state);
      },
      py::arg("data"), "(WireStatus, Go1LowState); the state is the default one unless Ok.");

  // ---- HighCmd / HighState (Unitree's sport mode) ----
  m.def("go1_high_mode_name", &go1_high_mode_name, py::arg("mode"),
        "The name of a HighCmd / HighState mode ('idle', 'velocity_walk', ..., 'unknown').");

  py::class_<Go1HighCmd> high_cmd(m, "Go1HighCmd", "The SDK's HighCmd as InitCmdData leaves a zeroed one.");
  high_cmd.def(py::init<>())
      .def_readwrite("levelFlag", &Go1HighCmd::levelFlag)
      .def_readwrite("frameReserve", &Go1HighCmd::frameReserve)
      .def_readwrite("bandWidth", &Go1HighCmd::bandWidth)
      .def_readwrite("mode", &Go1HighCmd::mode, "Go1HighMode")
      .def_readwrite("gaitType", &Go1HighCmd::gaitType)
      .def_readwrite("speedLevel", &Go1HighCmd::speedLevel)
      .def_readwrite("footRaiseHeight", &Go1HighCmd::footRaiseHeight, "delta [m]")
      .def_readwrite("bodyHeight", &Go1HighCmd::bodyHeight, "delta [m]")
      .def_readwrite("yawSpeed", &Go1HighCmd::yawSpeed, "[rad/s]")
      .def_readwrite("bms_off", &Go1HighCmd::bms_off, "never 0xA5 (battery off): sent as 0")
      .def_readwrite("reserve", &Go1HighCmd::reserve);
  def_numbers(high_cmd, "head", &Go1HighCmd::head, "u8[2], FE EF");
  def_numbers(high_cmd, "SN", &Go1HighCmd::SN, "u32[2]");
  def_numbers(high_cmd, "version", &Go1HighCmd::version, "u32[2]");
  def_numbers(high_cmd, "position", &Go1HighCmd::position, "f32[2], reserved");
  def_numbers(high_cmd, "euler", &Go1HighCmd::euler, "roll, pitch, yaw [rad]");
  def_numbers(high_cmd, "velocity", &Go1HighCmd::velocity, "vx, vy [m/s], body frame");
  def_numbers(high_cmd, "bms_reserve", &Go1HighCmd::bms_reserve, "u8[3]");
  def_matrix(high_cmd, "led", &Go1HighCmd::led, "u8[4][3]: r, g, b");
  def_numbers(high_cmd, "wirelessRemote", &Go1HighCmd::wirelessRemote, "u8[40]");

  py::class_<Go1HighState> high_state(m, "Go1HighState", "The SDK's HighState.");
  high_state.def(py::init<>())
      .def_readwrite("levelFlag", &Go1HighState::levelFlag)
      .def_readwrite("frameReserve", &Go1HighState::frameReserve)
      .def_readwrite("bandWidth", &Go1HighState::bandWidth)
      .def_readwrite("mode", &Go1HighState::mode)
      .def_readwrite("progress", &Go1HighState::progress)
      .def_readwrite("gaitType", &Go1HighState::gaitType)
      .def_readwrite("footRaiseHeight", &Go1HighState::footRaiseHeight, "[m]")
      .def_readwrite("bodyHeight", &Go1HighState::bodyHeight, "[m]")
      .def_readwrite("yawSpeed", &Go1HighState::yawSpeed, "[rad/s]")
      .def_readwrite("reserve", &Go1HighState::reserve);
  def_struct(high_state, "imu", &Go1HighState::imu, "Go1Imu");
  def_struct(high_state, "bms", &Go1HighState::bms, "Go1Bms (cell_vol any u16 on this wire)");
  def_numbers(high_state, "head", &Go1HighState::head, "u8[2], FE EF");
  def_numbers(high_state, "SN", &Go1HighState::SN, "u32[2]");
  def_numbers(high_state, "version", &Go1HighState::version, "u32[2]");
  def_structs(high_state, "motorState", &Go1HighState::motorState, "20 Go1MotorState (all f32 on this wire)");
  def_numbers(high_state, "footForce", &Go1HighState::footForce, "i16[4]");
  def_numbers(high_state, "footForceEst", &Go1HighState::footForceEst, "i16[4]");
  def_numbers(high_state, "position", &Go1HighState::position, "f32[3], odometry [m]");
  def_numbers(high_state, "velocity", &Go1HighState::velocity, "forward, side [m/s], rotate [rad/s]");
  def_numbers(high_state, "rangeObstacle", &Go1HighState::rangeObstacle, "f32[4]");
  def_matrix(high_state, "footPosition2Body", &Go1HighState::footPosition2Body, "f32[4][3] [m]");
  def_matrix(high_state, "footSpeed2Body", &Go1HighState::footSpeed2Body, "f32[4][3] [m/s]");
  def_numbers(high_state, "wirelessRemote", &Go1HighState::wirelessRemote, "u8[40]");

  m.def(
      "encode_high_cmd",
      [](const Go1HighCmd& cmd) {
        uint8_t buf[kHighCmdLength];
        encode_high_cmd(cmd, buf);
        return as_bytes(buf, kHighCmdLength);
      },
      py::arg("cmd"), "The 129 wire bytes of a HighCmd (plain CRC; bms_off 0xA5 sent as 0).");
  m.def(
      "decode_high_cmd",
      [](const py::bytes& data) {
        const std::string_view v = view_of(data);
        Go1HighCmd cmd;
        const WireStatus s = decode_high_cmd(data_of(v), v.size(), cmd);
        return py::make_tuple(s, cmd);
      },
      py::arg("data"), "(WireStatus, Go1HighCmd): a datagram as the robot would read it (either CRC form).");
  m.def(
      "encode_high_state",
      [](const Go1HighState& state) {
        uint8_t buf[kHighStateLength];
        encode_high_state(state, buf);
        return as_bytes(buf, kHighStateLength);
      },
      py::arg("state"), "The 1087 wire bytes of a HighState (\"encrypted\" CRC, as the robot sends).");
  m.def(
      "decode_high_state",
      [](const py::bytes& data) {
        const std::string_view v = view_of(data);
        Go1HighState state;
        const WireStatus s = decode_high_state(data_of(v), v.size(), state);
        return py::make_tuple(s, state);
      },
      py::arg("data"), "(WireStatus, Go1HighState); the state is the default one unless Ok.");

  py::class_<Go1Safety>(m, "Go1Safety",
                        "The SDK's Safety(LeggedType::Go1): the methods return the SDK's code and "
                        "change the passed command as the SDK does.")
      .def(py::init<>())
      .def("position_limit", &Go1Safety::position_limit, py::arg("cmd"),
           "SDK PositionLimit: clamps the commanded q of motors 0..11 (in place).")
      .def("power_protect", &Go1Safety::power_protect, py::arg("cmd"), py::arg("state"), py::arg("factor"),
           "SDK PowerProtect: 1, or -1 after damping motors 0..11 of cmd (in place).")
      .def(
          "position_protect",
          [](const Go1Safety& s, Go1LowCmd& cmd, const Go1LowState& state, double limit) {
            return s.position_protect(cmd, state, limit);
          },
          py::arg("cmd"), py::arg("state"), py::arg("limit") = 0.087,
          "SDK PositionProtect: 1, or -1 after damping motors 0..11 of cmd (in place) when a measured q is "
          "outside [min + limit, max - limit].")
      .def(
          "position_protect_joint",
          [](const Go1Safety& s, const Go1LowState& state, double limit) {
            Go1LowCmd scratch;
            int joint = -1;
            s.position_protect(scratch, state, limit, &joint);
            return joint;
          },
          py::arg("state"), py::arg("limit") = 0.087, "The first motor out of range, -1 when none.")
      .def_property_readonly("power_counter", &Go1Safety::power_counter)
      .def_property_readonly("last_power", &Go1Safety::last_power, "[W] of the last power_protect");
}

}  // namespace quadctl::bindings
