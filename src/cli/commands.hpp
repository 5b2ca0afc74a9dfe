// The `sievedem` subcommands; each registers itself on the CLI11 app.
#pragma once
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace sievedem::cli {

// The command line as main() received it, for the outputs' provenance (run_command.cpp).
void set_command_line(const std::vector<std::string>& argv);
const std::vector<std::string>& command_line();

void register_run_commands(CLI::App& app);    // run, info (run_command.cpp)
void register_theory_command(CLI::App& app);  // theory ... (theory_command.cpp)
void register_compare_command(CLI::App& app); // compare (compare_command.cpp)
void register_sweep_command(CLI::App& app);   // sweep (sweep_command.cpp)

// Exit codes: 0 success, 1 run-time failure (I/O, numerical fault), 2 bad input.
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

}  // namespace sievedem::cli
