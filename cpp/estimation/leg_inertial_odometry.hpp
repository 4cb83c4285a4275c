// The body state estimator a robot runs on (no ground truth): an 18-state linear Kalman filter
// in the world frame, as in Cheetah-Software, legged_control and unitree_guide
// (docs/estimation.md), plus what those lack:
//   - gyro bias estimated whenever the trunk is still (standing or lying), and the yaw integrated
//     from the bias-corrected gyro instead of taken from the IMU's own (drifting) attitude filter;
//     while walking, the z bias and the yaw corrected by the stance feet (StanceCompass,
//     yaw_from_legs);
//   - foot contact as a probability fused from the plan, the force sensor (thresholds calibrated
//     per leg from the run), the foot's height and its speed (ContactEstimator), which sets how
//     much each foot's measurements are trusted;
//   - a validity flag with a reason when the filter cannot be trusted (BodyEstimate::status).
//
// State x = [p (3), v (3), f_1..f_4 (12)]: trunk origin and its velocity, the four foot centres,
// world frame. Input: a = R a_imu + g (the accelerometer's specific force turned into the world).
// Measurements per leg, weighted by its contact probability c:
//   p - f_i = -R r_i(q)                      leg kinematics (3)
//   v       = -R (omega x r_i + J_i dq_i + omega_calf x d)   the stance foot's ground point does
//                                            not move; d = -foot_radius along world z (3)
//   f_i,z   = foot_radius                    the foot stands on flat ground at z = 0 (1)
// with noise sigma^2 (1 + swing_noise_scale (1 - c)) (the first two also times 1 + contact_edge_trust
// (1 - w), w the plan's support weight: touchdown and lift-off trusted less); the foot's process noise is
// inflated the same way, so a swinging foot follows the leg and a stance foot holds the body (or, with
// rolling_foot_position, moves its centre as its ball rolls: c omega_calf x r). The 28 scalar
// measurements are applied one by one (their noise is diagonal: exact, no 28x28 inverse).
// Orientation: roll and pitch of the IMU's quaternion (its filter sees gravity), yaw our own.
//
// Fixed size: no allocation after construction, nothing throws in update().
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <memory>

#include "common/settings_schema.hpp"
#include "core/leg_model.hpp"
#include "estimation/contact_estimator.hpp"
#include "estimation/stance_compass.hpp"
#include "estimation/state_estimator.hpp"

namespace quadctl {

// config "estimator" (NaN = unset: validate() refuses it)
struct EstimatorSettings {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double accelerometer_noise = kNaN;  // [m/s^2 per sqrt(Hz)] velocity process noise
  double foot_slip_noise = kNaN;      // [m per sqrt(s)] a stance foot's process noise
  double swing_noise_scale = kNaN;    // noise factor 1 + scale (1 - c) of a foot not in contact
  double kinematics_noise = kNaN;     // [m] leg forward kinematics (joint encoders, link lengths)
  double foot_velocity_noise = kNaN;  // [m/s] a stance foot's velocity (joint velocity noise)
  double foot_height_noise = kNaN;    // [m] the flat-ground assumption
  double foot_radius = kNaN;          // [m] foot centre above the ground in contact
  double gyro_bias_window = kNaN;     // [s] the still-time over which the gyro bias is averaged
  double still_rate = kNaN;           // [rad/s] trunk rate below which it counts as still
  double max_velocity_std = kNaN;     // [m/s] velocity uncertainty beyond which it is not valid
  double max_speed = kNaN;            // [m/s] estimated speed beyond which it is not valid
  ContactSettings contact;            // force_threshold_fraction is a config key, the rest fixed
  // Ours (issue 29): while walking, the gyro's z bias and the yaw corrected by the stance feet
  // (StanceCompass); false = the yaw integrated with the still-time bias alone.
  bool yaw_from_legs = false;
  double gyro_noise = kNaN;            // [rad/s per sqrt(Hz)] the gyro's white noise
  double gyro_bias_walk = kNaN;        // [rad/s^2 per sqrt(Hz)] its bias random walk
  double stance_heading_noise = kNaN;  // [rad] one stance interval's heading error (slip)
  double stance_turn_noise = kNaN;     // [1] its part per radian turned meanwhile (feet scrub)
  // Ours (issue 29): a stance foot's centre state moves as its ball rolls (omega_calf x r), in
  // the prediction; false = held still.
  bool rolling_foot_position = false;
  // Ours (issue 29): a leg's kinematic and velocity measurements get the noise factor
  // 1 + contact_edge_trust (1 - w), w the gait's planned support weight (its touchdown and
  // lift-off ramps): the foot skids there (Cheetah-Software's trust window); 0 = off.
  double contact_edge_trust = 0.0;
};
// The config's estimator section, one row per key (common/settings_schema.hpp).
const schema::Section<EstimatorSettings>& estimator_schema();
// Every range of estimator_schema(); throws std::invalid_argument naming the config key
// ("estimator.foot_radius: value 1 is out of range [0, 0.2]").
void validate(const EstimatorSettings& s);

class LegInertialOdometry final : public StateEstimator {
 public:
  static constexpr int kStates = 18;
  using StateVector = Eigen::Matrix<double, kStates, 1>;
  using Covariance = Eigen::Matrix<double, kStates, kStates>;

  // Keeps a reference to `model` (it must outlive the estimator). Throws for bad settings.
  LegInertialOdometry(const QuadrupedModel& model, const EstimatorSettings& settings);
  PoseSource source() const override { return PoseSource::Estimator; }
  void update(const RobotState& state, const LegContacts& contacts, double dt, BodyEstimate& out) override;
  // Forget everything: the next update starts again at x = y = 0, the IMU's yaw.
  void reset();

  const StateVector& state() const { return x_; }
  const Covariance& covariance() const { return P_; }
  const ContactEstimator& contacts() const { return contact_; }
  const StanceCompass& compass() const { return compass_; }
  double still_time() const { return still_time_; }  // [s] of gyro-bias averaging so far
  // Mean normalised innovation squared of the stance velocity measurements (about 1 when the
  // noise figures are right), low-passed over ~0.5 s.
  double velocity_nis() const { return nis_; }

 private:
  void initialise(const RobotState& s);
  // rolling: each foot centre's own world velocity as its ball rolls (rolling_foot_position)
  void predict(const Eigen::Vector3d& a_world, const std::array<double, kNumLegs>& c,
               const std::array<Eigen::Vector3d, kNumLegs>& rolling, double dt);
  // h x = x_i - x_j (j < 0: x_i); returns the innovation squared over (H P H^T + r_check)
  double scalar_update(int i, int j, double z, double r, double r_check);

  const QuadrupedModel& model_;
  EstimatorSettings s_;
  ContactEstimator contact_;
  StanceCompass compass_;
  bool initialised_ = false;
  StateVector x_ = StateVector::Zero();
  Covariance P_ = Covariance::Zero();
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
  double still_time_ = 0.0;
  double yaw_ = 0.0;  // [rad] ours, unwrapped
  double nis_ = 1.0;
  double bad_nis_time_ = 0.0;
  EstimateStatus status_ = EstimateStatus::Ok;
  std::array<LegWorkspace, kNumLegs> ws_{};
};

// The estimator a pose source names (allocates: call at start-up). `model` must outlive it.
std::unique_ptr<StateEstimator> make_state_estimator(PoseSource source, const QuadrupedModel& model,
                                                     const EstimatorSettings& settings);

}  // namespace quadctl
