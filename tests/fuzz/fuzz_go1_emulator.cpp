// libFuzzer target: the Go1 emulator's per-datagram entry, Go1Emulator::receive (the robot's side
// of the UDP link: emulator/go1_emulator.hpp), on the bytes as one received datagram. The emulator
// (MuJoCo scene loaded once per process) then steps once with what it took and answers, as
// `quadctl emulate-go1` does each period: the decoded command reaches the motor law.
// Invariants: receive() says what decode_low_cmd says and counts it (a bad datagram as its
// reason, never as a command); the reply is a valid LowState; what the motors apply is finite
// (or the backend refused the command and damps).
// State carries from one input to the next (the robot moves); a diverged simulation is reset.
#include <cmath>
#include <cstdint>
#include <vector>

#include "app/source_dir.hpp"
#include "backends/go1/go1_wire.hpp"
#include "emulator/go1_emulator.hpp"
#include "fuzz_check.hpp"

namespace {

using namespace quadctl;

Go1EmulatorOptions options() {
  Go1EmulatorOptions o;
  o.backend.scene_path = std::string(quadctl::source_dir()) + "/models/go1/scene.xml";
  o.record_capacity = 8;  // the record path runs too (the ring drained after each input)
  return o;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* input, std::size_t input_size) {
  static Go1Emulator emu(options());
  if (input_size < 1) return 0;
  std::vector<uint8_t> datagram(input + 1, input + input_size);
  const std::size_t size = datagram.size();
  if ((input[0] & 1) && size >= kLowCmdLength) {
    const uint32_t crc = go1_packet_crc(datagram.data(), kLowCmdLength);
    const uint32_t v = (input[0] & 2) ? go1_encrypt_crc(crc) : crc;
    for (int k = 0; k < 4; ++k) datagram[kLowCmdLength - 4 + k] = static_cast<uint8_t>(v >> (8 * k));
  }
  const uint8_t* data = datagram.data();
  const Go1EmulatorStats before = emu.stats();
  Go1LowCmd expected;
  const WireStatus want = decode_low_cmd(data, size, expected);
  const WireStatus got = emu.receive(data, size);
  FUZZ_CHECK(got == want);
  const Go1EmulatorStats& after = emu.stats();
  FUZZ_CHECK(after.datagrams == before.datagrams + 1);
  if (got == WireStatus::Ok) {
    FUZZ_CHECK(after.commands_received == before.commands_received + 1);
    FUZZ_CHECK(after.bad_total() == before.bad_total());
  } else {
    const auto k = static_cast<std::size_t>(got);
    FUZZ_CHECK(k >= 1 && k < after.bad_packets.size());
    FUZZ_CHECK(after.bad_packets[k] == before.bad_packets[k] + 1);
    FUZZ_CHECK(after.commands_received == before.commands_received);
  }
  EmulatorEvent e;
  int events = 0;
  while (emu.events()->try_pop(e)) {
    ++events;
    if (e.kind == EmulatorEvent::Kind::BadPacket) FUZZ_CHECK(e.reason == got && e.length == size);
    if (e.kind == EmulatorEvent::Kind::Command) FUZZ_CHECK(got == WireStatus::Ok && e.length == size);
  }
  FUZZ_CHECK(events == 1);

  // One period with it, and the answer.
  const uint64_t applied = after.commands_applied;
  const BackendStatus st = emu.step();
  FUZZ_CHECK(emu.stats().commands_applied == applied + (got == WireStatus::Ok ? 1 : 0));
  if (!emu.backend().command_rejected())
    for (const MotorCommand& m : emu.applied_commands().joint)
      FUZZ_CHECK(std::isfinite(m.tau) && std::isfinite(m.kp) && std::isfinite(m.kd) && m.kp >= 0.0 &&
                 m.kd >= 0.0);
  emu.reply();
  uint8_t out[kLowStateLength];
  int replies = 0;
  while (emu.pop_outgoing(out)) {
    ++replies;
    Go1LowState s;
    FUZZ_CHECK(decode_low_state(out, kLowStateLength, s) == WireStatus::Ok);
    FUZZ_CHECK(s.tick == emu.tick());
  }
  FUZZ_CHECK(replies == 1);  // no reply faults configured
  while (emu.events()->try_pop(e)) {
  }
  if (st != BackendStatus::Ok || emu.backend().diverged()) emu.backend().reset(InitialPose::Lying);
  return 0;
}
