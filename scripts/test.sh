#!/usr/bin/env bash
# Install what is missing, build everything (library, tests, benchmarks,
# examples, the Python module) and run the whole test suite through ctest,
# including the consumer project built against the installed package: first
# with GCC (preset ci, Release -O3: the build the benchmarks and the
# documented figures come from), then with Clang (preset clang-check), so
# that the code stays warning-free (-Werror) and correct on both compilers.
# The Clang pass is there for the second compiler's diagnostics and the
# tests' verdicts, not for speed: it is built at -O1 and leaves out the
# Python module (built and tested by the GCC pass) and the benchmarks (built
# by the GCC pass, run by hand: docs/performance.md), which keeps the whole
# run well under 20 minutes on 2 cores. (Preset clang is the same code at
# -O3 with the benchmarks, for measuring with Clang.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
for preset in ci clang-check; do
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$(nproc)"
  ctest --preset "$preset"
done
