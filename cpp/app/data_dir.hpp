// Where the model files and the default run configuration are: beside an installed executable
// (PREFIX/bin/quadctl -> PREFIX/share/quadctl, `cmake --install`, docs/real-robot.md), else the
// repository the executable was built from (source_dir()).
#pragma once

#include <string>

namespace quadctl {

// PREFIX/share/quadctl when the running executable is PREFIX/bin/quadctl and that directory holds
// models/go1/quadctl.yaml; else source_dir().
std::string data_dir();

// data_dir() + "/models/go1/quadctl.yaml": what every command runs with unless --config is given.
std::string default_config_path();

}  // namespace quadctl
