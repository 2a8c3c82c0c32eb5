#!/bin/sh
# ed against F. Smallenburg's event-driven hard-sphere code (EDMD, "Single": neighbour lists,
# one event per particle, calendar queue; Eur. Phys. J. E 45 (2022) 22), side by side on the
# same state point: elastic monodisperse spheres, n and φ given, one core, CPU time of each
# process. Prints each code's collisions per second and the ratio ed / EDMD.
#
#   bench/ed/side_by_side.sh [n] [phi] [repeats]        (defaults: 108000 0.45 3)
#
# n should be 4 m³ (EDMD starts from an fcc crystal of m³ cells); ed starts from a simple cubic
# lattice; both melt for about 10 collisions a sphere before timing. EDMD is cloned and built
# outside the project (PEERS, default /work/peers): it is never needed to build or test grains.
# grains_bench_ed_collisions must be built (cmake --build --preset release).
set -eu
n=${1:-108000}
phi=${2:-0.45}
repeats=${3:-3}
here=$(cd "$(dirname "$0")/../.." && pwd)
peers=${PEERS:-/work/peers}
src=$peers/EDMD
build=$peers/edmd-build
bench=$here/build/release/bench/grains_bench_ed_collisions

if [ ! -d "$src" ]; then
    git clone https://github.com/FSmallenburg/EDMD "$src"
fi
mkdir -p "$build"
# The parameters are globals in the source: set them, switch the thermostat off (an elastic
# NVE run, as ed's), and time the main loop after the melt in CPU time.
sed -e "s/^double maxtime = .*/double maxtime = 1e300;/" \
    -e "s/^int initialconfig = .*/int initialconfig = 1;/" \
    -e "s/^double packfrac = .*/double packfrac = $phi;/" \
    -e "s/^int N = .*/int N = $n;/" \
    -e "s/^const int usethermostat = .*/const int usethermostat = 0;/" \
    -e "s/^double writeinterval = .*/double writeinterval = 1e9;/" \
    "$src/Single/mdSingle.c" > "$build/mdSingle.c"
cp "$src/Single/mdSingle.h" "$src/Single/mt19937ar.c" "$build/"
/usr/bin/python3 - "$build/mdSingle.c" "$repeats" <<'PY'
import sys
path, repeats = sys.argv[1], int(sys.argv[2])
s = open(path).read()
old = """    while (simtime <= maxtime)
    {
      step();
    }"""
new = """    while (colcounter < 10u * (unsigned)N) step();
    for (int r = 0; r < %d; r++)
    {
        unsigned int c0 = colcounter;
        clock_t t0 = clock();
        while (colcounter - c0 < (N > 500000 ? 2u * N : 1000000u)) step();
        double s = (double)(clock() - t0) / CLOCKS_PER_SEC;
        fprintf(stderr, "EDMD collisions/s %%.6g\\n", (colcounter - c0) / s);
    }
    maxtime = simtime;""" % repeats
assert old in s
s = s.replace(old, new).replace("#include <string.h>", "#include <string.h>\n#include <time.h>", 1)
open(path, "w").write(s)
PY
(cd "$build" && gcc -Wall -Ofast -funroll-loops -march=native mdSingle.c -o md -lm)

edmd=$(cd "$build" && ./md 2>&1 >/dev/null | awk '/EDMD collisions/ {print $3}' | sort -g |
       awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
ed=$("$bench" --dimension 3 --sizes "$n" --phi "$phi" --neighbours lists --repeats "$repeats" |
     awk '{for (k = 2; k <= NF; k++) if ($k == "coll/s") {print $(k - 1); exit}}')
echo "n = $n, phi = $phi: ed $ed coll/s, EDMD $edmd coll/s (median of $repeats, CPU time)"
/usr/bin/python3 -c "print('ratio ed / EDMD = %.3f' % ($ed / $edmd))"
