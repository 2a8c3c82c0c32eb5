#!/usr/bin/python3
"""Writes validation/measurements/shear_le_2d.toml: a dense 2D flow of frictional disks in a
Lees–Edwards cell at constant normal stress, the same scene for md and cd (README.md, case 4).

    /usr/bin/python3 validation/measurements/make_shear_scene.py

400 disks, diameters uniform in [0.8, 1.2] (the seed's d ± 20 %), density 1, on a loose
hexagonal lattice of spacing 1.25 (Φ ≈ 0.59) in a cell 25 wide and about 21.65 high, with small
random velocities (the scene's seed); μ = 0.4. The cell is sheared at γ̇ = 0.1 along x and holds
σ_yy = P = 1 across y (L̇_y/L_y = (σ_yy − P)/η, η = 500, |L̇/L| ≤ 0.01): the inertial number
γ̇ √(m/P) ≈ 0.09, the dense regime. md: K_N = 10⁴ (κ = 10⁴), e_N = 0.1; cd (run with
law.restitution = 0): e_N = e_T = 0, Δt = 2·10⁻³, tolerance 10⁻⁴.
"""
import math
import random
from pathlib import Path

HERE = Path(__file__).resolve().parent
COLUMNS, ROWS, SPACING = 20, 20, 1.25
SEED = 7


def main():
    rng = random.Random(SEED)
    width = COLUMNS * SPACING
    height = ROWS * SPACING * math.sqrt(3.0) / 2.0
    lines = [
        "# A dense sheared flow at constant normal stress for md and cd (written by",
        "# make_shear_scene.py; validation/measurements/README.md, case 4).",
        "dimension = 2",
        "duration = 300.0",
        "output_interval = 1.0",
        f"seed = {SEED}",
        "",
        "[law]",
        'normal = "linear"',
        "kn = 1.0e4",
        "friction = 0.4",
        "restitution = 0.1",
        "",
        "[cell]",
        "lower = [0.0, 0.0]",
        f"upper = [{width!r}, {height!r}]",
        'control = ["strain_rate", "stress"]',
        "stress = [0.0, 1.0]",
        "stress_viscosity = 500.0",
        "max_strain_rate = 0.01",
        "shear_rate = 0.1",
        "initial_mean_flow = true",
        "",
        "[cd]",
        "timestep = 2.0e-3",
        "tolerance = 1.0e-4",
        "max_iterations = 1000",
        "",
        "[measure]",
        "layer_thickness = 2.0",
    ]
    for row in range(ROWS):
        for column in range(COLUMNS):
            x = (column + 0.5 * (row % 2) + 0.25) * SPACING
            y = (row + 0.5) * SPACING * math.sqrt(3.0) / 2.0
            d = rng.uniform(0.8, 1.2)
            v = (rng.gauss(0.0, 0.01), rng.gauss(0.0, 0.01))
            lines += [
                "",
                "[[grain]]",
                f"position = [{x!r}, {y!r}]",
                f"velocity = [{v[0]!r}, {v[1]!r}]",
                f"diameter = {d!r}",
                "density = 1.0",
            ]
    (HERE / "shear_le_2d.toml").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
