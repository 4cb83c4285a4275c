#include "control/recovery.hpp"

#include <algorithm>
#include <cmath>

namespace quadctl {

namespace {

// A leg's progress through its swing, (s - (1 + beta_t) / 2) mod 1 / (1 - beta_t): 0 at lift-off,
// 1 at touchdown, above 1 through the stance (phase s = 0 is mid-swing, Eq. 20's window).
double swing_progress(double phase, double occupancy) {
  const double lift_off = 0.5 * (1.0 + occupancy);
  double progress = phase - lift_off;
  return (progress - std::floor(progress)) / (1.0 - occupancy);
}

}  // namespace

void Recovery::reset() {
  attitude_.setZero();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    offset_[leg].setZero();
    held_[leg].setZero();
    decided_[leg].setZero();
    in_swing_[leg] = false;
    ground_[leg] = std::numeric_limits<double>::quiet_NaN();
    met_[leg] = std::numeric_limits<double>::quiet_NaN();
    last_contact_[leg] = true;  // the gait starts standing
  }
}

void Recovery::follow_terrain(const TerrainInputs& in, const std::array<double, kNumLegs>& phase,
                              double occupancy, double blend, const std::array<double, kNumLegs>& support,
                              double dt, FootReferences& ref) {
  if (!settings_.enabled || !settings_.terrain_following) return;
  const double a = std::min(1.0, dt / settings_.terrain_time_constant);
  if (in.valid && in.feet != nullptr) {
    const Eigen::Matrix3d R = in.orientation.toRotationMatrix();
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const double progress = swing_progress(phase[leg], occupancy);  // < 1 in the swing
      const bool swing = progress < 1.0;
      const double z = in.position.z() + R.row(2).dot((*in.feet)[leg]);  // the foot's world height
      if (!std::isfinite(z)) continue;
      if (!swing) met_[leg] = std::numeric_limits<double>::quiet_NaN();
      // Eq. R4a: contact made on the way down (the swing's second half): the ground is met here.
      // Made, not held: a contact flag stuck on (a broken sensor, a fixed-base rig) never meets
      // the ground in the air.
      if (swing && progress > 0.5 && in.contact[leg] && !last_contact_[leg] && std::isnan(met_[leg]))
        met_[leg] = z;
      last_contact_[leg] = in.contact[leg];
      const bool learn = in.contact[leg] && (!swing || !std::isnan(met_[leg]));
      if (std::isnan(ground_[leg])) ground_[leg] = z;          // the gait's first tick: every foot stands
      else if (learn) ground_[leg] += a * (z - ground_[leg]);  // Eq. R4: g_i, low-pass tau_g
      // Eq. R4b: past its touchdown ramp (the planned support weight full) and still without
      // contact (a step down), the foot reaches on down
      else if (!swing && !in.contact[leg] && support[leg] >= 1.0)
        ground_[leg] += a * std::min(0.0, z - settings_.terrain_search_depth - ground_[leg]);
    }
  }
  double mean = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) mean += ground_[leg] / kNumLegs;
  if (!std::isfinite(mean)) return;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double lim = settings_.terrain_limit;  // whatever the sensors say, within reach
    ref.position[leg].z() += blend * std::clamp(ground_[leg] - mean, -lim, lim);  // Eq. R4
    // Eq. R4a: no lower than where the foot met the ground (the trunk-level frame's height of it)
    if (!std::isnan(met_[leg]) && in.valid) {
      const double floor_z = met_[leg] - in.position.z();
      if (ref.position[leg].z() < floor_z) {
        ref.position[leg].z() = floor_z;
        ref.velocity[leg].z() = std::max(0.0, ref.velocity[leg].z());
        ref.acceleration[leg].z() = 0.0;
      }
    }
  }
}

double Recovery::step_height(double h, bool active, double dt, double ramp_time) {
  const double target = settings_.enabled && active ? settings_.swing_clearance : 0.0;
  const double step = settings_.swing_clearance / ramp_time * dt;  // Eq. R3, rate-limited
  clearance_ =
      clearance_ < target ? std::min(target, clearance_ + step) : std::max(target, clearance_ - step);
  return clearance_ > 0.0 ? h + clearance_ : h;
}

void Recovery::apply(double roll, double pitch, const Eigen::Vector2d& velocity_error,
                     const std::array<double, kNumLegs>& phase, double occupancy, double blend, bool in_place,
                     const std::array<double, kNumLegs>& support, FootReferences& ref) {
  if (!settings_.enabled) return;
  // Eq. R2 (Raibert): the landing point moves by k_r (v - v_planned), clamped per axis; a swing
  // blends from the offset held since its last touchdown to the new one (minimum-jerk in the
  // swing's progress), the stance keeps the offset it touched down with.
  if (settings_.step_placement) {
    const bool have_error = velocity_error.allFinite();
    Eigen::Vector2d target = Eigen::Vector2d::Zero();
    if (have_error)
      for (int i = 0; i < 2; ++i)
        target[i] = std::clamp(settings_.placement_gain * velocity_error[i], -settings_.placement_limit,
                               settings_.placement_limit);
    // Eq. R2a: stepping in place (a zero linear command), from the progress placement_decided_at on
    // the landing point stays as decided and the rest of the swing carries the foot there.
    // Following the error until touchdown, trotting in place on the simulator's ground truth, the
    // landing points fed the trunk's sideways sway back into itself, more each step, until the
    // robot fell at 39 s; walking, deciding early costs the response to a push (the robustness
    // sweep's 60 N sideways push: one fall in 20, mean largest roll 0.095 -> 0.132 rad), so there
    // the law is as before (docs/terrain-and-pushes.md, "Standing still").
    const double decided_at = in_place ? settings_.placement_decided_at : 1.0;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const double progress = swing_progress(phase[leg], occupancy);  // < 1 in the swing
      const bool swing = progress < 1.0;
      if (!swing && in_swing_[leg]) held_[leg] = offset_[leg];   // touchdown: keep it
      if (swing && !in_swing_[leg]) decided_[leg] = held_[leg];  // lift-off: nothing decided yet
      in_swing_[leg] = swing;
      if (swing && have_error) {
        if (progress < decided_at) decided_[leg] = target;
        offset_[leg] = held_[leg] + smoothstep(progress) * (decided_[leg] - held_[leg]);
      } else if (!swing) {
        offset_[leg] = held_[leg];
      }
      const Eigen::Vector2d o = blend * offset_[leg];
      ref.position[leg].x() += o.x();
      ref.position[leg].y() += o.y();
    }
  }
  // Eq. R1: the references turned about the trunk origin by R = Ry(c_pitch) Rx(c_roll),
  // c = clamp(k_a [roll, pitch]): a trunk pitched nose-up gets shorter front legs and longer rear
  // ones, a trunk rolled left-up shorter left legs; the legs' springs push it back towards level.
  if (settings_.attitude_hold) {
    const double lim = settings_.attitude_limit;
    attitude_.x() = blend * std::clamp(settings_.attitude_gain * roll, -lim, lim);
    attitude_.y() = blend * std::clamp(settings_.attitude_gain * pitch, -lim, lim);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(attitude_.y(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(attitude_.x(), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Vector3 p = R * ref.position[leg], v = R * ref.velocity[leg], a = R * ref.acceleration[leg];
      // Eq. R1a: the turn's horizontal part only as far as the leg carries the robot (w_i, the
      // planned support weight): a swing foot lands where the gait and Eq. R2 put it, not turned
      // towards the trunk's low side; its height is turned as before.
      if (!settings_.attitude_swing_height_only) {
        ref.position[leg] = p;
        ref.velocity[leg] = v;
        ref.acceleration[leg] = a;
        continue;
      }
      const double w = support[leg];
      ref.position[leg].head<2>() += w * (p.head<2>() - ref.position[leg].head<2>());
      ref.velocity[leg].head<2>() += w * (v.head<2>() - ref.velocity[leg].head<2>());
      ref.acceleration[leg].head<2>() += w * (a.head<2>() - ref.acceleration[leg].head<2>());
      ref.position[leg].z() = p.z();
      ref.velocity[leg].z() = v.z();
      ref.acceleration[leg].z() = a.z();
    }
  }
}

}  // namespace quadctl
