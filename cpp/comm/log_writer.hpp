// The LCM log file of a run (docs/design.md, "The log"). Events go through LCM's own writer
// (lcm::LogFile: lcm_eventlog, the format lcm-logplayer reads); on top of it this adds what LCM
// does not have: a size limit, and the failure rules: the first failed write, flush or fsync
// stops logging for good, says why once, and every event lost is counted. After a failure on a
// regular file (a full disk) the counters are what the file holds: the file is cut back to its
// last complete event, `logged` is the number of complete events in it and `bytes` its size; on a
// pipe or a device, `logged` counts the events flushed before the failure. One thread writes (the
// bridge's publish thread, then stop() once it has joined); the counters may be read from any.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace quadctl {

class LcmLogWriter {
 public:
  // An LCM log event on disk: 28 bytes of header (sync word, event number, time stamp, the two
  // lengths), the channel name, the data.
  static uint64_t event_bytes(const char* channel, int size);
  static constexpr uint64_t kReserve = 512;  // kept below max_bytes for the last event

  // Opens (truncates) `path`; throws std::runtime_error if it cannot. max_bytes: stop logging
  // before the file would pass it (0: no limit).
  LcmLogWriter(const std::string& path, uint64_t max_bytes);
  ~LcmLogWriter();  // closes the file (without fsync: use close())
  LcmLogWriter(const LcmLogWriter&) = delete;
  LcmLogWriter& operator=(const LcmLogWriter&) = delete;

  enum class Result : uint8_t {
    Written,       // into the file's buffer: counted as logged once a flush succeeds
    Dropped,       // not written, logging stopped before: counted (log_errors after a failure,
                   // skipped after the size limit)
    LimitReached,  // not written (skipped): it would have passed max_bytes, logging stops now;
                   // the caller says so, in one last event if it likes (write_last)
    Failed,        // the first failure: logging stopped, error() says why (also on stderr)
  };
  Result write(const char* channel, const void* data, int size, int64_t timestamp);
  // After LimitReached: one last event (within kReserve), whatever the limit.
  Result write_last(const char* channel, const void* data, int size, int64_t timestamp);
  // Flushes to the file: the events written so far count as logged. false: it failed now.
  bool flush();
  // flush(), fsync, close. false: it failed now. Idempotent.
  bool close();

  const std::string& path() const { return path_; }
  const char* error() const { return error_; }  // "" unless logging failed
  uint64_t max_bytes() const { return max_bytes_; }

  uint64_t logged() const { return logged_.load(); }    // complete events in the file
  uint64_t errors() const { return errors_.load(); }    // events lost to a failure
  uint64_t skipped() const { return skipped_.load(); }  // events not written after the size limit
  uint64_t bytes() const { return bytes_.load(); }      // bytes written (after a failure: in the file)
  bool size_limited() const { return size_limited_.load(); }

 private:
  Result put(const char* channel, const void* data, int size, int64_t timestamp);
  void fail(int error);  // the first failure: count what the file holds, say so (stderr), stop logging
  void count_what_reached_the_file();

  std::string path_;
  uint64_t max_bytes_;
  std::unique_ptr<lcm::LogFile> file_;
  lcm::LogEvent event_{};               // reused: keeps its channel string's storage
  uint64_t pending_ = 0;                // events written since the last successful flush
  std::vector<uint64_t> pending_ends_;  // their end offsets in the file (reserved: no allocation)
  uint64_t flushed_bytes_ = 0;          // the file's size at the last successful flush
  bool failed_ = false;
  char error_[256] = "";
  std::atomic<uint64_t> logged_{0}, errors_{0}, skipped_{0}, bytes_{0};
  std::atomic<bool> size_limited_{false};
};

}  // namespace quadctl
