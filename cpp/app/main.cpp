// quadctl: the 1 kHz control stack of Pedro et al. (Sensors 2024) as one executable. main is the
// table of subcommands; each lives in its own file (app/commands/):
//   quadctl sim          the Go1 in MuJoCo (headless)
//   quadctl go1-low      the real Go1 at the low level (LowCmd / LowState over UDP)
//   quadctl go1-high     the real Go1 at the high level: its own gait, our body controller
//   quadctl emulate-go1  the Go1's motor board (or sport mode) on UDP, emulated in MuJoCo
//   quadctl config       a config file checked, or every key of the schema described (--describe)
//   quadctl doctor       this computer checked for a real-time run on the robot
// A command's run: app/run_controller.hpp (start-up, the loop, the summary).
#include <CLI/CLI.hpp>

#include "app/cli.hpp"
#include "app/commands/commands.hpp"
#include "app/run_controller.hpp"

namespace {

constexpr const char* kAbout =
    "quadctl runs the whole 1 kHz control stack of Pedro et al. (Sensors 2024) against MuJoCo or a real "
    "Go1: stand up, walk or trot, follow the configured path (or LCM velocity commands), with telemetry on "
    "LCM. quadctl COMMAND --help for a command's options; docs/ for the depth.";

struct Command {
  void (*add)(CLI::App& app, quadctl::CommandRunner& run);
};

constexpr Command kCommands[] = {
    {quadctl::add_sim_command},         {quadctl::add_go1_low_command}, {quadctl::add_go1_high_command},
    {quadctl::add_emulate_go1_command}, {quadctl::add_config_command},  {quadctl::add_doctor_command},
};

}  // namespace

int main(int argc, char** argv) {
  quadctl::stop_on_signals();  // from the first instruction: a signal during start-up stops cleanly
  CLI::App app(kAbout, "quadctl");
  app.require_subcommand(1);
  app.formatter(quadctl::help_formatter());
  quadctl::CommandRunner run;
  for (const Command& c : kCommands) c.add(app, run);
  if (const int rc = quadctl::cli::parse(app, argc, argv); rc >= 0) return rc;
  return quadctl::cli::run_command(run);
}
