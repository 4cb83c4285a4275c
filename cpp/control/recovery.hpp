// Ours (config "recovery"; docs/terrain-and-pushes.md, "Recovery"): what the paper's law lacks on
// a step, a slope or after a push, added to the foot references the gait plans (Eq. 19-20), in
// command mode only. Each feature has its own switch; enabled: false is the paper.
//   R1 attitude hold: the feet's references turned about the trunk origin by k_a times the
//      IMU's roll and pitch (clamped), so the legs push the trunk back towards level.
//   R1a: the turn's horizontal part weighted by each leg's planned support, so a swing foot's
//      landing point is not moved towards the trunk's low side (only its height is turned).
//   R2 step placement (Raibert): a swing foot's landing point moved by k_r (v_measured - v_planned)
//      in the trunk's x-y plane (clamped), blended in over the swing and held through the stance;
//      stepping in place the landing point is decided at a fraction of the swing (Eq. R2a).
//   R3 swing clearance: the step height h of Eq. 19 raised by a clearance, so a swing foot clears
//      an edge the trunk-frame curve would hit (ramped in and out over the gait blend time).
//   R4 terrain following: each foot's stance height follows the ground it last stood on (its
//      measured height in the world while in contact), relative to the mean of the four, so the
//      trunk rides level at the base height above the mean ground; a swing foot that meets the
//      ground early (contact on the way down) stays where it met it (Eq. R4a); a foot past its
//      touchdown ramp without contact (a step down) reaches on down, d_s below itself (Eq. R4b).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <limits>

#include "control/foot_references.hpp"
#include "core/leg_model.hpp"

namespace quadctl {

struct RecoverySettings {
  bool enabled = false;  // false = the paper (every feature off)
  bool attitude_hold = false;
  double attitude_gain = std::numeric_limits<double>::quiet_NaN();   // k_a [1] of Eq. R1
  double attitude_limit = std::numeric_limits<double>::quiet_NaN();  // |correction| per axis [rad]
  bool attitude_swing_height_only = false;  // Eq. R1a: a swing foot's height turned, not its landing point
  bool step_placement = false;
  double placement_gain = std::numeric_limits<double>::quiet_NaN();   // k_r [s] of Eq. R2
  double placement_limit = std::numeric_limits<double>::quiet_NaN();  // |offset| per axis [m]
  // Eq. R2a: at a zero linear command (stepping in place), the swing's progress in (0, 1] from
  // which the landing point stays as decided; 1 = it follows the velocity error until touchdown
  // (the law before, and the law whenever the command moves)
  double placement_decided_at = std::numeric_limits<double>::quiet_NaN();
  double swing_clearance = std::numeric_limits<double>::quiet_NaN();  // [m] added to h (Eq. R3); 0 = off
  bool terrain_following = false;                                     // Eq. R4, R4a, R4b
  double terrain_time_constant = std::numeric_limits<double>::quiet_NaN();  // tau_g [s] of Eq. R4
  double terrain_search_depth = std::numeric_limits<double>::quiet_NaN();   // d_s [m] of Eq. R4b
  double terrain_limit = std::numeric_limits<double>::quiet_NaN();  // |g_i - mean(g)| used [m] (Eq. R4)
};

// What Eq. R4 reads each tick: the trunk's pose in the world (the pose source's estimate), the
// feet measured (trunk frame) and which of them touch the ground.
struct TerrainInputs {
  bool valid = false;                                  // the pose is usable (else Eq. R4 holds what it has)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // trunk origin, world [m]
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // trunk -> world
  const std::array<Vector3, kNumLegs>* feet = nullptr;              // measured, trunk frame [m]
  std::array<bool, kNumLegs> contact{};
};

// The per-tick state of the recovery features (fixed size, no allocation).
class Recovery {
 public:
  explicit Recovery(const RecoverySettings& s) : settings_(s) { reset(); }

  // Forget the held landing offsets (gait start, stop, a mode change).
  void reset();

  // Eq. R1 and R2 applied to `ref` in place (trunk frame). `roll`, `pitch`: the IMU's attitude;
  // `velocity_error`: measured - planned body velocity [v_x, v_y] at the trunk (heading frame),
  // or NaN when there is no valid estimate (R2 then holds its offsets); `phase`: each leg's
  // gait phase s in [0, 1) (0 = mid-swing) and `occupancy` beta_t; `blend`: the step curves' fade
  // in [0, 1] (the corrections fade with them at gait start and stop); `in_place`: the linear
  // command is zero (Eq. R2a applies); `support`: each leg's planned support weight in [0, 1]
  // (Eq. R1a).
  void apply(double roll, double pitch, const Eigen::Vector2d& velocity_error,
             const std::array<double, kNumLegs>& phase, double occupancy, double blend, bool in_place,
             const std::array<double, kNumLegs>& support, FootReferences& ref);

  // Eq. R4 and R4a applied to `ref` in place, before apply() (which turns the result with Eq.
  // R1): each foot's reference height moved by g_i - mean(g), g_i the world height of the ground
  // under foot i, learnt (low-pass tau_g) while the foot is in contact in its planned stance or
  // after an early touchdown; a descending swing foot in contact is held no lower than where it
  // met the ground; a foot past its touchdown ramp (`support` weight 1) without contact reaches
  // down (Eq. R4b). `phase`, `occupancy`, `blend`, `support` as for apply(); `dt` the tick [s].
  void follow_terrain(const TerrainInputs& in, const std::array<double, kNumLegs>& phase, double occupancy,
                      double blend, const std::array<double, kNumLegs>& support, double dt,
                      FootReferences& ref);

  // Eq. R3: the step height to plan with, h + the clearance; the clearance moves towards
  // swing_clearance while `active` (else towards 0) at swing_clearance / ramp_time per second, so
  // a change of gait or of velocity source never makes the swing curve jump. Not reset by reset().
  double step_height(double h, bool active, double dt, double ramp_time);
  double clearance() const { return clearance_; }

  const Eigen::Vector2d& attitude_correction() const { return attitude_; }  // [roll, pitch] [rad]
  const std::array<Eigen::Vector2d, kNumLegs>& placement() const { return offset_; }
  // Eq. R4: the ground height learnt under each foot (world z of the foot centre) [m]; NaN
  // until learnt.
  const std::array<double, kNumLegs>& ground() const { return ground_; }

 private:
  const RecoverySettings& settings_;
  Eigen::Vector2d attitude_ = Eigen::Vector2d::Zero();
  std::array<Eigen::Vector2d, kNumLegs> offset_;   // the landing offset now
  std::array<Eigen::Vector2d, kNumLegs> held_;     // the offset of the last touchdown
  std::array<Eigen::Vector2d, kNumLegs> decided_;  // the landing offset decided this swing (Eq. R2a)
  std::array<bool, kNumLegs> in_swing_{};
  double clearance_ = 0.0;                   // Eq. R3's clearance now [m]
  std::array<double, kNumLegs> ground_;      // Eq. R4's g_i [m] (NaN: not learnt)
  std::array<double, kNumLegs> met_;         // Eq. R4a: where a swing foot met the ground [m] (NaN: not)
  std::array<bool, kNumLegs> last_contact_;  // Eq. R4a: the contact of the last tick
};

}  // namespace quadctl
