#!/usr/bin/python3
"""Plot designed rotor-speed schedules and their open-loop flights.

Usage (Debian's python3, which has numpy and matplotlib):
  /usr/bin/python3 scripts/plot_schedule.py OUT.png LABEL=FLIGHT.csv [LABEL=FLIGHT.csv ...]

Each FLIGHT.csv is a flight log (docs/log-format.md), e.g. the one
`liedyn design ... --log FLIGHT.csv` writes: the schedule flown open loop.
The figure has, per flight, the four signed rotor speeds against time and
the trajectory (s_x, s_y, s_z) in 3-D, plus the pitch of the body (the
angle of 1^B in the 1-3 plane of E, in degrees, unwrapped) against time,
which shows a flip's full turn.

Written for docs/open-loop-design.md (the comparison harness's
scripts/plot_compare.py was not available on this branch).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_log(path):
    with open(path, encoding="utf-8") as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    header = lines[0].strip().split(",")
    data = np.array([[float(x) for x in ln.strip().split(",")] for ln in lines[1:] if ln.strip()])
    if data.ndim != 2 or data.shape[1] != len(header):
        raise SystemExit(f"{path}: not a flight log ({len(header)} columns in the header)")
    return {name: data[:, i] for i, name in enumerate(header)}


def pitch_of_body_axis(log):
    """The pitch of the body: the angle of 1^B (R's first column) in the 1-3 plane of E, unwrapped [deg]."""
    w, x, y, z = log["q_w"], log["q_x"], log["q_y"], log["q_z"]
    # first column of R (body 1-axis in E)
    r11 = 1 - 2 * (y * y + z * z)
    r31 = 2 * (x * z - w * y)
    return np.degrees(np.unwrap(np.arctan2(-r31, r11)))


def main(argv):
    if len(argv) < 3 or any("=" not in a for a in argv[2:]):
        raise SystemExit(__doc__)
    out = argv[1]
    flights = [a.split("=", 1) for a in argv[2:]]
    n = len(flights)
    fig = plt.figure(figsize=(13, 3.6 * n))
    for row, (label, path) in enumerate(flights):
        log = read_log(path)
        t = log["t"]
        ax = fig.add_subplot(n, 3, 3 * row + 1)
        for i in range(1, 5):
            ax.plot(t, np.abs(log[f"rotor_{i}"]), label=f"rotor {i}")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("|rotor speed| [rad/s]")
        ax.set_title(f"{label}: rotor speeds")
        ax.legend(fontsize=7)
        ax = fig.add_subplot(n, 3, 3 * row + 2, projection="3d")
        ax.plot(log["s_x"], log["s_y"], log["s_z"])
        ax.scatter([log["s_x"][0]], [log["s_y"][0]], [log["s_z"][0]], marker="o", label="start")
        ax.scatter([log["s_x"][-1]], [log["s_y"][-1]], [log["s_z"][-1]], marker="x", label="end")
        ax.set_xlabel("s_x [m]")
        ax.set_ylabel("s_y [m]")
        ax.set_zlabel("s_z [m]")
        ax.set_title(f"{label}: trajectory")
        ax.legend(fontsize=7)
        ax = fig.add_subplot(n, 3, 3 * row + 3)
        ax.plot(t, pitch_of_body_axis(log))
        ax.set_xlabel("t [s]")
        ax.set_ylabel("pitch of 1^B [deg], unwrapped")
        ax.set_title(f"{label}: attitude")
    fig.tight_layout()
    fig.savefig(out, dpi=90)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv)
