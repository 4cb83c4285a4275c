// quadctl doctor: whether this computer is set up for a real-time run on the robot (the limits and
// privileges for --rt-priority, the CPU governor, the clock source, an interface on the robot's
// subnet), checked without moving anything or sending a packet. Each failed check prints its fix;
// exit 0 only when every check passes. The checks: app/system_check.hpp.
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli.hpp"
#include "app/commands/commands.hpp"
#include "app/system_check.hpp"

namespace quadctl {

void add_doctor_command(CLI::App& app, CommandRunner& run) {
  auto w = std::make_shared<SystemWanted>();
  CLI::App* sub =
      add_subcommand(app, "doctor",
                     "Check this computer for a real-time run on the robot (limits, SCHED_FIFO, "
                     "mlockall, governor, clock source, the robot's subnet); moves and sends nothing. "
                     "Exit 0 only when every check passes (docs/real-robot.md).");
  sub->add_option_function<std::string>(
         "--rt-priority",
         [w](const std::string& v) {
           w->rt_priority =
               static_cast<int>(cli::whole_number("--rt-priority", v, 1, 99, "an integer in 1..99"));
         },
         "the SCHED_FIFO priority the run would ask (default 80)")
      ->type_name("P");
  cli::add_text(*sub, "--interface", w->interface, "IF",
                "check only this interface for the robot's subnet (default: any)");
  sub->callback([w, &run] {
    run = [w] {
      const std::vector<SystemCheck> checks = check_system(read_system_facts(*w), *w);
      int failed = 0;
      for (const SystemCheck& c : checks) {
        std::printf("  %-4s  %-20s %s\n", c.ok ? "ok" : "FAIL", c.name.c_str(), c.detail.c_str());
        if (!c.ok) {
          ++failed;
          std::printf("        fix: %s\n", c.fix.c_str());
        }
      }
      if (failed == 0) std::printf("quadctl doctor: every check passed\n");
      else
        std::printf("quadctl doctor: %d check%s failed (docs/real-robot.md, \"Real time without root\")\n",
                    failed, failed == 1 ? "" : "s");
      return failed == 0 ? 0 : 1;
    };
  });
}

}  // namespace quadctl
