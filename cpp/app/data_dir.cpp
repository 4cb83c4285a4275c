#include "app/data_dir.hpp"

#include <unistd.h>

#include <climits>
#include <string>

#include "app/source_dir.hpp"

namespace quadctl {

namespace {

constexpr const char* kDefaultConfig = "/models/go1/quadctl.yaml";

std::string executable_dir() {
  char path[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", path, sizeof path - 1);
  if (n <= 0) return "";
  const std::string exe(path, static_cast<size_t>(n));
  const size_t slash = exe.rfind('/');
  return slash == std::string::npos ? "" : exe.substr(0, slash);
}

}  // namespace

std::string data_dir() {
  const std::string bin = executable_dir();  // PREFIX/bin
  const size_t slash = bin.rfind('/');
  if (slash != std::string::npos) {
    const std::string installed = bin.substr(0, slash) + "/share/quadctl";
    if (::access((installed + kDefaultConfig).c_str(), R_OK) == 0) return installed;
  }
  return source_dir();
}

std::string default_config_path() { return data_dir() + kDefaultConfig; }

}  // namespace quadctl
