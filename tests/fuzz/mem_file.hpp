// An in-memory file (memfd) that a fuzz target fills with the input and hands to a reader by its
// /proc/self/fd name, so that the reader's own open, size limit and read run on the input.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <string>

#include "fuzz_check.hpp"

namespace quadctl::fuzz {

struct MemFile {
  int fd = -1;
  std::string name;
  explicit MemFile(const char* what) {
    fd = memfd_create(what, 0);
    FUZZ_CHECK(fd >= 0);
    name = "/proc/self/fd/" + std::to_string(fd);
  }
  void set(const uint8_t* data, std::size_t size) {
    FUZZ_CHECK(ftruncate(fd, 0) == 0);
    std::size_t done = 0;
    while (done < size) {
      const ssize_t w = pwrite(fd, data + done, size - done, static_cast<off_t>(done));
      FUZZ_CHECK(w > 0);
      done += static_cast<std::size_t>(w);
    }
  }
};

}  // namespace quadctl::fuzz
