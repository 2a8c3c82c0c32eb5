#!/usr/bin/python3
"""Overlay plots of grains run files (HDF5, docs/output.md), one curve per run.

`grains compare` calls this script (it carries a copy in the program and writes it beside the
report); it serves users' own post-processing as well:

    /usr/bin/python3 plot_runs.py RUN.h5 [RUN.h5 ...] [--out DIR] [--grain K]

writes, in DIR (default: the current directory),
    kinetic_energy.png   the series kinetic_energy against time;
    grain_velocity.png   the velocity components of grain K (default 0) at each frame;
    contact_force.png    Σ|F| over the contacts of each frame (md: the forces at that instant;
                         cd: percussions / Δt of the step; ed: impulses / Δt of the interval);
    profiles.png         when every run has /profiles ([measure] layer_thickness): Φ, the mean
                         flow velocity, δv and I across the gradient axis, averaged over the
                         second half of the rows (docs/theory/measurements.md).
Each curve is labelled by the file's `method` attribute (or its name when two runs share one).

The functions below read the layout with h5py alone, for use from other scripts:
    series(path, name)        -> (time, values)
    frames(path)              -> list of frame group names, in order
    grain_velocity(path, k)   -> (frame times, velocities (frames x D))
    contact_force(path)       -> (frame times, Σ|F| per frame)
    profiles(path, start)     -> (layer centres from the lower bound, {name: mean profile})
                                 averaged over the rows from the fraction `start` of them
Debian's python3-h5py and python3-matplotlib (installed by setup.sh) are all it needs.
"""
import argparse
import os
import sys

import h5py
import numpy as np


def series(path, name):
    with h5py.File(path, "r") as f:
        t = f["series/time"][()]
        v = f["series/" + name][()]
    n = min(len(t), len(v))  # a killed run may leave one series a row longer
    return t[:n], v[:n]


def frames(path):
    with h5py.File(path, "r") as f:
        return sorted(f["frames"].keys()) if "frames" in f else []


def grain_velocity(path, k):
    times, velocities = [], []
    with h5py.File(path, "r") as f:
        for name in sorted(f["frames"].keys()):
            g = f["frames"][name]
            times.append(g.attrs["time"])
            velocities.append(g["velocity"][k])
    return np.array(times), np.array(velocities)


def contact_force(path):
    times, totals = [], []
    with h5py.File(path, "r") as f:
        for name in sorted(f["frames"].keys()):
            g = f["frames"][name]
            times.append(g.attrs["time"])
            force = g["contacts/force"][()]
            totals.append(float(np.linalg.norm(force, axis=1).sum()) if len(force) else 0.0)
    return np.array(times), np.array(totals)


def profiles(path, start=0.5):
    """Time-averaged profiles of a run file: layer centres measured from the lower end of the
    layers (the layers follow a moving wall), and the mean over rows of each quantity, the
    instants without a value (NaN: an empty layer) left out."""
    with h5py.File(path, "r") as f:
        if "profiles" not in f:
            return None
        g = f["profiles"]
        axis = int(g.attrs["axis"])
        rows = len(g["time"])
        first = min(int(start * rows), max(rows - 1, 0))
        lower, upper = g["lower"][first:], g["upper"][first:]
        layers = g["solid_fraction"].shape[1]
        h = float(np.mean(upper - lower)) / layers
        flow = 1 if axis == 0 else 0
        with np.errstate(all="ignore"):
            out = {
                "solid_fraction": np.nanmean(g["solid_fraction"][first:], axis=0),
                "velocity": np.nanmean(g["velocity"][first:, :, flow], axis=0),
                "velocity_fluctuation": np.nanmean(g["velocity_fluctuation"][first:], axis=0),
                "inertial_number": np.nanmean(g["inertial_number"][first:], axis=0),
            }
    return (np.arange(layers) + 0.5) * h, out


def labels(paths):
    methods = []
    for p in paths:
        with h5py.File(p, "r") as f:
            m = f.attrs.get("method", os.path.basename(p))
            methods.append(m.decode() if isinstance(m, bytes) else str(m))
    return [m if methods.count(m) == 1 else os.path.basename(p) for m, p in zip(methods, paths)]


STYLES = ["-", "--", ":", "-."]


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", help="run files (HDF5)")
    parser.add_argument("--out", default=".", help="directory for the PNG files")
    parser.add_argument("--grain", type=int, default=0, help="grain whose velocity is plotted")
    args = parser.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(args.out, exist_ok=True)
    names = labels(args.runs)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for k, (p, label) in enumerate(zip(args.runs, names)):
        t, e = series(p, "kinetic_energy")
        ax.plot(t, e, STYLES[k % 4], label=label)
    ax.set_xlabel("time")
    ax.set_ylabel("kinetic energy")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "kinetic_energy.png"), dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    axes = "xyz"
    for k, (p, label) in enumerate(zip(args.runs, names)):
        t, v = grain_velocity(p, args.grain)
        for a in range(v.shape[1]):
            if np.any(v[:, a] != 0.0):
                ax.plot(t, v[:, a], STYLES[k % 4], marker=".", label=f"{label} v_{axes[a]}")
    ax.set_xlabel("time")
    ax.set_ylabel(f"velocity of grain {args.grain}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "grain_velocity.png"), dpi=100)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for k, (p, label) in enumerate(zip(args.runs, names)):
        t, force = contact_force(p)
        ax.plot(t, force, STYLES[k % 4], marker=".", label=label)
    ax.set_xlabel("time (frames)")
    ax.set_ylabel("Σ |F| over the frame's contacts")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "contact_force.png"), dpi=100)
    plt.close(fig)

    measured = [profiles(p) for p in args.runs]
    if all(m is not None for m in measured):
        fig, axs = plt.subplots(1, 4, figsize=(12.8, 4.0), sharey=True)
        titles = {"solid_fraction": "Φ", "velocity": "mean flow velocity",
                  "velocity_fluctuation": "δv", "inertial_number": "I"}
        for k, ((y, prof), label) in enumerate(zip(measured, names)):
            for ax, (name, title) in zip(axs, titles.items()):
                ax.plot(prof[name], y, STYLES[k % 4], marker=".", label=label)
                ax.set_xlabel(title)
        axs[0].set_ylabel("position across the gradient axis")
        axs[0].legend()
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "profiles.png"), dpi=100)
        plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
