#include "backends/go1/go1_sensor_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadctl {

namespace {

uint64_t splitmix64(uint64_t& x) {
  uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

Eigen::Vector3d gaussian3(SensorRandom& r) {
  const double x = r.gaussian(), y = r.gaussian(), z = r.gaussian();
  return Eigen::Vector3d(x, y, z);
}

}  // namespace

const char* sensor_model_name(SensorModelKind k) {
  switch (k) {
    case SensorModelKind::Ideal: return "ideal";
    case SensorModelKind::Go1: return "go1";
  }
  return "?";
}

SensorModelKind sensor_model_from_name(const std::string& name) {
  if (name == "ideal") return SensorModelKind::Ideal;
  if (name == "go1") return SensorModelKind::Go1;
  throw std::invalid_argument("unknown sensor model '" + name + "' (expected ideal or go1)");
}

const schema::Section<SensorSettings>& sensor_schema() {
  using S = SensorSettings;
  using schema::number;
  using schema::plain;
  static const schema::Section<S> section{
      "sensors",
      {
          schema::choice<sensor_model_name, sensor_model_from_name, &S::model>(
              "model", "ideal | go1", "MuJoCo's exact state, or what a Go1 reports (the figures below)"),
          plain<&S::seed>("seed", "the sensor noise's seed"),
          number<&S::latency_ticks>("latency_ticks", closed(0, kMaxSensorLatencyTicks), "ticks",
                                    "the state read at tick k is the reading of tick k - latency"),
          number<&S::gyro_noise_density>("gyro_noise_density", closed(0.0, 0.1), "rad/s/sqrt(Hz)",
                                         "the gyro's white noise"),
          number<&S::gyro_bias_initial>("gyro_bias_initial", closed(0.0, 0.5), "rad/s",
                                        "sigma of each axis's turn-on gyro bias"),
          number<&S::gyro_bias_random_walk>("gyro_bias_random_walk", closed(0.0, 0.01), "rad/s^2/sqrt(Hz)",
                                            "the gyro bias's random walk"),
          number<&S::accelerometer_noise_density>("accelerometer_noise_density", closed(0.0, 1.0),
                                                  "m/s^2/sqrt(Hz)", "the accelerometer's white noise"),
          number<&S::accelerometer_bias_initial>("accelerometer_bias_initial", closed(0.0, 5.0), "m/s^2",
                                                 "sigma of each axis's turn-on accelerometer bias"),
          number<&S::accelerometer_bias_random_walk>("accelerometer_bias_random_walk", closed(0.0, 0.1),
                                                     "m/s^3/sqrt(Hz)",
                                                     "the accelerometer bias's random walk"),
          number<&S::attitude_tilt_error>("attitude_tilt_error", closed(0.0, 0.2), "rad",
                                          "sigma of the attitude filter's roll and pitch error"),
          number<&S::attitude_tilt_time_constant>(
              "attitude_tilt_time_constant", open_closed(0.0, 1e5), "s",
              "the tilt error's correlation time (first-order Gauss-Markov)"),
          number<&S::attitude_yaw_drift_rate>("attitude_yaw_drift_rate", closed(0.0, 0.1), "rad/s",
                                              "sigma of the filter's constant yaw drift"),
          number<&S::attitude_yaw_random_walk>("attitude_yaw_random_walk", closed(0.0, 0.1), "rad/sqrt(s)",
                                               "the yaw error's random walk"),
          number<&S::joint_encoder_resolution>("joint_encoder_resolution", closed(0.0, 0.01), "rad",
                                               "hip, thigh, calf encoder steps"),
          number<&S::joint_velocity_noise>("joint_velocity_noise", closed(0.0, 5.0), "rad/s",
                                           "white noise on dq, per sample"),
          plain<&S::foot_force_sensors>("foot_force_sensors",
                                        "false: no foot sensors (a Go1 Air): footForce 0, no contact"),
          number<&S::foot_force_offset>("foot_force_offset", closed(-1000.0, 1000.0), "counts",
                                        "FR, FL, RR, RL unloaded"),
          number<&S::foot_force_gain>("foot_force_gain", open_closed(0.0, 1000.0), "counts/N",
                                      "FR, FL, RR, RL"),
          number<&S::foot_force_drift>("foot_force_drift", closed(0.0, 100.0), "counts/sqrt(s)",
                                       "random walk of each foot's offset"),
          number<&S::foot_force_noise>("foot_force_noise", closed(0.0, 100.0), "counts",
                                       "white noise, per sample"),
          number<&S::foot_contact_threshold>("foot_contact_threshold", open_closed(0.0, 10000.0), "counts",
                                             "contact: above the foot's lowest reading so far by this"),
      }};
  return section;
}

void validate(const SensorSettings& s) {
  if (s.model != SensorModelKind::Ideal && s.model != SensorModelKind::Go1)
    throw std::invalid_argument("sensors.model: unknown sensor model");
  schema::check_keys(sensor_schema(), s);
}

// ---- SensorRandom ---------------------------------------------------------------------------

void SensorRandom::reseed(uint64_t seed) {
  uint64_t x = seed;
  for (uint64_t& w : s_) w = splitmix64(x);  // never all zero (splitmix64 is a bijection of a counter)
  has_spare_ = false;
  spare_ = 0.0;
}

uint64_t SensorRandom::next() {  // xoshiro256**
  const uint64_t result = rotl(s_[1] * 5, 7) * 9;
  const uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double SensorRandom::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double SensorRandom::gaussian() {  // Marsaglia's polar method: two N(0, 1) per accepted pair
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u, v, s;
  do {
    u = 2.0 * uniform() - 1.0;
    v = 2.0 * uniform() - 1.0;
    s = u * u + v * v;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = v * f;
  has_spare_ = true;
  return u * f;
}

// ---- Go1SensorModel --------------------------------------------------------------------------

Go1SensorModel::Go1SensorModel(const SensorSettings& settings, double tick_period)
    : settings_(settings), dt_(tick_period) {
  validate(settings_);
  if (!(dt_ > 0.0) || !std::isfinite(dt_))
    throw std::invalid_argument("Go1SensorModel: the tick period must be > 0, got " + std::to_string(dt_));
  const SensorSettings& s = settings_;
  // Continuous-time densities to per-sample figures (Kalibr's IMU noise model): white noise
  // sigma_d = sigma_c / sqrt(dt), bias random walk sigma_bd = sigma_bc sqrt(dt).
  gyro_sigma_ = s.gyro_noise_density / std::sqrt(dt_);
  gyro_walk_ = s.gyro_bias_random_walk * std::sqrt(dt_);
  accel_sigma_ = s.accelerometer_noise_density / std::sqrt(dt_);
  accel_walk_ = s.accelerometer_bias_random_walk * std::sqrt(dt_);
  // First-order Gauss-Markov x_{k+1} = phi x_k + sigma sqrt(1 - phi^2) w_k keeps the variance at
  // sigma^2 (exact discretisation of dx = -x/tau dt + sigma sqrt(2/tau) dW).
  tilt_phi_ = std::exp(-dt_ / s.attitude_tilt_time_constant);
  tilt_drive_ = s.attitude_tilt_error * std::sqrt(1.0 - tilt_phi_ * tilt_phi_);
  yaw_walk_ = s.attitude_yaw_random_walk * std::sqrt(dt_);
  foot_walk_ = s.foot_force_drift * std::sqrt(dt_);
  reset(s.seed);
}

void Go1SensorModel::reset(uint64_t seed) {
  random_.reseed(seed);
  const SensorSettings& s = settings_;
  gyro_bias_.setZero();
  accel_bias_.setZero();
  attitude_error_.setZero();
  yaw_rate_ = 0.0;
  foot_drift_.fill(0.0);
  foot_floor_.fill(INFINITY);
  head_ = 0;
  count_ = 0;
  if (s.model == SensorModelKind::Ideal) return;  // nothing drawn, nothing applied
  // The turn-on errors: constant biases, the filter's tilt error drawn from its stationary
  // distribution, the yaw error from zero with a constant random rate.
  gyro_bias_ = s.gyro_bias_initial * gaussian3(random_);
  accel_bias_ = s.accelerometer_bias_initial * gaussian3(random_);
  attitude_error_.x() = s.attitude_tilt_error * random_.gaussian();
  attitude_error_.y() = s.attitude_tilt_error * random_.gaussian();
  attitude_error_.z() = 0.0;
  yaw_rate_ = s.attitude_yaw_drift_rate * random_.gaussian();
}

void Go1SensorModel::measure(const RobotState& truth, Reading& out) {
  const SensorSettings& s = settings_;
  // The same draws every tick, in this order, whatever the settings: the sequence depends on the
  // seed only. Errors advance first, then the tick's reading is taken with them.
  // IMU: measured = truth + bias + white noise; bias += random walk.
  gyro_bias_ += gyro_walk_ * gaussian3(random_);
  accel_bias_ += accel_walk_ * gaussian3(random_);
  out.imu.gyro = truth.imu.gyro + gyro_bias_ + gyro_sigma_ * gaussian3(random_);
  out.imu.accelerometer = truth.imu.accelerometer + accel_bias_ + accel_sigma_ * gaussian3(random_);
  // Attitude filter: roll/pitch Gauss-Markov, yaw integrates its rate plus a random walk. The
  // error rotation acts in the world frame (tilt against gravity, yaw about the vertical):
  // q_meas = q_err(yaw, pitch, roll) * q_true.
  attitude_error_.x() = tilt_phi_ * attitude_error_.x() + tilt_drive_ * random_.gaussian();
  attitude_error_.y() = tilt_phi_ * attitude_error_.y() + tilt_drive_ * random_.gaussian();
  attitude_error_.z() += yaw_rate_ * dt_ + yaw_walk_ * random_.gaussian();
  const Eigen::Quaterniond err = Eigen::AngleAxisd(attitude_error_.z(), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(attitude_error_.y(), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(attitude_error_.x(), Eigen::Vector3d::UnitX());
  out.imu.orientation = (err * truth.imu.orientation).normalized();
  // Joints: the encoder's angle rounded to its step; the velocity with white noise.
  for (int j = 0; j < kNumJoints; ++j) {
    const double res = s.joint_encoder_resolution[j % kJointsPerLeg];
    out.q[j] = res > 0.0 ? res * std::round(truth.q[j] / res) : truth.q[j];
    out.dq[j] = truth.dq[j] + s.joint_velocity_noise * random_.gaussian();
  }
  // Feet: raw counts = offset + drift + gain F + noise, whole counts in int16 as footForce[4].
  for (int leg = 0; leg < kNumLegs; ++leg) {
    foot_drift_[leg] += foot_walk_ * random_.gaussian();
    const double noise = s.foot_force_noise * random_.gaussian();
    if (!s.foot_force_sensors) {
      out.foot_force[leg] = 0.0;
      out.foot_contact[leg] = false;
      continue;
    }
    const double counts =
        s.foot_force_offset[leg] + foot_drift_[leg] + s.foot_force_gain[leg] * truth.foot_force[leg] + noise;
    const double raw = std::round(std::clamp(counts, -32768.0, 32767.0));
    out.foot_force[leg] = raw;
    out.foot_contact[leg] = raw_foot_contact(raw, foot_floor_[leg], s.foot_contact_threshold);
  }
}

void Go1SensorModel::apply(RobotState& state) {
  if (settings_.model == SensorModelKind::Ideal) return;
  constexpr int kSlots = kMaxSensorLatencyTicks + 1;
  head_ = (head_ + 1) % kSlots;
  measure(state, ring_[head_]);
  count_ = std::min(count_ + 1, settings_.latency_ticks + 1);
  // The reading of latency ticks ago (the oldest one until the ring has filled).
  const Reading& r = ring_[(head_ - (count_ - 1) + kSlots) % kSlots];
  state.q = r.q;
  state.dq = r.dq;
  state.imu = r.imu;
  state.foot_force = r.foot_force;
  state.foot_contact = r.foot_contact;
}

}  // namespace quadctl
