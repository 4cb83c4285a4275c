// A value as an error message shows it: in single quotes, cut to about 100 characters (a 50 MB
// value does not make a 50 MB message).
#pragma once

#include <string>

namespace quadctl {

inline std::string quoted(const std::string& s, std::size_t max = 100) {
  if (s.size() <= max) return "'" + s + "'";
  return "'" + s.substr(0, max) + "...' (" + std::to_string(s.size()) + " characters)";
}

// A message as printed: every run of more than `max` characters without a space or a quote (a
// value the user gave, echoed) cut to `max` and its length, so that no message repeats a huge
// option value, key or file name whole.
inline std::string shortened(const std::string& text, std::size_t max = 100) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && text[j] != ' ' && text[j] != '\'' && text[j] != '\n') ++j;
    if (j - i > max) out += text.substr(i, max) + "...(" + std::to_string(j - i) + " characters)";
    else out += text.substr(i, j - i);
    if (j < text.size()) out += text[j++];
    i = j;
  }
  return out;
}

}  // namespace quadctl
