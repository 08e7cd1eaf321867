// src/cli/main.cpp — the `liedyn` command: one CLI11 app, a subcommand per
// file (see commands.hpp for their contract).
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "liedyn/version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"liedyn: Lie-group integration of rigid bodies and quadcopters"};
  app.set_version_flag("--version", std::string("liedyn ") + LIEDYN_VERSION_STRING);
  app.require_subcommand(1);
  // One line per subcommand (its file in src/cli/):
  liedyn::cli::addListCommand(app);
  liedyn::cli::addSimulateCommand(app);
  liedyn::cli::addCompareCommand(app);
  liedyn::cli::addDesignCommand(app);
  liedyn::cli::addIdentifyCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return 0;
}
