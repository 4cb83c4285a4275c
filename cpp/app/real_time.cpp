#include "app/real_time.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace quadctl {

namespace {

std::string cpu_list(const std::vector<int>& cpus) {
  std::string s;
  for (int c : cpus) s += (s.empty() ? "" : ",") + std::to_string(c);
  return s;
}

const char* kFix = " (docs/real-robot.md, \"Real time without root\"; quadctl doctor checks it)";

}  // namespace

std::vector<int> allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

void keep_threads_off_cpu(int cpu) {
  const std::vector<int> cpus = allowed_cpus();
  cpu_set_t others;
  CPU_ZERO(&others);
  bool found = false;
  int n_others = 0;
  for (int c : cpus) {
    if (c == cpu) found = true;
    else {
      CPU_SET(c, &others);
      ++n_others;
    }
  }
  if (!found)
    throw std::runtime_error("--cpu " + std::to_string(cpu) + ": not a CPU this process may use (" +
                             cpu_list(cpus) + ")");
  if (n_others == 0)
    throw std::runtime_error(
        "--cpu " + std::to_string(cpu) +
        ": it is the only CPU this process may use; the LCM and log threads need another");
  if (sched_setaffinity(0, sizeof others, &others) != 0)
    throw std::runtime_error(std::string("--cpu: sched_setaffinity failed: ") + std::strerror(errno));
}

void pin_this_thread(int cpu) {
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  if (const int e = pthread_setaffinity_np(pthread_self(), sizeof one, &one); e != 0)
    throw std::runtime_error("--cpu " + std::to_string(cpu) +
                             ": pinning the loop failed: " + std::strerror(e));
}

void enter_real_time(int priority) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    throw std::runtime_error(std::string("--rt-priority: mlockall failed: ") + std::strerror(errno) + kFix);
  sched_param sp{};
  sp.sched_priority = priority;
  if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); e != 0)
    throw std::runtime_error(std::string("--rt-priority: SCHED_FIFO refused: ") + std::strerror(e) + kFix);
}

}  // namespace quadctl
