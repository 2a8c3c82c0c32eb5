#!/usr/bin/python3
"""Scenes for the md-against-LAMMPS benchmark: one initial state, written for both codes.

For each scene this writes, into one directory,
  NAME.data  a LAMMPS data file (atom_style sphere: id type diameter density x y z; velocities
             and spins in its Velocities section),
  NAME.in    the LAMMPS input script that runs it (pair_style gran/hooke/history),
  NAME.toml  the grains scene file with the same grains, velocities, spins, box and contact law,
numbers written with repr(), so that both codes read bitwise the same doubles.

Scenes:
  chute      LAMMPS's granular chute benchmark (bench/in.chute): 32000 unit spheres of density 1
             in a 40 x 20 box periodic in x and y, 912 of them a frozen rough base, gravity 1
             tilted by 26 degrees toward +x. LAMMPS's own initial state (data.chute, a steady
             flow after 10^6 steps) is not shipped by Debian, so the state is built here:
               - base: 912 grains on a 38 x 24 triangular grid (rows shifted by half a spacing),
                 x and y jittered by +-0.02, heights drawn uniformly in [0, 1.2] (the range of the
                 base heights in data.chute) and redrawn until the grain overlaps none placed
                 before it;
               - flow: 31088 grains on a face-centred cubic lattice of cubic cell 40/26 = 20/13
                 (nearest-neighbour distance 1.088, solid fraction 0.5755), jittered by +-0.025
                 per axis, from z = 0.5 upward; the sites that would overlap a base grain are
                 dropped, and the surplus of the last layer is dropped at random;
               - velocities: a Bagnold profile u(h) = U (1 - (1 - h/H)^(3/2)) along x over the
                 height h above the base, plus Gaussian fluctuations of 0.3 per component; U is
                 solved so that the translational kinetic energy equals data.chute's (784139.13,
                 LAMMPS's thermo "ke" at step 0). Spins: Gaussian, scaled to data.chute's
                 rotational energy (1601.1263). Base grains are at rest.
  gas-N      a dense 3D periodic gas: N = 4 n^3 unit spheres of density 1 on a face-centred cubic
             lattice at solid fraction 0.5 in a periodic cube, jittered by +-0.04 per axis (the
             largest displacement, 0.069, is less than half the 0.140 gap between neighbours, so
             no two grains overlap), Gaussian velocities of 1 per component with zero total
             momentum, no spin, no gravity.

No two grains overlap in any scene (checked here with a cell list), so grains needs no
`allow_initial_overlap`.

The contact law is in.chute's: gran/hooke/history with k_n = 2e5, k_t = 2/7 k_n, gamma_n = 50,
mu = 0.5, dampflag 0 (no tangential damping). LAMMPS's normal damping force is m_eff gamma_n v_n;
grains' md derives a dashpot alpha_N hdot from the restitution e_N, with
alpha_N = zeta 2 sqrt(m* k_n), zeta = -ln e_N / sqrt(pi^2 + ln^2 e_N). For two equal grains
(m* = m_eff = m/2) the two agree when alpha_N = m* gamma_n, that is when
e_N = exp(-pi zeta / sqrt(1 - zeta^2)) with zeta = m* gamma_n / (2 sqrt(m* k_n)); that e_N is
written into the scene files (and checked by inverting it).

Deterministic: every random number comes from Python's random.random() (whose sequence the
language guarantees across versions) seeded with --seed; no numpy.
"""

import argparse
import math
import os
import random
import sys
import time

# Contact law and integration: bench/in.chute, LAMMPS lj units (length = d, mass = rho d^3,
# time = sqrt(d / g)).
KN = 2.0e5                 # normal stiffness, force / length
KT = KN * 2.0 / 7.0        # tangential stiffness, in.chute's "NULL" = 2/7 k_n
GAMMA_N = 50.0             # LAMMPS normal damping, 1 / time
FRICTION = 0.5             # xmu
TIMESTEP = 1.0e-4
SKIN = 0.1                 # neighbor 0.1 bin
DIAMETER = 1.0
DENSITY = 1.0
MASS = DENSITY * math.pi / 6.0 * DIAMETER ** 3
INERTIA = MASS * DIAMETER ** 2 / 10.0
GRAVITY = 1.0              # fix gravity 1.0
CHUTE_ANGLE_DEG = 26.0     # fix gravity ... chute 26.0

# Chute geometry and state (data.chute: box 40 x 20, 32000 atoms of which 912 frozen).
CHUTE_LX, CHUTE_LY = 40.0, 20.0
BASE_NX, BASE_NY = 38, 24          # 38 x 24 = 912 base grains
BASE_JITTER_XY = 0.02
BASE_Z_RANGE = (0.0, 1.2)
BASE_Z_TRIES = 400
FLOW_GRAINS = 31088
FLOW_CELLS_X, FLOW_CELLS_Y = 26, 13   # cubic cell 40/26 = 20/13
FLOW_JITTER = 0.025                   # per axis: at most 0.043, < (1.0879 - 1) / 2
FLOW_Z0 = 0.5
CHUTE_KINETIC_ENERGY = 784139.13      # data.chute, thermo ke at step 0 (norm no)
CHUTE_ROTATIONAL_ENERGY = 1601.1263   # data.chute, c_1 = erotate/sphere at step 0
CHUTE_FLUCTUATION = 0.3               # velocity fluctuation per component, read off data.chute
# Construction clearance: sites closer than d (1 + 1e-3) to a grain are refused, far above the
# 1e-9 tolerance of grains' initial-overlap check.
CLEARANCE = 1.0e-3

# Gas.
GAS_SOLID_FRACTION = 0.5
GAS_JITTER = 0.04          # per axis: at most 0.069, < (1.1399 - 1) / 2 at solid fraction 0.5
GAS_VELOCITY = 1.0         # standard deviation per component
GAS_DEFAULT_CELLS = 20     # 4 * 20^3 = 32000 grains

DEFAULT_STEPS = 5000
VERIFY_LIMIT = 200000      # overlap check by cell list up to this many grains


# --- contact law -------------------------------------------------------------------------

def restitution_from_gamma(gamma_n, m_star, kn):
    """e_N of the linear spring-dashpot whose dashpot is m* gamma_n (LAMMPS gran/hooke)."""
    zeta = m_star * gamma_n / (2.0 * math.sqrt(m_star * kn))
    return math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta)), zeta


def dashpot_from_restitution(e_n, m_star, kn):
    """alpha_N as grains' md derives it from e_N (PHYSICS.md section 1)."""
    log_e = math.log(e_n)
    zeta = -log_e / math.sqrt(math.pi ** 2 + log_e ** 2)
    return zeta * 2.0 * math.sqrt(m_star * kn)


def contact_law():
    m_star = MASS / 2.0
    e_n, zeta = restitution_from_gamma(GAMMA_N, m_star, KN)
    alpha = dashpot_from_restitution(e_n, m_star, KN)
    if abs(alpha - m_star * GAMMA_N) > 1e-12 * m_star * GAMMA_N:
        raise SystemExit("make_scenes: e_N does not reproduce m* gamma_n")
    omega0 = math.sqrt(KN / m_star)
    return {
        "kn": KN, "kt": KT, "gamma_n": GAMMA_N, "friction": FRICTION, "restitution": e_n,
        "zeta": zeta, "alpha_n": alpha, "m_star": m_star,
        "contact_time": math.pi / (omega0 * math.sqrt(1.0 - zeta * zeta)),
    }


# --- random numbers: random.random() only ------------------------------------------------

class Draws:
    def __init__(self, seed):
        self.r = random.Random(seed)

    def uniform(self, a, b):
        return a + (b - a) * self.r.random()

    def normal(self):
        # Box-Muller on random() alone; 1 - u1 is in (0, 1], so the logarithm is finite.
        u1 = self.r.random()
        u2 = self.r.random()
        return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)

    def shuffle(self, items):
        for i in range(len(items) - 1, 0, -1):
            j = min(int(self.r.random() * (i + 1)), i)
            items[i], items[j] = items[j], items[i]


# --- geometry ----------------------------------------------------------------------------

def wrap(x, length):
    """x taken into [0, length)."""
    x = math.fmod(x, length)
    if x < 0.0:
        x += length
    if x >= length:
        x = 0.0
    return x


class CellGrid:
    """Points in cells; periodic axes have a length, others None.

    Cells are at least CELL_SIDE wide, so the 27 cells around a point hold every point closer
    than CELL_SIDE: more than the one diameter plus clearance that the construction tests.
    """

    CELL_SIDE = 1.1

    def __init__(self, lengths):
        self.lengths = lengths
        self.counts = [max(3, int(L // self.CELL_SIDE)) if L else None for L in lengths]
        self.cell = [L / n if L else self.CELL_SIDE for L, n in zip(lengths, self.counts)]
        self.cells = {}
        self.points = []

    def key(self, p):
        k = []
        for a in range(3):
            c = int(math.floor(p[a] / self.cell[a]))
            if self.counts[a]:
                c %= self.counts[a]
            k.append(c)
        return tuple(k)

    def add(self, p):
        self.cells.setdefault(self.key(p), []).append(len(self.points))
        self.points.append(p)

    def nearest_distance(self, p, limit=2.0):
        """Distance from p to the nearest stored point (limit if none is within one cell)."""
        k = self.key(p)
        best2 = limit * limit
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    c = [k[0] + dx, k[1] + dy, k[2] + dz]
                    for a in range(3):
                        if self.counts[a]:
                            c[a] %= self.counts[a]
                    for j in self.cells.get(tuple(c), ()):
                        best2 = min(best2, self.distance2(p, self.points[j]))
        return math.sqrt(best2)

    def distance2(self, p, q):
        s = 0.0
        for a in range(3):
            d = q[a] - p[a]
            L = self.lengths[a]
            if L:
                d -= L * round(d / L)
            s += d * d
        return s


def smallest_distance(positions, lengths):
    """Smallest centre distance over all pairs (cell list), for the no-overlap check."""
    grid = CellGrid(lengths)
    smallest = float("inf")
    for p in positions:
        smallest = min(smallest, grid.nearest_distance(p, limit=2.0))
        grid.add(p)
    return smallest


def fcc_layer(k, cells_x, cells_y, a, z0):
    """Sites of atomic layer k of an FCC lattice of cubic cell a, (100) layers along z."""
    offsets = ((0.0, 0.0), (0.5, 0.5)) if k % 2 == 0 else ((0.5, 0.0), (0.0, 0.5))
    z = z0 + 0.5 * a * k
    return [((i + ox + 0.25) * a, (j + oy + 0.25) * a, z)
            for j in range(cells_y) for i in range(cells_x) for ox, oy in offsets]


# --- scenes ------------------------------------------------------------------------------

def build_chute(draws):
    d = DIAMETER
    ax, ay = CHUTE_LX / BASE_NX, CHUTE_LY / BASE_NY
    lengths = (CHUTE_LX, CHUTE_LY, None)
    base_grid = CellGrid(lengths)
    base = []
    for j in range(BASE_NY):
        for i in range(BASE_NX):
            x = wrap((i + 0.5 + 0.5 * (j % 2)) * ax + draws.uniform(-BASE_JITTER_XY,
                                                                    BASE_JITTER_XY), CHUTE_LX)
            y = wrap((j + 0.5) * ay + draws.uniform(-BASE_JITTER_XY, BASE_JITTER_XY), CHUTE_LY)
            for _ in range(BASE_Z_TRIES):
                p = (x, y, draws.uniform(*BASE_Z_RANGE))
                if base_grid.nearest_distance(p) >= d * (1.0 + CLEARANCE):
                    break
            else:
                raise SystemExit("make_scenes: no free height for base grain %d" % len(base))
            base_grid.add(p)
            base.append(p)

    a = CHUTE_LX / FLOW_CELLS_X
    flow = []
    k = 0
    while len(flow) < FLOW_GRAINS:
        layer = []
        for sx, sy, sz in fcc_layer(k, FLOW_CELLS_X, FLOW_CELLS_Y, a, FLOW_Z0):
            p = (wrap(sx + draws.uniform(-FLOW_JITTER, FLOW_JITTER), CHUTE_LX),
                 wrap(sy + draws.uniform(-FLOW_JITTER, FLOW_JITTER), CHUTE_LY),
                 sz + draws.uniform(-FLOW_JITTER, FLOW_JITTER))
            if base_grid.nearest_distance(p) >= d * (1.0 + CLEARANCE):
                layer.append(p)
        surplus = len(flow) + len(layer) - FLOW_GRAINS
        if surplus > 0:
            order = list(range(len(layer)))
            draws.shuffle(order)
            dropped = set(order[:surplus])
            layer = [p for n, p in enumerate(layer) if n not in dropped]
        flow.extend(layer)
        k += 1

    # Velocities: Bagnold profile over the height above the base's mean top surface.
    z_bed = sum(p[2] for p in base) / len(base) + 0.5 * d
    z_top = max(p[2] for p in flow) + 0.5 * d
    depth = z_top - z_bed
    shape = [1.0 - (1.0 - min(max((p[2] - z_bed) / depth, 0.0), 1.0)) ** 1.5 for p in flow]
    fluct = [(CHUTE_FLUCTUATION * draws.normal(), CHUTE_FLUCTUATION * draws.normal(),
              CHUTE_FLUCTUATION * draws.normal()) for _ in flow]
    # KE(U) = m/2 sum((U f + dvx)^2 + dvy^2 + dvz^2) = CHUTE_KINETIC_ENERGY, for U > 0.
    qa = sum(f * f for f in shape)
    qb = 2.0 * sum(f * v[0] for f, v in zip(shape, fluct))
    qc = sum(v[0] ** 2 + v[1] ** 2 + v[2] ** 2 for v in fluct) - 2.0 * CHUTE_KINETIC_ENERGY / MASS
    top_speed = (-qb + math.sqrt(qb * qb - 4.0 * qa * qc)) / (2.0 * qa)
    velocity = [(top_speed * f + v[0], v[1], v[2]) for f, v in zip(shape, fluct)]
    spins = [(draws.normal(), draws.normal(), draws.normal()) for _ in flow]
    spin_scale = math.sqrt(2.0 * CHUTE_ROTATIONAL_ENERGY /
                           (INERTIA * sum(w[0] ** 2 + w[1] ** 2 + w[2] ** 2 for w in spins)))
    spins = [(w[0] * spin_scale, w[1] * spin_scale, w[2] * spin_scale) for w in spins]

    n_base = len(base)
    z_low = min(p[2] for p in base) - d
    z_high = z_top + 2.0 * d
    grains = []
    for p in base:
        grains.append({"position": p, "velocity": (0.0, 0.0, 0.0), "spin": (0.0, 0.0, 0.0),
                       "fixed": True})
    for p, v, w in zip(flow, velocity, spins):
        grains.append({"position": p, "velocity": v, "spin": w, "fixed": False})
    theta = math.radians(CHUTE_ANGLE_DEG)
    return {
        "name": "chute",
        "grains": grains,
        "lower": (0.0, 0.0, z_low), "upper": (CHUTE_LX, CHUTE_LY, z_high),
        "periodic": (True, True, False),
        "gravity": (GRAVITY * math.sin(theta), 0.0, -GRAVITY * math.cos(theta)),
        "notes": {
            "base grains": n_base, "flow grains": len(flow), "flow layers": k,
            "FCC cubic cell": a, "bed height": z_bed, "free surface": z_top,
            "Bagnold top speed U": top_speed,
            "kinetic energy": 0.5 * MASS * sum(v[0] ** 2 + v[1] ** 2 + v[2] ** 2
                                               for v in velocity),
            "rotational energy": 0.5 * INERTIA * sum(w[0] ** 2 + w[1] ** 2 + w[2] ** 2
                                                     for w in spins),
            "flow solid fraction (bed to surface)": len(flow) * MASS / DENSITY /
            (CHUTE_LX * CHUTE_LY * depth),
        },
        "description": ("LAMMPS chute benchmark (bench/in.chute settings), state built by "
                        "bench/lammps/make_scenes.py"),
    }


def build_gas(draws, cells):
    a = (4.0 * (math.pi / 6.0) * DIAMETER ** 3 / GAS_SOLID_FRACTION) ** (1.0 / 3.0)
    L = cells * a
    basis = ((0.0, 0.0, 0.0), (0.5, 0.5, 0.0), (0.5, 0.0, 0.5), (0.0, 0.5, 0.5))
    positions = []
    for kz in range(cells):
        for ky in range(cells):
            for kx in range(cells):
                for bx, by, bz in basis:
                    positions.append(tuple(
                        wrap((c + b + 0.25) * a + draws.uniform(-GAS_JITTER, GAS_JITTER), L)
                        for c, b in ((kx, bx), (ky, by), (kz, bz))))
    velocity = [(GAS_VELOCITY * draws.normal(), GAS_VELOCITY * draws.normal(),
                 GAS_VELOCITY * draws.normal()) for _ in positions]
    n = len(positions)
    mean = [sum(v[a_] for v in velocity) / n for a_ in range(3)]
    velocity = [(v[0] - mean[0], v[1] - mean[1], v[2] - mean[2]) for v in velocity]
    grains = [{"position": p, "velocity": v, "spin": (0.0, 0.0, 0.0), "fixed": False}
              for p, v in zip(positions, velocity)]
    return {
        "name": "gas-%d" % n,
        "grains": grains,
        "lower": (0.0, 0.0, 0.0), "upper": (L, L, L),
        "periodic": (True, True, True),
        "gravity": None,
        "notes": {
            "FCC cells per side": cells, "FCC cubic cell": a, "box side": L,
            "solid fraction": n * MASS / DENSITY / L ** 3,
            "kinetic energy": 0.5 * MASS * sum(v[0] ** 2 + v[1] ** 2 + v[2] ** 2
                                               for v in velocity),
        },
        "description": ("dense periodic gas at solid fraction 0.5 for the md-against-LAMMPS "
                        "benchmark, built by bench/lammps/make_scenes.py"),
    }


# --- writers -----------------------------------------------------------------------------

def r(x):
    return repr(float(x))


def vec(v):
    return "[" + ", ".join(r(x) for x in v) + "]"


def write_lammps_data(scene, path, seed):
    with open(path, "w") as out:
        out.write("LAMMPS data file written by bench/lammps/make_scenes.py (%s, seed %d)\n\n"
                  % (scene["name"], seed))
        types = 2 if any(g["fixed"] for g in scene["grains"]) else 1
        out.write("%d atoms\n%d atom types\n\n" % (len(scene["grains"]), types))
        for a, name in enumerate("xyz"):
            out.write("%s %s %slo %shi\n" % (r(scene["lower"][a]), r(scene["upper"][a]),
                                             name, name))
        out.write("\nAtoms # sphere\n\n")
        for n, g in enumerate(scene["grains"], start=1):
            p = g["position"]
            out.write("%d %d %s %s %s %s %s\n" % (n, 2 if g["fixed"] else 1, r(DIAMETER),
                                                  r(DENSITY), r(p[0]), r(p[1]), r(p[2])))
        out.write("\nVelocities\n\n")
        for n, g in enumerate(scene["grains"], start=1):
            v, w = g["velocity"], g["spin"]
            out.write("%d %s %s %s %s %s %s\n" % (n, r(v[0]), r(v[1]), r(v[2]),
                                                  r(w[0]), r(w[1]), r(w[2])))


def write_lammps_input(scene, path, law, steps):
    name = scene["name"]
    chute = scene["gravity"] is not None
    lines = [
        "# %s: written by bench/lammps/make_scenes.py; the settings of LAMMPS's bench/in.chute."
        % name,
        "# Run length: lmp -var steps N -in %s.in (default %d)." % (name, steps),
        "variable        steps index %d" % steps,
        "units           lj",
        "atom_style      sphere",
        "dimension       3",
        "boundary        %s" % ("p p fs" if chute else "p p p"),
        "newton          off",
        "comm_modify     vel yes",
        "read_data       %s.data" % name,
        "# Kn Kt gamma_n gamma_t xmu dampflag; Kt = 2/7 Kn (in.chute's NULL), gamma_t unused with"
        " dampflag 0",
        "pair_style      gran/hooke/history %s %s %s NULL %s 0"
        % (r(law["kn"]), r(law["kt"]), r(law["gamma_n"]), r(law["friction"])),
        "pair_coeff      * *",
        "neighbor        %s bin" % r(SKIN),
        "neigh_modify    every 1 delay 0 check yes",
        "timestep        %s" % r(TIMESTEP),
    ]
    if chute:
        lines += [
            "group           bottom type 2",
            "group           active subtract all bottom",
            "neigh_modify    exclude group bottom bottom",
            "fix             1 all gravity %s chute %s" % (r(GRAVITY), r(CHUTE_ANGLE_DEG)),
            "fix             2 bottom freeze",
            "fix             3 active nve/sphere",
        ]
    else:
        lines += ["fix             1 all nve/sphere"]
    lines += [
        "compute         1 all erotate/sphere",
        "thermo_style    custom step atoms ke c_1 vol",
        "thermo_modify   norm no",
        "thermo          1000",
        "run             ${steps}",
    ]
    with open(path, "w") as out:
        out.write("\n".join(lines) + "\n")


def write_grains_scene(scene, path, law, steps, seed):
    duration = steps * TIMESTEP
    with open(path, "w") as out:
        out.write("# %s: written by bench/lammps/make_scenes.py (seed %d); the same grains as "
                  "%s.data.\n" % (scene["name"], seed, scene["name"]))
        out.write("# Contact law of LAMMPS's gran/hooke/history %s NULL %s NULL %s 0: "
                  "restitution is the e_N\n# whose dashpot alpha_N equals m* gamma_n for two "
                  "equal grains (zeta = %s).\n"
                  % (r(law["kn"]), r(law["gamma_n"]), r(law["friction"]), r(law["zeta"])))
        out.write('description = "%s"\n' % scene["description"])
        out.write("dimension = 3\n")
        out.write("duration = %s\n" % r(duration))
        out.write("output_interval = %s\n" % r(duration))
        out.write("seed = %d\n" % seed)
        if scene["gravity"] is not None:
            out.write("gravity = %s\n" % vec(scene["gravity"]))
        out.write("\n[law]\nnormal = \"linear\"\nkn = %s\nkt = %s\nfriction = %s\n"
                  "restitution = %s\n" % (r(law["kn"]), r(law["kt"]), r(law["friction"]),
                                          r(law["restitution"])))
        out.write("\n[md]\ntimestep = %s\n" % r(TIMESTEP))
        out.write("\n[box]\nlower = %s\nupper = %s\nperiodic = [%s]\n"
                  % (vec(scene["lower"]), vec(scene["upper"]),
                     ", ".join("true" if p else "false" for p in scene["periodic"])))
        for g in scene["grains"]:
            out.write("\n[[grain]]\nposition = %s\n" % vec(g["position"]))
            if any(g["velocity"]):
                out.write("velocity = %s\n" % vec(g["velocity"]))
            if any(g["spin"]):
                out.write("angular_velocity = %s\n" % vec(g["spin"]))
            out.write("diameter = %s\ndensity = %s\n" % (r(DIAMETER), r(DENSITY)))
            if g["fixed"]:
                out.write("fixed = true\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                      "scenes"),
                        help="output directory (default: bench/lammps/scenes)")
    parser.add_argument("--scene", choices=("chute", "gas", "all"), default="all")
    parser.add_argument("--gas-grains", type=int, default=4 * GAS_DEFAULT_CELLS ** 3,
                        help="about this many gas grains: 4 n^3 for the nearest n (default 32000)")
    parser.add_argument("--steps", type=int, default=DEFAULT_STEPS,
                        help="time steps of the run written in both files (default %d)"
                        % DEFAULT_STEPS)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    if args.steps < 1 or args.gas_grains < 4:
        parser.error("--steps and --gas-grains must be positive")

    law = contact_law()
    os.makedirs(args.out, exist_ok=True)
    print("contact law: kn %s, kt %s, mu %s, gamma_n %s -> e_N %s (zeta %s, alpha_N %s for "
          "m* %s), contact time %s = %.1f steps"
          % (r(law["kn"]), r(law["kt"]), r(law["friction"]), r(law["gamma_n"]),
             r(law["restitution"]), r(law["zeta"]), r(law["alpha_n"]), r(law["m_star"]),
             r(law["contact_time"]), law["contact_time"] / TIMESTEP))
    builders = []
    if args.scene in ("chute", "all"):
        builders.append(lambda draws: build_chute(draws))
    if args.scene in ("gas", "all"):
        # Two cells at least: the periodic side must exceed two diameters.
        cells = max(2, round((args.gas_grains / 4.0) ** (1.0 / 3.0)))
        builders.append(lambda draws, cells=cells: build_gas(draws, cells))
    for build in builders:
        start = time.perf_counter()
        scene = build(Draws(args.seed))
        n = len(scene["grains"])
        lengths = tuple(scene["upper"][a] - scene["lower"][a] if scene["periodic"][a] else None
                        for a in range(3))
        if n <= VERIFY_LIMIT:
            gap = smallest_distance([g["position"] for g in scene["grains"]], lengths) - DIAMETER
            if gap <= 0.0:
                raise SystemExit("make_scenes: %s has overlapping grains (gap %g)"
                                 % (scene["name"], gap))
            scene["notes"]["smallest gap"] = gap
        stem = os.path.join(args.out, scene["name"])
        write_lammps_data(scene, stem + ".data", args.seed)
        write_lammps_input(scene, stem + ".in", law, args.steps)
        write_grains_scene(scene, stem + ".toml", law, args.steps, args.seed)
        print("%s: %d grains, %d steps -> %s.{data,in,toml} (%.1f s)"
              % (scene["name"], n, args.steps, stem, time.perf_counter() - start))
        for key, value in scene["notes"].items():
            print("  %-38s %s" % (key, value if isinstance(value, int) else "%.6g" % value))
    return 0


if __name__ == "__main__":
    sys.exit(main())
