// src/cli/errors.hpp — the error contract of commands.hpp in one place: a
// subcommand's work runs inside guarded(), which turns any exception into
// "liedyn <sub>: <message>" on stderr and exit code 1; and the one parser of
// numbers inside list-valued options (--dts, --wind).
#pragma once

#include <exception>
#include <iostream>
#include <string>

#include "liedyn/core/error.hpp"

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

/// The whole of `text` as a number; InvalidArgument "<what>: '<text>' is not a number" otherwise.
inline double parseNumber(const std::string& what, const std::string& text) {
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) detail::throwInvalid(what, ": '", text, "' is not a number");
  return x;
}

}  // namespace liedyn::cli
