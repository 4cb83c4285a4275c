#include "common/range.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace quadctl {

bool in_range(double v, const Range& r) {
  const bool below = r.lo_open ? !(v > r.lo) : !(v >= r.lo);
  const bool above = r.hi_open ? !(v < r.hi) : !(v <= r.hi);
  return std::isfinite(v) && !below && !above;
}

std::string range_text(const Range& r) {
  std::ostringstream os;
  os << (r.lo_open ? "(" : "[") << r.lo << ", " << r.hi << (r.hi_open ? ")" : "]");
  return os.str();
}

void check_range(double v, const Range& r, const std::string& key) {
  if (in_range(v, r)) return;
  std::ostringstream os;
  os << key << ": value " << v << " is out of range " << range_text(r);
  throw std::invalid_argument(os.str());
}

}  // namespace quadctl
