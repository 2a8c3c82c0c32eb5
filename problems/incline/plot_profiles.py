#!/usr/bin/python3
"""Time-averaged profiles of steady incline flows (docs/experiments/incline.md): the velocity
v_x(y), the solid fraction Φ(y) and the inertial number I(y) across the layer, from the
/profiles group of each run file (docs/output.md), averaged over the rows from t_from on.

    /usr/bin/python3 plot_profiles.py OUT.png T_FROM RUN.h5 [RUN.h5 ...]
"""
import sys

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    out, t_from, files = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
    fig, axes = plt.subplots(1, 3, figsize=(10, 4), sharey=True)
    for k, name in enumerate(files):
        with h5py.File(name, "r") as f:
            p = f["profiles"]
            rows = p["time"][:] >= t_from
            lower, upper = p["lower"][rows].mean(), p["upper"][rows].mean()
            n = p["solid_fraction"].shape[1]
            y = lower + (np.arange(n) + 0.5) * (upper - lower) / n
            v = np.nanmean(p["velocity"][rows, :, 0], axis=0)
            phi = p["solid_fraction"][rows].mean(axis=0)
            inertial = np.nanmean(p["inertial_number"][rows], axis=0)
        label = name.split("/")[-1].replace("-md.h5", "")
        axes[0].plot(v, y, "o-", ms=3, color="C%d" % k, label=label)
        axes[1].plot(phi, y, "o-", ms=3, color="C%d" % k)
        axes[2].plot(inertial, y, "o-", ms=3, color="C%d" % k)
    axes[0].set_xlabel("v_x / √(gd)")
    axes[0].set_ylabel("y / d")
    axes[1].set_xlabel("Φ")
    axes[1].set_xlim(0.4, 0.9)
    axes[2].set_xlabel("I")
    axes[2].set_xlim(0.0, 0.5)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main()
