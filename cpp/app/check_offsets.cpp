#include "app/check_offsets.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/control_loop.hpp"  // TickPacer

namespace quadctl {

int check_offsets(const OffsetCheckOptions& o, const QuadctlConfig& config, RobotBackend& backend,
                  const std::atomic<bool>& stop) {
  constexpr double kTolerance = 0.05;  // [rad]
  constexpr int kTicks = 2000;
  double ref[3];
  for (int j = 0; j < 3; ++j)
    ref[j] = o.has_reference_pose ? o.reference_pose[j] : config.controller.modes.lying_joint_angles[j];
  if (backend.activate() == BackendStatus::Error) {
    std::fprintf(stderr, "quadctl: go1-low start-up: %s\n", backend.error_message());
    backend.deactivate();
    return 1;
  }
  MotorCommands zero_torque;  // servo mode, PosStopF, VelStopF, no gains, no torque
  std::array<double, kNumJoints> sum{}, sum_sq{};
  int n = 0;
  ControlLoopStats pacing;  // the pacer's figures (not reported)
  TickPacer pacer(backend.control_period());
  pacer.start();
  RobotState s;
  for (int tick = 0; tick < kTicks && !stop.load(); ++tick) {
    const BackendStatus r = backend.read(s);
    if (r == BackendStatus::Error) break;
    if (r == BackendStatus::Ok) {
      for (int j = 0; j < kNumJoints; ++j) {
        sum[j] += s.q[j];
        sum_sq[j] += s.q[j] * s.q[j];
      }
      ++n;
    }
    backend.write(zero_torque);
    pacer.wait(pacing, stop);
  }
  backend.deactivate();
  if (n < kTicks / 2) {
    std::fprintf(stderr, "quadctl: --check-offsets: only %d fresh states in %d ticks\n", n, kTicks);
    return 1;
  }
  std::array<double, kNumJoints> mean{};
  for (int j = 0; j < kNumJoints; ++j) mean[j] = sum[j] / n;
  std::printf(
      "joint offset check: %d states over %.1f s, robot %s; reference pose (%.3f, %.3f, %.3f) rad%s\n", n,
      kTicks * backend.control_period(), o.suspended ? "hanging" : "lying", ref[0], ref[1], ref[2],
      o.has_reference_pose ? "" : " (lying)");
  std::printf("  joint       measured   std      reference  diff     mirror diff\n");
  bool ok = true;
  const QuadrupedModel& model = *config.model;
  for (int j = 0; j < kNumJoints; ++j) {
    const int leg = j / 3, k = j % 3;
    const double sign = (k == 0 && (leg == 0 || leg == 2)) ? -1.0 : 1.0;  // right hips mirrored
    const double reference = sign * ref[k];
    const double stdev = std::sqrt(std::max(0.0, sum_sq[j] / n - mean[j] * mean[j]));
    const int mirror = 3 * (leg ^ 1) + k;  // FR <-> FL, RR <-> RL
    const double mirror_diff = (k == 0 ? mean[j] + mean[mirror] : mean[j] - mean[mirror]);
    const bool bad = std::abs(mean[j] - reference) > kTolerance || std::abs(mirror_diff) > kTolerance;
    ok = ok && !bad;
    std::printf("  %-14s %+8.4f  %7.4f  %+8.4f  %+8.4f  %+8.4f%s\n", model.legs[leg].joint_names[k].c_str(),
                mean[j], stdev, reference, mean[j] - reference, mirror_diff,
                bad ? "   <-- off by more than 0.05 rad" : "");
  }
  std::printf("%s\n",
              ok ? "all joints agree with the reference pose and their mirror within 0.05 rad"
                 : "some joints disagree: check their zero (the robot still, in the reference pose?)");
  return ok ? 0 : 1;
}

}  // namespace quadctl
