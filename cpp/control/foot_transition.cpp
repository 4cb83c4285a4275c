#include "control/foot_transition.hpp"

namespace quadctl {

void FootTransition::begin(const std::array<Vector3, kNumLegs>& from, const std::array<Vector3, kNumLegs>& to,
                           double start, double duration) {
  from_ = from;
  to_ = to;
  start_ = start;
  duration_ = duration;
}

double FootTransition::evaluate(double time, FootReferences& ref, double* weight) const {
  const double a = (time - start_) / duration_;
  const double w = smoothstep(a), dw = smoothstep_rate(a) / duration_;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vector3 delta = to_[leg] - from_[leg];
    ref.position[leg] = from_[leg] + w * delta;
    ref.velocity[leg] = dw * delta;
    ref.acceleration[leg].setZero();
  }
  if (weight) *weight = w;
  return a;
}

}  // namespace quadctl
