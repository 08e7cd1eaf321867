// src/cli/commands.hpp — how the `liedyn` command is put together.
//
// main.cpp builds one CLI::App and calls one add*Command per subcommand; each
// lives in its own file (list.cpp, simulate.cpp, compare.cpp, identify.cpp,
// design.cpp) and adds a CLI11 subcommand whose callback runs it.
//
// Contract of a subcommand callback:
// - results go to `out` (stdout), messages to stderr;
// - on a user error (bad value, unreadable file, failed run) it prints
//   "liedyn <sub>: <message>" to stderr and throws CLI::RuntimeError(1)
//   (main returns that code); it never leaves a partial output file behind
//   (writers in liedyn write atomically).
// - an invalid name (integrator, vehicle, scenario, ...) lists the valid ones.
#pragma once

#include <CLI/CLI.hpp>

namespace liedyn::cli {

void addListCommand(CLI::App& app);
void addSimulateCommand(CLI::App& app);
void addCompareCommand(CLI::App& app);
void addIdentifyCommand(CLI::App& app);
void addDesignCommand(CLI::App& app);

}  // namespace liedyn::cli
