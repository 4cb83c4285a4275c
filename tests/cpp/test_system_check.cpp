// quadctl doctor's judgement (app/system_check.hpp) on made-up facts: each check passes on a
// machine set up as docs/real-robot.md says and fails, with its fix, one fault at a time.
#include <gtest/gtest.h>

#include <string>

#include "app/system_check.hpp"

namespace quadctl {
namespace {

// A non-root user set up as the docs say: limits, performance governor, tsc, an interface.
SystemFacts set_up() {
  SystemFacts f;
  f.rtprio_soft = 98;
  f.memlock_soft = -1;
  f.sched_fifo_ok = f.mlockall_ok = true;
  f.governors = {"performance", "performance"};
  f.clocksource = "tsc";
  f.machine = "x86_64";
  f.interfaces = {{"lo", "127.0.0.1", 8, 65536, true}, {"eth0", "192.168.123.162", 24, 1500, true}};
  return f;
}

const SystemCheck& find(const std::vector<SystemCheck>& checks, const std::string& name) {
  for (const SystemCheck& c : checks)
    if (c.name == name) return c;
  throw std::runtime_error("no check " + name);
}

bool passes(const SystemFacts& f, const std::string& name, const SystemWanted& w = {}) {
  return find(check_system(f, w), name).ok;
}

TEST(SystemCheck, AMachineSetUpAsDocumentedPassesEveryCheck) {
  for (const SystemCheck& c : check_system(set_up(), {})) EXPECT_TRUE(c.ok) << c.name << ": " << c.detail;
}

TEST(SystemCheck, RtprioLimitAtTheWantedPriorityAndOneBelow) {
  SystemFacts f = set_up();
  SystemWanted w;
  w.rt_priority = 80;
  f.rtprio_soft = 80;
  EXPECT_TRUE(passes(f, "rtprio limit", w));
  f.rtprio_soft = 79;
  const SystemCheck c = find(check_system(f, w), "rtprio limit");
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.fix.find("rtprio"), std::string::npos);
  EXPECT_NE(c.fix.find("setcap cap_sys_nice"), std::string::npos);
  f.rtprio_soft = 0;
  f.cap_sys_nice = true;  // the capability stands in for the limit
  EXPECT_TRUE(passes(f, "rtprio limit", w));
  f.cap_sys_nice = false;
  f.root = true;
  EXPECT_TRUE(passes(f, "rtprio limit", w));
}

TEST(SystemCheck, MemlockLimit) {
  SystemFacts f = set_up();
  SystemWanted w;
  f.memlock_soft = w.memlock;
  EXPECT_TRUE(passes(f, "memlock limit", w));
  f.memlock_soft = w.memlock - 1;
  EXPECT_FALSE(passes(f, "memlock limit", w));
  f.memlock_soft = 8 * 1024 * 1024;  // Debian's default 8 MiB
  EXPECT_FALSE(passes(f, "memlock limit", w));
  f.cap_ipc_lock = true;
  EXPECT_TRUE(passes(f, "memlock limit", w));
}

TEST(SystemCheck, TheTriedCallsReportTheirError) {
  SystemFacts f = set_up();
  f.sched_fifo_ok = false;
  f.sched_fifo_error = "Operation not permitted";
  const SystemCheck c = find(check_system(f, {}), "SCHED_FIFO");
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.detail.find("Operation not permitted"), std::string::npos);
  f.mlockall_ok = false;
  f.mlockall_error = "Cannot allocate memory";
  EXPECT_FALSE(passes(f, "mlockall"));
}

TEST(SystemCheck, GovernorEveryCpuPerformanceOrNoCpufreq) {
  SystemFacts f = set_up();
  f.governors = {"performance", "ondemand"};
  const SystemCheck c = find(check_system(f, {}), "CPU governor");
  EXPECT_FALSE(c.ok);
  EXPECT_NE(c.detail.find("cpu1 ondemand"), std::string::npos);
  EXPECT_NE(c.fix.find("scaling_governor"), std::string::npos);
  f.governors.clear();  // a VM or a fixed clock: nothing to set
  EXPECT_TRUE(passes(f, "CPU governor"));
}

TEST(SystemCheck, ClockSource) {
  SystemFacts f = set_up();
  for (const char* good : {"tsc", "arch_sys_counter"}) {
    f.clocksource = good;
    EXPECT_TRUE(passes(f, "clock source")) << good;
  }
  for (const char* bad : {"hpet", "acpi_pm", "jiffies", ""}) {
    f.clocksource = bad;
    EXPECT_FALSE(passes(f, "clock source")) << bad;
  }
}

TEST(SystemCheck, RobotNetwork) {
  SystemFacts f = set_up();
  SystemWanted w;
  EXPECT_TRUE(passes(f, "robot network", w));
  f.interfaces[1].mtu = 1499;
  EXPECT_FALSE(passes(f, "robot network", w));
  f.interfaces[1].mtu = 1500;
  f.interfaces[1].up = false;
  EXPECT_FALSE(passes(f, "robot network", w));
  f.interfaces[1].up = true;
  f.interfaces[1].ipv4 = "192.168.124.162";  // another subnet
  EXPECT_FALSE(passes(f, "robot network", w));
  f.interfaces[1].ipv4 = "192.168.123.162";
  f.interfaces[1].prefix = 16;  // wider than the robot's /24: still reaches it
  EXPECT_TRUE(passes(f, "robot network", w));
  f.interfaces[1].prefix = 25;  // .128-.255: the sport mode's .161, not the motor board's .10
  const SystemCheck half = find(check_system(f, w), "robot network");
  EXPECT_FALSE(half.ok);
  EXPECT_NE(half.detail.find("does not reach .10"), std::string::npos) << half.detail;
  f.interfaces[1].prefix = 24;
  // the robot's own addresses: a clash on an external PC; on the robot's aarch64 boards, its own
  for (const char* robot : {"192.168.123.10", "192.168.123.161", "192.168.123.13", "192.168.123.15"}) {
    f.interfaces[1].ipv4 = robot;
    f.machine = "x86_64";
    const SystemCheck c = find(check_system(f, w), "robot network");
    EXPECT_FALSE(c.ok) << robot;
    EXPECT_NE(c.detail.find("clashes with"), std::string::npos) << c.detail;
    f.machine = "aarch64";
    EXPECT_EQ(passes(f, "robot network", w), std::string(robot) != "192.168.123.10") << robot;
  }
  f.interfaces[1].ipv4 = "192.168.123.162";
  f.machine = "x86_64";
  w.interface = "eth1";  // only that one is looked at
  EXPECT_FALSE(passes(f, "robot network", w));
  w.interface = "eth0";
  EXPECT_TRUE(passes(f, "robot network", w));
}

}  // namespace
}  // namespace quadctl
