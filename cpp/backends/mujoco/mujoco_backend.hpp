// The Go1 in MuJoCo 2.2.2: loads an MJCF scene, runs the Go1 motor law
//   tau = tau_ff + Kp (q_des - q) + Kd (dq_des - dq)
// at every physics sub-step from the last written MotorCommands (the motor MCU's inner loop,
// docs/go1-protocol.md §10.1), clamps it to the actuator forcerange, and reports joints, IMU, foot
// contacts and ground truth in the Go1 SDK order. Headless; the viewer is not part of this.
//
// The scene must name its parts like models/go1/go1.xml (docs/model-choices.md): joints
// "<LEG>_<hip|thigh|calf>_joint" (hinges), torque motors "<LEG>_<hip|thigh|calf>" (gear 1) in SDK
// order, body "trunk" with a free joint, sensors imu_quat (framequat), imu_gyro (gyro), imu_acc
// (accelerometer) and "<LEG>_touch" (touch). Everything is looked up by name at construction;
// anything missing or of the wrong kind throws std::runtime_error naming the scene and the part.
//
// Per-tick calls (read, write, wait_next_tick) never allocate, lock or throw.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "backends/go1/go1_sensor_model.hpp"
#include "backends/mujoco/sim_world.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

// Where the robot starts (construction and reset()).
enum class InitialPose : uint8_t {
  // Lying on the floor on its folded legs, motors off: joints kLyingJoints on every leg, trunk
  // level, its height computed from the geometry so the lowest geom just touches z = 0 (0.1047 m
  // for go1.xml). The trunk rests on the thighs near the knees and on the feet; the calves sit on
  // their lower joint stop. See mujoco_backend.cpp for how the angles were found.
  Lying = 0,
  // The scene's "home" keyframe (go1.xml: (0, 0.9, -1.8) per leg, trunk at 0.285 m).
  Standing = 1,
};
const char* initial_pose_name(InitialPose p);

// Joint angles (hip, thigh, calf) of the lying pose: the resting state of go1.xml under zero
// torque, found by simulation. The calf rests 0.01 rad below the MJCF range (-2.721): MuJoCo's
// joint limit is soft and carries the lying load, so the measured calf angle reads like this.
constexpr std::array<double, 3> kLyingJoints = {0.0, 1.141, -2.731};

struct MujocoBackendOptions {
  std::string scene_path;         // MJCF scene (models/go1/scene.xml)
  double control_period = 0.001;  // [s] one tick of the controller
  // [s] MuJoCo step; 0 = the model's (go1.xml: 0.0005). Must divide the control period and be at
  // least kMinPhysicsTimestep (finer steps only cost time: 1e-7 s took 98 s per 0.05 s simulated).
  double physics_timestep = 0.0;
  InitialPose initial_pose = InitialPose::Lying;
  // Robot hung up (leg-tracking tests): the trunk is held still at (0, 0, suspended_height), level.
  // The trunk's mass and inertia are scaled up by kSuspendedMassScale and its own weight is
  // cancelled by an applied force, so the legs move as on a fixed base (gravity on the legs
  // included); the trunk's pose and velocity are reset to the hold pose after every sub-step.
  bool suspended = false;
  double suspended_height = 0.6;  // [m] trunk origin; 0.6 keeps stretched legs (0.446 m) off the floor
  // Apply the Go1 wire quantisation to tau / Kp / Kd (truncation toward zero to 1/256 Nm,
  // 1/32 Nm/rad, 1/16 Nm s/rad; q and dq go through float32), as the robot receives them.
  bool quantize_wire = false;
  // Kd of damping mode [Nm s/rad]. Unitree's Gazebo uses 20; here 10 keeps the explicit motor
  // damping well inside the 0.5 ms Euler step (dt Kd max eig(M^-1 of the legs) = 0.77 < 1, no
  // step-to-step ringing; 20 gives 1.53: stable but ringing; > 26 is unstable).
  double damping_kd = 10.0;
  double contact_threshold = 5.0;  // [N] a foot is in contact above this normal force (stance ~32 N)
  // The sensors read() reports: ideal (the default) = the simulator's exact state, above; go1 =
  // the measured fields as a Go1 reports them (backends/go1/go1_sensor_model.hpp: foot_force then in
  // raw counts and foot_contact from them, contact_threshold unused). reset() reseeds.
  SensorSettings sensors;
  // The world (backends/mujoco/sim_world.hpp): with apply_world, `world`'s foot-ground friction, payload
  // and terrain are applied to the loaded scene (whose file must then be the terrain's scene,
  // terrain_scene_path); without, the scene is used as it is (tests' small models).
  bool apply_world = false;
  SimWorldSettings world;
};

constexpr double kMinPhysicsTimestep = 1e-5;  // [s] 100 sub-steps per 1 ms tick

class MujocoBackend : public RobotBackend {
 public:
  // Trunk mass/inertia factor in suspended mode.
  static constexpr double kSuspendedMassScale = 1e6;

  // Loads the scene and puts the robot in options.initial_pose. Throws std::runtime_error on a
  // missing or bad scene file (names the file and quotes MuJoCo's error), a missing or wrong
  // part, a timestep that does not divide the control period, or a bad option value.
  explicit MujocoBackend(const MujocoBackendOptions& options);
  ~MujocoBackend() override;
  MujocoBackend(const MujocoBackend&) = delete;
  MujocoBackend& operator=(const MujocoBackend&) = delete;

  const char* name() const override { return "mujoco"; }
  double control_period() const override { return control_period_; }
  // The scene is loaded by the constructor: configure() only checks it has not diverged since.
  BackendStatus configure() override;
  BackendStatus activate() override;    // Ok (a simulated robot needs no start-up)
  BackendStatus deactivate() override;  // every motor in damping mode
  // State after the last tick: joints, the torque applied at the last sub-step, IMU (quaternion
  // and gyro of the current state; accelerometer and touch from the last sub-step's forces),
  // foot contact and normal force (touch sensor), ground truth. Error once the sim diverged.
  // With options.sensors.model go1 the measured fields are the Go1's readings (one call = one
  // sensor sample: call it once per tick).
  BackendStatus read(RobotState& state) override;
  // Stores the commands for the next tick. A command with a non-finite field or a negative gain
  // is rejected: the motors go to damping mode until the next valid command (command_rejected()
  // tells; the applied damping torque shows in RobotState::tau). Always Ok unless diverged.
  BackendStatus write(const MotorCommands& commands) override;
  // substeps() physics steps, the motor law applied at each. Error (latched until reset) when
  // the simulation diverges: non-finite qpos/qvel/qacc or a MuJoCo bad-number / full-buffer warning.
  BackendStatus wait_next_tick() override;

  // Back to time 0 in `pose` (suspension kept), zero-torque command, errors cleared. Throws for
  // Standing when the scene has no "home" keyframe.
  void reset(InitialPose pose);

  // For tests and tools. After editing data()'s qpos/qvel, call mj_forward(model(), data()).
  const mjModel* model() const { return m_; }
  mjData* data() { return d_; }
  int substeps() const { return substeps_; }
  double timestep() const;
  const MujocoBackendOptions& options() const { return options_; }
  bool command_rejected() const { return command_rejected_; }  // last write() was rejected
  bool damping_active() const { return damping_active_; }      // motors in damping mode now
  uint64_t rejected_commands() const { return rejected_count_; }
  bool diverged() const { return diverged_; }
  const char* error_message() const override { return error_; }  // why the sim diverged ("" if not)
  // Actuator torque limits [Nm] from the model (forcerange, and ctrlrange when limited).
  const std::array<double, kNumJoints>& torque_min() const { return tau_min_; }
  const std::array<double, kNumJoints>& torque_max() const { return tau_max_; }
  // Trunk height of the lying pose [m], from the geometry.
  double lying_height() const { return lying_height_; }

  // A force [N] (world frame) at the trunk's centre of mass for `duration` [s] from the next
  // physics step on (rounded to whole physics steps, at least one), added to any other push
  // under way. False (nothing applied) for a non-finite force, a duration outside (0, 10] s or
  // when kMaxPushes pushes are already under way. No allocation.
  static constexpr int kMaxPushes = 8;
  bool push_trunk(const double force[3], double duration) override;
  int pushes_under_way() const { return num_pushes_; }
  int trunk_body() const { return trunk_body_; }

 private:
  // One motor's law after sentinels, damping mode and quantisation have been resolved.
  struct ServoLaw {
    double q_des = 0.0, dq_des = 0.0, kp = 0.0, kd = 0.0, tau_ff = 0.0;
  };
  void set_damping_law();
  void apply_motor_law();
  void hold_trunk();
  int bad_state() const;
  bool check_divergence(double t);
  void compute_lying_height();
  void apply_world();
  void apply_terrain();
  void apply_payload();
  void apply_pushes();

  MujocoBackendOptions options_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  double control_period_ = 0.001;
  int substeps_ = 1;

  std::array<int, kNumJoints> qpos_adr_{}, dof_adr_{}, actuator_{};
  std::array<double, kNumJoints> tau_min_{}, tau_max_{};
  int trunk_body_ = -1, trunk_qpos_ = 0, trunk_dof_ = 0;
  int imu_quat_adr_ = 0, imu_gyro_adr_ = 0, imu_acc_adr_ = 0;
  std::array<int, kNumLegs> touch_adr_{};
  int home_key_ = -1;
  double lying_height_ = 0.0;

  Go1SensorModel sensors_;  // Ideal: does nothing
  std::array<ServoLaw, kNumJoints> law_{};
  std::array<double, kNumJoints> tau_applied_{};
  std::array<double, kNumJoints> tau_peak_{};  // max |tau| over the sub-steps since the last read
  bool command_rejected_ = false;
  bool damping_active_ = false;
  uint64_t rejected_count_ = 0;
  bool diverged_ = false;
  std::array<int, 8> warning_seen_{};
  struct Push {
    double force[3] = {0, 0, 0};
    long steps_left = 0;  // physics steps it still acts
  };
  std::array<Push, kMaxPushes> pushes_{};
  int num_pushes_ = 0;
  char error_[160] = "";
};

// Start-up check that the controller and the simulator agree on the robot: the rotor armature
// of every joint (config model.rotor_armature vs the MJCF joint's armature) and the effort limits
// (URDF vs the actuator forcerange). Throws std::runtime_error naming both values.
void check_model_agreement(const MujocoBackend& backend, const QuadrupedModel& model,
                           const std::array<double, 3>& rotor_armature, const std::string& config_source);

// MuJoCo's default warning handler prints and appends to MUJOCO_LOG.TXT: I/O on the control
// thread. capture_mujoco_warnings() replaces it (process-wide) with one that keeps a count and the
// last message (the backend detects divergence from mjData's counters itself).
void capture_mujoco_warnings();
long mujoco_warning_count();
const char* last_mujoco_warning();

// Throws std::runtime_error("MuJoCo scene '<path>': <what>"): a scene the backend cannot use
// (mujoco_backend.cpp, mujoco_world.cpp).
[[noreturn]] void scene_error(const std::string& path, const std::string& what);

}  // namespace quadctl
