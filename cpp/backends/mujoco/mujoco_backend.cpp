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

void scene_error(const std::string& path, const std::string& what) {
  throw std::runtime_error("MuJoCo scene '" + path + "': " + what);
}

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

}  // namespace quadctl
