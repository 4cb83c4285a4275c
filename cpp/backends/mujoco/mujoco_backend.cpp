#include "backends/mujoco/mujoco_backend.hpp"

#include "backends/go1/go1_wire.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace quadctl {

namespace {

// MuJoCo warnings that mean the physics is no longer trustworthy: a bad number (MuJoCo then
// resets the state by itself) or a full contact / constraint buffer (contacts are dropped).
constexpr int kFatalWarnings[] = {mjWARN_BADQPOS, mjWARN_BADQVEL,     mjWARN_BADQACC,
                                  mjWARN_BADCTRL, mjWARN_CONTACTFULL, mjWARN_CNSTRFULL};
constexpr int kNumFatalWarnings = sizeof(kFatalWarnings) / sizeof(kFatalWarnings[0]);

const char* warning_text(int w) {
  switch (w) {
    case mjWARN_BADQPOS: return "bad number in qpos";
    case mjWARN_BADQVEL: return "bad number in qvel";
    case mjWARN_BADQACC: return "bad number in qacc";
    case mjWARN_BADCTRL: return "bad number in ctrl";
    case mjWARN_CONTACTFULL: return "contact buffer full (nconmax)";
    case mjWARN_CNSTRFULL: return "constraint buffer full (njmax)";
    default: return "warning";
  }
}

[[noreturn]] void scene_error(const std::string& path, const std::string& what) {
  throw std::runtime_error("MuJoCo scene '" + path + "': " + what);
}

std::string part_name(int leg, int joint) { return std::string(leg_name(leg)) + "_" + joint_suffix(joint); }

bool finite_command(const MotorCommand& c) {
  return std::isfinite(c.q) && std::isfinite(c.dq) && std::isfinite(c.kp) && std::isfinite(c.kd) &&
         std::isfinite(c.tau) && c.kp >= 0.0 && c.kd >= 0.0;
}

// Lowest point of a geom along world z (centre minus its extent along z).
double geom_lowest_z(const mjModel* m, const mjData* d, int g) {
  const mjtNum* R = d->geom_xmat + 9 * g;  // row-major; row 2 = z of each geom axis
  const mjtNum* s = m->geom_size + 3 * g;
  const double z = d->geom_xpos[3 * g + 2];
  const double az = std::fabs(R[8]);
  switch (m->geom_type[g]) {
    case mjGEOM_SPHERE: return z - s[0];
    case mjGEOM_CAPSULE: return z - (az * s[1] + s[0]);
    case mjGEOM_CYLINDER: return z - (az * s[1] + s[0] * std::sqrt(std::max(0.0, 1.0 - az * az)));
    case mjGEOM_BOX: return z - (std::fabs(R[6]) * s[0] + std::fabs(R[7]) * s[1] + az * s[2]);
    case mjGEOM_ELLIPSOID:
      return z - std::sqrt(R[6] * R[6] * s[0] * s[0] + R[7] * R[7] * s[1] * s[1] + R[8] * R[8] * s[2] * s[2]);
    default: return z - m->geom_rbound[g];  // mesh etc.: bounding sphere
  }
}

}  // namespace

const char* initial_pose_name(InitialPose p) {
  switch (p) {
    case InitialPose::Lying: return "lying";
    case InitialPose::Standing: return "standing";
  }
  return "?";
}

// How kLyingJoints was found: go1.xml dropped from (0, 1.2, -2.7) with zero torque settles on the
// thigh boxes (near the knees) and the feet, the calves pressed on their stop, at thigh 1.141,
// calf -2.731 (hips opened by 0.006 to 0.025) and trunk z = 0.1041 after 3 s. Started from
// (0, 1.141, -2.731) with the trunk at the geometric height (lowest geom on the floor, 0.10466)
// it moves less than 1 mm and 0.003 rad in 1 s; the residual is the soft dry friction letting
// the hips creep open under the weight, about 2e-3 rad/s. Each foot then carries about 27 N.

MujocoBackend::MujocoBackend(const MujocoBackendOptions& options) : options_(options) {
  const std::string& path = options_.scene_path;
  if (path.empty()) throw std::runtime_error("MujocoBackend: the scene path is empty");
  auto check_option = [&](bool ok, const char* what) {
    if (!ok) scene_error(path, std::string("bad option: ") + what);
  };
  check_option(std::isfinite(options_.control_period) && options_.control_period > 0.0,
               "control_period must be > 0");
  check_option(
      std::isfinite(options_.physics_timestep) &&
          (options_.physics_timestep == 0.0 || (options_.physics_timestep >= kMinPhysicsTimestep &&
                                                options_.physics_timestep <= options_.control_period)),
      "physics_timestep must be 0 (the model's) or in [1e-05, the control period] s");
  check_option(std::isfinite(options_.damping_kd) && options_.damping_kd >= 0.0, "damping_kd must be >= 0");
  check_option(std::isfinite(options_.contact_threshold) && options_.contact_threshold >= 0.0,
               "contact_threshold must be >= 0");
  check_option(std::isfinite(options_.suspended_height), "suspended_height must be finite");
  try {
    sensors_ = Go1SensorModel(options_.sensors, options_.control_period);
  } catch (const std::invalid_argument& e) {
    scene_error(path, std::string("bad option: ") + e.what());
  }

  {  // MuJoCo also loads URDF files, and then fails on something else: say what the file is
    std::ifstream in(path);
    std::string head((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto strip = [&](const char* open, const char* close) {
      for (std::size_t a; (a = head.find(open)) != std::string::npos;) {
        const std::size_t b = head.find(close, a);
        head.erase(a, b == std::string::npos ? std::string::npos : b - a + std::strlen(close));
      }
    };
    strip("<!--", "-->");
    strip("<?", "?>");
    const std::size_t tag = head.find('<');
    if (tag != std::string::npos && head.compare(tag, 6, "<robot") == 0)
      scene_error(path,
                  "is a URDF (<robot>), not an MJCF scene (<mujoco>): model.mjcf names the MuJoCo scene");
  }
  char err[1000] = "";
  m_ = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
  if (!m_) {
    std::string why = err[0] ? err : "unknown error";
    while (!why.empty() && std::isspace(static_cast<unsigned char>(why.back()))) why.pop_back();
    scene_error(path, "MuJoCo could not load it: " + why);
  }

  try {
    // --- timing: whole physics steps per control period ---
    const double dt = options_.physics_timestep > 0.0 ? options_.physics_timestep : m_->opt.timestep;
    control_period_ = options_.control_period;
    const double ratio = control_period_ / dt;
    const long long n = std::llround(ratio);
    if (n < 1 || std::fabs(static_cast<double>(n) * dt - control_period_) > 1e-9 * control_period_) {
      char msg[200];
      std::snprintf(msg, sizeof(msg),
                    "physics timestep %.9g s does not divide the control period %.9g s (ratio %.9g)", dt,
                    control_period_, ratio);
      scene_error(path, msg);
    }
    m_->opt.timestep = dt;
    substeps_ = static_cast<int>(n);
    if (m_->opt.integrator == mjINT_RK4)
      scene_error(path, "integrator RK4 is not supported (the motor law runs between mj_step2 and "
                        "mj_step1, which integrate with Euler or implicit)");

    // --- joints, by name, in SDK order ---
    for (int leg = 0; leg < kNumLegs; ++leg) {
      for (int j = 0; j < kJointsPerLeg; ++j) {
        const int i = kJointsPerLeg * leg + j;
        const std::string jname = part_name(leg, j) + "_joint";
        const int jid = mj_name2id(m_, mjOBJ_JOINT, jname.c_str());
        if (jid < 0) scene_error(path, "joint '" + jname + "' not found");
        if (m_->jnt_type[jid] != mjJNT_HINGE) scene_error(path, "joint '" + jname + "' must be a hinge");
        qpos_adr_[i] = m_->jnt_qposadr[jid];
        dof_adr_[i] = m_->jnt_dofadr[jid];

        // --- its motor: same name without "_joint", at the same index (SDK order) ---
        const std::string aname = part_name(leg, j);
        const int aid = mj_name2id(m_, mjOBJ_ACTUATOR, aname.c_str());
        if (aid < 0) scene_error(path, "actuator '" + aname + "' not found");
        if (aid != i)
          scene_error(path, "actuator '" + aname + "' is number " + std::to_string(aid) + ", expected " +
                                std::to_string(i) +
                                ": actuators must follow the joint order FR, FL, RR, RL x hip, thigh, calf");
        if (m_->actuator_trntype[aid] != mjTRN_JOINT || m_->actuator_trnid[2 * aid] != jid)
          scene_error(path, "actuator '" + aname + "' must drive joint '" + jname + "'");
        const mjtNum* gear = m_->actuator_gear + 6 * aid;
        if (m_->actuator_dyntype[aid] != mjDYN_NONE || m_->actuator_gaintype[aid] != mjGAIN_FIXED ||
            m_->actuator_gainprm[mjNGAIN * aid] != 1.0 || m_->actuator_biastype[aid] != mjBIAS_NONE ||
            gear[0] != 1.0)
          scene_error(path,
                      "actuator '" + aname +
                          "' must be a torque motor (<motor gear=\"1\">): the backend computes the torque");
        actuator_[i] = aid;
        double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
        if (m_->actuator_forcelimited[aid]) {
          lo = std::max(lo, m_->actuator_forcerange[2 * aid]);
          hi = std::min(hi, m_->actuator_forcerange[2 * aid + 1]);
        }
        if (m_->actuator_ctrllimited[aid]) {  // MuJoCo clamps ctrl too
          lo = std::max(lo, m_->actuator_ctrlrange[2 * aid]);
          hi = std::min(hi, m_->actuator_ctrlrange[2 * aid + 1]);
        }
        tau_min_[i] = lo;
        tau_max_[i] = hi;
      }
    }
    if (m_->nu != kNumJoints)
      scene_error(path, "has " + std::to_string(m_->nu) + " actuators, the Go1 needs exactly 12");

    // --- trunk with its free joint ---
    trunk_body_ = mj_name2id(m_, mjOBJ_BODY, "trunk");
    if (trunk_body_ < 0) scene_error(path, "body 'trunk' not found");
    if (m_->body_jntnum[trunk_body_] < 1 || m_->jnt_type[m_->body_jntadr[trunk_body_]] != mjJNT_FREE)
      scene_error(path, "body 'trunk' must have a free joint (<freejoint/>)");
    trunk_qpos_ = m_->jnt_qposadr[m_->body_jntadr[trunk_body_]];
    trunk_dof_ = m_->jnt_dofadr[m_->body_jntadr[trunk_body_]];

    // --- sensors ---
    auto sensor = [&](const std::string& sname, int type, int dim, const char* kind) {
      const int sid = mj_name2id(m_, mjOBJ_SENSOR, sname.c_str());
      if (sid < 0) scene_error(path, "sensor '" + sname + "' not found");
      if (m_->sensor_type[sid] != type || m_->sensor_dim[sid] != dim)
        scene_error(path, "sensor '" + sname + "' must be a " + kind);
      return m_->sensor_adr[sid];
    };
    imu_quat_adr_ = sensor("imu_quat", mjSENS_FRAMEQUAT, 4, "framequat");
    imu_gyro_adr_ = sensor("imu_gyro", mjSENS_GYRO, 3, "gyro");
    imu_acc_adr_ = sensor("imu_acc", mjSENS_ACCELEROMETER, 3, "accelerometer");
    for (int leg = 0; leg < kNumLegs; ++leg)
      touch_adr_[leg] = sensor(std::string(leg_name(leg)) + "_touch", mjSENS_TOUCH, 1, "touch sensor");

    home_key_ = mj_name2id(m_, mjOBJ_KEY, "home");
    if (home_key_ < 0 && options_.initial_pose == InitialPose::Standing)
      scene_error(path, "keyframe 'home' not found (it is the standing pose)");

    if (options_.apply_world) {
      try {
        validate(options_.world);
      } catch (const std::invalid_argument& e) {
        scene_error(path, std::string("bad option: ") + e.what());
      }
      apply_world();
    }

    d_ = mj_makeData(m_);
    if (!d_) scene_error(path, "mj_makeData failed");
    if (options_.apply_world && options_.world.payload_mass > 0.0) apply_payload();

    if (options_.suspended) {
      // Heavy trunk: the legs' reaction moves it by ~1e-7 of what it would, so within a step the
      // legs see a fixed base. Its subtree masses follow (only subtree-COM quantities use them).
      const double added = (kSuspendedMassScale - 1.0) * m_->body_mass[trunk_body_];
      m_->body_mass[trunk_body_] *= kSuspendedMassScale;
      for (int k = 0; k < 3; ++k) m_->body_inertia[3 * trunk_body_ + k] *= kSuspendedMassScale;
      for (int b = trunk_body_;; b = m_->body_parentid[b]) {
        m_->body_subtreemass[b] += added;
        if (b == 0) break;
      }
    }
    compute_lying_height();
    reset(options_.initial_pose);
  } catch (...) {
    if (d_) mj_deleteData(d_);
    mj_deleteModel(m_);
    d_ = nullptr;
    m_ = nullptr;
    throw;
  }
}

namespace {

// Bounding sphere of a box of half sizes s (MuJoCo's geom_rbound).
double box_rbound(const mjtNum* s) { return std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]); }

void set_box(mjModel* m, int g, double hx, double hy, double hz, double x, double z) {
  mjtNum* s = m->geom_size + 3 * g;
  s[0] = hx;
  s[1] = hy;
  s[2] = hz;
  m->geom_rbound[g] = box_rbound(s);
  m->geom_pos[3 * g] = x;
  m->geom_pos[3 * g + 1] = 0.0;
  m->geom_pos[3 * g + 2] = z;
}

// A smooth random surface in [0, 1]: uniform random heights on a lattice of `cell` [m], joined by
// smoothstep interpolation, faded to 0 over the outer `cell` so the edges meet the floor. Row r
// is y, column c is x (MuJoCo's hfield layout).
void rough_heights(float* data, int nrow, int ncol, double size_x, double size_y, uint64_t seed) {
  constexpr double kCell = 0.1;  // [m] bump spacing, about a foot's step length / 2
  const int nx = static_cast<int>(std::ceil(2.0 * size_x / kCell)) + 1;
  const int ny = static_cast<int>(std::ceil(2.0 * size_y / kCell)) + 1;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<double> lattice(static_cast<std::size_t>(nx) * ny);
  for (double& v : lattice) v = uniform(rng);
  const auto smooth = [](double u) { return u * u * (3.0 - 2.0 * u); };
  for (int r = 0; r < nrow; ++r) {
    const double y = (nrow > 1 ? 2.0 * size_y * r / (nrow - 1) : 0.0);  // from the -y edge
    for (int c = 0; c < ncol; ++c) {
      const double x = (ncol > 1 ? 2.0 * size_x * c / (ncol - 1) : 0.0);
      const int i = std::min(static_cast<int>(x / kCell), nx - 2),
                j = std::min(static_cast<int>(y / kCell), ny - 2);
      const double u = smooth(std::min(1.0, x / kCell - i)), v = smooth(std::min(1.0, y / kCell - j));
      const auto at = [&](int a, int b) { return lattice[static_cast<std::size_t>(b) * nx + a]; };
      const double h = (1 - v) * ((1 - u) * at(i, j) + u * at(i + 1, j)) +
                       v * ((1 - u) * at(i, j + 1) + u * at(i + 1, j + 1));
      const double edge = std::min({x, y, 2.0 * size_x - x, 2.0 * size_y - y}) / kCell;
      data[r * ncol + c] = static_cast<float>(h * smooth(std::clamp(edge, 0.0, 1.0)));
    }
  }
}

}  // namespace

// The world of options.world on the loaded model (before mj_makeData): the feet's friction, the
// terrain's geoms placed and sized. Throws (scene_error) for a missing part.
void MujocoBackend::apply_world() {
  const std::string& path = options_.scene_path;
  const SimWorldSettings& w = options_.world;
  int foot_priority = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const std::string name = std::string(leg_name(leg)) + "_foot";
    const int g = mj_name2id(m_, mjOBJ_GEOM, name.c_str());
    if (g < 0) scene_error(path, "geom '" + name + "' not found (sim.floor_friction is the feet's friction)");
    for (int k = 0; k < 3; ++k) m_->geom_friction[3 * g + k] = w.floor_friction[k];
    foot_priority = std::max(foot_priority, m_->geom_priority[g]);
  }
  apply_terrain();
  if (w.terrain.type == TerrainType::Slippery) {
    const int patch = mj_name2id(m_, mjOBJ_GEOM, "terrain_patch");
    if (m_->geom_priority[patch] <= foot_priority)
      scene_error(path, "geom 'terrain_patch' must have a higher priority than the feet (" +
                            std::to_string(foot_priority) + ") for its friction to act");
  }
}

void MujocoBackend::apply_terrain() {
  const std::string& path = options_.scene_path;
  const TerrainSettings& t = options_.world.terrain;
  const auto geom = [&](const char* name) {
    const int g = mj_name2id(m_, mjOBJ_GEOM, name);
    if (g < 0)
      scene_error(path, std::string("geom '") + name + "' not found (terrain " + terrain_type_name(t.type) +
                            ": model.mjcf's folder must hold its terrain_" + terrain_type_name(t.type) +
                            ".xml)");
    if (m_->geom_bodyid[g] != 0)
      scene_error(path, std::string("geom '") + name + "' must belong to the world body");
    return g;
  };
  const auto need_box = [&](int g, const char* name) {
    if (m_->geom_type[g] != mjGEOM_BOX) scene_error(path, std::string("geom '") + name + "' must be a box");
  };
  const double half_w = 0.5 * t.width;
  switch (t.type) {
    case TerrainType::Flat: return;
    case TerrainType::Step: {  // a box across the path, its top step_height above the floor
      const int g = geom("terrain_step");
      need_box(g, "terrain_step");
      set_box(m_, g, 0.5 * t.length, half_w, 0.5 * t.step_height, t.start + 0.5 * t.length,
              0.5 * t.step_height);
      return;
    }
    case TerrainType::Ramp: {  // an inclined box whose top face rises from (start, 0), then a plateau
      const int g = geom("terrain_ramp"), top = geom("terrain_ramp_top");
      need_box(g, "terrain_ramp");
      need_box(top, "terrain_ramp_top");
      constexpr double kHalfThickness = 0.1, kPlateau = 3.0;  // [m]
      const double th = t.ramp_angle, a = 0.5 * t.length / std::cos(th), rise = t.length * std::tan(th);
      set_box(m_, g, a, half_w, kHalfThickness, t.start + a * std::cos(th) + kHalfThickness * std::sin(th),
              a * std::sin(th) - kHalfThickness * std::cos(th));
      mjtNum* q = m_->geom_quat + 4 * g;  // about y by -angle: the box's x axis rises along world +x
      q[0] = std::cos(0.5 * th);
      q[1] = 0.0;
      q[2] = -std::sin(0.5 * th);
      q[3] = 0.0;
      set_box(m_, top, 0.5 * kPlateau, half_w, 0.5 * rise, t.start + t.length + 0.5 * kPlateau, 0.5 * rise);
      return;
    }
    case TerrainType::Rough: {
      const int g = geom("terrain_rough");
      if (m_->geom_type[g] != mjGEOM_HFIELD || m_->geom_dataid[g] < 0)
        scene_error(path, "geom 'terrain_rough' must be a heightfield (type hfield)");
      const int h = m_->geom_dataid[g];
      mjtNum* hs = m_->hfield_size + 4 * h;
      hs[0] = 0.5 * t.length;
      hs[1] = half_w;
      hs[2] = t.rough_amplitude;  // elevation = data (in [0, 1]) x this
      m_->geom_size[3 * g] = hs[0];
      m_->geom_size[3 * g + 1] = hs[1];
      m_->geom_rbound[g] = std::sqrt(hs[0] * hs[0] + hs[1] * hs[1] + (hs[2] + hs[3]) * (hs[2] + hs[3]));
      m_->geom_pos[3 * g] = t.start + 0.5 * t.length;
      m_->geom_pos[3 * g + 1] = 0.0;
      m_->geom_pos[3 * g + 2] = 0.0;
      rough_heights(m_->hfield_data + m_->hfield_adr[h], m_->hfield_nrow[h], m_->hfield_ncol[h], hs[0], hs[1],
                    t.rough_seed);
      return;
    }
    case TerrainType::Slippery: {  // the floor plane replaced by boxes flush with it: near, patch, far
      const int floor = geom("floor");
      m_->geom_contype[floor] = 0;
      m_->geom_conaffinity[floor] = 0;
      const int near = geom("terrain_ground_near"), patch = geom("terrain_patch"),
                far = geom("terrain_ground_far");
      for (int g : {near, patch, far})
        need_box(g, "terrain_ground_near, terrain_patch and terrain_ground_far");
      constexpr double kHalfDepth = 0.5, kBack = 20.0, kAhead = 40.0, kHalfWidth = 20.0;  // [m]
      set_box(m_, near, 0.5 * (t.start + kBack), kHalfWidth, kHalfDepth, 0.5 * (t.start - kBack),
              -kHalfDepth);
      set_box(m_, patch, 0.5 * t.length, kHalfWidth, kHalfDepth, t.start + 0.5 * t.length, -kHalfDepth);
      set_box(m_, far, 0.5 * kAhead, kHalfWidth, kHalfDepth, t.start + t.length + 0.5 * kAhead, -kHalfDepth);
      m_->geom_friction[3 * patch] = t.patch_friction;
      m_->geom_friction[3 * patch + 1] = options_.world.floor_friction[1];
      m_->geom_friction[3 * patch + 2] = options_.world.floor_friction[2];
      return;
    }
  }
}

// A point mass fixed to the trunk: the trunk's mass, centre of mass and inertia (about the new
// centre, re-diagonalised) change; the model's derived constants are recomputed (mj_setConst).
void MujocoBackend::apply_payload() {
  const SimWorldSettings& w = options_.world;
  const int b = trunk_body_;
  const double M = m_->body_mass[b], mp = w.payload_mass, total = M + mp;
  const Eigen::Vector3d c(m_->body_ipos[3 * b], m_->body_ipos[3 * b + 1], m_->body_ipos[3 * b + 2]);
  const Eigen::Vector3d p(w.payload_position[0], w.payload_position[1], w.payload_position[2]);
  const mjtNum* iq = m_->body_iquat + 4 * b;
  const Eigen::Matrix3d R = Eigen::Quaterniond(iq[0], iq[1], iq[2], iq[3]).toRotationMatrix();
  const Eigen::Vector3d diag(m_->body_inertia[3 * b], m_->body_inertia[3 * b + 1],
                             m_->body_inertia[3 * b + 2]);
  const Eigen::Vector3d cn = (M * c + mp * p) / total;
  const auto shift = [](double mass, const Eigen::Vector3d& d) {  // parallel axis theorem
    return (mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose())).eval();
  };
  const Eigen::Matrix3d I = R * diag.asDiagonal() * R.transpose() + shift(M, c - cn) + shift(mp, p - cn);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  Eigen::Matrix3d V = eig.eigenvectors();
  if (V.determinant() < 0) V.col(2) = -V.col(2);
  const Eigen::Quaterniond qn(V);
  m_->body_mass[b] = total;
  for (int k = 0; k < 3; ++k) {
    m_->body_ipos[3 * b + k] = cn[k];
    m_->body_inertia[3 * b + k] = eig.eigenvalues()[k];
  }
  m_->body_iquat[4 * b] = qn.w();
  m_->body_iquat[4 * b + 1] = qn.x();
  m_->body_iquat[4 * b + 2] = qn.y();
  m_->body_iquat[4 * b + 3] = qn.z();
  for (int a = b;; a = m_->body_parentid[a]) {
    m_->body_subtreemass[a] += mp;
    if (a == 0) break;
  }
  mj_setConst(m_, d_);
}

bool MujocoBackend::push_trunk(const double force[3], double duration) {
  if (!(std::isfinite(force[0]) && std::isfinite(force[1]) && std::isfinite(force[2])) ||
      !(duration > 0.0 && duration <= 10.0) || num_pushes_ >= kMaxPushes)
    return false;
  Push& p = pushes_[num_pushes_++];
  for (int k = 0; k < 3; ++k) p.force[k] = force[k];
  p.steps_left = std::max(1L, std::lround(duration / m_->opt.timestep));
  return true;
}

// Before a physics step with pushes under way: their sum (plus the suspended trunk's weight
// compensation) at the trunk's centre of mass; a push that has acted its steps is removed.
void MujocoBackend::apply_pushes() {
  double f[3] = {0.0, 0.0, 0.0};
  if (options_.suspended)
    for (int k = 0; k < 3; ++k) f[k] = -m_->body_mass[trunk_body_] * m_->opt.gravity[k];
  int kept = 0;
  for (int i = 0; i < num_pushes_; ++i) {
    Push& p = pushes_[i];
    if (p.steps_left <= 0) continue;
    for (int k = 0; k < 3; ++k) f[k] += p.force[k];
    --p.steps_left;
    pushes_[kept++] = p;
  }
  num_pushes_ = kept;
  for (int k = 0; k < 3; ++k) d_->xfrc_applied[6 * trunk_body_ + k] = f[k];
}

MujocoBackend::~MujocoBackend() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

double MujocoBackend::timestep() const { return m_->opt.timestep; }

// Lying trunk height: joints at kLyingJoints, trunk level at z = 0, lowest robot geom -> floor.
void MujocoBackend::compute_lying_height() {
  mj_resetData(m_, d_);
  for (int k = 0; k < 7; ++k) d_->qpos[trunk_qpos_ + k] = (k == 3) ? 1.0 : 0.0;
  for (int i = 0; i < kNumJoints; ++i) d_->qpos[qpos_adr_[i]] = kLyingJoints[i % kJointsPerLeg];
  mj_kinematics(m_, d_);
  double lowest = std::numeric_limits<double>::infinity();
  for (int g = 0; g < m_->ngeom; ++g) {
    if (m_->geom_bodyid[g] == 0 || m_->geom_type[g] == mjGEOM_PLANE) continue;  // the world's (floor)
    if (m_->body_rootid[m_->geom_bodyid[g]] != m_->body_rootid[trunk_body_]) continue;
    lowest = std::min(lowest, geom_lowest_z(m_, d_, g));
  }
  if (!std::isfinite(lowest)) scene_error(options_.scene_path, "the robot has no geoms");
  lying_height_ = -lowest;
}

void MujocoBackend::reset(InitialPose pose) {
  if (pose == InitialPose::Standing) {
    if (home_key_ < 0)
      scene_error(options_.scene_path, "keyframe 'home' not found (it is the standing pose)");
    mj_resetDataKeyframe(m_, d_, home_key_);
  } else {
    mj_resetData(m_, d_);
    const double base[7] = {0.0, 0.0, lying_height_, 1.0, 0.0, 0.0, 0.0};
    for (int k = 0; k < 7; ++k) d_->qpos[trunk_qpos_ + k] = base[k];
    for (int i = 0; i < kNumJoints; ++i) d_->qpos[qpos_adr_[i]] = kLyingJoints[i % kJointsPerLeg];
  }
  if (options_.suspended) {
    // Cancel the (heavy) trunk's own weight at its COM; the legs keep theirs.
    for (int k = 0; k < 3; ++k)
      d_->xfrc_applied[6 * trunk_body_ + k] = -m_->body_mass[trunk_body_] * m_->opt.gravity[k];
    hold_trunk();
  }
  for (int a = 0; a < m_->nu; ++a) d_->ctrl[a] = 0.0;
  law_.fill(ServoLaw{});  // zero torque, no gains
  tau_applied_.fill(0.0);
  tau_peak_.fill(0.0);
  command_rejected_ = false;
  damping_active_ = false;
  rejected_count_ = 0;
  diverged_ = false;
  error_[0] = '\0';
  sensors_.reset(options_.sensors.seed);
  num_pushes_ = 0;
  mj_forward(m_, d_);
  for (int k = 0; k < kNumFatalWarnings; ++k) warning_seen_[k] = d_->warning[kFatalWarnings[k]].number;
}

void MujocoBackend::hold_trunk() {
  mjtNum* q = d_->qpos + trunk_qpos_;
  q[0] = 0.0;
  q[1] = 0.0;
  q[2] = options_.suspended_height;
  q[3] = 1.0;
  q[4] = q[5] = q[6] = 0.0;
  for (int k = 0; k < 6; ++k) d_->qvel[trunk_dof_ + k] = 0.0;
}

void MujocoBackend::set_damping_law() {
  // Damping mode (0x00), as Unitree's Gazebo model: Kp = 0, dq_des = 0, Kd = damping_kd, tau = 0.
  for (ServoLaw& l : law_) l = ServoLaw{0.0, 0.0, 0.0, options_.damping_kd, 0.0};
  damping_active_ = true;
}

BackendStatus MujocoBackend::write(const MotorCommands& commands) {
  if (diverged_) return BackendStatus::Error;
  if (commands.damping) {
    set_damping_law();
    command_rejected_ = false;
    return BackendStatus::Ok;
  }
  for (const MotorCommand& c : commands.joint) {
    if (!finite_command(c)) {
      set_damping_law();
      command_rejected_ = true;
      ++rejected_count_;
      return BackendStatus::Ok;
    }
  }
  for (int i = 0; i < kNumJoints; ++i) {
    const MotorCommand& c = commands.joint[i];
    const MotorCommand w = options_.quantize_wire ? as_received(c) : c;  // the Go1 wire (go1_wire.hpp)
    const double q = w.q, dq = w.dq, kp = w.kp, kd = w.kd, tau = w.tau;
    ServoLaw& l = law_[i];
    const bool pos_off = (q == kPosStopF), vel_off = (dq == kVelStopF);  // SDK sentinels
    l.q_des = pos_off ? 0.0 : q;
    l.kp = pos_off ? 0.0 : kp;
    l.dq_des = vel_off ? 0.0 : dq;
    l.kd = vel_off ? 0.0 : kd;
    l.tau_ff = tau;
  }
  command_rejected_ = false;
  damping_active_ = false;
  return BackendStatus::Ok;
}

// The motor MCU's law from the current state, clamped to the actuator's torque limits.
void MujocoBackend::apply_motor_law() {
  for (int i = 0; i < kNumJoints; ++i) {
    const ServoLaw& l = law_[i];
    const double q = d_->qpos[qpos_adr_[i]], dq = d_->qvel[dof_adr_[i]];
    double tau = l.tau_ff + l.kp * (l.q_des - q) + l.kd * (l.dq_des - dq);
    tau = std::min(std::max(tau, tau_min_[i]), tau_max_[i]);
    tau_applied_[i] = tau;
    tau_peak_[i] = std::max(tau_peak_[i], std::abs(tau));
    d_->ctrl[actuator_[i]] = tau;
  }
}

// Non-finite state (also catches a state corrupted between ticks through data()).
int MujocoBackend::bad_state() const {
  for (int k = 0; k < m_->nq; ++k)
    if (!std::isfinite(d_->qpos[k])) return mjWARN_BADQPOS;
  for (int k = 0; k < m_->nv; ++k) {
    if (!std::isfinite(d_->qvel[k])) return mjWARN_BADQVEL;
    if (!std::isfinite(d_->qacc[k])) return mjWARN_BADQACC;
  }
  return -1;
}

// After a sub-step: a new fatal MuJoCo warning (its counters restart when MuJoCo auto-resets the
// state, hence "changed", not "grew") or a non-finite state. Latches the error.
bool MujocoBackend::check_divergence(double t) {
  int bad = bad_state();
  for (int k = 0; k < kNumFatalWarnings && bad < 0; ++k)
    if (d_->warning[kFatalWarnings[k]].number != warning_seen_[k]) bad = kFatalWarnings[k];
  if (bad < 0) return false;
  diverged_ = true;
  const bool auto_reset = bad == mjWARN_BADQPOS || bad == mjWARN_BADQVEL || bad == mjWARN_BADQACC;
  std::snprintf(error_, sizeof(error_), "simulation diverged at t = %.4f s: %s%s", t, warning_text(bad),
                auto_reset ? " (MuJoCo reset the state)" : "");
  return true;
}

BackendStatus MujocoBackend::wait_next_tick() {
  if (diverged_) return BackendStatus::Error;
  if (bad_state() >= 0) {
    check_divergence(d_->time);
    return BackendStatus::Error;
  }
  // Invariant: positions and velocities computed (mj_step1 stage) for the current state.
  for (int s = 0; s < substeps_; ++s) {
    const double t = d_->time;
    if (num_pushes_ > 0) apply_pushes();  // untouched when nothing pushes (bit for bit as before)
    apply_motor_law();
    mj_step2(m_, d_);  // actuation, acceleration, constraints, acc sensors, integrate
    if (options_.suspended) hold_trunk();
    mj_step1(m_, d_);  // positions, velocities, pos/vel sensors of the new state
    if (check_divergence(t)) return BackendStatus::Error;
  }
  return BackendStatus::Ok;
}

BackendStatus MujocoBackend::configure() { return diverged_ ? BackendStatus::Error : BackendStatus::Ok; }

BackendStatus MujocoBackend::activate() { return diverged_ ? BackendStatus::Error : BackendStatus::Ok; }

BackendStatus MujocoBackend::deactivate() {
  MotorCommands damping;
  damping.damping = true;
  return write(damping);
}

BackendStatus MujocoBackend::read(RobotState& state) {
  state.time = d_->time;
  for (int i = 0; i < kNumJoints; ++i) {
    state.q[i] = d_->qpos[qpos_adr_[i]];
    state.dq[i] = d_->qvel[dof_adr_[i]];
    state.tau[i] = tau_applied_[i];
    state.tau_peak[i] = std::max(tau_peak_[i], std::abs(tau_applied_[i]));
    tau_peak_[i] = 0.0;
  }
  const mjtNum* s = d_->sensordata;
  const mjtNum* quat = s + imu_quat_adr_;  // w, x, y, z: site (body) -> world
  state.imu.orientation = Eigen::Quaterniond(quat[0], quat[1], quat[2], quat[3]);
  state.imu.gyro = Eigen::Vector3d(s[imu_gyro_adr_], s[imu_gyro_adr_ + 1], s[imu_gyro_adr_ + 2]);
  state.imu.accelerometer = Eigen::Vector3d(s[imu_acc_adr_], s[imu_acc_adr_ + 1], s[imu_acc_adr_ + 2]);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    state.foot_force[leg] = s[touch_adr_[leg]];
    state.foot_contact[leg] = state.foot_force[leg] > options_.contact_threshold;
  }
  // Free joint: position and quaternion of the trunk frame; linear velocity in the world frame,
  // angular velocity in the trunk frame.
  const mjtNum* bq = d_->qpos + trunk_qpos_;
  const mjtNum* bv = d_->qvel + trunk_dof_;
  state.has_ground_truth = true;
  state.base_position = Eigen::Vector3d(bq[0], bq[1], bq[2]);
  state.base_orientation = Eigen::Quaterniond(bq[3], bq[4], bq[5], bq[6]);
  state.base_linear_velocity = Eigen::Vector3d(bv[0], bv[1], bv[2]);
  state.base_angular_velocity = Eigen::Vector3d(bv[3], bv[4], bv[5]);
  // The measured fields as a Go1 reports them (sensors.model: go1); ideal returns at once.
  sensors_.apply(state);
  return diverged_ ? BackendStatus::Error : BackendStatus::Ok;
}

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
