#include "core/gait.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quadctl {

const char* leg_name(int leg) {
  static const char* names[kNumLegs] = {"FR", "FL", "RR", "RL"};
  return (leg >= 0 && leg < kNumLegs) ? names[leg] : "?";
}

GaitType gait_from_name(const std::string& name) {
  if (name == "walk" || name == "static_walk") return GaitType::StaticWalk;
  if (name == "trot") return GaitType::Trot;
  throw std::invalid_argument("unknown gait '" + name + "' (expected 'walk' or 'trot')");
}

const char* gait_name(GaitType gait) { return gait == GaitType::Trot ? "trot" : "walk"; }

std::array<double, kNumLegs> gait_phase_offsets(GaitType gait) {
  switch (gait) {
    case GaitType::Trot: return {0.0, 0.5, 0.5, 0.0};  // FR+RL together, FL+RR half a cycle later
    case GaitType::StaticWalk:
    default: return {0.75, 0.25, 0.5, 0.0};  // swing order RL, FL, RR, FR (lateral sequence)
  }
}

double leg_phase(double clock_phase, double offset) {
  if (!std::isfinite(clock_phase) || !std::isfinite(offset))
    throw std::invalid_argument("leg phase: clock_phase and offset must be finite");
  double s = clock_phase - offset;
  s -= std::floor(s);
  return s >= 1.0 ? 0.0 : s;
}

void validate(const StepLimits& l) {
  if (!std::isfinite(l.max_length) || l.max_length <= 0.0)
    throw std::invalid_argument("step limits: maximum step length must be > 0");
  if (!std::isfinite(l.min_frequency) || l.min_frequency <= 0.0)
    throw std::invalid_argument("step limits: minimum step frequency must be > 0");
  if (!std::isfinite(l.max_frequency) || l.max_frequency < l.min_frequency)
    throw std::invalid_argument("step limits: maximum step frequency must be >= the minimum");
}

namespace {
void check_speed(double v) {
  if (!std::isfinite(v) || v < 0.0)
    throw std::invalid_argument("step length/frequency: leg speed must be finite and >= 0, got " +
                                std::to_string(v));
}
}  // namespace

StepLengthFrequency step_length_frequency_algorithm1(double vel_d, const StepLimits& lim) {
  validate(lim);
  check_speed(vel_d);
  const double cp_max = lim.max_length, f_max = lim.max_frequency, f_min = lim.min_frequency;
  int a = 1;                     // line 3
  double cp = cp_max;            // line 4
  double freqP = f_max;          // line 5
  if (vel_d > f_max * cp_max) {  // line 7
    cp = cp_max;                 // line 8
    freqP = f_max;               // line 9
  } else {
    long iterations = 0;
    while (a == 1) {  // line 13
      if (++iterations > 100000000L) throw std::runtime_error("Algorithm 1 did not converge");
      if (vel_d >= cp * (freqP - f_min) && vel_d <= cp * freqP) {  // line 15
        freqP = freqP + 0.001;                                     // line 17
        cp = vel_d / freqP;                                        // line 18
        a = 0;                                                     // line 19
        break;                                                     // line 21
      } else if (freqP <= f_min) {                                 // line 23
        cp = cp + 0.005;                                           // line 25
        freqP = f_max;                                             // line 26
        if (cp > cp_max) cp = 0;                                   // lines 27-28
      } else {
        freqP = freqP - 0.001;  // line 33
      }
    }
  }
  return {cp, freqP};  // line 37
}

StepLengthFrequency step_length_frequency(double v, const StepLimits& lim) {
  validate(lim);
  check_speed(v);
  // Algorithm 1 stops at the highest grid frequency with v >= cp_max (f - f_min), i.e. at
  // f = f_min + v / cp_max, capped at f_max; then cp = v / f (Eq. 21), capped at cp_max.
  const double f = std::clamp(lim.min_frequency + v / lim.max_length, lim.min_frequency, lim.max_frequency);
  const double cp = std::min(v / f, lim.max_length);  // Eq. 21: d = v / f
  return {cp, f};
}

StepPlan plan_steps(const std::array<double, kNumLegs>& speeds, const StepLimits& lim) {
  double fastest = 0.0;
  for (double v : speeds) {
    check_speed(v);
    fastest = std::max(fastest, v);
  }
  StepPlan plan;
  plan.frequency = step_length_frequency(fastest, lim).frequency;  // Algorithm 1 on the fastest leg
  for (int i = 0; i < kNumLegs; ++i)
    plan.length[i] = std::min(speeds[i] / plan.frequency, lim.max_length);  // Eq. 21: d = v / f
  return plan;
}

}  // namespace quadctl
