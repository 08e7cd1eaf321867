#!/usr/bin/env bash
# The main job: install what is missing, build in Release, run the SO(3) tour
# example, a quadcopter flight (logs in build/release/*.csv), the SO(3)
# benchmark with its ratio summary and the integrator comparison
# (docs/performance.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
./build/release/examples/so3_tour
./build/release/examples/quad_flight build/release
./build/release/bench/so3_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
./build/release/bench/integrators_bench
