#!/usr/bin/python3
"""Plots md's Chung & Ooi (2011) sweeps over the published curves (docs/validation/chung-ooi.md).

Reads the tables the hidden sweep test writes and the digitised curves of reference/, writes
PNG files:

    build/release/tests/grains_tests "[chung-ooi-sweep]"      # writes build/chung_ooi/*.csv
    /usr/bin/python3 validation/md/chung_ooi/plot.py [TABLES_DIR [OUT_DIR]]

Defaults: TABLES_DIR = build/chung_ooi, OUT_DIR = docs/validation (paths from the source tree).
Run with Debian's /usr/bin/python3 (python3-matplotlib).
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
REFERENCE = os.path.join(HERE, "reference")


def read_table(directory, name):
    with open(os.path.join(directory, name), newline="") as f:
        return list(csv.DictReader(f))


def column(rows, key, where=None):
    return [float(r[key]) for r in rows if where is None or where(r)]


def read_curves(name):
    """Digitised curves: '#Label' lines start a curve, other '#' lines are comments."""
    curves, label = {}, None
    with open(os.path.join(REFERENCE, name)) as f:
        for line in f:
            line = line.strip()
            if not line:
                continue
            if line.startswith("#"):
                text = line[1:].strip()
                # A label line is a single short name; comment lines describe the file.
                if text and ":" not in text and "," not in text and len(text) < 40:
                    label = text
                continue
            x, y = (float(v) for v in line.replace(",", " ").split()[:2])
            curves.setdefault(label, ([], []))
            curves[label][0].append(x)
            curves[label][1].append(y)
    return curves


PUBLISHED = dict(marker="o", linestyle="none", markersize=5, markerfacecolor="none",
                 color="black")
RIGID = dict(color="C3", linestyle=":", linewidth=1.6)
VARIANT = dict(color="0.45", linestyle="-.", linewidth=1.0)


def plot_test3(tables, out):
    rows = read_table(tables, "test3.csv")
    fig, ax = plt.subplots(figsize=(4.2, 3.6))
    for material, style in (("al_oxide", "o"), ("cast_iron", "x")):
        sel = lambda r, m=material: r["material"] == m
        ax.plot(column(rows, "e_requested", sel), column(rows, "e_measured", sel), style,
                markersize=4, label=material.replace("_", " "), markerfacecolor="none")
    ax.plot([0, 1], [0, 1], **RIGID, label="e out = e in")
    ax.set_xlabel("requested restitution e")
    ax.set_ylabel("md restitution (normal velocities)")
    ax.set_title("Chung & Ooi test 3", fontsize=10)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "chung-ooi-test3.png"), dpi=110)
    plt.close(fig)


def plot_test4(tables, out):
    rows = read_table(tables, "test4.csv")
    angle = column(rows, "angle")
    mu, e, speed, radius = 0.092, 0.98, 3.9, 0.0025
    sliding = [a for a in range(33, 90)]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    panels = [
        ("e_t", "ref_e_t", "test4_tangential_restitution.dat", "tangential restitution v'_t / v_t",
         lambda a: 1 - mu * (1 + e) / math.tan(math.radians(a))),
        ("spin", "ref_spin", "test4_angular_velocity.dat", "angular velocity after (rad/s)",
         lambda a: -2.5 * mu * (1 + e) * speed * math.cos(math.radians(a)) / radius),
        ("rebound_angle", "ref_rebound_angle", "test4_rebound_angle.dat",
         "rebound angle of the contact point (°)", None),
    ]
    for ax, (key, ref_key, dat, label, rigid) in zip(axes, panels):
        ax.plot(angle, column(rows, key), "-", color="C0", linewidth=1.8, label="md")
        ax.plot(angle, column(rows, ref_key), "--", color="C1", linewidth=1.0,
                label="md's model (ODE)")
        for name, (x, y) in read_curves(dat).items():
            ax.plot(x, y, **PUBLISHED, label="Chung & Ooi 2011")
        if rigid is not None:
            ax.plot(sliding, [rigid(a) for a in sliding], **RIGID, label="rigid body, gross sliding")
        ax.set_xlabel("incident angle (°)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.set_xlim(0, 90)
    axes[0].legend(fontsize=8, loc="lower right")
    fig.suptitle("Chung & Ooi test 4: Al oxide sphere on an Al alloy wall, |v| = 3.9 m/s, "
                 "e = 0.98, μ = 0.092", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "chung-ooi-test4.png"), dpi=100)
    plt.close(fig)


def plot_test5(tables, out):
    rows = read_table(tables, "test5.csv")
    fig, ax = plt.subplots(figsize=(6.2, 4.2))
    colours = {"steel": "C0", "polyethylene": "C2"}
    for material, colour in colours.items():
        sel = lambda r, m=material: r["material"] == m and float(r["x"]) <= 21
        ax.plot(column(rows, "x", sel), column(rows, "spin", sel), "-", color=colour,
                linewidth=1.8, label=f"md, {material}")
        ax.plot(column(rows, "x", sel), column(rows, "ref_spin", sel), "--", color="C1",
                linewidth=0.9, label="md's model (ODE)" if material == "steel" else None)
        ax.plot(column(rows, "x", sel), column(rows, "variant_half_stiffness", sel), **VARIANT,
                label="variant: k_t halved (ODE)" if material == "steel" else None)
    markers = {"Steel": "o", "Polyethylene": "s", "FEM": "^"}
    for name, (x, y) in read_curves("test5_recoil.dat").items():
        style = dict(PUBLISHED)
        style["marker"] = markers.get(name, "o")
        ax.plot(x, y, **style, label=f"Chung & Ooi 2011, {name}")
    ax.axhline(-5.0, **RIGID, label="rigid body, gross sliding: −2.5 (1 + e)")
    ax.set_xlabel("V_st / (μ V_n)")
    ax.set_ylabel("R ω' / (μ V_n)")
    ax.set_xlim(0, 21)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="upper right")
    ax.set_title("Chung & Ooi test 5: R = 10 µm, rigid wall,\nV_n = 5 m/s, e = 1, μ = 0.3",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "chung-ooi-test5.png"), dpi=100)
    plt.close(fig)


def plot_test6(tables, out):
    rows = read_table(tables, "test6.csv")
    fig, ax = plt.subplots(figsize=(6.2, 4.2))
    colours = {"al_alloy": "C0", "nylon": "C2"}
    for material, colour in colours.items():
        sel = lambda r, m=material: r["material"] == m and float(r["x"]) <= 25
        ax.plot(column(rows, "x", sel), column(rows, "beta", sel), "-", color=colour,
                linewidth=1.8, label=f"md, {material.replace('_', ' ')}")
        ax.plot(column(rows, "x", sel), column(rows, "ref_beta", sel), "--", color="C1",
                linewidth=0.9, label="md's model (ODE)" if material == "al_alloy" else None)
        ax.plot(column(rows, "x", sel), column(rows, "variant_tangential_damping", sel),
                **VARIANT,
                label="variant: + tangential dashpot (ODE)" if material == "al_alloy" else None)
    curves = read_curves("test6_8_beta.dat")
    for name, (x, y) in curves.items():
        if "Test 6" in name:
            ax.plot(x, y, **PUBLISHED, label="Chung & Ooi 2011, test 6")
    ax.plot([0, 1], [-1, 0], **RIGID, label="rigid body, gross sliding: β = x − 1")
    ax.set_xlabel("x = 3.5 μ (1 + e) V_n / V_st")
    ax.set_ylabel("β = −V'_st / V_st")
    ax.set_xlim(0, 25)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7.5, loc="lower right")
    ax.set_title("Chung & Ooi test 6: spinning sphere, R = 0.1 m, rigid wall,\n"
                 "V_n = 0.2 m/s, e = 0.5, μ = 0.4", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "chung-ooi-test6.png"), dpi=100)
    plt.close(fig)


def main():
    tables = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "chung_ooi")
    out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "docs", "validation")
    os.makedirs(out, exist_ok=True)
    plot_test3(tables, out)
    plot_test4(tables, out)
    plot_test5(tables, out)
    plot_test6(tables, out)


if __name__ == "__main__":
    main()
