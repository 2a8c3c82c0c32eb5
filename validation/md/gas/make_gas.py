#!/usr/bin/env python3
"""Writes the scene files of validation/md/gas: an elastic frictionless gas in a periodic box.

Grains of diameter 1 on a simple lattice (spacing `a`, no overlaps), velocities drawn from a
normal distribution by a seeded generator, shifted to zero total momentum and scaled to a
mean kinetic energy of 1/2 per degree of freedom. Usage: python3 make_gas.py (rewrites
gas_2d.toml and gas_3d.toml beside this script).
"""
import math
import os
import random


def write(path, dimension, per_side, spacing, kn, duration, seed):
    rng = random.Random(seed)
    n = per_side**dimension
    velocities = [[rng.gauss(0.0, 1.0) for _ in range(dimension)] for _ in range(n)]
    mean = [sum(v[a] for v in velocities) / n for a in range(dimension)]
    velocities = [[v[a] - mean[a] for a in range(dimension)] for v in velocities]
    square = sum(v[a] ** 2 for v in velocities for a in range(dimension)) / (n * dimension)
    velocities = [[x / math.sqrt(square) for x in v] for v in velocities]
    length = per_side * spacing
    volume = length**dimension
    grain = math.pi / 4 if dimension == 2 else math.pi / 6
    lines = [
        "# Validation case md/gas: elastic frictionless gas (e_N = 1, μ = 0) in a periodic box,",
        f"# {n} grains of diameter 1 at solid fraction {n * grain / volume:.3f}, written by make_gas.py",
        f"# (seed {seed}). Expected: total energy E_k + E_el constant up to the O(Δt²) error of the",
        "# integration (relative drift < 1e-4 over 1e4 collisions), total momentum constant to",
        "# round-off. Checked by tests/solvers/md/gas_test.cpp.",
        f"dimension = {dimension}",
        f"duration = {duration}",
        f"output_interval = {duration / 10}",
        "",
        "# Grains as an inline array: top-level keys come before the first [table].",
        "grain = [",
    ]
    tables = [
        "",
        "[law]",
        'normal = "linear"',
        f"kn = {kn}",
        "friction = 0.0",
        "restitution = 1.0",
        "",
        "[box]",
        "lower = [" + ", ".join(["0.0"] * dimension) + "]",
        "upper = [" + ", ".join([f"{length}"] * dimension) + "]",
        "periodic = [" + ", ".join(["true"] * dimension) + "]",
    ]
    k = 0
    for index in range(n):
        cell = []
        rest = index
        for _ in range(dimension):
            cell.append(rest % per_side)
            rest //= per_side
        position = ", ".join(f"{(c + 0.5) * spacing}" for c in cell)
        velocity = ", ".join(f"{x:.4f}" for x in velocities[k])
        lines.append(
            f"  {{ position = [{position}], velocity = [{velocity}], diameter = 1.0, "
            "density = 1.0 },"
        )
        k += 1
    lines.append("]")
    lines += tables
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


here = os.path.dirname(os.path.abspath(__file__))
write(os.path.join(here, "gas_2d.toml"), 2, 44, 1.5, 300.0, 4.5, 1)
write(os.path.join(here, "gas_3d.toml"), 3, 12, 1.5, 300.0, 4.5, 2)
