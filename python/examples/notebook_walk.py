#!/usr/bin/env python3
"""From `import liedyn` to a work-precision plot and an identification: the
notebook-sized walk of docs/python.md as a script (ctest runs it as
python_example_walk).

    PYTHONPATH=build/ci/python /usr/bin/python3 python/examples/notebook_walk.py [OUT_DIR]

Writes OUT_DIR/work_precision_compare.png (default: the current directory)
and prints the comparison's summary and the identification report. Exits 1
if the identification misses the truth by more than the bounds below.
"""

import os
import sys

import numpy as np

import liedyn
from liedyn import compare, ident, quad

# The identification's pass bounds: issue 8's accuracy bounds (k2 0.5 %,
# kappa 2 %), here for the equation error alone, from a start 15 % off, on
# 12 s of a realistic measured flight.
K2_BOUND, KAPPA_BOUND = 0.005, 0.02
GUESS_FACTOR = 1.15


def main(out_dir="."):
    # --- 1. the comparison harness: a work-precision study as arrays
    methods = ["lie-euler", "rkmk2", "rkmk4", "cf4", "lgvi", "rkmk-dp45"]
    results = compare.run(problems=["free-rigid-body"], integrators=methods, long_steps=0, threads=1,
                          repeats=1)
    print(results.summary_table())
    wp = compare.work_precision(results, "free-rigid-body", cost="rhs_evaluations")
    slopes = dict(zip(results.slopes["method"], results.slopes["slope"]))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    for m, (cost, err) in wp.items():
        ax.loglog(cost, err, "o-", label=f"{m} (slope {slopes.get(m, float('nan')):.2f})")
    ax.set_xlabel("right-hand-side evaluations")
    ax.set_ylabel("global error at T = 10 s")
    ax.set_title("free rigid body, liedyn.compare.run")
    ax.legend(fontsize=8)
    path = os.path.join(out_dir, "work_precision_compare.png")
    fig.savefig(path, dpi=100)
    print(f"wrote {path}")

    # --- 2. identification: a measured flight, equation error, the report
    truth = quad.preset("iris")
    log = compare.fly("excitation", truth, duration=12.0, h=2e-3, sensors="realistic", seed=1)
    data = ident.FlightData.from_log(log, "excitation (simulated, realistic sensors)")
    guess = truth.replace(k2=GUESS_FACTOR * truth.k2)  # k1 kept: kappa starts 15 % off too
    sol = ident.equation_error(data, guess, free=["k2", "kappa"]).solve()
    report = sol.report
    print(report.text())
    for e in report.estimates:
        print(f"  {e.name:22s} {e.value:.6g} +- {e.sigma:.2g} {e.unit}")
    print("correlation of", report.correlation_names, "\n", np.round(report.correlation, 3))
    print("verdicts:", report.identifiability or "none", "| termination:", report.termination)
    e_k2 = report.values["k2"] / truth.k2 - 1
    e_kappa = report.values["kappa"] / truth.kappa - 1
    ok = abs(e_k2) <= K2_BOUND and abs(e_kappa) <= KAPPA_BOUND
    print(f"{'OK' if ok else 'FAIL'}: k2 {100 * e_k2:+.3f} %, kappa {100 * e_kappa:+.3f} % off the truth "
          f"(bounds {100 * K2_BOUND:.1f} %, {100 * KAPPA_BOUND:.1f} %)")
    # Freeing the accelerometer bias too: the report says the data cannot
    # separate it from k2 (the verdicts), which is why it is left out above.
    biased = ident.equation_error(data, guess, free=["k2", "kappa", "accel_bias"]).solve().report
    print("with accel_bias free:", biased.identifiability or "no verdicts")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:2]))
