#include "app/input_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace quadctl {

std::string read_input_file(const std::string& path, std::size_t max_bytes, const std::string& what) {
  const std::string name = what + " '" + path + "'";
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    throw std::runtime_error(name + ": is a directory, not a file");
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) throw std::runtime_error(name + ": cannot open the file (" + std::strerror(errno) + ")");
  std::string out;
  char buf[65536];
  for (;;) {
    const std::size_t n = std::fread(buf, 1, sizeof buf, f);
    out.append(buf, n);
    if (out.size() > max_bytes) {
      std::fclose(f);
      throw std::runtime_error(name + ": more than " + std::to_string(max_bytes) + " bytes (the limit of a " +
                               what + ")");
    }
    if (n < sizeof buf) break;
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw std::runtime_error(name + ": read error");
  return out;
}

}  // namespace quadctl
