#!/usr/bin/env python3
"""Work-precision diagram of the registry's methods on the free rigid body.

    PYTHONPATH=build/ci/python /usr/bin/python3 python/examples/work_precision.py [out.png]

Every method integrates the reference free body (J = diag(2, 1, 2/3)) over
10 s at several step sizes (the adaptive ones at several tolerances); the
error of the final state against RKMK-DP5 at h = 1e-3 is plotted against the
number of right-hand-side evaluations. The loop runs in C++ (built-in
problem); the same calls accept a Python callable instead of the body.
"""

import sys

import numpy as np

import liedyn
from liedyn import SO3


def error(out, ref):
    # normalising: quaternion-rk4 without renormalisation drifts off |q| = 1
    # (that drift is its own error, beyond the rotation compared here)
    R = SO3.from_quaternion_normalizing(out["q"][-1])
    R_ref = SO3.from_quaternion(ref["q"][-1])
    return np.linalg.norm(R.rminus(R_ref)) + np.linalg.norm(out["x"][-1] - ref["x"][-1])


def main(path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    body = liedyn.FreeRigidBody.reference()
    R0, Pi0 = liedyn.FreeRigidBody.reference_state()
    T = 10.0
    ref = liedyn.integrate(body, "rkmk-dp5", R0, Pi0, [0.0, T], 1e-3)
    fig, ax = plt.subplots(figsize=(7, 5))
    for m in liedyn.integrators():
        work, errs = [], []
        if m["adaptive"]:
            for tol in 10.0 ** -np.arange(3, 12):
                out = liedyn.integrate(body, m["name"], R0, Pi0, [0.0, T], 0.0, atol=tol, rtol=tol)
                work.append(out["stats"]["rhs_evaluations"])
                errs.append(error(out, ref))
        else:
            for h in 0.2 / 2.0 ** np.arange(0, 7):
                out = liedyn.integrate(body, m["name"], R0, Pi0, [0.0, T], h)
                work.append(out["stats"]["rhs_evaluations"] or out["stats"]["steps"])
                errs.append(error(out, ref))
        ax.loglog(work, np.maximum(errs, 1e-16), "o-" if m["kind"] == "Lie group" else "s--",
                  label=f"{m['name']} ({m['order']})", markersize=3)
        print(f"{m['name']:24s} order {m['order']}: error {errs[-1]:.2e} with {work[-1]} evaluations")
    ax.set_xlabel("right-hand-side evaluations")
    ax.set_ylabel("error of the final state at t = 10 s")
    ax.set_title("Free rigid body: work vs precision")
    ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "work_precision.png")
