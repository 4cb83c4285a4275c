// quadctl doctor (docs/real-robot.md, "Real time without root"): what a real-time run on this
// computer would get, checked without moving anything. The facts are read from the system
// (read_system_facts) and judged apart (check_system), so that the judgement is tested on made-up
// facts (tests/cpp/test_system_check.cpp).
#pragma once

#include <string>
#include <vector>

namespace quadctl {

struct NetworkInterface {
  std::string name;
  std::string ipv4;  // dotted quad
  int prefix = 0;    // netmask length
  int mtu = 0;
  bool up = false;
};

struct SystemFacts {
  bool root = false;
  bool cap_sys_nice = false, cap_ipc_lock = false;  // effective capabilities
  long long rtprio_soft = 0;                        // RLIMIT_RTPRIO (-1: unlimited)
  long long memlock_soft = 0;                       // RLIMIT_MEMLOCK [bytes] (-1: unlimited)
  bool sched_fifo_ok = false;                       // SCHED_FIFO at the wanted priority, tried
  std::string sched_fifo_error;
  bool mlockall_ok = false;  // mlockall(MCL_CURRENT | MCL_FUTURE), tried and undone
  std::string mlockall_error;
  std::vector<std::string> governors;  // per CPU; empty: no cpufreq
  std::string clocksource;
  std::string isolated_cpus;  // /sys/devices/system/cpu/isolated
  std::string machine;        // uname -m
  std::vector<NetworkInterface> interfaces;
};

struct SystemWanted {
  int rt_priority = 80;                     // what --rt-priority would ask
  long long memlock = 512LL * 1024 * 1024;  // [bytes] enough for mlockall of a go1-low run
  std::string interface;                    // only this one ("" = any)
};

struct SystemCheck {
  std::string name;
  bool ok = false;
  std::string detail;  // what was found
  std::string fix;     // what to do when not ok
};

// sys_root: where /sys is ("/sys"); tries SCHED_FIFO (in a thread of its own, which then ends)
// and mlockall (undone at once).
SystemFacts read_system_facts(const SystemWanted& wanted, const std::string& sys_root = "/sys");

// One check per line of quadctl doctor, in order; the last ones are notes that never fail.
std::vector<SystemCheck> check_system(const SystemFacts& f, const SystemWanted& wanted);

}  // namespace quadctl
