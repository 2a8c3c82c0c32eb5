#!/usr/bin/env python3
"""Writes the scenes of validation/cd/pile: the deposits, and the settled piles from their runs.

    python3 make_piles.py deposits
        rewrites deposit_2d.toml and deposit_3d.toml: 1000 polydisperse grains (diameters uniform
        in [0.75, 1.25], seeded) on a loose jittered lattice in a box of walls, at rest, under
        g = 1 (e_N = 0, μ = 0.3).
    python3 make_piles.py settled D RUN.h5 [T0]
        rewrites settled_Dd.toml (D = 2 or 3) from the last frame of the deposit run
        (`grains run deposit_Dd.toml --method cd --out RUN.h5`): positions, velocities, spins to
        17 digits, the same law and walls. T0 (default 0): the deposit time at which RUN.h5
        started, for a run continued from an earlier settled_Dd.toml (README.md).

The settled scenes are what tests/solvers/cd/pile_test.cpp solves one step of (README.md).
"""
import os
import random
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
COUNT = 1000
SPACING = 1.3  # lattice pitch: above the largest diameter 1.25, so that no grains overlap


def layout(dimension):
    """Box size and lattice cells per axis (the last axis is vertical)."""
    if dimension == 2:
        return [32.0], [24]
    return [10.0, 10.0], [7, 7]


def header(dimension, kind):
    return [
        f"# Validation case cd/pile: {COUNT} polydisperse {'disks' if dimension == 2 else 'spheres'}"
        f" (d uniform in [0.75, 1.25]) {kind}",
        "# in a box of walls under g = 1, written by make_piles.py; e_N = 0, μ = 0.3.",
        "# README.md says how the deposit was settled and what tests/solvers/cd/pile_test.cpp checks.",
    ]


def tables(dimension, widths, cd_lines):
    zero = ", ".join(["0.0"] * dimension)
    lines = ["", "[law]", "friction = 0.3", "restitution = 0.0", "", "[cd]"] + cd_lines
    for axis in range(dimension - 1):
        for side, sign in ((0.0, 1.0), (widths[axis], -1.0)):
            point = [0.0] * dimension
            point[axis] = side
            normal = [0.0] * dimension
            normal[axis] = sign
            lines += ["", "[[wall]]", f"point = [{', '.join(map(repr, point))}]",
                      f"normal = [{', '.join(map(repr, normal))}]"]
    floor = [0.0] * dimension
    floor[-1] = 1.0
    lines += ["", "[[wall]]", f"point = [{zero}]", f"normal = [{', '.join(map(repr, floor))}]"]
    return lines


def gravity(dimension):
    g = [0.0] * dimension
    g[-1] = -1.0
    return "gravity = [" + ", ".join(map(repr, g)) + "]"


def write_deposit(dimension, seed):
    rng = random.Random(seed)
    widths, cells = layout(dimension)
    lines = header(dimension, "deposited from a loose lattice") + [
        f"dimension = {dimension}",
        "duration = 20.0",
        "output_interval = 1.0",
        gravity(dimension),
        "",
        "grain = [",
    ]
    per_layer = 1
    for c in cells:
        per_layer *= c
    for index in range(COUNT):
        layer, rest = divmod(index, per_layer)
        position = []
        for axis in range(dimension - 1):
            rest, cell = divmod(rest, cells[axis]) if axis < dimension - 2 else (0, rest)
            offset = 0.5 * (widths[axis] - cells[axis] * SPACING)
            position.append(offset + (cell + 0.5) * SPACING + rng.uniform(-0.02, 0.02))
        position.append((layer + 0.5) * SPACING)
        diameter = rng.uniform(0.75, 1.25)
        lines.append(f"  {{ position = [{', '.join(f'{x:.6f}' for x in position)}], "
                     f"diameter = {diameter:.6f}, density = 1.0 }},")
    lines.append("]")
    cd = ["timestep = 2e-3", "tolerance = 1e-4", "max_iterations = 500"]
    lines += tables(dimension, widths, cd)
    with open(os.path.join(HERE, f"deposit_{dimension}d.toml"), "w") as f:
        f.write("\n".join(lines) + "\n")


def write_settled(dimension, run, start=0.0):
    import h5py

    widths, _ = layout(dimension)
    with h5py.File(run, "r", locking=False) as h:
        frames = sorted(h["frames"].keys())
        last = h["frames"][frames[-1]]
        x = last["position"][...]
        v = last["velocity"][...]
        w = last["angular_velocity"][...]
        d = h["grains/diameter"][...]
        rho = h["grains/density"][...]
        time = start + (float(h["series/time"][-1]) if "series/time" in h else float("nan"))
    lines = header(dimension, f"settled (last frame of the deposit run, t = {time:g})") + [
        f"dimension = {dimension}",
        "duration = 0.002",
        "output_interval = 0.002",
        gravity(dimension),
        "",
        "grain = [",
    ]

    def vec(a):
        return "[" + ", ".join(repr(float(c)) for c in a) + "]"

    for k in range(len(d)):
        spin = repr(float(w[k])) if dimension == 2 else vec(w[k])
        lines.append(f"  {{ position = {vec(x[k])}, velocity = {vec(v[k])}, "
                     f"angular_velocity = {spin}, diameter = {float(d[k])!r}, "
                     f"density = {float(rho[k])!r} }},")
    lines.append("]")
    # A settled cd state keeps the overlaps of its impacts (velocity-level constraints).
    cd = ["timestep = 2e-3", "tolerance = 1e-8", "initial_overlap = 0.02"]
    lines += tables(dimension, widths, cd)
    with open(os.path.join(HERE, f"settled_{dimension}d.toml"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    if sys.argv[1:2] == ["deposits"]:
        write_deposit(2, 11)
        write_deposit(3, 12)
    elif sys.argv[1:2] == ["settled"] and len(sys.argv) in (4, 5) and sys.argv[2] in ("2", "3"):
        write_settled(int(sys.argv[2]), sys.argv[3], float(sys.argv[4]) if len(sys.argv) == 5 else 0.0)
    else:
        sys.exit(__doc__)
