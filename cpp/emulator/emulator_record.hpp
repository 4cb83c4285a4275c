// The emulator's record (--record FILE, the tests' oracle): Go1Emulator's events (valid commands,
// bad packets, faults, the LowStates sent) as JSON lines, formatted and written by a thread of its
// own. Wire values are float32, written exactly (17 digits): compare them with ==.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>

#include "comm/lock_free.hpp"
#include "emulator/go1_emulator.hpp"

namespace quadctl {

class RecordWriter {
 public:
  // Opens `path` and starts draining `ring`; throws std::runtime_error when it cannot be opened.
  RecordWriter(const std::string& path, SpscRing<EmulatorEvent>* ring);
  ~RecordWriter() { finish(); }
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;
  // Drains what is left and closes the file; false on a write error.
  bool finish();
  uint64_t written() const { return written_; }

 private:
  void run();
  void put(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  void floats(const char* name, const float* v, int n);
  void write(const EmulatorEvent& e);
  void write_state(const EmulatorEvent& e);

  SpscRing<EmulatorEvent>* ring_;
  std::FILE* file_ = nullptr;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  bool ok_ = true;
  uint64_t written_ = 0;
};

}  // namespace quadctl
