#!/bin/bash
# grains md against LAMMPS on the same scene, same machine, one after the other
# (bench/lammps/README.md).
#
# For each scene and each core count N: LAMMPS with N MPI ranks (Debian's LAMMPS has no OPENMP
# package), then grains with N OpenMP threads, REPEATS times each, alternating. Prints
# particle-steps per second of both (grains counted over all its grains, frozen base included, as
# LAMMPS counts atoms) and the ratio grains / LAMMPS (> 1: grains is faster).
#
#   bench/lammps/compare.sh [SCENE ...]        default: chute gas-32000
#
# What is timed:
#   LAMMPS  the "Loop time" of its log: the run loop only (read_data, setup, the first neighbour
#           build and force evaluation are outside it);
#   grains  the "wall time" of `grains run`'s summary: the whole run driver, which also holds
#           md's start (first neighbour search and forces), writing the first and last frames
#           (HDF5) and copying the state; reading the scene file is outside it;
#   process each whole command, from outside (reading the data or scene file included).
# The grains figure thus carries set-up that the LAMMPS one does not: the ratio is, if anything,
# unfavourable to grains; the process columns compare everything included.
#
# Environment: GRAINS (build/release/grains), LMP (lmp), STEPS (5000), THREADS ("1 2"),
# REPEATS (1), PYTHON (/usr/bin/python3), OUT (bench/lammps/scenes), METHOD (md; another grains
# method runs through the same steps, e.g. METHOD=free to check this script itself).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
tool=compare
source "$here/common.sh"
grains=${GRAINS:-$root/build/release/grains}
threads=${THREADS:-"1 2"}
repeats=${REPEATS:-1}
method=${METHOD:-md}
timestep=1e-4   # make_scenes.py's TIMESTEP (in.chute's)
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
    scenes=(chute gas-32000)
fi

[ -x "$grains" ] ||
    fail "no $grains (cmake --preset release && cmake --build --preset release -j2)"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Is the method there? A two-grain scene tells in a few milliseconds, before any long run.
cat > "$work/probe.toml" <<'PROBE'
dimension = 3
duration = 1e-3
[law]
kn = 2e5
restitution = 0.9
[[grain]]
position = [0.0, 0.0, 0.0]
velocity = [1.0, 0.0, 0.0]
diameter = 1.0
density = 1.0
[[grain]]
position = [2.0, 0.0, 0.0]
diameter = 1.0
density = 1.0
PROBE
if ! probe=$("$grains" run "$work/probe.toml" --method "$method" --quiet \
                 --out "$work/probe.h5" 2>&1); then
    if grep -q "unknown method '$method'" <<<"$probe"; then
        echo "compare: this grains has no $method method yet; '$grains run ..." \
             "--method $method' says:" >&2
        echo "  $(grep "unknown method" <<<"$probe" | head -1)" >&2
        echo "  Nothing to compare; bench/lammps/run_lammps.sh gives the LAMMPS side alone." >&2
        exit 3
    fi
    echo "compare: grains $method failed on a two-grain probe scene:" >&2
    echo "$probe" >&2
    exit 1
fi

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { print b - a }'; }

# lammps NAME N -> "atoms steps loop_seconds process_seconds"
lammps() {
    local log="$work/log.lammps" t0 t1
    t0=$(now)
    run_lmp "$1" "$2" "$log"
    t1=$(now)
    awk -v process="$(elapsed "$t0" "$t1")" '
        /^Loop time of/ { loop = $4; nsteps = $9; atoms = $12 }
        END { print atoms, nsteps, loop, process }' "$log"
}

# grains_run NAME N -> "grains steps wall_seconds process_seconds"
grains_run() {
    local t0 t1 text duration
    duration=$(awk -v s="$steps" -v dt="$timestep" 'BEGIN { printf "%.17g", s * dt }')
    t0=$(now)
    text=$("$grains" --threads "$2" run "$out/$1.toml" --method "$method" --quiet \
               --out "$work/run.h5" --set duration="$duration" \
               --set output_interval="$duration" 2>&1) ||
        fail "grains failed on $1: $text"
    t1=$(now)
    awk -v process="$(elapsed "$t0" "$t1")" '
        $1 == "grains" { count = $2 }
        $1 == "simulated" && $2 == "time" {
            s = $0; sub(/.* frames, /, "", s); sub(/ steps.*/, "", s); nsteps = s
        }
        $1 == "wall" && $2 == "time" { wall = $3 }
        END { print count, nsteps, wall, process }' <<<"$text"
}

echo "grains: $grains ($(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?'))," \
     "method $method"
machine_line
printf "%-11s %3s %7s %6s | %9s %10s %9s | %9s %10s %9s | %7s %7s\n" scene N grains steps \
    lmp_loop lmp_pstep/s lmp_proc grains_wl grains_ps/s grains_pr ratio ratio_pr
for name in "${scenes[@]}"; do
    scene_files "$name"
    for n in $threads; do
        for k in $(seq 1 "$repeats"); do
            read -r l_atoms l_steps l_loop l_proc <<<"$(lammps "$name" "$n")"
            read -r g_count g_steps g_wall g_proc <<<"$(grains_run "$name" "$n")"
            awk -v name="$name" -v n="$n" -v la="$l_atoms" -v ls="$l_steps" -v ll="$l_loop" \
                -v lp="$l_proc" -v gc="$g_count" -v gs="$g_steps" -v gw="$g_wall" \
                -v gp="$g_proc" '
                BEGIN {
                    lr = la * ls / ll; gr = gc * gs / gw
                    lrp = la * ls / lp; grp = gc * gs / gp
                    printf "%-11s %3d %7d %6d | %9.3f %10.4g %9.3f | %9.3f %10.4g %9.3f |" \
                           " %7.3f %7.3f\n", name, n, gc, gs, ll, lr, lp, gw, gr, gp,
                           gr / lr, grp / lrp
                    if (la != gc || ls != gs)
                        printf "  note: LAMMPS ran %d atoms for %d steps, grains %d grains" \
                               " for %d steps\n", la, ls, gc, gs
                }'
        done
    done
done
echo "ratio = grains / LAMMPS particle-steps per second (LAMMPS loop time, grains wall time);"
echo "ratio_pr the same from whole-process times (file reading and set-up included)."
