#!/usr/bin/env python3
"""Writes the scene files of validation/md/energy: dissipative runs whose energy balance
E_k + E_g + E_el + D − W must stay constant (tests/solvers/md/energy_test.cpp).

  sheared_2d.toml  100 polydisperse disks (d in [0.8, 1.2]), linear law, μ = 0.5, e_N = 0.5,
                   gravity, periodic along x, a fixed floor and a lid moving at (1, −0.1).
  sheared_3d.toml  125 polydisperse spheres, Hertz–Mindlin, μ = 0.5, e_N = 0.5, gravity,
                   periodic along x and y, a fixed floor and a lid moving at (1, 0, −0.1).

Grains on a lattice of spacing 1.22 (no overlaps), velocities from a seeded generator
(random.Random). Usage: python3 make_scenes.py (rewrites both files beside this script).
"""
import os
import random

SPACING = 1.22


def write(path, dimension, per_side, layers, law, seed, header):
    rng = random.Random(seed)
    length = per_side * SPACING
    top = layers * SPACING
    zero = ["0.0"] * (dimension - 1)
    lines = header + [
        f"dimension = {dimension}",
        "duration = 2.0",
        "output_interval = 0.02",
        "gravity = [" + ", ".join(zero + ["-1.0"]) + "]",
        "",
        "grain = [",
    ]
    count = per_side ** (dimension - 1) * layers
    for index in range(count):
        cell = []
        rest = index
        for _ in range(dimension - 1):
            cell.append(rest % per_side)
            rest //= per_side
        cell.append(rest)
        position = ", ".join(f"{(c + 0.5) * SPACING:.2f}" for c in cell)
        velocity = ", ".join(f"{rng.uniform(-1.0, 1.0):.3f}" for _ in range(dimension))
        diameter = 0.8 + 0.4 * rng.random()
        lines.append(
            f"  {{ position = [{position}], velocity = [{velocity}], diameter = {diameter:.4f}, "
            "density = 1.0 },"
        )
    lines.append("]")
    lid_velocity = ["1.0"] + ["0.0"] * (dimension - 2) + ["-0.1"]
    lines += ["", "[law]"] + law + [
        "",
        "[box]",
        "lower = [" + ", ".join(zero + ["-1.0"]) + "]",
        "upper = [" + ", ".join([f"{length:.2f}"] * (dimension - 1) + [f"{top + 1.0:.2f}"]) + "]",
        "periodic = [" + ", ".join(["true"] * (dimension - 1) + ["false"]) + "]",
        "",
        "[[wall]]",
        "point = [" + ", ".join(["0.0"] * dimension) + "]",
        "normal = [" + ", ".join(zero + ["1.0"]) + "]",
        "",
        "[[wall]]",
        "point = [" + ", ".join(zero + [f"{top:.2f}"]) + "]",
        "normal = [" + ", ".join(zero + ["-1.0"]) + "]",
        "velocity = [" + ", ".join(lid_velocity) + "]",
    ]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


COMMON = [
    "# Expected (tests/solvers/md/energy_test.cpp): the series energy_balance",
    "# (E_k + E_g + E_el + D − W) constant up to the O(Δt²) time-integration error.",
]
here = os.path.dirname(os.path.abspath(__file__))
write(os.path.join(here, "sheared_2d.toml"), 2, 10, 10,
      ['normal = "linear"', "kn = 1.0e4", "friction = 0.5", "restitution = 0.5"], 5,
      ["# Validation case md/energy: 100 polydisperse disks, linear law with friction and damping,",
       "# gravity, periodic x, a fixed floor and a lid moving at (1, -0.1); written by",
       "# make_scenes.py (seed 5)."] + COMMON)
write(os.path.join(here, "sheared_3d.toml"), 3, 5, 5,
      ['normal = "hertz"', "youngs_modulus = 1.0e6", "friction = 0.5", "restitution = 0.5"], 6,
      ["# Validation case md/energy: 125 polydisperse spheres, Hertz-Mindlin with friction and",
       "# damping, gravity, periodic x and y, a fixed floor and a lid moving at (1, 0, -0.1);",
       "# written by make_scenes.py (seed 6)."] + COMMON)
