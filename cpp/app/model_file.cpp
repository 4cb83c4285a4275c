#include "app/model_file.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace quadctl {

QuadrupedModel load_quadruped_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("robot model '" + path + "': cannot open the file");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_quadruped_model_from_string(ss.str(), path);
}

}  // namespace quadctl
