// Benchmark of the Go1 wire codec (cpp/backends/go1/go1_wire.hpp): nanoseconds per encode_low_cmd and
// per decode_low_state (median of batches), each beside a baseline measured in the same run, a
// plain memcpy of the same number of bytes, printed as a ratio. Not a test: this machine is shared.
//   build/bench_go1_wire [--quick]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <vector>

#include "backends/go1/go1_wire.hpp"

#include "bench_timing.hpp"

using namespace quadctl;

static volatile uint32_t g_sink = 0;

using bench::ns_per_call;

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  const int n = quick ? 20000 : 200000;
  const int batches = quick ? 5 : 15;

  std::mt19937 rng(1);
  Go1LowCmd cmd;
  for (auto& m : cmd.motorCmd) {
    m.q = std::uniform_real_distribution<float>(-2.0f, 2.0f)(rng);
    m.dq = std::uniform_real_distribution<float>(-10.0f, 10.0f)(rng);
    m.tau = std::uniform_real_distribution<float>(-20.0f, 20.0f)(rng);
    m.Kp = 20.0f;
    m.Kd = 0.5f;
  }
  Go1LowState state;
  for (auto& m : state.motorState) m.q = std::uniform_real_distribution<float>(-2.0f, 2.0f)(rng);
  alignas(16) uint8_t cmd_buf[kLowCmdLength], state_buf[kLowStateLength], copy_buf[kLowStateLength];
  encode_low_state(state, state_buf);
  WireClamps clamps;

  const double encode = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          cmd.motorCmd[i % kWireMotors].tau = static_cast<float>(i % 64);
          encode_low_cmd(cmd, cmd_buf, &clamps);
          g_sink = g_sink + cmd_buf[610];
        }
      },
      n, batches);
  const double decode = ns_per_call(
      [&](int k) {
        Go1LowState s;
        for (int i = 0; i < k; ++i) {
          g_sink = g_sink + static_cast<uint32_t>(decode_low_state(state_buf, kLowStateLength, s));
          g_sink = g_sink + s.tick;
        }
      },
      n, batches);
  const double crc = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          state_buf[5] = static_cast<uint8_t>(i);
          g_sink = g_sink + go1_packet_crc(state_buf, kLowStateLength);
        }
      },
      n, batches);
  // Baselines: a plain copy of the same bytes (the volatile sink keeps each copy).
  const double copy_cmd = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          cmd_buf[0] = static_cast<uint8_t>(i);
          std::memcpy(copy_buf, cmd_buf, kLowCmdLength);
          g_sink = g_sink + copy_buf[kLowCmdLength - 1 - i % 7];
        }
      },
      n, batches);
  const double copy_state = ns_per_call(
      [&](int k) {
        for (int i = 0; i < k; ++i) {
          state_buf[0] = static_cast<uint8_t>(i);
          std::memcpy(copy_buf, state_buf, kLowStateLength);
          g_sink = g_sink + copy_buf[kLowStateLength - 1 - i % 7];
        }
      },
      n, batches);
  encode_low_state(state, state_buf);

  std::printf("Go1 wire codec (median of %d batches of %d calls)\n", batches, n);
  std::printf("  encode_low_cmd (614 B, CRC incl.)     %8.1f ns   memcpy 614 B %6.1f ns   ratio %6.1f\n",
              encode, copy_cmd, encode / copy_cmd);
  std::printf("  decode_low_state (807 B, CRC incl.)   %8.1f ns   memcpy 807 B %6.1f ns   ratio %6.1f\n",
              decode, copy_state, decode / copy_state);
  std::printf("  go1_packet_crc (807 B, 200 words)     %8.1f ns\n", crc);
  std::printf("  (a 1 kHz tick is 1000000 ns)\n");
  return g_sink == 12345u ? 1 : 0;
}
