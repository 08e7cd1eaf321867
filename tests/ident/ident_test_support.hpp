// Helpers of the reader tests (tests/ident/).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "liedyn/core/error.hpp"

namespace liedyn::ident::test {

/// The third-party data folder (README there): LIEDYN_SHARED_DATA_DIR, set
/// by tests/CMakeLists.txt to ${PROJECT_SOURCE_DIR}/../shared/data unless
/// configured otherwise. Tests that need it GTEST_SKIP naming the path when
/// it is absent.
inline std::string sharedDataDir() { return LIEDYN_SHARED_DATA_DIR; }

/// f() throws liedyn::InvalidArgument whose message contains `needle`.
template <typename F>
void expectInvalid(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one containing: " << needle;
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
        << "message: " << e.what() << "\nexpected to contain: " << needle;
  }
}

}  // namespace liedyn::ident::test
