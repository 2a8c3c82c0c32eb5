#!/usr/bin/python3
"""Residual against sweeps and against time, grains (nsgs, apgd) and Siconos (NSGS), for the
problems of the side-by-side table: docs/performance/cd_residual_sweeps.png and
cd_residual_time.png. Run by bench/cd/compare_siconos.sh after the table.

    /usr/bin/python3 bench/cd/plot_histories.py --grains GRAINS --out DIR --table CSV \
        --images docs/performance FILE.hdf5[:N] ...

Histories (cold start, one thread, to 10⁻⁸ or N sweeps, at most 10⁴):
  grains   grains solve --history: the residual after every iteration of one uninterrupted
           solve, with the time since the solve began.
  Siconos  siconos_nsgs.py --history: one driver call per sweep from the current r (the same
           Gauss–Seidel sequence), the natural map computed in Python between the calls. Its
           time axis is sweep k × the time per sweep of Siconos' timed run in the table (CSV of
           compare_siconos.py), because a driver call per sweep adds a per-call overhead that
           the timed run does not have.
"""

import argparse
import csv
import os
import subprocess

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))


def read_history(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return np.atleast_1d(data["iteration"]), np.atleast_1d(data["residual"]), np.atleast_1d(
        data["seconds"])


def seconds_per_sweep(table, name):
    """Siconos' time per sweep in its longest timed run of the table."""
    best = None
    with open(table) as f:
        for row in csv.DictReader(f):
            if row["problem"] != name:
                continue
            sweeps = int(str(row["siconos_sweeps"]).split("–")[-1])
            if best is None or sweeps > best[0]:
                best = (sweeps, float(row["siconos_seconds"]))
    return best[1] / best[0] if best else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--grains", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--table", required=True)
    ap.add_argument("--images", required=True)
    ap.add_argument("problems", nargs="+")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    os.makedirs(args.images, exist_ok=True)
    curves = []
    for spec in args.problems:
        path, _, budget = spec.partition(":")
        n = int(budget) if budget else 10000
        name = os.path.basename(path).removesuffix(".hdf5")
        h = {}
        for solver in ("nsgs", "apgd"):
            csv_path = os.path.join(args.out, f"{name}-{solver}.csv")
            subprocess.run([args.grains, "--threads", "1", "solve", path, "--solver", solver,
                            "--tolerance", "1e-8", "--max-iterations", str(n), "--history",
                            csv_path], check=False, capture_output=True)
            h[solver] = read_history(csv_path)
        csv_path = os.path.join(args.out, f"{name}-siconos.csv")
        subprocess.run(["/usr/bin/python3", os.path.join(here, "siconos_nsgs.py"), path,
                        "--tolerance", "1e-8", "--max-iterations", str(n), "--history", csv_path],
                       check=False, capture_output=True)
        k, e, _ = read_history(csv_path)
        per_sweep = seconds_per_sweep(args.table, name)
        h["siconos"] = (k, e, k * per_sweep if per_sweep else None)
        curves.append((name, h))
        print(f"{name}: histories done", flush=True)

    styles = {"nsgs": ("grains nsgs", "C0", "-"), "siconos": ("Siconos NSGS", "C3", "--"),
              "apgd": ("grains apgd", "C2", "-")}
    for axis, filename, label in ((0, "cd_residual_sweeps.png", "sweeps / iterations"),
                                  (2, "cd_residual_time.png", "time (s)")):
        columns = 4
        rows = (len(curves) + columns - 1) // columns
        fig, axes = plt.subplots(rows, columns, figsize=(4.2 * columns, 3.3 * rows), squeeze=False)
        for ax, (name, h) in zip(axes.flat, curves):
            for code in ("nsgs", "siconos", "apgd"):
                x = h[code][axis]
                if x is None:
                    continue
                title, color, line = styles[code]
                ax.loglog(np.maximum(x, 1e-6 if axis == 2 else 1), h[code][1], line, color=color,
                          label=title, lw=1.2)
            for t in (1e-4, 1e-6, 1e-8):
                ax.axhline(t, color="0.8", lw=0.6, zorder=0)
            ax.set_title(name if len(name) < 32 else name[:30] + "…", fontsize=9)
            ax.set_xlabel(label, fontsize=8)
            ax.set_ylabel("normalised natural-map residual", fontsize=8)
            ax.tick_params(labelsize=7)
        for ax in list(axes.flat)[len(curves):]:
            ax.axis("off")
        axes.flat[0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(args.images, filename), dpi=90)
        print(f"wrote {os.path.join(args.images, filename)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
