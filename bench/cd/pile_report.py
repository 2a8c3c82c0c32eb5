#!/usr/bin/python3
"""How settled a benchmark pile is, and what its dumped problem holds.

    /usr/bin/python3 bench/cd/pile_report.py RUN-cd.h5 PILE.hdf5

From the run (grains' HDF5 output): the kinetic energy at the end, against its peak during the
fall and against M g d̄ (the energy of lifting the whole pile by one mean diameter), the mean
speed √(2 E_k / M) against √(g d̄), and the solver's last series row (sweeps per step and the
worst residual of the last output interval). From the FCLib file: contacts, how many touch the
floor, μ, and the number of blocks of W.
"""

import os
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fclib_problem  # noqa: E402


def main():
    run_path, problem_path = sys.argv[1], sys.argv[2]
    with h5py.File(run_path, "r") as run:
        series = run["series"]
        rows = min(len(series[k]) for k in series)
        s = {k: series[k][:rows] for k in series}
        mass = run["grains/mass"][()].sum()
        d_mean = run["grains/diameter"][()].mean()
    problem = fclib_problem.read(problem_path)
    g = 9.81
    ek = s["kinetic_energy"]
    print(f"run {run_path}: t = {s['time'][-1]:g} s")
    print(f"  kinetic energy at the end {ek[-1]:.3g} J, peak {ek.max():.3g} J "
          f"(end / peak = {ek[-1] / ek.max():.2g})")
    print(f"  end / (M g d̄) = {ek[-1] / (mass * g * d_mean):.2g}; mean speed "
          f"{np.sqrt(2 * ek[-1] / mass):.3g} m/s = {np.sqrt(2 * ek[-1] / mass / (g * d_mean)):.2g} √(g d̄)")
    print(f"  active contacts {int(s['active_contacts'][-1])}, "
          f"sweeps per step (max of the last interval) {int(s['solver_iterations_max'][-1])}, "
          f"worst residual {s['solver_residual'][-1]:.3g}")
    print(f"problem {problem_path}: {problem.contacts} contacts ({problem.dimension}D, "
          f"{problem.form} form), μ = {np.unique(problem.mu)}, "
          f"W: {problem.W.nnz // problem.dimension ** 2} blocks")
    return 0


if __name__ == "__main__":
    sys.exit(main())
