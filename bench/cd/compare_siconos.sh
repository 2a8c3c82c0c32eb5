#!/bin/bash
# The side-by-side table of grains' cd solvers and Siconos' NSGS (docs/performance.md, "cd:
# nonsmooth solvers and Siconos"): the six FCLib problems of validation/fclib at 10⁻⁴, 10⁻⁶ and
# 10⁻⁸ (at most 10⁴ sweeps), and the two dumped piles for a fixed budget of sweeps (2D: 1000,
# 3D: 200), if bench/cd/settle_piles.sh has written them. Then the residual histories and the
# plots (plot_histories.py). Needs a release build and Debian's python3-siconos; one thread.
#
# Usage: bench/cd/compare_siconos.sh [REPEAT]   (default 3 rounds; about 10 min)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
grains=${GRAINS:-$root/build/release/grains}
fclib=${FCLIB:-$root/validation/fclib}
out=${OUT:-$root/build/bench-cd}
repeat=${1:-3}
mkdir -p "$out"
problems=()
for f in Box_Stacks-i0122-82-5 Capsules-i125-1213 Spheres-i099-356-679 \
    spheres-in-a-box-98-i10000-256-10 LMGC_100_PR_PerioBox-i00361-60-03000 \
    fclib-local_problem_test; do
    problems+=("$fclib/$f.hdf5")
done
[ -f "$out/pile_2d.hdf5" ] && problems+=("$out/pile_2d.hdf5:1000")
[ -f "$out/pile_3d.hdf5" ] && problems+=("$out/pile_3d.hdf5:200")
/usr/bin/python3 "$here/compare_siconos.py" --grains "$grains" --repeat "$repeat" \
    --csv "$out/compare_siconos.csv" "${problems[@]}" | tee "$out/compare_siconos.md"
/usr/bin/python3 "$here/plot_histories.py" --grains "$grains" --out "$out/histories" \
    --table "$out/compare_siconos.csv" --images "$root/docs/performance" "${problems[@]}"
