// Gaits and step timing (Pedro et al. 2024, Sec. 2.4): relative phases of static walk and trot
// (Fig. 3/4), the step length / frequency search of Algorithm 1, and the shared step frequency
// with d = v / f for the other legs (Eq. 21).
//
// Leg order everywhere is the Go1 SDK's: FR, FL, RR, RL.
#pragma once

#include <array>
#include <string>

namespace quadctl {

constexpr int kNumLegs = 4;
enum Leg : int { FR = 0, FL = 1, RR = 2, RL = 3 };
const char* leg_name(int leg);

enum class GaitType { StaticWalk, Trot };
GaitType gait_from_name(const std::string& name);  // "walk"/"static_walk" or "trot"; throws otherwise
const char* gait_name(GaitType gait);

// Relative phases (fraction of a cycle) by which each leg lags the shared gait clock. Static walk
// is the lateral-sequence walk RL -> FL -> RR -> FR, a quarter cycle apart; trot moves the
// diagonal pairs FR+RL and FL+RR half a cycle apart.
std::array<double, kNumLegs> gait_phase_offsets(GaitType gait);

// Phase of one leg in [0, 1) from the shared clock phase: s_leg = frac(clock - offset).
// s = 0 is the middle of the leg's swing (P0 of Eq. 19). Throws std::invalid_argument for a
// non-finite clock_phase or offset.
double leg_phase(double clock_phase, double offset);

// Step length and frequency for one leg speed (Algorithm 1, "calc_cp_freqP").
struct StepLengthFrequency {
  double length;     // cp [m]
  double frequency;  // freqP [Hz]
};

// Limits of Algorithm 1 (paper: cp_max 0.18 m, frequency 1-2 Hz).
struct StepLimits {
  double max_length = 0.18;
  double min_frequency = 1.0;
  double max_frequency = 2.0;
};
void validate(const StepLimits& limits);  // throws std::invalid_argument

// Algorithm 1 exactly as printed (frequency scanned down from the maximum in 0.001 Hz steps,
// step length raised in 0.005 m steps). Kept as the reference; speed must be finite and >= 0
// (as printed the search never ends for a negative speed).
StepLengthFrequency step_length_frequency_algorithm1(double speed, const StepLimits& limits);

// Closed form of Algorithm 1 for run-time use: f = clamp(f_min + v / cp_max, f_min, f_max),
// cp = min(v / f, cp_max). Agrees with the literal search within its 0.001 Hz grid.
StepLengthFrequency step_length_frequency(double speed, const StepLimits& limits);

// The fastest leg sets the shared frequency (closed form of Algorithm 1); every leg takes
// d_i = v_i / f (Eq. 21).
struct StepPlan {
  double frequency = 0.0;
  std::array<double, kNumLegs> length{};
};
StepPlan plan_steps(const std::array<double, kNumLegs>& leg_speeds, const StepLimits& limits);

}  // namespace quadctl
