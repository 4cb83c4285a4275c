// Reading an input file whole, with a size limit (docs/configuration.md, "Limits"): the run
// configuration and the path file are at most a few kB; anything past the limit (a wrong file, a
// device such as /dev/zero, a FIFO that never ends) is refused, naming the file and the limit,
// before any of it is parsed.
#pragma once

#include <cstddef>
#include <string>

namespace quadctl {

constexpr std::size_t kMaxConfigFileBytes = 1 << 20;  // 1 MiB: the shipped config is 12 kB
constexpr std::size_t kMaxPathFileBytes = 1 << 20;    // 1 MiB: kMaxWaypoints points are a few kB

// The file's bytes; std::runtime_error "<what> '<path>': ..." when it cannot be opened, is a
// directory, or holds more than max_bytes.
std::string read_input_file(const std::string& path, std::size_t max_bytes, const std::string& what);

}  // namespace quadctl
