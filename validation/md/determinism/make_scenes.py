#!/usr/bin/env python3
"""Writes the scene file of validation/md/determinism: more grains than md's parallel threshold
(2048), and the force paths of the linear law, for the thread-count determinism check.

  mixed_2d.toml  2304 polydisperse disks (d in [0.8, 1.2]), linear law with friction, damping and
                 cohesion, periodic along x, a fixed bottom wall and a moving top wall, a row of
                 fixed grains at the bottom, gravity.

(The 3D scene of the check, Hertz-Mindlin spheres, is built in C++ by the test.) Grains sit on a
lattice of spacing 1.22 (no overlaps, gaps of 0.02 at least), with velocities and spins drawn by
a seeded generator (random.Random: the same on every platform). Usage: python3 make_scenes.py
(rewrites the file beside this script).
"""
import os
import random

SPACING = 1.22


def write(path, dimension, per_side, header, law, timestep, seed):
    rng = random.Random(seed)
    length = per_side * SPACING
    lines = header + [
        f"dimension = {dimension}",
        f"duration = {200 * timestep:.6g}",
        f"output_interval = {40 * timestep:.6g}",
        "gravity = [" + ", ".join(["0.0"] * (dimension - 1) + ["-1.0"]) + "]",
        "",
        "grain = [",
    ]
    for index in range(per_side**dimension):
        cell = []
        rest = index
        for _ in range(dimension):
            cell.append(rest % per_side)
            rest //= per_side
        position = [(c + 0.5) * SPACING for c in cell]
        diameter = 0.8 + 0.4 * rng.random()
        fixed = cell[-1] == 0
        velocity = [0.0] * dimension if fixed else [rng.uniform(-3.0, 3.0) for _ in range(dimension)]
        entry = (
            "  { position = [" + ", ".join(f"{x:.2f}" for x in position) + "], "
            "velocity = [" + ", ".join(f"{v:.3f}" for v in velocity) + "], "
            f"diameter = {diameter:.4f}, density = 1.0"
        )
        if dimension == 3 and not fixed:
            spin = [rng.uniform(-1.0, 1.0) for _ in range(3)]
            entry += ", angular_velocity = [" + ", ".join(f"{w:.3f}" for w in spin) + "]"
        elif dimension == 2 and not fixed:
            entry += f", angular_velocity = {rng.uniform(-1.0, 1.0):.3f}"
        if fixed:
            entry += ", fixed = true"
        lines.append(entry + " },")
    lines.append("]")
    top = per_side * SPACING
    periodic = ["true"] * (dimension - 1) + ["false"]
    lines += [
        "",
        "[law]",
    ] + law + [
        "",
        "[md]",
        f"timestep = {timestep}",
        "",
        "[box]",
        "lower = [" + ", ".join(["0.0"] * (dimension - 1) + ["-1.0"]) + "]",
        "upper = [" + ", ".join([f"{length:.4f}"] * (dimension - 1) + [f"{top + 1.0:.4f}"]) + "]",
        "periodic = [" + ", ".join(periodic) + "]",
        "",
        "[[wall]]",
        "point = [" + ", ".join(["0.0"] * dimension) + "]",
        "normal = [" + ", ".join(["0.0"] * (dimension - 1) + ["1.0"]) + "]",
        "",
        "[[wall]]",
        "point = [" + ", ".join(["0.0"] * (dimension - 1) + [f"{top:.4f}"]) + "]",
        "normal = [" + ", ".join(["0.0"] * (dimension - 1) + ["-1.0"]) + "]",
        "velocity = [" + ", ".join(["0.5"] + ["0.0"] * (dimension - 2) + ["-0.5"]) + "]",
    ]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


COMMON = [
    "# Checked by tests/solvers/md/determinism_test.cpp: md with 1 and 2 OpenMP threads gives",
    "# bitwise the same positions, velocities, spins and series (in C++ and through the CLI).",
]
here = os.path.dirname(os.path.abspath(__file__))
write(
    os.path.join(here, "mixed_2d.toml"), 2, 48,
    ["# Validation case md/determinism: 2304 polydisperse disks, linear law with friction,",
     "# damping and cohesion, fixed and moving walls, fixed grains, periodic x, gravity;",
     "# written by make_scenes.py (seed 3)."] + COMMON,
    ['normal = "linear"', "kn = 1.0e4", "friction = 0.5", "restitution = 0.3", "cohesion = 20.0"],
    4.0e-4, 3,
)
