#include "comm/log_writer.hpp"

#include <stdio_ext.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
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
  pending_ends_.reserve(1 << 16);  // more between two flushes only if the flushes fall far behind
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
    pending_ends_.push_back(bytes_.load());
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
  pending_ends_.clear();
  flushed_bytes_ = bytes_.load();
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
    pending_ends_.clear();
  }
  file_.reset();  // closes the file
  return ok;
}

// After a failed write or flush: a regular file holds the flushed events and some of the pending
// ones (the part of the buffer the kernel took), perhaps the beginning of one more. Count the
// complete ones, cut the file back to the last of them, and drop the rest of the buffer, so that
// closing the file writes nothing more. On a pipe or a device what was taken is not known: the
// pending events count as lost.
void LcmLogWriter::count_what_reached_the_file() {
  std::FILE* f = file_->getFilePtr();
  const int fd = fileno(f);
  struct stat st {};
  uint64_t complete = 0;
  if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    const uint64_t size = static_cast<uint64_t>(st.st_size);
    complete = static_cast<uint64_t>(std::upper_bound(pending_ends_.begin(), pending_ends_.end(), size) -
                                     pending_ends_.begin());
    const uint64_t end = complete > 0 ? pending_ends_[complete - 1] : flushed_bytes_;
    if (size > end && ftruncate(fd, static_cast<off_t>(end)) != 0) complete = 0;
    bytes_.store(std::min(size, end));
  }
  __fpurge(f);
  logged_.fetch_add(complete);
  errors_.fetch_add(pending_ - complete);  // written into the buffer, never reached the file
  pending_ = 0;
  pending_ends_.clear();
}

void LcmLogWriter::fail(int error) {
  if (failed_) return;
  failed_ = true;
  count_what_reached_the_file();
  std::snprintf(error_, sizeof(error_), "log '%s': %s (logging stopped; %llu events written)", path_.c_str(),
                std::strerror(error), static_cast<unsigned long long>(logged_.load()));
  std::fprintf(stderr, "quadctl: %s\n", error_);
}

}  // namespace quadctl
