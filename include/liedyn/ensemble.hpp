// liedyn/ensemble.hpp — independent simulations (Monte Carlo over
// parameters, noise seeds, initial states) on every core, with results that
// do not depend on the number of threads.
//
//   std::vector<R> out = liedyn::runEnsemble(n, [&](std::size_t i, std::uint64_t seed) {
//     return fly(member i, std::mt19937_64(seed));   // a pure function of (i, seed)
//   }, {.threads = 0, .seed = 2026});
//
// Member i gets the seed taskSeed(options.seed, i) (SplitMix64, below) and its
// result lands in out[i], so as long as the member is a function of (i, seed)
// alone the vector is the same bit for bit whether it ran on 1 thread or 64,
// and in whatever order the members were scheduled. Parallelism is oneTBB's
// (tbb::parallel_for in a tbb::task_arena of options.threads), compiled in
// src/ensemble/ensemble.cpp only: this header needs no TBB, and callers link
// liedyn::ensemble.
//
// Errors: a member that throws does not stop the others; once all have run,
// the exception of the lowest-index member that failed is rethrown (as it
// was thrown: InvalidArgument stays InvalidArgument), so which error a
// caller sees does not depend on the thread count either.
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

namespace liedyn {

struct EnsembleOptions {
  /// Worker threads: 0 = every core the process may use
  /// (tbb::info::default_concurrency(), which honours the CPU affinity mask);
  /// 1 runs the members in index order on the calling thread.
  int threads = 0;
  /// The ensemble's base seed: member i gets taskSeed(seed, i).
  std::uint64_t seed = 0;
  /// Members per TBB task (>= 1). 1 suits members of a millisecond or more
  /// (a flight); larger grains amortise scheduling for microsecond members.
  std::size_t grain = 1;
};

/// SplitMix64's output function (Steele, Lea & Flood, "Fast splittable
/// pseudorandom number generators", OOPSLA 2014, Fig. 3 `mix64`; the
/// constants are theirs): a bijection of 64-bit words whose outputs for
/// consecutive inputs pass BigCrush as a stream.
constexpr std::uint64_t splitMix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// The seed of member `index` of an ensemble with base seed `base`: the
/// (index + 1)-th output of SplitMix64 started at `base`, i.e.
/// mix64(base + (index + 1) * 0x9e3779b97f4a7c15) (the golden-ratio gamma of
/// the same paper). Distinct indices give distinct seeds (mix64 is a
/// bijection and the gamma is odd), and a member's seed depends on nothing
/// but (base, index) — not on the thread that runs it.
constexpr std::uint64_t taskSeed(std::uint64_t base, std::size_t index) {
  return splitMix64(base + (static_cast<std::uint64_t>(index) + 1) * 0x9e3779b97f4a7c15ULL);
}

/// The number of threads runEnsemble uses for `options` (validated: throws
/// InvalidArgument for threads < 0 or grain == 0).
int ensembleThreads(const EnsembleOptions& options);

namespace internal {
/// Runs body(i) for i in [0, n) on options.threads threads (oneTBB). body
/// must not throw (runEnsemble catches per member).
void parallelForEach(std::size_t n, const EnsembleOptions& options,
                     const std::function<void(std::size_t)>& body);
}  // namespace internal

/// Runs member(i, taskSeed(options.seed, i)) for i = 0..n-1 on
/// options.threads threads and returns the results in index order. member
/// is called concurrently from several threads: it must not write shared
/// state (read-only shared data, e.g. vehicle parameters, is fine).
template <typename Member,
          typename Result = std::invoke_result_t<Member&, std::size_t, std::uint64_t>>
std::vector<Result> runEnsemble(std::size_t n, Member member, const EnsembleOptions& options = {}) {
  static_assert(!std::is_void_v<Result>, "runEnsemble: the member must return its result");
  std::vector<std::optional<Result>> slots(n);
  std::vector<std::exception_ptr> errors(n);
  internal::parallelForEach(n, options, [&](std::size_t i) {
    try {
      slots[i].emplace(member(i, taskSeed(options.seed, i)));
    } catch (...) {
      errors[i] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : errors) {
    if (e) std::rethrow_exception(e);  // the lowest index that failed
  }
  std::vector<Result> out;
  out.reserve(n);
  for (std::optional<Result>& r : slots) out.push_back(std::move(*r));
  return out;
}

}  // namespace liedyn
