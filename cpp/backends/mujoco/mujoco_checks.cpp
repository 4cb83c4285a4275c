// What MujocoBackend is checked against at start-up (the model files' agreement with the
// controller's URDF and config) and MuJoCo's warnings, counted instead of printed.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "backends/mujoco/mujoco_backend.hpp"

namespace quadctl {

void check_model_agreement(const MujocoBackend& backend, const QuadrupedModel& model,
                           const std::array<double, 3>& rotor_armature, const std::string& config_source) {
  const mjModel* m = backend.model();
  for (int j = 0; j < kNumJoints; ++j) {
    const std::string& name = model.legs[j / 3].joint_names[j % 3];
    const int jid = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    const double mj_armature = jid >= 0 ? m->dof_armature[m->jnt_dofadr[jid]] : NAN;
    if (!(std::abs(mj_armature - rotor_armature[j % 3]) <= 1e-12))
      throw std::runtime_error("config '" + config_source + "': model.rotor_armature[" +
                               std::to_string(j % 3) + "] = " + std::to_string(rotor_armature[j % 3]) +
                               " but the MJCF joint " + name + " has armature " +
                               std::to_string(mj_armature));
  }
  for (int j = 0; j < kNumJoints; ++j) {
    const double effort = model.legs[j / 3].limits[j % 3].effort;
    if (std::abs(backend.torque_max()[j] - effort) > 1e-9 ||
        std::abs(backend.torque_min()[j] + effort) > 1e-9)
      throw std::runtime_error("model files disagree: " + model.legs[j / 3].joint_names[j % 3] +
                               " effort limit " + std::to_string(effort) + " (URDF) vs actuator forcerange " +
                               std::to_string(backend.torque_max()[j]) + " (MJCF)");
  }
}

namespace {
char g_last_warning[256] = "";
std::atomic<long> g_warnings{0};
void keep_warning(const char* msg) {
  std::snprintf(g_last_warning, sizeof(g_last_warning), "%s", msg);
  g_warnings.fetch_add(1);
}
}  // namespace

void capture_mujoco_warnings() { mju_user_warning = keep_warning; }
long mujoco_warning_count() { return g_warnings.load(); }
const char* last_mujoco_warning() { return g_last_warning; }

}  // namespace quadctl
