#!/bin/bash
# grains md against LAMMPS on the same scene, same machine, one after the other
# (bench/lammps/README.md).
#
# For each scene and each thread count N: LAMMPS with N MPI ranks (Debian's LAMMPS has no OPENMP
# package), then grains with N OpenMP threads, REPEATS times each, alternating. Prints
# particle-steps per second of both (grains counted over all its grains, frozen base included, as
# LAMMPS counts atoms) and the ratio grains / LAMMPS (> 1: grains is faster).
#
#   bench/lammps/compare.sh [SCENE ...]        default: chute gas-32000
#
# What is timed:
#   LAMMPS  the "Loop time" of its log: the run loop only (its setup, read_data and the first
#           neighbour build are outside it);
#   grains  the "wall time" of `grains run`'s summary: the whole run driver, which also holds
#           the set-up of md (first neighbour search and forces), writing the first and last
#           frames (HDF5) and copying the state; reading the scene file is outside it.
#   process the whole command of each, from outside (reading the data or scene file included).
# So the grains figure carries some set-up that the LAMMPS figure does not: the ratio is, if
# anything, unfavourable to grains; the process columns show both with everything included.
#
# Environment: GRAINS (build/release/grains), LMP (lmp), STEPS (5000), THREADS ("1 2"),
# REPEATS (1), PYTHON (/usr/bin/python3), OUT (bench/lammps/scenes), METHOD (md; another grains
# method runs through the same steps, e.g. METHOD=free to check this script itself).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${OUT:-$here/scenes}
grains=${GRAINS:-$root/build/release/grains}
lmp=${LMP:-lmp}
steps=${STEPS:-5000}
threads=${THREADS:-"1 2"}
repeats=${REPEATS:-1}
python=${PYTHON:-/usr/bin/python3}
method=${METHOD:-md}
timestep=1e-4   # make_scenes.py's TIMESTEP (in.chute's)
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
    scenes=(chute gas-32000)
fi

[ -x "$grains" ] || { echo "compare: no $grains (cmake --preset release && cmake --build --preset release -j2)" >&2; exit 1; }
command -v "$lmp" >/dev/null || { echo "compare: no '$lmp' (apt-get install lammps)" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Is the method there? A two-grain scene tells in a few milliseconds, before any long run.
cat > "$work/probe.toml" <<'EOF'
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
EOF
if ! probe=$("$grains" run "$work/probe.toml" --method "$method" --quiet --out "$work/probe.h5" 2>&1); then
    if grep -q "unknown method '$method'" <<<"$probe"; then
        echo "compare: this grains has no $method method yet ($grains run ... --method $method says:" >&2
        echo "  $(grep "unknown method" <<<"$probe" | head -1))" >&2
        echo "  Nothing to compare; bench/lammps/run_lammps.sh gives the LAMMPS side alone." >&2
        exit 3
    fi
    echo "compare: grains $method failed on a two-grain probe scene:" >&2
    echo "$probe" >&2
    exit 1
fi

mpi_flags=(--bind-to core)
if [ "$(id -u)" -eq 0 ]; then
    mpi_flags+=(--allow-run-as-root)
fi

scene_files() {
    local name=$1
    if [ -f "$out/$name.data" ] && [ -f "$out/$name.in" ] && [ -f "$out/$name.toml" ]; then
        return
    fi
    case $name in
        chute) "$python" "$here/make_scenes.py" --out "$out" --scene chute ;;
        gas-*) "$python" "$here/make_scenes.py" --out "$out" --scene gas --gas-grains "${name#gas-}" ;;
        *) echo "compare: unknown scene '$name' (chute or gas-N)" >&2; exit 1 ;;
    esac
    [ -f "$out/$name.toml" ] || { echo "compare: make_scenes.py wrote no $name (gas-N needs N = 4 n^3)" >&2; exit 1; }
}

now() { date +%s.%N; }

# lammps NAME N -> "atoms steps loop_seconds process_seconds builds"
lammps() {
    local name=$1 np=$2 log="$work/log.lammps" t0 t1
    t0=$(now)
    if [ "$np" -eq 1 ]; then
        (cd "$out" && OMP_NUM_THREADS=1 "$lmp" -var steps "$steps" -in "$name.in" -log "$log" -screen none)
    else
        (cd "$out" && OMP_NUM_THREADS=1 mpirun "${mpi_flags[@]}" -np "$np" \
            "$lmp" -var steps "$steps" -in "$name.in" -log "$log" -screen none)
    fi
    t1=$(now)
    awk -v process="$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" '
        /^Loop time of/ { loop = $4; nsteps = $9; atoms = $12 }
        /^Neighbor list builds/ { builds = $NF }
        END { print atoms, nsteps, loop, process, builds }' "$log"
}

# grains_md NAME N -> "grains steps wall_seconds process_seconds"
grains_md() {
    local name=$1 n=$2 t0 t1 text duration
    duration=$(awk -v s="$steps" -v dt="$timestep" 'BEGIN { printf "%.17g", s * dt }')
    t0=$(now)
    if ! text=$("$grains" --threads "$n" run "$out/$name.toml" --method "$method" --quiet \
                --out "$work/run.h5" --set duration="$duration" \
                --set output_interval="$duration" 2>&1); then
        echo "compare: grains failed on $name:" >&2
        echo "$text" >&2
        exit 1
    fi
    t1=$(now)
    awk -v process="$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" '
        $1 == "grains" { count = $2 }
        $1 == "simulated" && $2 == "time" { s = $0; sub(/.* frames, /, "", s); sub(/ steps.*/, "", s); nsteps = s }
        $1 == "wall" && $2 == "time" { wall = $3 }
        END { print count, nsteps, wall, process }' <<<"$text"
}

echo "grains: $grains ($(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo '?'))"
echo "lmp: $("$lmp" -h | sed -n 's/^Large-scale[^-]*- //p' | head -1); $(nproc) cores," \
     "$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1); load average" \
     "$(cut -d' ' -f1-3 /proc/loadavg)"
printf "%-11s %3s %7s %6s | %9s %10s %9s | %9s %10s %9s | %7s %7s\n" scene N grains steps \
    lmp_loop lmp_pstep/s lmp_proc grains_wl grains_ps/s grains_pr ratio ratio_pr
for name in "${scenes[@]}"; do
    scene_files "$name"
    for n in $threads; do
        for k in $(seq 1 "$repeats"); do
            read -r l_atoms l_steps l_loop l_proc l_builds <<<"$(lammps "$name" "$n")"
            read -r g_count g_steps g_wall g_proc <<<"$(grains_md "$name" "$n")"
            awk -v name="$name" -v n="$n" -v la="$l_atoms" -v ls="$l_steps" -v ll="$l_loop" \
                -v lp="$l_proc" -v gc="$g_count" -v gs="$g_steps" -v gw="$g_wall" -v gp="$g_proc" '
                BEGIN {
                    lr = la * ls / ll; gr = gc * gs / gw
                    lrp = la * ls / lp; grp = gc * gs / gp
                    printf "%-11s %3d %7d %6d | %9.3f %10.4g %9.3f | %9.3f %10.4g %9.3f | %7.3f %7.3f\n",
                        name, n, gc, gs, ll, lr, lp, gw, gr, gp, gr / lr, grp / lrp
                    if (la != gc || ls != gs)
                        printf "  note: LAMMPS ran %d atoms for %d steps, grains %d grains for %d steps\n",
                            la, ls, gc, gs
                }'
        done
    done
done
echo "ratio = grains / LAMMPS particle-steps per second (loop time vs grains wall time);"
echo "ratio_pr the same from whole-process times (file reading and set-up included)."
