# Shared by run_lammps.sh and compare.sh (sourced, not run): where the scenes are, how they are
# written, how LAMMPS is started, what machine this is.
#
# Expects $here (this folder) and $tool (the calling script's name, for messages); reads
# OUT, LMP, PYTHON, STEPS from the environment.

out=${OUT:-$here/scenes}
lmp=${LMP:-lmp}
python=${PYTHON:-/usr/bin/python3}
steps=${STEPS:-5000}

fail() {
    echo "$tool: $*" >&2
    exit 1
}

command -v "$lmp" >/dev/null || fail "no '$lmp' (apt-get install lammps)"

# Open MPI refuses to start as root unless told; this machine's sessions run as root.
mpi_flags=(--bind-to core)
if [ "$(id -u)" -eq 0 ]; then
    mpi_flags+=(--allow-run-as-root)
fi

# scene_files NAME: writes NAME.{data,in,toml} into $out unless they are there.
scene_files() {
    local name=$1
    if [ -f "$out/$name.data" ] && [ -f "$out/$name.in" ] && [ -f "$out/$name.toml" ]; then
        return
    fi
    case $name in
        chute) "$python" "$here/make_scenes.py" --out "$out" --scene chute ;;
        gas-*) "$python" "$here/make_scenes.py" --out "$out" --scene gas \
                   --gas-grains "${name#gas-}" ;;
        *) fail "unknown scene '$name' (chute or gas-N)" ;;
    esac
    [ -f "$out/$name.toml" ] || fail "make_scenes.py wrote no $name (gas-N needs N = 4 n^3)"
}

# run_lmp NAME RANKS LOG: one LAMMPS run of $steps steps, from $out (read_data's relative path).
# One rank runs lmp directly, more go through mpirun.
run_lmp() {
    local name=$1 np=$2 log=$3
    local args=(-var steps "$steps" -in "$name.in" -log "$log" -screen none)
    if [ "$np" -eq 1 ]; then
        (cd "$out" && OMP_NUM_THREADS=1 "$lmp" "${args[@]}")
    else
        (cd "$out" && OMP_NUM_THREADS=1 mpirun "${mpi_flags[@]}" -np "$np" "$lmp" "${args[@]}")
    fi
}

# machine_line: LAMMPS version, cores, CPU model and load average, for the head of a report.
machine_line() {
    echo "lmp: $("$lmp" -h | sed -n 's/^Large-scale[^-]*- //p' | head -1); $(nproc) cores," \
         "$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo | head -1); load average" \
         "$(cut -d' ' -f1-3 /proc/loadavg)"
}
