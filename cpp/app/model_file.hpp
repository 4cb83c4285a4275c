// Reading the robot model's URDF file (the core builds the model from its text and does no I/O).
#pragma once

#include <string>

#include "core/leg_model.hpp"

namespace quadctl {

// The model of the URDF file at `urdf_path` (load_quadruped_model_from_string, core/leg_model.hpp,
// with the file's path in every message). Throws std::runtime_error when the file cannot be read.
QuadrupedModel load_quadruped_model(const std::string& urdf_path);

}  // namespace quadctl
