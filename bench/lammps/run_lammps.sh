#!/bin/bash
# The LAMMPS side of the md-against-LAMMPS benchmark (bench/lammps/README.md).
#
# Writes the scenes with make_scenes.py (if they are not there yet), runs Debian's `lmp` on each
# with 1 and 2 MPI ranks (Debian's LAMMPS has no OPENMP package, so 2 cores means 2 ranks),
# REPEATS times each, and prints particle-steps per second = atoms x steps / loop time, from the
# "Loop time of ..." line of LAMMPS's log (the time of the run loop, setup excluded), with the
# neighbour-list builds and the time breakdown of each run.
#
#   bench/lammps/run_lammps.sh [SCENE ...]        default: chute gas-32000
#
# Scenes are chute or gas-N (N = 4 n^3, e.g. gas-864, gas-32000, gas-256000, gas-1000188).
# Environment: STEPS (5000), REPEATS (3), RANKS ("1 2"), LMP (lmp), PYTHON (/usr/bin/python3),
# OUT (bench/lammps/scenes).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
out=${OUT:-$here/scenes}
steps=${STEPS:-5000}
repeats=${REPEATS:-3}
ranks=${RANKS:-"1 2"}
lmp=${LMP:-lmp}
python=${PYTHON:-/usr/bin/python3}
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
    scenes=(chute gas-32000)
fi

command -v "$lmp" >/dev/null || { echo "run_lammps: no '$lmp' (apt-get install lammps)" >&2; exit 1; }

# Open MPI refuses to start as root unless told; this machine's sessions run as root.
mpi_flags=(--bind-to core)
if [ "$(id -u)" -eq 0 ]; then
    mpi_flags+=(--allow-run-as-root)
fi

# scene_files NAME: writes NAME.{data,in,toml} into $out unless they exist.
scene_files() {
    local name=$1
    if [ -f "$out/$name.data" ] && [ -f "$out/$name.in" ] && [ -f "$out/$name.toml" ]; then
        return
    fi
    case $name in
        chute) "$python" "$here/make_scenes.py" --out "$out" --scene chute ;;
        gas-*) "$python" "$here/make_scenes.py" --out "$out" --scene gas --gas-grains "${name#gas-}" ;;
        *) echo "run_lammps: unknown scene '$name' (chute or gas-N)" >&2; exit 1 ;;
    esac
    [ -f "$out/$name.data" ] || { echo "run_lammps: make_scenes.py wrote no $name (gas-N needs N = 4 n^3)" >&2; exit 1; }
}

# run_lmp NAME RANKS LOG: one LAMMPS run of $steps steps, in $out (read_data's relative path).
run_lmp() {
    local name=$1 np=$2 log=$3
    if [ "$np" -eq 1 ]; then
        (cd "$out" && OMP_NUM_THREADS=1 "$lmp" -var steps "$steps" -in "$name.in" -log "$log" -screen none)
    else
        (cd "$out" && OMP_NUM_THREADS=1 mpirun "${mpi_flags[@]}" -np "$np" \
            "$lmp" -var steps "$steps" -in "$name.in" -log "$log" -screen none)
    fi
}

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
        END {
            printf "%6d %7d %6d %9.3f %10.4g %7d %4d %7.2f %6.1f %6.1f %6.1f %6.1f\n",
                procs, atoms, nsteps, loop, atoms * nsteps / loop, builds, dangerous, neighs,
                pair, neigh, comm, modify
        }' "$1"
}

mkdir -p "$out/logs"
echo "lmp: $("$lmp" -h | sed -n 's/^Large-scale[^-]*- //p' | head -1); $(nproc) cores," \
     "$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1); load average" \
     "$(cut -d' ' -f1-3 /proc/loadavg)"
printf "%-12s %6s %7s %6s %9s %10s %7s %4s %7s %6s %6s %6s %6s\n" scene ranks atoms steps \
    loop_s pstep/s nbuilds dang neigh/a pair% neigh% comm% modif%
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
