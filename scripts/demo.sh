#!/usr/bin/env bash
# The main job (README, first command): install what is missing, build the
# `liedyn` command (Release), run the default integrator comparison
# (`liedyn compare`: every method on the four problems, CSV + Markdown report
# + PNG plots), print its summary table and the paths of the report and the
# plots, then fly seed 001's open-loop square with `liedyn simulate`.
# Documented in docs/cli.md; the numbers of a run: docs/results.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# Debian's python3 draws the plots (the one first on the PATH may lack matplotlib)
py=()
[ -x /usr/bin/python3 ] && py=(-DPython3_EXECUTABLE=/usr/bin/python3)
cmake --preset release "${py[@]}" >/dev/null
cmake --build --preset release --target liedyn_cli -j "$(nproc)"
liedyn=./build/release/liedyn
out=build/release/compare
echo
echo "== liedyn compare --out $out"
"$liedyn" compare --out "$out"
echo
echo "== liedyn simulate: seed 001's open-loop square, Lie group variational integrator"
"$liedyn" simulate --vehicle seed-generic --scenario square-open-loop --integrator lgvi --dt 1e-3 \
  --out build/release/square_open_loop.csv
