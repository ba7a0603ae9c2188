"""The reference time histories of the Otter's standard manoeuvres, from Fossen's own `otter.py`.

`otter.py` (T. I. Fossen, Python Vehicle Simulator, https://github.com/cybergalactic/PythonVehicleSimulator,
commit c717e073d7a839dcb5956cf20c595132f1fa249a, 2025-05-13) is not on the package registries and is
not vendored here. To regenerate the CSV files beside this script:

    git clone https://github.com/cybergalactic/PythonVehicleSimulator /tmp/pvs
    git -C /tmp/pvs checkout c717e073d7a839dcb5956cf20c595132f1fa249a
    PYTHONPATH=/tmp/pvs/src python rust/sim/tests/data/otter/reference.py

Each manoeuvre commands the two propellers' shaft speeds directly (open loop, the same rules in
rust/sim/tests/otter.rs): from rest, 60 s of straight running, then

- `turn`: the starboard (right) propeller at 80 % of the port's full speed, 120 s — a turn to
  starboard;
- `zigzag10`, `zigzag20`: both at 80 % with ±20 % of full speed between them, the sign switched
  each time the heading has turned 10° (20°) from the approach's (checked every 0.1 s), 90 s;
- `stop`: both full astern, 30 s.

`otter.py` is a 6-DOF model integrated by forward Euler; it runs here at 0.005 s steps, written
every 0.1 s, twice: as it is (`-6dof`), and as the horizontal-plane model the project implements
(`-3dof`: the mass matrix's couplings of surge, sway and yaw to the other degrees of freedom
removed, and heave, roll and pitch held at rest after every step). The files are in this
project's frame, the mirror of Fossen's NED (y and the yaw to port): `t, x, y, psi, u, v, r`
(s, m, m, rad, m/s, m/s, rad/s) and the commanded `n_port, n_starboard` (rad/s).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
from python_vehicle_simulator.lib.gnc import attitudeEuler
from python_vehicle_simulator.vehicles.otter import otter

H = 0.005
WRITE = 0.1
APPROACH = 60.0


def run(name: str, planar: bool) -> list[list[float]]:
    v = otter()
    if planar:
        # The horizontal-plane model: M without its couplings of surge, sway and yaw to heave,
        # roll and pitch (which would pass the payload's unbalanced weight on to the surge),
        # and those three held at rest after each step.
        keep = np.zeros((6, 6), bool)
        for group in ([0, 1, 5], [2, 3, 4]):
            keep[np.ix_(group, group)] = True
        v.Minv = np.linalg.inv(np.where(keep, v.M, 0.0))
    eta, nu, revs = np.zeros(6), np.zeros(6), np.zeros(2)
    full = v.n_max
    duration = {"turn": 120.0, "zigzag10": 90.0, "zigzag20": 90.0, "stop": 30.0}[name]
    sign = 1.0
    rows = []
    steps = round((APPROACH + duration) / H)
    every = round(WRITE / H)
    for k in range(steps + 1):
        t = k * H
        # Fossen's yaw is positive to starboard; the project's is its mirror.
        heading = -eta[5]
        if t < APPROACH:
            n = (full, full) if name in ("turn", "stop") else (0.8 * full, 0.8 * full)
        elif name == "turn":
            n = (full, 0.8 * full)
        elif name == "stop":
            n = (v.n_min, v.n_min)
        else:
            limit = math.radians(10.0 if name == "zigzag10" else 20.0)
            # First a turn to starboard (negative heading here), then the switches, decided every
            # 0.1 s (the project's physics step) so that both sides switch at the same instants.
            if k % every == 0 and sign > 0 and heading <= -limit:
                sign = -1.0
            elif k % every == 0 and sign < 0 and heading >= limit:
                sign = 1.0
            n = (0.8 * full + sign * 0.2 * full, 0.8 * full - sign * 0.2 * full)
        if k % every == 0:
            rows.append([t, eta[0], -eta[1], -eta[5], nu[0], -nu[1], -nu[5], n[0], n[1]])
        if k == steps:
            break
        nu, revs = v.dynamics(eta, nu, revs, np.array(n, float), H)
        eta = attitudeEuler(eta, nu, H)
        if planar:
            nu[2:5] = 0.0
            eta[2:5] = 0.0
    return rows


def main() -> None:
    here = Path(__file__).resolve().parent
    for name in ("turn", "zigzag10", "zigzag20", "stop"):
        for planar in (True, False):
            path = here / f"{name}-{'3dof' if planar else '6dof'}.csv"
            with open(path, "w", newline="", encoding="utf-8") as f:
                w = csv.writer(f)
                w.writerow(["t", "x", "y", "psi", "u", "v", "r", "n_port", "n_starboard"])
                for row in run(name, planar):
                    w.writerow([f"{x:.6g}" if i == 0 else f"{x:.9g}" for i, x in enumerate(row)])
            print(path.name)


if __name__ == "__main__":
    main()
