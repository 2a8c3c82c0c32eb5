#!/usr/bin/python3
"""Plots md's convergence to the rigid bounce (cross-method case 1, README §1).

    /usr/bin/python3 validation/cross/plot_convergence.py RUNS/cross_binary_collision.csv OUT.png

The CSV is written by the case into the scratch directory of `grains validate` (DIR/runs/):
one row per k_n with md's velocity after the bounce, the rigid one, and the relative
differences to the rigid bounce (ed) and to cd. The plot shows both against k_n on log axes,
with the fitted slope and the k_n^(-1/2) line of O(g τ_c).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

rows = list(csv.DictReader(open(sys.argv[1])))
kn = np.array([float(r["kn"]) for r in rows])
rigid = np.array([float(r["error_vs_rigid"]) for r in rows])
vs_cd = np.array([float(r["error_vs_cd"]) for r in rows])
slope = np.polyfit(np.log(kn), np.log(rigid), 1)[0]

fig, ax = plt.subplots(figsize=(6.4, 4.2))
ax.loglog(kn, rigid, "o-", label=f"md vs ed (rigid, exact): slope {slope:.3f}")
ax.loglog(kn, vs_cd, "s--", label="md vs cd")
ax.loglog(kn, rigid[0] * np.sqrt(kn[0] / kn), ":", color="grey", label="k_n^(-1/2)")
ax.set_xlabel("k_n")
ax.set_ylabel("|v_md - v_rigid| / |v_rigid| after the bounce")
ax.set_title("a disk thrown on a floor under gravity, e_N = 0.5")
ax.legend()
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=100)
