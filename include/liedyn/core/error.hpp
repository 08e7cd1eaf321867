// liedyn/core/error.hpp — the error types of liedyn.
//
// Three tiers (see docs/conventions.md, "Errors"):
//   * misuse of types is a static_assert or a failed concept;
//   * input that a user can get wrong (NaN, a non-orthonormal matrix, a zero
//     quaternion, an invalid parameter) is always checked and reported by
//     throwing liedyn::InvalidArgument with a message that names the problem;
//   * functions named *Unchecked skip those checks on purpose (fast paths) and
//     say so in their comment.
#pragma once

#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <string>

namespace liedyn {

/// Thrown when an argument violates a documented precondition. The message
/// names the function, the offending quantity and, where it helps, its value.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Thrown when an integration cannot go on: a step size underflow, a Newton
/// iteration that does not converge, a coordinate singularity. The message
/// names the method, the time and the quantity that failed.
class IntegrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {

/// The message built from its parts with operator<< (numbers to 10 digits).
template <typename... Parts>
std::string message(const Parts&... parts) {
  std::ostringstream out;
  out << std::setprecision(10);
  (out << ... << parts);
  return out.str();
}

/// Throws InvalidArgument with that message. Kept out of line of the hot
/// paths by [[noreturn]].
template <typename... Parts>
[[noreturn]] void throwInvalid(const Parts&... parts) {
  throw InvalidArgument(message(parts...));
}

/// Throws IntegrationError with that message.
template <typename... Parts>
[[noreturn]] void throwIntegration(const Parts&... parts) {
  throw IntegrationError(message(parts...));
}

}  // namespace detail
}  // namespace liedyn
