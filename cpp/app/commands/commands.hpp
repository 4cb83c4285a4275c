// The subcommands of the executable, one file each: each declares its options on its CLI11
// subcommand and, once parsed, leaves the function that runs it in `run`.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>

namespace quadctl {

using CommandRunner = std::function<int()>;

void add_sim_command(CLI::App& app, CommandRunner& run);          // commands/sim.cpp
void add_go1_low_command(CLI::App& app, CommandRunner& run);      // commands/go1_low.cpp
void add_go1_high_command(CLI::App& app, CommandRunner& run);     // commands/go1_high.cpp
void add_emulate_go1_command(CLI::App& app, CommandRunner& run);  // commands/emulate_go1.cpp
void add_config_command(CLI::App& app, CommandRunner& run);       // commands/config.cpp
void add_doctor_command(CLI::App& app, CommandRunner& run);       // commands/doctor.cpp

// The help's layout: option names in a column, descriptions wrapped at 100 characters.
std::shared_ptr<CLI::Formatter> help_formatter();

// A subcommand whose later options win over earlier ones (as --set does), with its help's width.
CLI::App* add_subcommand(CLI::App& app, const std::string& name, const std::string& description);

}  // namespace quadctl
