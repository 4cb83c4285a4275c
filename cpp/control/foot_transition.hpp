// The feet moving from where they were to a target on a minimum-jerk profile in foot space:
// stand-up (lying -> nominal stance), lie-down (-> the lying feet) and the settle into the
// nominal stance after a gait stops. Ours: the paper does not say how its robot stands up.
#pragma once

#include "control/foot_references.hpp"

namespace quadctl {

class FootTransition {
 public:
  void begin(const std::array<Vector3, kNumLegs>& from, const std::array<Vector3, kNumLegs>& to, double start,
             double duration);
  // The references at `time` (zero acceleration). Returns the progress (time - start) / duration;
  // >= 1 means the feet have arrived. `weight` (may be null) gets the profile's value in [0, 1].
  double evaluate(double time, FootReferences& ref, double* weight = nullptr) const;

 private:
  std::array<Vector3, kNumLegs> from_{}, to_{};
  double start_ = 0.0, duration_ = 1.0;
};

}  // namespace quadctl
