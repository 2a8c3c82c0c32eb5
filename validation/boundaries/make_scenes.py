#!/usr/bin/python3
"""Writes the scenes of validation/boundaries: a bed of disks on a floor, loaded from above by a
rough wall (a rigid body of glued grains) or by a flat load-controlled wall.

    /usr/bin/python3 validation/boundaries/make_scenes.py

The bed is 10 columns by 3 layers of unit disks on a square lattice (touching), periodic along
x (L = 10); the lid sits on top, touching. Gravity g = 1 acts on the grains, not on the lid.
"""
from pathlib import Path

HERE = Path(__file__).resolve().parent
COLUMNS, LAYERS = 10, 3

HEADER = """\
# {title}
# Written by make_scenes.py; validation/boundaries/README.md says what it checks.
dimension = 2
duration = {duration}
output_interval = {interval}
gravity = [0.0, -1.0]

[law]
normal = "linear"
kn = 1.0e4
friction = 0.3
restitution = 0.1

[box]
lower = [0.0, -1.0]
upper = [10.0, 20.0]
periodic = [true, false]

[[wall]]
point = [0.0, 0.0]
normal = [0.0, 1.0]

[cd]
timestep = 1.0e-3
tolerance = 1.0e-10
"""


def bed():
    rows = []
    for layer in range(LAYERS):
        for column in range(COLUMNS):
            rows.append((0.5 + column, 0.5 + layer))
    return rows


def grain(x, y, body=None):
    text = f"\n[[grain]]\nposition = [{x}, {y}]\ndiameter = 1.0\ndensity = 1.0\n"
    if body is not None:
        text += f"body = {body}\n"
    return text


def body_lid(control_block):
    out = "\n[[body]]\n" + control_block
    return out


def write(name, text):
    (HERE / name).write_text(text)


def main():
    top = 0.5 + LAYERS
    # A rough lid pushed down by F = 10 (1 a column) through a servo, then through a mass.
    for kind, response in (("servo", "servo_gain = 2500.0"), ("mass", "mass = 10.0")):
        text = HEADER.format(title=f"Bed under a rough lid held at F = 10 ({kind})",
                             duration=4.0, interval=0.02)
        text += body_lid('control = ["velocity", "force"]\nforce = [0.0, -10.0]\n' + response + "\n")
        for x, y in bed():
            text += grain(x, y)
        for column in range(COLUMNS):
            text += grain(0.5 + column, top, body=0)
        write(f"lid_body_{kind}_2d.toml", text)
    # The same load through a flat wall under pressure P = 1 (area L = 10).
    for kind, response in (("servo", "servo_gain = 2500.0"), ("mass", "mass = 10.0")):
        text = HEADER.format(title=f"Bed under a flat lid at pressure P = 1 ({kind})",
                             duration=4.0, interval=0.02)
        text += f"\n[[wall]]\npoint = [0.0, {LAYERS}.0]\nnormal = [0.0, -1.0]\npressure = 1.0\n"
        text += response + "\n"
        for x, y in bed():
            text += grain(x, y)
        write(f"lid_wall_{kind}_2d.toml", text)
    # A rough wall shearing the bed at imposed velocity, with a piecewise-linear start.
    text = HEADER.format(title="Bed sheared by a rough wall at an imposed, ramped velocity",
                         duration=2.0, interval=0.02)
    # It presses into the bed by 0.01 over [0, 1] (v_y ramps to −0.02 and back), then slides along
    # the flow (v_x ramps to 0.05 over [1, 1.5] and holds).
    text += body_lid("velocity_schedule = [[0.0, 0.0, 0.0], [0.5, 0.0, -0.02], [1.0, 0.0, 0.0], "
                     "[1.5, 0.05, 0.0]]\n")
    for x, y in bed():
        text += grain(x, y)
    for column in range(COLUMNS):
        text += grain(0.5 + column, top, body=0)
    write("shear_body_2d.toml", text)


if __name__ == "__main__":
    main()
