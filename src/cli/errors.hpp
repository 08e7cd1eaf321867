// src/cli/errors.hpp — the error contract of commands.hpp in one place: a
// subcommand's work runs inside guarded(), which turns any exception into
// "liedyn <sub>: <message>" on stderr and exit code 1; and the one parser of
// numbers inside list-valued options (--dts, --wind); and the check of an
// output file's path before any work.
#pragma once

#include <unistd.h>

#include <exception>
#include <filesystem>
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

/// An output path (the value of `option`) must be a file in an existing,
/// writable directory: checked before the work, so a bad path costs no
/// simulation or solve (the writers themselves are atomic and check again).
inline void checkOutputFile(const std::string& option, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) detail::throwInvalid(option, ": the path is empty");
  if (fs::is_directory(path, ec)) detail::throwInvalid(option, " '", path, "' is a directory, not a file");
  const fs::path parent = fs::path(path).has_parent_path() ? fs::path(path).parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    detail::throwInvalid(option, " '", path, "': the directory '", parent.string(), "' does not exist");
  }
  if (::access(parent.c_str(), W_OK | X_OK) != 0) {
    detail::throwInvalid(option, " '", path, "': the directory '", parent.string(), "' is not writable");
  }
}

}  // namespace liedyn::cli
