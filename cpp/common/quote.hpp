// A value as an error message shows it: in single quotes, cut to about 100 characters (a 50 MB
// value does not make a 50 MB message).
#pragma once

#include <string>

namespace quadctl {

inline std::string quoted(const std::string& s, std::size_t max = 100) {
  if (s.size() <= max) return "'" + s + "'";
  return "'" + s.substr(0, max) + "...' (" + std::to_string(s.size()) + " characters)";
}

}  // namespace quadctl
