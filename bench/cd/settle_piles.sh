#!/bin/bash
# Regenerates the two dumped piles of the cd solver benchmark (docs/performance.md, "cd:
# nonsmooth solvers and Siconos"): writes the deposit scenes (make_pile.py), settles them with
# `grains run --method cd` and keeps the last step's frictional contact problem as FCLib files
#   OUT/pile_2d.hdf5   10⁴ disks     OUT/pile_3d.hdf5   10⁴ spheres
# with the runs OUT/pile_2d-cd.h5, OUT/pile_3d-cd.h5 (kinetic energy and solver series).
# The dumped files are large (tens of MB): they are not committed.
#
# Usage: bench/cd/settle_piles.sh [OUT]   (default OUT = build/bench-cd; about 10 min, 1 thread)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/build/bench-cd}
grains=${GRAINS:-$root/build/release/grains}
mkdir -p "$out"
for d in 2 3; do
    /usr/bin/python3 "$here/make_pile.py" $d > "$out/pile_${d}d.toml"
    cmp -s "$out/pile_${d}d.toml" "$here/pile_${d}d.toml" ||
        echo "note: $out/pile_${d}d.toml differs from the committed $here/pile_${d}d.toml" >&2
    # fclib_dump is relative to the working directory.
    (cd "$out" && "$grains" --threads 1 run "pile_${d}d.toml" --method cd -o "pile_${d}d-cd.h5" -q)
    /usr/bin/python3 "$here/pile_report.py" "$out/pile_${d}d-cd.h5" "$out/pile_${d}d.hdf5"
done
