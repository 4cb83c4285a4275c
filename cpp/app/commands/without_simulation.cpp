// The robot build (-DQUADCTL_SIMULATION=OFF): `quadctl sim` and `quadctl emulate-go1` exist as
// names, so that a user who types them learns why they do not run, and exit 2 with nothing
// started. Compiled instead of commands/sim.cpp and commands/emulate_go1.cpp (CMakeLists.txt).
#include <cstdio>
#include <string>

#include "app/commands/commands.hpp"

namespace quadctl {

namespace {

void add_unavailable(CLI::App& app, CommandRunner& run, const std::string& name, const std::string& what) {
  CLI::App* sub = add_subcommand(app, name, what + " (not in this build: built without simulation)");
  sub->allow_extras();  // whatever follows: the answer is the same
  sub->callback([&run, name, what] {
    run = [name, what] {
      std::fprintf(stderr,
                   "quadctl %s (%s) is not in this build: it was built without simulation "
                   "(-DQUADCTL_SIMULATION=OFF, the robot build: no MuJoCo). It runs go1-low, go1-high "
                   "and config; build with -DQUADCTL_SIMULATION=ON (the default) for sim and "
                   "emulate-go1.\n",
                   name.c_str(), what.c_str());
      return 2;
    };
  });
}

}  // namespace

void add_sim_command(CLI::App& app, CommandRunner& run) {
  add_unavailable(app, run, "sim", "the Go1 in MuJoCo");
}

void add_emulate_go1_command(CLI::App& app, CommandRunner& run) {
  add_unavailable(app, run, "emulate-go1", "the Go1's motor board emulated in MuJoCo");
}

}  // namespace quadctl
