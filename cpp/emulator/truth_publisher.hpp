// The emulator's ground truth on LCM (GO1_EMULATOR_TRUTH, robot_state_t), for test oracles: the
// serving loop pushes each step's RobotState into a ring (never blocking; a full ring drops), a
// thread of its own publishes them.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "comm/lock_free.hpp"
#include "robot/robot_io.hpp"

namespace quadctl {

constexpr char kTruthChannel[] = "GO1_EMULATOR_TRUTH";

class TruthPublisher {
 public:
  // Throws std::runtime_error when LCM cannot start on `url`.
  explicit TruthPublisher(const std::string& url);
  ~TruthPublisher() { stop(); }
  TruthPublisher(const TruthPublisher&) = delete;
  TruthPublisher& operator=(const TruthPublisher&) = delete;
  void push(const RobotState& s) { ring_.try_push(s); }
  // Publishes what is queued, then ends the thread.
  void stop();
  uint64_t published() const { return published_; }
  uint64_t dropped() const { return ring_.dropped(); }

 private:
  void run();
  SpscRing<RobotState> ring_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  uint64_t published_ = 0;
};

}  // namespace quadctl
