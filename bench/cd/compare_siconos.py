#!/usr/bin/python3
"""grains' nsgs and apgd side by side with Siconos' NSGS: the table of docs/performance.md
("cd: nonsmooth solvers and Siconos"). Run through bench/cd/compare_siconos.sh.

For every problem and tolerance, the three solves run one after the other, cold (r = 0), on one
thread, and the round is repeated --repeat times (grains nsgs, Siconos NSGS, grains apgd,
grains nsgs, …), so that the load of the shared machine falls on all three alike; the table
quotes the medians. All stop on the same rule: the normalised natural-map residual (Siconos'
fc3d_compute_error; docs/theory/cd.md) checked after every sweep, at the tolerance.

  grains   build/release/grains --threads 1 solve FILE --solver nsgs|apgd --tolerance T
           (the time it prints is that of the solver alone)
  Siconos  siconos_nsgs.py's problem (sparse block storage, Siconos' default local solver, contacts
           in file order), fc3d_driver with SICONOS_FRICTION_3D_NSGS and the full error every
           sweep; time.perf_counter around the driver call.

Problems that do not reach a tolerance within a budget of sweeps (the two dumped piles reach
about 10⁻² in 10³ sweeps cold, and stall near 10⁻³; two FCLib files stall, README of the FCLib
folder) are run for that fixed budget instead: the time of the same number of sweeps compares
the codes as well, with the residual each reached. In 2D, Siconos' NSGS (fc2d_nsgs_sbm) cannot
evaluate the full error per sweep, so 2D problems are always run for a fixed budget in both codes
with the residual evaluated once at the end (grains --residual-interval N).

Writes the table (Markdown) to stdout and every measurement to --csv.
"""

import argparse
import csv
import os
import re
import statistics
import subprocess
import sys

import numpy as np

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import fclib_problem  # noqa: E402
import siconos_nsgs  # noqa: E402

TOLERANCES = [1e-4, 1e-6, 1e-8]


def run_grains(grains, path, solver, tolerance, max_iterations, fixed):
    command = [grains, "--threads", "1", "solve", path, "--solver", solver,
               "--tolerance", f"{tolerance:g}", "--max-iterations", str(max_iterations)]
    if fixed:
        command += ["--residual-interval", str(max_iterations)]
    text = subprocess.run(command, capture_output=True, text=True).stdout
    value = lambda key: re.search(rf"^\s*{key}\s+(\S+)", text, re.M).group(1)  # noqa: E731
    return int(value("iterations")), float(value("residual")), float(value("time"))


def run_siconos(sp, tolerance, max_iterations, fixed):
    p = sp.problem
    r = np.zeros(p.dimension * p.contacts)
    u = np.zeros_like(r)
    if fixed:
        so = sp.options(0.0, max_iterations, "light-only")
    else:
        so = sp.options(tolerance, max_iterations, "full")
    seconds, sweeps, _ = sp.drive(r, u, so)
    return sweeps, fclib_problem.natural_map_residual(p, r), seconds


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--grains", required=True)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--csv")
    ap.add_argument("--max-sweeps", type=int, default=10000,
                    help="sweep budget of the FCLib problems (default 10⁴)")
    ap.add_argument("problems", nargs="+",
                    help="FILE.hdf5, or FILE.hdf5:N for a fixed budget of N sweeps")
    args = ap.parse_args()

    records = []
    table = []
    for spec in args.problems:
        path, _, budget = spec.partition(":")
        p = fclib_problem.read(path)
        if p.dimension == 2 and not budget:
            budget = str(args.max_sweeps)
        sp = siconos_nsgs.SiconosProblem(p, "sbm")
        name = os.path.basename(path).removesuffix(".hdf5")
        fixed = bool(budget)
        n = int(budget) if budget else args.max_sweeps
        tolerances = [TOLERANCES[0]] if budget else TOLERANCES
        for tolerance in tolerances:
            runs = {"nsgs": [], "siconos": [], "apgd": []}
            for _ in range(args.repeat):
                runs["nsgs"].append(run_grains(args.grains, path, "nsgs", tolerance, n, fixed))
                runs["siconos"].append(run_siconos(sp, tolerance, n, fixed))
                runs["apgd"].append(run_grains(args.grains, path, "apgd", tolerance, n, fixed))
            row = {"problem": name, "dimension": p.dimension, "contacts": p.contacts,
                   "tolerance": tolerance, "fixed": fixed}
            for code, results in runs.items():
                sweeps = [s for s, _, _ in results]
                row[f"{code}_sweeps"] = sweeps[-1]
                row[f"{code}_residual"] = results[-1][1]
                row[f"{code}_seconds"] = statistics.median(t for _, _, t in results)
                row[f"{code}_times"] = " ".join(f"{t:.4g}" for _, _, t in results)
                if len(set(sweeps)) != 1:
                    row[f"{code}_sweeps"] = f"{min(sweeps)}–{max(sweeps)}"
            records.append(row)
            table.append(row)
            print(f"{name} {tolerance:g}: done", file=sys.stderr, flush=True)

    def cell(row, code):
        sweeps, residual, seconds = (row[f"{code}_sweeps"], row[f"{code}_residual"],
                                     row[f"{code}_seconds"])
        mark = "" if residual <= row["tolerance"] else f" ({residual:.1e})"
        return f"{sweeps}{mark} | {seconds * 1e3:.3g}"

    print("| problem | contacts | tol | grains nsgs: sweeps | ms | updates/s | Siconos NSGS: sweeps "
          "| ms | updates/s | time grains/Siconos | grains apgd: iterations | ms |")
    print("|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for row in table:
        def rate(code):
            sweeps = row[f"{code}_sweeps"]
            sweeps = int(str(sweeps).split("–")[-1])
            return f"{row['contacts'] * sweeps / row[f'{code}_seconds']:.2e}"
        ratio = row["nsgs_seconds"] / row["siconos_seconds"]
        tol = f"{str(row['nsgs_sweeps']).split('–')[-1]} sweeps" if row["fixed"] else f"{row['tolerance']:g}"
        print(f"| {row['problem']} | {row['contacts']} | {tol} | {cell(row, 'nsgs')} | "
              f"{rate('nsgs')} | {cell(row, 'siconos')} | {rate('siconos')} | {ratio:.2f} | "
              f"{cell(row, 'apgd')} |")
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(records[0].keys()))
            w.writeheader()
            w.writerows(records)
    return 0


if __name__ == "__main__":
    sys.exit(main())
