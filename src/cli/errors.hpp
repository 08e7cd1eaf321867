// src/cli/errors.hpp — the error contract of commands.hpp in one place: a
// subcommand's work runs inside guarded(), which turns any exception into
// "liedyn <sub>: <message>" on stderr and exit code 1.
#pragma once

#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

namespace liedyn::cli {

[[noreturn]] inline void fail(const std::string& sub, const std::string& message) {
  std::cerr << "liedyn " << sub << ": " << message << '\n';
  throw CLI::RuntimeError(1);
}

template <typename F>
void guarded(const std::string& sub, F&& f) {
  try {
    f();
  } catch (const CLI::RuntimeError&) {
    throw;
  } catch (const std::exception& e) {
    fail(sub, e.what());
  }
}

}  // namespace liedyn::cli
