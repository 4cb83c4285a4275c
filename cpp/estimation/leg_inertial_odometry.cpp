#include "estimation/leg_inertial_odometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadctl {

namespace {

constexpr int kP = 0, kV = 3, kF = 6;  // state offsets: position, velocity, feet (3 each)
constexpr double kMaxDt = 0.05;        // [s] a longer gap (a stalled loop) is integrated as this
constexpr double kMaxNis = 10.0;    // velocity NIS beyond this for kNisTime -> inconsistent (walking: < 2.5)
constexpr double kNisTime = 1.0;    // [s]
constexpr double kNisFilter = 0.5;  // [s] low-pass of the NIS
constexpr double kInitialStd = 1e-3;  // [m, m/s] of p, v and the feet at the first update

bool finite_input(const RobotState& s) {
  for (int j = 0; j < kNumJoints; ++j)
    if (!std::isfinite(s.q[j]) || !std::isfinite(s.dq[j])) return false;
  for (int leg = 0; leg < kNumLegs; ++leg)
    if (!std::isfinite(s.foot_force[leg])) return false;
  const double n = s.imu.orientation.norm();
  return s.imu.gyro.allFinite() && s.imu.accelerometer.allFinite() && std::isfinite(n) &&
         std::abs(n - 1.0) < 0.1;
}

}  // namespace

const schema::Section<EstimatorSettings>& estimator_schema() {
  using E = EstimatorSettings;
  using schema::number;
  static const schema::Section<E> section{
      "estimator",
      {
          number<&E::accelerometer_noise>("accelerometer_noise", closed(1e-6, 100.0), "m/s^2/sqrt(Hz)",
                                          "velocity process noise (IMU noise, tilt error, offset)"),
          number<&E::foot_slip_noise>("foot_slip_noise", closed(1e-6, 10.0), "m/sqrt(s)",
                                      "a stance foot's process noise"),
          number<&E::swing_noise_scale>("swing_noise_scale", closed(1.0, 1e9), "1",
                                        "a foot's noise factor 1 + scale (1 - contact probability)"),
          number<&E::kinematics_noise>("kinematics_noise", closed(1e-6, 1.0), "m", "leg forward kinematics"),
          number<&E::foot_velocity_noise>("foot_velocity_noise", closed(1e-6, 10.0), "m/s",
                                          "a stance foot's velocity (joint velocity noise through J)"),
          number<&E::foot_height_noise>("foot_height_noise", closed(1e-6, 1.0), "m",
                                        "stance feet on flat ground at z = 0"),
          number<&E::foot_radius>("foot_radius", closed(0.0, 0.2), "m", "the foot centre above the ground"),
          number<&E::gyro_bias_window>("gyro_bias_window", closed(0.01, 3600.0), "s",
                                       "of stillness the gyro bias averages over"),
          number<&E::still_rate>("still_rate", closed(1e-4, 1.0), "rad/s",
                                 "corrected gyro rate below which a standing trunk is still"),
          number<&E::max_velocity_std>("max_velocity_std", closed(1e-3, 100.0), "m/s",
                                       "velocity uncertainty beyond which the estimate is not valid"),
          number<&E::max_speed>("max_speed", closed(0.1, 100.0), "m/s",
                                "estimated speed beyond which the estimate is not valid"),
          number<&E::contact, &ContactSettings::force_threshold_fraction>(
              "force_threshold_fraction", closed(0.05, 0.95), "1",
              "foot force threshold between a leg's unloaded and standing levels"),
          schema::plain<&E::yaw_from_legs>(
              "yaw_from_legs",
              "ours: the gyro z bias and the yaw corrected by the stance feet while walking"),
          number<&E::gyro_noise>("gyro_noise", closed(1e-7, 1.0), "rad/s/sqrt(Hz)",
                                 "the gyro's white noise (yaw_from_legs)"),
          number<&E::gyro_bias_walk>("gyro_bias_walk", closed(1e-9, 1.0), "rad/s^2/sqrt(Hz)",
                                     "the gyro bias's random walk (yaw_from_legs)"),
          number<&E::stance_heading_noise>("stance_heading_noise", closed(1e-6, 1.0), "rad",
                                           "one stance interval's heading error of two feet (yaw_from_legs)"),
          number<&E::stance_turn_noise>("stance_turn_noise", closed(0.0, 1.0), "1",
                                        "its part per radian the trunk turns meanwhile (yaw_from_legs)"),
          schema::plain<&E::rolling_foot_position>(
              "rolling_foot_position", "ours: a stance foot's centre state moves as its ball rolls"),
          number<&E::contact_edge_trust>(
              "contact_edge_trust", closed(0.0, 1e6), "1",
              "ours: a leg's kinematics and velocity noise x 1 + this (1 - the plan's "
              "support weight): touchdown and lift-off trusted less; 0 = off"),
      }};
  return section;
}

void validate(const EstimatorSettings& s) { schema::check_keys(estimator_schema(), s); }

LegInertialOdometry::LegInertialOdometry(const QuadrupedModel& model, const EstimatorSettings& settings)
    : model_(model),
      s_(settings),
      contact_(settings.contact),
      compass_({settings.gyro_noise, settings.gyro_bias_walk, settings.stance_heading_noise,
                settings.stance_turn_noise}) {
  validate(s_);
}

void LegInertialOdometry::reset() {
  initialised_ = false;
  contact_.reset();
  compass_.reset();
  gyro_bias_.setZero();
  still_time_ = 0.0;
  nis_ = 1.0;
  bad_nis_time_ = 0.0;
  status_ = EstimateStatus::Ok;
}

// At rest on the ground where the robot is: x = y = 0, the height from the four feet, the IMU's
// heading (the world frame of the estimate is the IMU's, translated to the start).
void LegInertialOdometry::initialise(const RobotState& s) {
  double roll, pitch, yaw;
  roll_pitch_yaw(s.imu.orientation.normalized(), roll, pitch, yaw);
  yaw_ = yaw;
  const Eigen::Matrix3d R = s.imu.orientation.normalized().toRotationMatrix();
  double z = 0.0;
  std::array<Eigen::Vector3d, kNumLegs> foot;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegVector q(s.q[3 * leg], s.q[3 * leg + 1], s.q[3 * leg + 2]);
    leg_forward_kinematics(model_.legs[leg], q, ws_[leg]);
    foot[leg] = R * ws_[leg].foot;
    z += (s_.foot_radius - foot[leg].z()) / kNumLegs;
  }
  x_.setZero();
  x_(kP + 2) = z;
  for (int leg = 0; leg < kNumLegs; ++leg) x_.segment<3>(kF + 3 * leg) = x_.segment<3>(kP) + foot[leg];
  P_ = Covariance::Identity() * (kInitialStd * kInitialStd);
  initialised_ = true;
}

void LegInertialOdometry::predict(const Eigen::Vector3d& a, const std::array<double, kNumLegs>& c,
                                  const std::array<Eigen::Vector3d, kNumLegs>& rolling, double dt) {
  // x+ = F x + B a: p += v dt + a dt^2 / 2, v += a dt, feet stay (or roll: rolling_foot_position).
  x_.segment<3>(kP) += x_.segment<3>(kV) * dt + 0.5 * dt * dt * a;
  x_.segment<3>(kV) += a * dt;
  if (s_.rolling_foot_position)
    for (int leg = 0; leg < kNumLegs; ++leg) x_.segment<3>(kF + 3 * leg) += (c[leg] * dt) * rolling[leg];
  // P+ = F P F^T + Q, F = [I dt I 0; 0 I 0; 0 0 I]: rows, then columns.
  P_.block<3, kStates>(kP, 0) += dt * P_.block<3, kStates>(kV, 0);
  P_.block<kStates, 3>(0, kP) += dt * P_.block<kStates, 3>(0, kV);
  // Q: white acceleration noise on (p, v); each foot slips, and moves freely when not in contact.
  const double qa = s_.accelerometer_noise * s_.accelerometer_noise;
  for (int k = 0; k < 3; ++k) {
    P_(kP + k, kP + k) += qa * dt * dt * dt / 3.0;
    P_(kP + k, kV + k) += qa * dt * dt / 2.0;
    P_(kV + k, kP + k) += qa * dt * dt / 2.0;
    P_(kV + k, kV + k) += qa * dt;
  }
  const double qf = s_.foot_slip_noise * s_.foot_slip_noise * dt;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double q = qf * (1.0 + s_.swing_noise_scale * (1.0 - c[leg]));
    for (int k = 0; k < 3; ++k) P_(kF + 3 * leg + k, kF + 3 * leg + k) += q;
  }
}

// One scalar measurement z = x_i - x_j (x_i alone when j < 0) with noise variance r; returns the
// innovation squared over (H P H^T + r_check): r_check is the noise of a foot surely in contact,
// so that a foot whose trust was lowered still shows how far it disagrees.
double LegInertialOdometry::scalar_update(int i, int j, double z, double r, double r_check) {
  StateVector PHt = P_.col(i);
  double hx = x_(i);
  if (j >= 0) {
    PHt -= P_.col(j);
    hx -= x_(j);
  }
  const double HPHt = j >= 0 ? PHt(i) - PHt(j) : PHt(i);
  const double S = HPHt + r;
  const double innovation = z - hx;
  const StateVector K = PHt / S;
  x_ += K * innovation;
  P_.noalias() -= K * PHt.transpose();
  return innovation * innovation / (HPHt + r_check);
}

void LegInertialOdometry::update(const RobotState& s, const LegContacts& contacts, double dt,
                                 BodyEstimate& out) {
  if (!finite_input(s)) {
    out.valid = false;
    out.status = EstimateStatus::BadInput;
    return;
  }
  if (!initialised_) {
    initialise(s);
    dt = 0.0;
  }
  dt = std::clamp(dt, 0.0, kMaxDt);

  // --- attitude: the gyro bias while still, our yaw from the corrected gyro ---
  const Eigen::Quaterniond q_imu = s.imu.orientation.normalized();
  double roll, pitch, yaw_imu;
  roll_pitch_yaw(q_imu, roll, pitch, yaw_imu);
  Eigen::Vector3d w = s.imu.gyro - gyro_bias_;
  const bool still = (contacts.standing || contacts.motors_off) && w.norm() < s_.still_rate;
  if (still && dt > 0.0) {  // the trunk does not turn: the gyro reads its bias (and noise)
    still_time_ += dt;
    const double window = std::min(still_time_, s_.gyro_bias_window);
    gyro_bias_ += (dt / window) * (s.imu.gyro - gyro_bias_);
    w = s.imu.gyro - gyro_bias_;
    compass_.set_bias_variance(s_.gyro_noise * s_.gyro_noise / window);  // the mean's variance
  }
  const double cp = std::cos(pitch);
  if (std::abs(cp) > 1e-3)  // Z-Y-X Euler rates: yaw' = (sin(roll) w_y + cos(roll) w_z) / cos(pitch)
    yaw_ += dt * (std::sin(roll) * w.y() + std::cos(roll) * w.z()) / cp;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw_ - yaw_imu, Eigen::Vector3d::UnitZ()) * q_imu;
  const Eigen::Matrix3d R = q.toRotationMatrix();

  // --- the legs: foot positions and velocities relative to the trunk, in the world frame ---
  std::array<Eigen::Vector3d, kNumLegs> foot_rel, foot_vel_rel, rolling;
  std::array<double, kNumLegs> height, speed, c;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const LegVector qi(s.q[3 * leg], s.q[3 * leg + 1], s.q[3 * leg + 2]);
    const LegVector dqi(s.dq[3 * leg], s.dq[3 * leg + 1], s.dq[3 * leg + 2]);
    LegWorkspace& ws = ws_[leg];
    leg_jacobian(model_.legs[leg], qi, ws);  // also the forward kinematics
    foot_rel[leg] = R * ws.foot;
    // The foot is a ball that rolls: the point of it touching the ground (r below its centre)
    // is the one at rest, not the centre, which moves at omega_calf x r (6 % of the speed for a
    // 2 cm foot on a 0.3 m leg if left out).
    const Eigen::Vector3d w_calf = w + ws.z[0] * dqi(0) + ws.z[1] * dqi(1) + ws.z[2] * dqi(2);  // trunk frame
    const Eigen::Vector3d to_ground = R.transpose() * Eigen::Vector3d(0.0, 0.0, -s_.foot_radius);
    foot_vel_rel[leg] = R * (w.cross(ws.foot) + ws.J * dqi + w_calf.cross(to_ground));
    rolling[leg] = -(R * w_calf.cross(to_ground));  // the centre of a ball whose ground point rests
    height[leg] = x_(kP + 2) + foot_rel[leg].z() - s_.foot_radius;
    speed[leg] = (x_.segment<3>(kV) + foot_vel_rel[leg]).norm();
  }
  contact_.update(s.foot_force, contacts, height, speed, dt, c);
  if (s_.yaw_from_legs && dt > 0.0) {  // walking: the stance feet's heading corrects bias and yaw
    if (still) {
      compass_.reset();
    } else {
      const CompassCorrection k = compass_.update(foot_rel, rolling, c, yaw_, dt);
      if (k.valid) {  // from the next tick on (this tick's R is the prior's)
        gyro_bias_.z() += k.bias;
        yaw_ += k.yaw;
      }
    }
  }

  // --- Kalman filter: predict with the IMU, correct with each leg ---
  if (dt > 0.0) {
    predict(R * s.imu.accelerometer + model_.gravity, c, rolling, dt);
    const double rk = s_.kinematics_noise * s_.kinematics_noise;
    const double rv = s_.foot_velocity_noise * s_.foot_velocity_noise;
    const double rh = s_.foot_height_noise * s_.foot_height_noise;
    double nis = 0.0, nis_n = 0.0;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const double trust = 1.0 + s_.swing_noise_scale * (1.0 - c[leg]);
      // Ours (contact_edge_trust): while the plan ramps the leg's support in or out, the foot
      // skids (forward at touchdown, backward at lift-off: on MuJoCo's ground truth ~20 mm/s at
      // 0.2 m/s), so its kinematics and velocity count less (docs/estimation.md, item 8).
      const double edge =
          1.0 + s_.contact_edge_trust * (1.0 - std::clamp(contacts.planned_weight[leg], 0.0, 1.0));
      const int f = kF + 3 * leg;
      for (int k = 0; k < 3; ++k) scalar_update(kP + k, f + k, -foot_rel[leg](k), rk * trust * edge, rk);
      for (int k = 0; k < 3; ++k) {
        const double e = scalar_update(kV + k, -1, -foot_vel_rel[leg](k), rv * trust * edge, rv);
        if (c[leg] > 0.5) {
          nis += e;
          nis_n += 1.0;
        }
      }
      scalar_update(f + 2, -1, s_.foot_radius, rh * trust, rh);
    }
    P_ = 0.5 * (P_ + P_.transpose()).eval();
    if (nis_n > 0.0) nis_ += (nis / nis_n - nis_) * std::min(1.0, dt / kNisFilter);
    bad_nis_time_ = nis_ > kMaxNis ? bad_nis_time_ + dt : 0.0;
  }

  // --- validity ---
  if (!x_.allFinite() || !P_.allFinite()) {
    initialised_ = false;  // start again at the next update
    status_ = EstimateStatus::ImplausibleVelocity;
  } else {
    const double v_std = std::sqrt(std::max({P_(kV, kV), P_(kV + 1, kV + 1), P_(kV + 2, kV + 2)}));
    if (still && status_ != EstimateStatus::Ok) {  // at rest again: the velocity is known to be zero
      x_.segment<3>(kV).setZero();
      P_.block<3, kStates>(kV, 0).setZero();
      P_.block<kStates, 3>(0, kV).setZero();
      P_.block<3, 3>(kV, kV) = Eigen::Matrix3d::Identity() * (kInitialStd * kInitialStd);
      nis_ = 1.0;
      bad_nis_time_ = 0.0;
      status_ = EstimateStatus::Ok;
    } else if (v_std > s_.max_velocity_std) {
      status_ = EstimateStatus::NoContact;
    } else if (bad_nis_time_ > kNisTime) {
      status_ = EstimateStatus::InconsistentKinematics;
    } else if (x_.segment<3>(kV).norm() > s_.max_speed) {
      status_ = EstimateStatus::ImplausibleVelocity;
    } else {
      status_ = EstimateStatus::Ok;
    }
  }

  out.valid = status_ == EstimateStatus::Ok;
  out.status = status_;
  out.position = x_.segment<3>(kP);
  out.orientation = q;
  out.roll = roll;
  out.pitch = pitch;
  out.yaw = wrap_angle(yaw_);
  out.linear_velocity = x_.segment<3>(kV);
  out.angular_velocity = w;
  out.covariance = P_.topLeftCorner<6, 6>();
  out.contact_probability = c;
  out.gyro_bias = gyro_bias_;
  for (int leg = 0; leg < kNumLegs; ++leg) out.force_threshold[leg] = contact_.threshold(leg);
}

std::unique_ptr<StateEstimator> make_state_estimator(PoseSource source, const QuadrupedModel& model,
                                                     const EstimatorSettings& settings) {
  switch (source) {
    case PoseSource::GroundTruth: return std::make_unique<GroundTruthEstimator>();
    case PoseSource::Estimator: return std::make_unique<LegInertialOdometry>(model, settings);
  }
  throw std::invalid_argument("make_state_estimator: unknown pose source");
}

}  // namespace quadctl
