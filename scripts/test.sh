#!/usr/bin/env bash
# Install what is missing, build everything (library, tests, benchmarks,
# examples) and run the whole test suite through ctest, including the
# consumer project built against the installed package.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset ci >/dev/null
cmake --build --preset ci -j "$(nproc)"
ctest --preset ci
