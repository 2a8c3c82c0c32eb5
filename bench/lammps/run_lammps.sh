#!/bin/bash
# The LAMMPS side of the md-against-LAMMPS benchmark (bench/lammps/README.md).
#
# Writes the scenes with make_scenes.py (if they are not there yet), runs Debian's `lmp` on each
# with 1 and 2 MPI ranks (Debian's LAMMPS has no OPENMP package, so 2 cores means 2 ranks),
# REPEATS times each, and prints particle-steps per second = atoms x steps / loop time, from the
# "Loop time of ..." line of LAMMPS's log (the time of the run loop, setup excluded), with the
# neighbour-list builds, the time breakdown of each run and LAMMPS's "CPU use" (CPU time over
# loop time, averaged over ranks: below about 97 % another process took the core for a while, and
# that run's time says more about the machine than about LAMMPS).
#
#   bench/lammps/run_lammps.sh [SCENE ...]        default: chute gas-32000
#
# Scenes are chute or gas-N (N = 4 n^3, e.g. gas-864, gas-32000, gas-256000, gas-1000188).
# Environment: STEPS (5000), REPEATS (3), RANKS ("1 2"), LMP (lmp), PYTHON (/usr/bin/python3),
# OUT (bench/lammps/scenes). Logs: $OUT/logs/log.SCENE.npRANKS.REPEAT.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
tool=run_lammps
source "$here/common.sh"
repeats=${REPEATS:-3}
ranks=${RANKS:-"1 2"}
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
    scenes=(chute gas-32000)
fi

# summarise LOG: one line of figures from a LAMMPS log.
summarise() {
    awk '
        /^Loop time of/ { loop = $4; procs = $6; nsteps = $9; atoms = $12 }
        /^Pair   *\|/   { pair = $NF }
        /^Neigh  *\|/   { neigh = $NF }
        /^Comm   *\|/   { comm = $NF }
        /^Modify *\|/   { modify = $NF }
        /^Ave neighs\/atom/ { neighs = $NF }
        /^Neighbor list builds/ { builds = $NF }
        /^Dangerous builds/ { dangerous = $NF }
        / CPU use with / { cpu = $1; sub(/%/, "", cpu) }
        END {
            printf "%6d %7d %6d %9.3f %10.4g %7d %4d %7.2f %6.1f %6.1f %6.1f %6.1f %5.1f\n",
                procs, atoms, nsteps, loop, atoms * nsteps / loop, builds, dangerous, neighs,
                pair, neigh, comm, modify, cpu
        }' "$1"
}

mkdir -p "$out/logs"
machine_line
printf "%-12s %6s %7s %6s %9s %10s %7s %4s %7s %6s %6s %6s %6s %5s\n" scene ranks atoms steps \
    loop_s pstep/s nbuilds dang neigh/a pair% neigh% comm% modif% cpu%
for name in "${scenes[@]}"; do
    scene_files "$name"
    for np in $ranks; do
        rates=()
        for k in $(seq 1 "$repeats"); do
            log="$out/logs/log.$name.np$np.$k"
            run_lmp "$name" "$np" "$log"
            line=$(summarise "$log")
            printf "%-12s %s\n" "$name" "$line"
            rates+=("$(echo "$line" | awk '{print $5}')")
        done
        printf "%s\n" "${rates[@]}" | sort -g | awk -v name="$name" -v np="$np" '
            { v[NR] = $1 }
            END { printf "%-12s %6s particle-steps/s over %d runs: median %.4g, best %.4g\n",
                         name, np, NR, v[int((NR + 1) / 2)], v[NR] }'
    done
done
