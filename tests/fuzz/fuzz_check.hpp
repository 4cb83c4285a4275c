// The fuzz targets' invariant check: a failed one prints what and aborts (libFuzzer reports the
// input as a crash and writes it out).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace quadctl::fuzz {

[[noreturn]] inline void fail(const char* target, const char* what) {
  std::fprintf(stderr, "%s: invariant violated: %s\n", target, what);
  std::abort();
}

// Bitwise equality (NaN payloads included).
template <typename T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace quadctl::fuzz

#define FUZZ_CHECK(c)                              \
  do {                                             \
    if (!(c)) ::quadctl::fuzz::fail(__FILE__, #c); \
  } while (0)
