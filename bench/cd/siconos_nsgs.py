#!/usr/bin/python3
"""Siconos' NSGS on an FCLib problem: sweeps, residual, time, contact updates per second.

Runs with Debian's python3-siconos (Siconos 4.4 numerics; /usr/bin/python3). That build has no
FCLib support, so the file is read with h5py and scipy (fclib_problem.py: local form, or the
global form assembled as W = Hᵀ M⁻¹ H, q = Hᵀ M⁻¹ f + w) and the problem is built with
siconos.numerics.FrictionContactProblem over a NumericsMatrix:
    --storage sbm     sparse block (NM_SPARSE_BLOCK, D × D blocks): the storage the 2D and 3D
                      NSGS of Siconos index by contact; the default
    --storage sparse  compressed sparse (NM_SPARSE, CSR rows; 3D only: fc2d_driver refuses it)
    --storage dense   column-major dense (small problems only: O(n²) memory and work per sweep)

Solvers: fc3d_driver with SICONOS_FRICTION_3D_NSGS (local solver: Siconos' default
SICONOS_FRICTION_3D_ONECONTACT_NSN_GP_HYBRID, Alart–Curnier nonsmooth Newton with a projection
fallback, local tolerance 1e-14), fc2d_driver with SICONOS_FRICTION_2D_NSGS (fc2d_nsgs_sbm, the
closed-form local solver). Contacts in file order, cold start r = 0.

Stopping rule (--error):
    full   the normalised natural-map error every sweep (Siconos' fc3d_compute_error, the rule
           grains uses): 3D SICONOS_FRICTION_3D_NSGS_ERROR_EVALUATION_FULL with frequency 0
           (every sweep). Siconos' 2D NSGS has no such mode (fc2d_nsgs_sbm only knows the light
           error), so in 2D the sweep count is found one sweep at a time (fc2d_driver with one
           iteration from the current r, the natural map computed here between the calls,
           untimed), and the timed run is one fc2d_driver call that does exactly that many sweeps
           (light error, tolerance 0): its time leaves out the error evaluations that grains'
           time includes.
    light  Siconos' default and fastest: the light error ‖Δr‖/‖r‖ each sweep, and the full error
           once it is met (ERROR_EVALUATION_LIGHT_WITH_FULL_FINAL; if the full error is still
           above the tolerance, the light tolerance is lowered and the sweeps go on).

Timing: time.perf_counter around the driver call only (the problem and its matrix are built
beforehand); --repeat K runs K cold solves and prints the median and every time.

--history CSV writes iteration,residual,seconds after every sweep (one driver call per sweep from
the current r, which continues the same Gauss–Seidel sequence; seconds is the cumulative time of
the driver calls; in 3D each call includes Siconos' own full error evaluation).

Usage: /usr/bin/python3 bench/cd/siconos_nsgs.py FILE.hdf5 --tolerance 1e-8 [--storage sbm]
       [--error full|light] [--max-iterations N] [--repeat K] [--history CSV]
"""

import argparse
import os
import statistics
import sys
import time

import numpy as np
import scipy.sparse as sp

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fclib_problem  # noqa: E402

import siconos.numerics as sn  # noqa: E402


class SiconosProblem:
    """A FrictionContactProblem over the chosen storage, with the objects it points to kept."""

    def __init__(self, problem, storage):
        d = problem.dimension
        self.problem = problem
        size = d * problem.contacts
        if storage == "dense":
            self.matrix = sn.NumericsMatrix(np.asfortranarray(problem.W.toarray()))
        else:
            # Siconos indexes with 64-bit integers: hand it CSC with int64 indices.
            W = sp.csc_matrix(problem.W)
            W.sort_indices()
            W.indices = W.indices.astype(np.int64)
            W.indptr = W.indptr.astype(np.int64)
            if storage == "sparse":
                self.matrix = sn.NumericsMatrix(W)
            else:
                info, self.sbm = sn.SBM_from_csparse(d, W)
                if info != 0:
                    raise RuntimeError("SBM_from_csparse failed")
                self.matrix = sn.NM_new_SBM(size, size, self.sbm)
        self.q = problem.q.copy()
        self.mu = problem.mu.copy()
        self.fc = sn.FrictionContactProblem(d, problem.contacts, self.matrix, self.q, self.mu)

    def options(self, tolerance, max_iterations, error):
        d = self.problem.dimension
        so = sn.SolverOptions(sn.SICONOS_FRICTION_2D_NSGS if d == 2 else sn.SICONOS_FRICTION_3D_NSGS)
        so.iparam[sn.SICONOS_IPARAM_MAX_ITER] = max_iterations
        so.dparam[sn.SICONOS_DPARAM_TOL] = tolerance
        if error == "full":
            so.iparam[sn.SICONOS_FRICTION_3D_IPARAM_ERROR_EVALUATION] = (
                sn.SICONOS_FRICTION_3D_NSGS_ERROR_EVALUATION_FULL
            )
            so.iparam[sn.SICONOS_FRICTION_3D_IPARAM_ERROR_EVALUATION_FREQUENCY] = 0
        elif error == "light-only":
            so.iparam[sn.SICONOS_FRICTION_3D_IPARAM_ERROR_EVALUATION] = (
                sn.SICONOS_FRICTION_3D_NSGS_ERROR_EVALUATION_LIGHT
            )
        else:
            so.iparam[sn.SICONOS_FRICTION_3D_IPARAM_ERROR_EVALUATION] = (
                sn.SICONOS_FRICTION_3D_NSGS_ERROR_EVALUATION_LIGHT_WITH_FULL_FINAL
            )
        return so

    def drive(self, r, u, so):
        """One driver call from r (in place); returns (seconds, sweeps, Siconos' residual)."""
        driver = sn.fc2d_driver if self.problem.dimension == 2 else sn.fc3d_driver
        t0 = time.perf_counter()
        driver(self.fc, r, u, so)
        seconds = time.perf_counter() - t0
        return seconds, so.iparam[sn.SICONOS_IPARAM_ITER_DONE], so.dparam[sn.SICONOS_DPARAM_RESIDU]


def sweeps_one_at_a_time(sp_problem, tolerance, max_iterations, history=None):
    """Sweep by sweep from r = 0, the natural map after each; returns (sweeps, residual, r)."""
    p = sp_problem.problem
    r = np.zeros(p.dimension * p.contacts)
    u = np.zeros_like(r)
    error = "full" if p.dimension == 3 else "light-only"
    elapsed = 0.0
    residual = fclib_problem.natural_map_residual(p, r)
    sweeps = 0
    for sweeps in range(1, max_iterations + 1):
        so = sp_problem.options(tolerance if p.dimension == 3 else 0.0, 1, error)
        seconds, _, _ = sp_problem.drive(r, u, so)
        elapsed += seconds
        residual = fclib_problem.natural_map_residual(p, r)
        if history is not None:
            history.write(f"{sweeps},{residual:.17g},{elapsed:.9g}\n")
        if residual <= tolerance:
            break
    return sweeps, residual, r


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("problem")
    ap.add_argument("--tolerance", type=float, default=1e-8)
    ap.add_argument("--storage", choices=["sbm", "sparse", "dense"], default="sbm")
    ap.add_argument("--error", choices=["full", "light"], default="full")
    ap.add_argument("--max-iterations", type=int, default=100000)
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--history")
    args = ap.parse_args()

    p = fclib_problem.read(args.problem)
    if p.dimension == 2 and args.storage == "sparse":
        ap.error("fc2d_driver takes dense or sparse-block matrices only")
    s = SiconosProblem(p, args.storage)

    if args.history:
        with open(args.history, "w") as history:
            history.write("iteration,residual,seconds\n")
            sweeps, residual, _ = sweeps_one_at_a_time(s, args.tolerance, args.max_iterations, history)
        print(f"history: {sweeps} sweeps, residual {residual:.6g}")
        return 0

    fixed_sweeps = None
    if p.dimension == 2 and args.error == "full":
        fixed_sweeps, _, _ = sweeps_one_at_a_time(s, args.tolerance, args.max_iterations)

    times = []
    for _ in range(args.repeat):
        r = np.zeros(p.dimension * p.contacts)
        u = np.zeros_like(r)
        if fixed_sweeps is not None:
            so = s.options(0.0, fixed_sweeps, "light-only")
        else:
            so = s.options(args.tolerance, args.max_iterations, args.error)
        seconds, sweeps, siconos_residual = s.drive(r, u, so)
        times.append(seconds)
    residual = fclib_problem.natural_map_residual(p, r)
    median = statistics.median(times)
    print(f"problem {args.problem}")
    print(f"contacts {p.contacts} ({p.dimension}D, {p.form} form, {args.storage} storage)")
    print(f"error {args.error}")
    print(f"tolerance {args.tolerance:g}")
    print(f"iterations {sweeps}")
    print(f"residual {residual:.6g} (Siconos: {siconos_residual:.6g})")
    print(f"converged {'yes' if residual <= args.tolerance else 'no'}")
    print(f"time {median:.6g} s (median of {len(times)}: {' '.join(f'{t:.4g}' for t in times)})")
    print(f"contact updates/s {p.contacts * sweeps / median:.6g}")
    return 0 if residual <= args.tolerance else 2


if __name__ == "__main__":
    sys.exit(main())
