// The Go1's sensors as its low-level state reports them, applied to a simulator's ideal
// RobotState (docs/model-choices.md §5): IMU gyro and accelerometer with white noise and a
// drifting bias, the onboard attitude filter's orientation error (bounded roll/pitch, drifting
// yaw), quantised joint encoders, noisy joint velocities, foot force in raw counts (per-leg offset,
// gain, drift, noise; none on a Go1 Air) with the naive contact detector of the Go1 low-level
// backend, and a fixed latency of whole ticks. No MuJoCo: the MuJoCo backend applies it, and the
// emulator can.
//
// Only the MEASURED fields are replaced (q, dq, imu, foot_force, foot_contact); time, fresh,
// faults, tau, tau_peak and the ground truth (has_ground_truth, base_*) stay as they came.
// Deterministic: an own PRNG (xoshiro256** seeded by splitmix64, polar Gaussian), so a seed gives
// the same sequence whatever the standard library. Fixed size, no allocation after construction.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>

#include "common/settings_schema.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

enum class SensorModelKind : uint8_t {
  Ideal = 0,  // the simulator's state as it is (not one bit changed)
  Go1 = 1,    // what a Go1 reports
};
const char* sensor_model_name(SensorModelKind k);                 // "ideal", "go1"
SensorModelKind sensor_model_from_name(const std::string& name);  // throws std::invalid_argument

constexpr int kMaxSensorLatencyTicks = 8;

// The Go1 backends' foot contact from a raw footForce count (go1-low and this model alike): above
// the lowest reading of that foot so far (`floor`, lowered here) by `threshold` counts, an
// auto-zero. A foot loaded since the first reading is not in contact until it has been lifted.
inline bool raw_foot_contact(double raw, double& floor, double threshold) {
  floor = std::min(floor, raw);
  return raw - floor > threshold;
}

// Every figure of the model; the config's `sensors:` section has one key per field, same name.
// Noise densities are continuous-time (Kalibr's convention): per-sample sigma = density / sqrt(dt),
// bias random walk per sample = density * sqrt(dt). Defaults: docs/model-choices.md §5.
struct SensorSettings {
  SensorModelKind model = SensorModelKind::Ideal;
  uint64_t seed = 1;
  int latency_ticks = 1;  // 0..kMaxSensorLatencyTicks: reported at tick k = measured at k - latency
  // IMU gyroscope [rad/s]
  double gyro_noise_density = 2.4e-4;     // [rad/s/sqrt(Hz)] white noise
  double gyro_bias_initial = 3.5e-3;      // [rad/s] sigma of the constant bias drawn at reset
  double gyro_bias_random_walk = 2.0e-5;  // [rad/s^2/sqrt(Hz)]
  // IMU accelerometer [m/s^2]
  double accelerometer_noise_density = 1.8e-3;     // [m/s^2/sqrt(Hz)]
  double accelerometer_bias_initial = 0.05;        // [m/s^2]
  double accelerometer_bias_random_walk = 3.0e-4;  // [m/s^3/sqrt(Hz)]
  // Orientation of the onboard attitude filter: roll/pitch error a first-order Gauss-Markov
  // process (stationary sigma, time constant), yaw error a constant random rate plus a random walk.
  double attitude_tilt_error = 0.0087;        // [rad] sigma of roll and pitch error (0.5 deg)
  double attitude_tilt_time_constant = 30.0;  // [s]
  double attitude_yaw_drift_rate = 1.0e-4;    // [rad/s] sigma of the constant yaw rate
  double attitude_yaw_random_walk = 2.4e-4;   // [rad/sqrt(s)] (the gyro's angle random walk)
  // Joints
  std::array<double, 3> joint_encoder_resolution = {3.2e-5, 3.2e-5, 2.1e-5};  // [rad] hip, thigh, calf
  double joint_velocity_noise = 0.02;                                         // [rad/s] white, per sample
  // Foot force sensors (raw counts, like footForce[4])
  bool foot_force_sensors = true;  // false: a Go1 Air, every foot reads 0 and no contact
  std::array<double, kNumLegs> foot_force_offset = {18.0, 24.0, 12.0, 21.0};  // [counts] FR, FL, RR, RL
  std::array<double, kNumLegs> foot_force_gain = {10.0, 10.0, 10.0, 10.0};    // [counts/N]
  double foot_force_drift = 0.5;  // [counts/sqrt(s)] random walk of each offset
  double foot_force_noise = 2.0;  // [counts] white, per sample
  // The Go1 low-level backend's detector: raw - the leg's lowest reading so far > threshold.
  double foot_contact_threshold = 40.0;  // [counts]
};

// The config's sensors section, one row per key (common/settings_schema.hpp).
const schema::Section<SensorSettings>& sensor_schema();
// Every range of sensor_schema(); throws std::invalid_argument "sensors.<key>: <problem>".
void validate(const SensorSettings& s);

// xoshiro256** (Blackman & Vigna), seeded through splitmix64; Gaussian by Marsaglia's polar
// method. Integer steps are exact everywhere; the Gaussian uses std::log and std::sqrt only.
class SensorRandom {
 public:
  explicit SensorRandom(uint64_t seed = 1) { reseed(seed); }
  void reseed(uint64_t seed);
  uint64_t next();
  double uniform();   // [0, 1), 53 bits
  double gaussian();  // N(0, 1)

 private:
  std::array<uint64_t, 4> s_{};
  bool has_spare_ = false;
  double spare_ = 0.0;
};

class Go1SensorModel {
 public:
  // tick_period [s]: the time between two apply() calls (the control period). Throws
  // std::invalid_argument for bad settings (validate) or a period <= 0.
  Go1SensorModel(const SensorSettings& settings, double tick_period);
  Go1SensorModel() : Go1SensorModel(SensorSettings{}, 0.001) {}  // ideal

  // Back to the start: biases, attitude and foot offsets drawn anew from `seed`, latency ring and
  // contact detector emptied.
  void reset(uint64_t seed);
  // The measured fields of `state` (ideal on entry) replaced by the Go1's readings. Ideal: returns
  // at once. No allocation, no exception.
  void apply(RobotState& state);

  const SensorSettings& settings() const { return settings_; }
  double tick_period() const { return dt_; }
  // The current errors (tests, tools): biases, the attitude filter's roll/pitch/yaw error [rad]
  // and each foot's offset drift [counts].
  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  const Eigen::Vector3d& accelerometer_bias() const { return accel_bias_; }
  const Eigen::Vector3d& attitude_error() const { return attitude_error_; }
  const std::array<double, kNumLegs>& foot_force_drift() const { return foot_drift_; }

 private:
  struct Reading {
    std::array<double, kNumJoints> q{}, dq{};
    ImuState imu;
    std::array<double, kNumLegs> foot_force{};
    std::array<bool, kNumLegs> foot_contact{};
  };
  void measure(const RobotState& truth, Reading& out);

  SensorSettings settings_;
  double dt_ = 0.001;
  // per-sample figures, from the settings and dt
  double gyro_sigma_ = 0, gyro_walk_ = 0, accel_sigma_ = 0, accel_walk_ = 0;
  double tilt_phi_ = 0, tilt_drive_ = 0, yaw_walk_ = 0, foot_walk_ = 0;

  SensorRandom random_;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero(), accel_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_error_ = Eigen::Vector3d::Zero();  // roll, pitch, yaw [rad]
  double yaw_rate_ = 0.0;
  std::array<double, kNumLegs> foot_drift_{}, foot_floor_{};
  std::array<Reading, kMaxSensorLatencyTicks + 1> ring_{};
  int head_ = 0;   // slot of the newest reading
  int count_ = 0;  // readings in the ring (up to latency + 1)
};

}  // namespace quadctl
