#include "app/system_check.hpp"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace quadctl {

namespace {

std::string first_line(const std::string& path) {
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  return line;
}

long long limit_value(rlim_t v) { return v == RLIM_INFINITY ? -1 : static_cast<long long>(v); }

// CapEff of /proc/self/status, as a bit mask.
uint64_t effective_capabilities() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("CapEff:", 0) == 0) return std::stoull(line.substr(7), nullptr, 16);
  return 0;
}

constexpr int kCapIpcLock = 14, kCapSysNice = 23;  // linux/capability.h

std::vector<NetworkInterface> read_interfaces(const std::string& sys_root) {
  std::vector<NetworkInterface> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr == nullptr || a->ifa_addr->sa_family != AF_INET) continue;
    NetworkInterface i;
    i.name = a->ifa_name;
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr, text, sizeof text);
    i.ipv4 = text;
    if (a->ifa_netmask != nullptr)
      i.prefix = __builtin_popcount(reinterpret_cast<const sockaddr_in*>(a->ifa_netmask)->sin_addr.s_addr);
    i.up = (a->ifa_flags & IFF_UP) != 0;
    const std::string mtu = first_line(sys_root + "/class/net/" + i.name + "/mtu");
    i.mtu = mtu.empty() ? 0 : std::atoi(mtu.c_str());
    out.push_back(i);
  }
  freeifaddrs(list);
  return out;
}

// The robot's own addresses on 192.168.123.0/24 (docs/real-robot.md).
const char* robot_host(const std::string& ip) {
  if (ip == "192.168.123.10") return "the motor board (low level)";
  if (ip == "192.168.123.161") return "the Raspberry Pi (sport mode, high level)";
  if (ip == "192.168.123.13" || ip == "192.168.123.14" || ip == "192.168.123.15") return "a Jetson board";
  return nullptr;
}

// Whether `target` is on the interface's subnet.
bool same_subnet(const NetworkInterface& i, const char* target) {
  in_addr a{}, b{};
  if (inet_pton(AF_INET, i.ipv4.c_str(), &a) != 1 || inet_pton(AF_INET, target, &b) != 1) return false;
  if (i.prefix <= 0 || i.prefix > 32) return false;
  const uint32_t mask = i.prefix == 32 ? 0xffffffffU : ~(0xffffffffU >> i.prefix);
  return ((ntohl(a.s_addr) ^ ntohl(b.s_addr)) & mask) == 0;
}

std::string limit_text(long long v, bool bytes) {
  if (v < 0) return "unlimited";
  if (bytes) return std::to_string(v / 1024) + " KiB";
  return std::to_string(v);
}

const char* kLimitsFile = "/etc/security/limits.d/99-quadctl.conf";

}  // namespace

SystemFacts read_system_facts(const SystemWanted& wanted, const std::string& sys_root) {
  SystemFacts f;
  f.root = geteuid() == 0;
  const uint64_t caps = effective_capabilities();
  f.cap_sys_nice = (caps >> kCapSysNice) & 1U;
  f.cap_ipc_lock = (caps >> kCapIpcLock) & 1U;
  rlimit r{};
  if (getrlimit(RLIMIT_RTPRIO, &r) == 0) f.rtprio_soft = limit_value(r.rlim_cur);
  if (getrlimit(RLIMIT_MEMLOCK, &r) == 0) f.memlock_soft = limit_value(r.rlim_cur);
  // SCHED_FIFO in a thread of its own, which ends at once: nothing else changes policy.
  std::thread([&f, &wanted] {
    sched_param sp{};
    sp.sched_priority = wanted.rt_priority;
    const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    f.sched_fifo_ok = e == 0;
    if (e != 0) f.sched_fifo_error = std::strerror(e);
  }).join();
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    f.mlockall_ok = true;
    munlockall();
  } else {
    f.mlockall_error = std::strerror(errno);
  }
  for (int cpu = 0;; ++cpu) {
    const std::string dir = sys_root + "/devices/system/cpu/cpu" + std::to_string(cpu);
    if (access(dir.c_str(), F_OK) != 0) break;
    const std::string g = first_line(dir + "/cpufreq/scaling_governor");
    if (!g.empty()) f.governors.push_back(g);
  }
  f.clocksource = first_line(sys_root + "/devices/system/clocksource/clocksource0/current_clocksource");
  f.isolated_cpus = first_line(sys_root + "/devices/system/cpu/isolated");
  utsname u{};
  if (uname(&u) == 0) f.machine = u.machine;
  f.interfaces = read_interfaces(sys_root);
  return f;
}

std::vector<SystemCheck> check_system(const SystemFacts& f, const SystemWanted& w) {
  std::vector<SystemCheck> out;
  const std::string who = f.root ? "root" : "this user";
  {
    SystemCheck c{"rtprio limit", false, "", ""};
    const bool limit_ok = f.rtprio_soft < 0 || f.rtprio_soft >= w.rt_priority;
    c.ok = f.root || f.cap_sys_nice || limit_ok;
    c.detail = "RLIMIT_RTPRIO " + limit_text(f.rtprio_soft, false) + ", wanted " +
               std::to_string(w.rt_priority) +
               (f.root           ? " (root: not needed)"
                : f.cap_sys_nice ? " (CAP_SYS_NICE: not needed)"
                                 : "");
    c.fix = std::string("add 'USER - rtprio 98' (USER: who runs quadctl, or @GROUP) to ") + kLimitsFile +
            " and log in again, or give the executable the capability: "
            "setcap cap_sys_nice,cap_ipc_lock+ep $(command -v quadctl)";
    out.push_back(c);
  }
  {
    SystemCheck c{"memlock limit", false, "", ""};
    const bool limit_ok = f.memlock_soft < 0 || f.memlock_soft >= w.memlock;
    c.ok = f.root || f.cap_ipc_lock || limit_ok;
    c.detail = "RLIMIT_MEMLOCK " + limit_text(f.memlock_soft, true) + ", wanted " +
               limit_text(w.memlock, true) +
               (f.root           ? " (root: not needed)"
                : f.cap_ipc_lock ? " (CAP_IPC_LOCK: not needed)"
                                 : "");
    c.fix = std::string("add 'USER - memlock unlimited' to ") + kLimitsFile +
            " and log in again, or setcap cap_sys_nice,cap_ipc_lock+ep $(command -v quadctl)";
    out.push_back(c);
  }
  out.push_back({"SCHED_FIFO", f.sched_fifo_ok,
                 f.sched_fifo_ok
                     ? "priority " + std::to_string(w.rt_priority) + " granted to " + who
                     : "priority " + std::to_string(w.rt_priority) + " refused: " + f.sched_fifo_error,
                 "raise the rtprio limit or grant CAP_SYS_NICE (the two checks above); in a container, "
                 "also --cap-add SYS_NICE; with cgroup v1 real-time groups, a cpu.rt_runtime_us budget"});
  out.push_back({"mlockall", f.mlockall_ok,
                 f.mlockall_ok ? "memory can be locked" : "refused: " + f.mlockall_error,
                 "raise the memlock limit or grant CAP_IPC_LOCK (the checks above)"});
  {
    SystemCheck c{"CPU governor", false, "", ""};
    std::string bad;
    for (size_t i = 0; i < f.governors.size(); ++i)
      if (f.governors[i] != "performance")
        bad += (bad.empty() ? "" : ", ") + ("cpu" + std::to_string(i)) + " " + f.governors[i];
    c.ok = bad.empty();
    c.detail = f.governors.empty() ? "no cpufreq driver: the frequency is not scaled (nothing to set)"
               : c.ok              ? "performance on every CPU"
                                   : bad;
    c.fix = "echo performance | tee /sys/devices/system/cpu/cpu*/cpufreq/scaling_governor (on a Jetson: "
            "jetson_clocks), and make it stick in the boot set-up";
    out.push_back(c);
  }
  {
    SystemCheck c{"clock source", false, "", ""};
    c.ok = f.clocksource == "tsc" || f.clocksource == "arch_sys_counter";
    c.detail = f.clocksource.empty() ? "unknown (no clocksource in /sys)" : f.clocksource;
    c.fix = "a fast, stable clock source (tsc on x86_64, arch_sys_counter on aarch64): echo tsc > "
            "/sys/devices/system/clocksource/clocksource0/current_clocksource, or the kernel option "
            "clocksource=tsc; 'dmesg | grep -i clocksource' says why the kernel left it";
    out.push_back(c);
  }
  {
    SystemCheck c{"robot network", false, "", ""};
    c.fix = "an interface on the robot's subnet: ip addr add 192.168.123.162/24 dev IF (any host address "
            "but .10 motor board, .161 sport mode, .13-.15 Jetsons), ip link set IF up, MTU 1500";
    const bool on_robot_board = f.machine == "aarch64";
    std::string found;
    for (const NetworkInterface& i : f.interfaces) {
      if (!w.interface.empty() && i.name != w.interface) continue;
      const bool low = same_subnet(i, "192.168.123.10"), high = same_subnet(i, "192.168.123.161");
      if (!low && !high) continue;
      std::string line =
          i.name + " " + i.ipv4 + "/" + std::to_string(i.prefix) + " mtu " + std::to_string(i.mtu);
      bool good = i.up && i.mtu >= 1500 && low && high;
      if (!low) line += " (does not reach .10, the low level)";
      if (!high) line += " (does not reach .161, the high level)";
      if (!i.up) line += " (down)";
      if (i.mtu < 1500) line += " (MTU below 1500)";
      if (const char* host = robot_host(i.ipv4)) {
        const bool own = on_robot_board && i.ipv4 != "192.168.123.10";
        line += own ? std::string(" (this is ") + host + ")" : std::string(" (clashes with ") + host + ")";
        good = good && own;
      }
      if (good) c.ok = true;
      found += (found.empty() ? "" : "; ") + line;
    }
    c.detail = found.empty() ? (w.interface.empty()
                                    ? "no interface on 192.168.123.0/24"
                                    : "interface " + w.interface + " has no address on 192.168.123.0/24")
                             : found;
    out.push_back(c);
  }
  out.push_back({"isolated CPUs (note)", true,
                 f.isolated_cpus.empty()
                     ? "none (optional: isolcpus=N on the kernel command line, then --cpu N)"
                     : f.isolated_cpus + " (run with --cpu on one of them)",
                 ""});
  return out;
}

}  // namespace quadctl
