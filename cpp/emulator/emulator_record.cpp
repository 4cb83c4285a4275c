#include "emulator/emulator_record.hpp"

#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <cstring>
#include <stdexcept>

#include "backends/go1/go1_wire.hpp"

namespace quadctl {

RecordWriter::RecordWriter(const std::string& path, SpscRing<EmulatorEvent>* ring) : ring_(ring) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) throw std::runtime_error("--record '" + path + "': " + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  thread_ = std::thread([this] { run(); });
}

bool RecordWriter::finish() {
  if (!file_) return ok_;
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  if (std::fflush(file_) != 0) ok_ = false;
  if (std::fclose(file_) != 0) ok_ = false;
  file_ = nullptr;
  return ok_;
}

void RecordWriter::run() {
  EmulatorEvent e;
  for (;;) {
    if (ring_->try_pop(e)) {
      write(e);
      continue;
    }
    if (stop_.load()) {
      while (ring_->try_pop(e)) write(e);
      return;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
}

void RecordWriter::put(const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  if (std::vfprintf(file_, fmt, ap) < 0) ok_ = false;
  va_end(ap);
}

// float32 values exactly (as doubles, 17 digits): compare with ==.
void RecordWriter::floats(const char* name, const float* v, int n) {
  put("\"%s\": [", name);
  for (int k = 0; k < n; ++k) put("%s%.17g", k ? ", " : "", static_cast<double>(v[k]));
  put("]");
}

void RecordWriter::write(const EmulatorEvent& e) {
  ++written_;
  put("{\"type\": \"");
  switch (e.kind) {
    case EmulatorEvent::Kind::Command: {
      put("command\", \"time\": %.6f, \"tick\": %u, \"motors\": [", e.time, e.tick);
      Go1LowCmd c;
      decode_low_cmd(e.bytes.data(), kLowCmdLength, c);
      for (int i = 0; i < kNumJoints; ++i) {
        const Go1MotorCmd& m = c.motorCmd[i];
        put("%s{\"mode\": %u, \"q\": %.17g, \"dq\": %.17g, \"tau\": %.17g, \"Kp\": %.17g, \"Kd\": %.17g}",
            i ? ", " : "", m.mode, static_cast<double>(m.q), static_cast<double>(m.dq),
            static_cast<double>(m.tau), static_cast<double>(m.Kp), static_cast<double>(m.Kd));
      }
      put("]}\n");
      break;
    }
    case EmulatorEvent::Kind::BadPacket:
      put("bad_packet\", \"time\": %.6f, \"tick\": %u, \"reason\": \"%s\", \"length\": %u}\n", e.time, e.tick,
          wire_status_name(e.reason), e.length);
      break;
    case EmulatorEvent::Kind::Fault:
      put("fault\", \"time\": %.6f, \"tick\": %u, \"fault\": \"%s\"", e.time, e.tick,
          emulator_fault_name(e.fault));
      if (e.joint >= 0) put(", \"joint\": %d", e.joint);
      put("}\n");
      break;
    case EmulatorEvent::Kind::State: write_state(e); break;
  }
}

void RecordWriter::write_state(const EmulatorEvent& e) {
  put("state\", \"time\": %.6f, \"tick\": %u, \"corrupted\": %s, \"delayed_ticks\": %u, \"reordered\": %s, ",
      e.time, e.tick, e.corrupted ? "true" : "false", e.delayed_ticks, e.reordered ? "true" : "false");
  Go1LowState s;
  const WireStatus st = decode_low_state(e.bytes.data(), kLowStateLength, s);
  if (st != WireStatus::Ok) {  // our own encoding failed our own decoder: say so
    put("\"decode_error\": \"%s\"}\n", wire_status_name(st));
    return;
  }
  put("\"state\": {\"tick\": %u, \"SN\": [%u, %u], \"imu\": {", s.tick, s.SN[0], s.SN[1]);
  floats("quaternion", s.imu.quaternion.data(), 4);
  put(", ");
  floats("gyroscope", s.imu.gyroscope.data(), 3);
  put(", ");
  floats("accelerometer", s.imu.accelerometer.data(), 3);
  put(", ");
  floats("rpy", s.imu.rpy.data(), 3);
  put(", \"temperature\": %d}, \"motors\": [", s.imu.temperature);
  for (int i = 0; i < kNumJoints; ++i) {
    const Go1MotorState& m = s.motorState[i];
    put("%s{\"mode\": %u, \"q\": %.17g, \"dq\": %.17g, \"ddq\": %.17g, \"tauEst\": %.17g, \"temperature\": "
        "%d}",
        i ? ", " : "", m.mode, static_cast<double>(m.q), static_cast<double>(m.dq),
        static_cast<double>(m.ddq), static_cast<double>(m.tauEst), m.temperature);
  }
  put("], \"footForce\": [%d, %d, %d, %d], ", s.footForce[0], s.footForce[1], s.footForce[2], s.footForce[3]);
  put("\"bms\": {\"bms_status\": %u, \"SOC\": %u, \"current\": %d, \"cell_vol\": [", s.bms.bms_status,
      s.bms.SOC, s.bms.current);
  for (int k = 0; k < 10; ++k) put("%s%u", k ? ", " : "", s.bms.cell_vol[k]);
  put("]}}}\n");
}

}  // namespace quadctl
