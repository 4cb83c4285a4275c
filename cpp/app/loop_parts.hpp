// The parts of the tick loop (app/tick_loop.hpp) that do not depend on the level: its options
// (the --at schedule, the --push list), its statistics (tick times, walking metrics, the
// estimator against ground truth, robustness, link health), the progress the printer reads, the
// merge of scripted and LCM mode requests, and the real-time pacer.
#pragma once

#include <time.h>
#include <Eigen/Dense>

#include <array>
#include <atomic>
#include <cstdint>
#include <utility>
#include <vector>

#include "control/controller_io.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

// A push on the trunk (docs/terrain-and-pushes.md): `force` [N] in the world frame at its centre
// of mass for `duration` [s] from controller time `time` [s] (--push T:FX,FY,FZ[:DURATION]).
struct TrunkPush {
  double time = 0.0;
  double force[3] = {0.0, 0.0, 0.0};
  double duration = 0.1;
};

struct ControlLoopOptions {
  // Every this many ticks a robot backend's link health goes to the bridge (QUADCTL_LINK).
  static constexpr long kLinkHealthTicks = 100;
  bool realtime = false;  // pace ticks on the wall clock; else as fast as possible, deterministic
  long max_ticks = -1;    // < 0: until `stop`
  // --at T:MODE, sorted by T (controller time [s]): merged with the LCM mode requests (whichever
  // came last wins).
  std::vector<std::pair<double, ModeRequest>> schedule;
  // --push, sorted by time: handed to the backend (RobotBackend::push_trunk) at their tick.
  std::vector<TrunkPush> pushes;
};

// Tick compute times in 0.1 us bins up to 10 ms (and one bin beyond): fixed memory, so the
// statistics cover a run of any length; percentiles to 0.1 us, the maximum exact.
struct TickTimeHistogram {
  static constexpr double kBin = 1e-7;
  static constexpr std::size_t kBins = 100000;
  std::vector<uint32_t> count = std::vector<uint32_t>(kBins + 1, 0);
  long n = 0, over_half_period = 0;
  double max = 0.0;
  void add(double t, double half_period);
  double percentile(double p) const;  // upper edge of the bin holding the p-quantile
};

struct ControlLoopStats {
  long ticks = 0;
  double wall_time = 0.0;  // [s]
  TickTimeHistogram compute_times;
  std::array<double, kNumJoints> peak_torque{};
  std::array<long, kNumJoints> saturated_ticks{};  // ticks whose command was clamped at the effort limit
  long falls = 0, events = 0, overruns = 0, missed_ticks = 0, late_work = 0;
  long stale_ticks = 0;  // ticks whose read() said Timeout (no fresh state)
  long allocations = 0, allocation_ticks = 0;
  double worst_period_error = 0.0, worst_work = 0.0, worst_wake_late = 0.0;  // [s], realtime only
  // Walking metrics, from the ground truth when the backend has it, else from the estimate.
  bool metrics_from_ground_truth = true;
  bool pose_known = true;  // false: a walking tick had neither ground truth nor a valid estimate
  double distance = 0.0, walk_time = 0.0;
  double path_error_sq = 0.0;  // sum over walking ticks after the first 5 s (path follower only)
  long path_error_n = 0;
  double path_error_truth_sq = 0.0;  // the same ticks, against ground truth (when the simulator knows it)
  long path_error_truth_n = 0;
  Eigen::Vector2d walk_from = Eigen::Vector2d::Constant(NAN), walk_to = Eigen::Vector2d::Constant(NAN);
  double last_state_time = 0.0;
  // The estimator against the ground truth, when the controller walks on it in a simulation
  // (controller.pose_source = estimator): every tick with an estimate and ground truth counts.
  struct Estimator {
    bool ran = false;
    double final_drift = 0.0;         // planar |position error| at the last tick [m]
    double final_yaw_error = 0.0;     // [rad]
    double max_position_error = 0.0;  // largest |position error| (3D) [m]
    double velocity_error_sq = 0.0;   // sum of the planar |velocity error|^2 over walking ticks
    long velocity_error_n = 0;
    double invalid_time = 0.0;          // [s] the estimate was not valid
    double rms_velocity_error() const;  // [m/s], NaN when no walking tick counted
  } estimator;
  // Derived for the summary.
  double rms_path_error() const;                 // NaN when no tick counted
  double rms_path_error_ground_truth() const;    // NaN without ground truth
  double displacement() const;                   // net, from the first to the last walking tick [m]
  BackendStatus end_status = BackendStatus::Ok;  // Error: the backend failed and the loop stopped
  // Robustness (docs/terrain-and-pushes.md): the first fall (the safety monitor's "fall" event:
  // tilt beyond safety.max_tilt -> damping) and the largest |roll| and |pitch| of the trunk
  // (ground truth, else the IMU) up to it (the whole run without a fall).
  double first_fall_time = NAN;
  double max_roll = 0.0, max_pitch = 0.0;
  // The pushes handed to the backend (the first kMaxRecordedPushes), whether it applied them.
  struct AppliedPush {
    TrunkPush push;
    bool applied = false;
    bool from_lcm = false;
  };
  static constexpr int kMaxRecordedPushes = 64;
  std::array<AppliedPush, kMaxRecordedPushes> pushes{};
  int num_pushes = 0;
  long pushes_total = 0, pushes_refused = 0;
  // A robot backend's link health at the end of the run (after deactivate).
  bool has_link = false;
  LinkHealth link;
};

// What the progress printer reads (atomics: no lock between the threads).
struct ControlLoopProgress {
  std::atomic<double> time{0.0}, x{0.0}, y{0.0}, distance{0.0};
  std::atomic<int> mode{0};
};

// --at T:MODE (sorted by T, controller time [s]) merged with the LCM mode requests: whichever came
// last wins; a scheduled e-stop is added to the e-stop count.
class ModeSchedule {
 public:
  explicit ModeSchedule(std::vector<std::pair<double, ModeRequest>> schedule)
      : schedule_(std::move(schedule)) {}
  void merge(CommandState& command, double now);

 private:
  std::vector<std::pair<double, ModeRequest>> schedule_;
  std::size_t next_ = 0;
  uint64_t lcm_mode_seq_ = 0, mode_seq_ = 0, extra_estops_ = 0;
  ModeRequest request_ = ModeRequest::None;
};

// The walking metrics of ControlLoopStats, one tick at a time: distance and displacement of the
// trunk (`xy`: ground truth or the estimate), walking time, the path error after the first 5 s.
class WalkMetrics {
 public:
  // `known`: xy is a pose (false: no ground truth and no valid estimate this tick).
  void add(ControlLoopStats& stats, const Telemetry& tel, const Eigen::Vector2d& xy, bool from_ground_truth,
           bool known, double dt);
  // The same tick's path error against ground truth: `frame_xy` the robot frame's true position.
  void add_truth(ControlLoopStats& stats, const Telemetry& tel, const Eigen::Vector2d& frame_xy) const;

 private:
  Eigen::Vector2d last_xy_ = Eigen::Vector2d::Constant(NAN);
  double gait_start_ = -1.0;
};

// Real-time pacing with absolute-time sleeps (never bursting ticks after a delay: more than a
// period late, it resynchronises and counts the missed ticks), and its statistics.
class TickPacer {
 public:
  explicit TickPacer(double period);
  void start();
  // After a tick's work: sleep until the next tick (or count the overrun).
  void wait(ControlLoopStats& stats, const std::atomic<bool>& stop);

 private:
  double period_;
  timespec next_{};
  double last_wake_ = 0.0;
};

}  // namespace quadctl
