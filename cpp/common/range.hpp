// The one range check of every setting (config keys, run options, emulator faults): a closed or
// open interval and the check of a value against it, naming the key. The message is the same
// everywhere: "<key>: value <v> is out of range <interval>", e.g.
// "gait.occupancy: value 1.2 is out of range (0, 1)". A non-finite value is always out of range.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <limits>
#include <string>

namespace quadctl {

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;  // (lo, ...  or  ..., hi)
};
constexpr Range closed(double lo, double hi) { return {lo, hi, false, false}; }
constexpr Range open(double lo, double hi) { return {lo, hi, true, true}; }
constexpr Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
constexpr Range at_least(double lo) { return {lo, std::numeric_limits<double>::infinity(), false, false}; }
// Range{}: any finite value.

bool in_range(double v, const Range& r);  // finite and within
std::string range_text(const Range& r);   // "[0, 1)"

// Throws std::invalid_argument "<key>: value <v> is out of range <interval>".
void check_range(double v, const Range& r, const std::string& key);
// Each element, named "<key>[i]".
template <std::size_t N>
void check_range(const std::array<double, N>& v, const Range& r, const std::string& key) {
  for (std::size_t i = 0; i < N; ++i) check_range(v[i], r, key + "[" + std::to_string(i) + "]");
}
template <typename Derived>
void check_range(const Eigen::MatrixBase<Derived>& v, const Range& r, const std::string& key) {
  static_assert(Derived::ColsAtCompileTime == 1, "a vector; a matrix is checked entry by entry by its owner");
  for (Eigen::Index i = 0; i < v.size(); ++i) check_range(v[i], r, key + "[" + std::to_string(i) + "]");
}

}  // namespace quadctl
