#!/usr/bin/env bash
# Install what is missing, build everything (library, tests, benchmarks,
# examples) and run the whole test suite through ctest, including the
# consumer project built against the installed package: first with GCC
# (preset ci), then with Clang (preset clang), so that the code stays
# warning-free (-Werror) and correct on both compilers. The Clang pass
# leaves out the Python module (built and tested by the GCC pass) and the
# benchmarks (built by the GCC pass, run by hand: docs/performance.md), which
# add minutes of compile time, so the whole run stays well under 20 minutes
# on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
declare -A extra=([ci]="" [clang]="-DLIEDYN_BUILD_PYTHON=OFF -DLIEDYN_BUILD_BENCHMARKS=OFF")
for preset in ci clang; do
  # shellcheck disable=SC2086
  cmake --preset "$preset" ${extra[$preset]} >/dev/null
  cmake --build --preset "$preset" -j "$(nproc)"
  ctest --preset "$preset"
done
