#include "comm/log_writer.hpp"

#include <unistd.h>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace quadctl {

uint64_t LcmLogWriter::event_bytes(const char* channel, int size) {
  return 28 + std::strlen(channel) + static_cast<uint64_t>(size);
}

LcmLogWriter::LcmLogWriter(const std::string& path, uint64_t max_bytes)
    : path_(path), max_bytes_(max_bytes), file_(std::make_unique<lcm::LogFile>(path, "w")) {
  if (!file_->good()) throw std::runtime_error("LcmBridge: cannot open LCM log '" + path + "' for writing");
}

LcmLogWriter::~LcmLogWriter() = default;

LcmLogWriter::Result LcmLogWriter::put(const char* channel, const void* data, int size, int64_t timestamp) {
  lcm::LogEvent& ev = event_;
  ev.eventnum = 0;  // set by LogFile
  ev.timestamp = timestamp;
  ev.channel = channel;
  ev.datalen = size;
  ev.data = const_cast<void*>(data);
  if (file_->writeEvent(&ev) == 0) {
    bytes_.fetch_add(event_bytes(channel, size));
    ++pending_;  // counted as logged once flushed
    return Result::Written;
  }
  errors_.fetch_add(1);
  fail(errno);
  return Result::Failed;
}

LcmLogWriter::Result LcmLogWriter::write(const char* channel, const void* data, int size, int64_t timestamp) {
  if (!file_) return Result::Dropped;  // closed
  if (failed_) {
    errors_.fetch_add(1);
    return Result::Dropped;
  }
  if (size_limited_.load()) {
    skipped_.fetch_add(1);
    return Result::Dropped;
  }
  if (max_bytes_ > 0 && bytes_.load() + event_bytes(channel, size) + kReserve > max_bytes_) {
    size_limited_.store(true);
    skipped_.fetch_add(1);
    return Result::LimitReached;
  }
  return put(channel, data, size, timestamp);
}

LcmLogWriter::Result LcmLogWriter::write_last(const char* channel, const void* data, int size,
                                              int64_t timestamp) {
  if (!file_) return Result::Dropped;
  if (failed_) {
    errors_.fetch_add(1);
    return Result::Dropped;
  }
  return put(channel, data, size, timestamp);
}

bool LcmLogWriter::flush() {
  if (!file_ || failed_) return true;
  std::FILE* f = file_->getFilePtr();
  if (std::fflush(f) != 0 || std::ferror(f)) {
    fail(errno);
    return false;
  }
  logged_.fetch_add(pending_);
  pending_ = 0;
  return true;
}

bool LcmLogWriter::close() {
  if (!file_) return true;
  bool ok = flush();
  if (ok && !failed_ && fsync(fileno(file_->getFilePtr())) != 0 && errno != EINVAL && errno != EROFS) {
    fail(errno);
    ok = false;
  }
  if (!failed_) {  // confirmed on disk
    logged_.fetch_add(pending_);
    pending_ = 0;
  }
  file_.reset();  // closes the file
  return ok;
}

void LcmLogWriter::fail(int error) {
  if (failed_) return;
  failed_ = true;
  errors_.fetch_add(pending_);  // written into the buffer, never reached the file
  pending_ = 0;
  std::snprintf(error_, sizeof(error_), "log '%s': %s (logging stopped; %llu events written)", path_.c_str(),
                std::strerror(error), static_cast<unsigned long long>(logged_.load()));
  std::fprintf(stderr, "quadctl: %s\n", error_);
}

}  // namespace quadctl
