// ed throughput: collisions per second on one core, elastic smooth disks or spheres in a periodic
// box (docs/performance.md, "ed: collisions per second").
//
//   grains_bench_ed_collisions [--dimension 2|3] [--sizes 10000,100000] [--phi 0.25,0.45]
//                              [--collisions C] [--repeats R] [--neighbours auto|cells|lists]
//                              [--skin s] [--seed S] [--renumber k]
//
// Scene: granular_gas<D>() (problems/gas/granular_gas.hpp): n grains of d = 1, m = 1 on a
// lattice at solid fraction φ, Maxwellian velocities at T = 1, e_N = 1, μ = 0, no gravity. Each
// state point first melts the lattice for 10 collisions a grain (untimed; the structure and the
// event rate of the fluid are reached within a few), then times `repeats` runs of C collisions
// each (default max(10⁶, 2 n)) in CPU time of the process and prints the median and the fastest.
// Output intervals are long (one per run): ed's cost per output instant is O(n), so it stays out of
// the figure. ed is serial: the figure is one core's whatever OMP_NUM_THREADS says.
//
// --renumber k: [ed] renumber_every (renumber the grains every k n events; 0: never; default:
// ed's).
//
// Per line: D, n, φ, neighbour mode, collisions/s (median, best), events per collision, and the
// resident memory after the runs.
#include "problems/gas/granular_gas.hpp"
#include "solvers/ed/event_driven.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace grains;

namespace {

struct Options {
    int dimension = 3;
    std::vector<std::size_t> sizes{10000, 100000};
    std::vector<double> phis{0.25, 0.45};
    std::uint64_t collisions = 0; // 0: max(10⁶, 2 n)
    int repeats = 3;
    std::string neighbours = "auto";
    std::uint64_t seed = 1;
    double skin = -1.0;         // < 0: ed's automatic skin
    std::int64_t renumber = -1; // < 0: ed's default
};

template <class T>
std::vector<T> parse_list(const char* text) {
    std::vector<T> out;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        out.push_back(static_cast<T>(std::stod(item)));
    }
    return out;
}

// CPU time of the process: on a shared machine, the time the core was really given to the run
// (wall time counts the other jobs' slices too).
double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Resident set size in MB (Linux), for the memory column.
double resident_mb() {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line)) {
        if (line.rfind("VmRSS:", 0) == 0) {
            return std::stod(line.substr(6)) / 1024.0;
        }
    }
    return 0.0;
}

template <int D>
void run(const Options& o, std::size_t n, double phi) {
    GasSpec spec;
    spec.grains = n;
    spec.solid_fraction = phi;
    spec.seed = o.seed;
    Scene<D> s = granular_gas<D>(spec);
    s.ed.frame_collisions = 0;
    s.ed.skin = o.skin;
    if (o.renumber >= 0) {
        s.ed.renumber_every = o.renumber;
    }
    s.ed.max_events_per_interval = std::int64_t{1} << 50;
    s.ed.neighbours = o.neighbours == "cells"   ? EdNeighbours::cells
                      : o.neighbours == "lists" ? EdNeighbours::lists
                                                : EdNeighbours::automatic;
    EventDriven<D> ed(s);
    State<D> st = s.initial;
    ed.start(st);
    // Time per collision from the first collisions, then intervals sized to about C collisions.
    double t = 0.0, dt = 1e-3;
    const auto collisions = [&] { return ed.engine().counts().collisions; };
    const std::uint64_t melt = 10 * static_cast<std::uint64_t>(n);
    while (collisions() < melt) {
        const std::uint64_t before = collisions();
        t += dt;
        ed.advance(st, t);
        const std::uint64_t taken = collisions() - before;
        if (taken < melt / 8) {
            dt *= 2.0;
        }
    }
    const double rate = static_cast<double>(collisions()) / t; // collisions per unit time
    const std::uint64_t target =
        o.collisions > 0 ? o.collisions : std::max<std::uint64_t>(1000000, 2 * n);
    std::vector<double> per_second;
    double events_per_collision = 0.0;
    for (int r = 0; r < o.repeats; ++r) {
        const std::uint64_t c0 = collisions(), e0 = ed.engine().counts().events;
        const double start = cpu_seconds();
        t += static_cast<double>(target) / rate;
        ed.advance(st, t);
        const double seconds = cpu_seconds() - start;
        const double c = static_cast<double>(collisions() - c0);
        per_second.push_back(c / seconds);
        events_per_collision = static_cast<double>(ed.engine().counts().events - e0) / c;
    }
    std::sort(per_second.begin(), per_second.end());
    std::printf(
        "%dD  n = %8zu  phi = %.2f  %-5s skin %.2f  renumber %3lld  %10.4g coll/s (best %10.4g)  "
        "%.2f ev/coll  %6.0f MB\n",
        D, n, phi, ed.model().lists ? "lists" : "cells", ed.model().lists ? ed.model().skin : 0.0,
        static_cast<long long>(s.ed.renumber_every), per_second[per_second.size() / 2],
        per_second.back(), events_per_collision, resident_mb());
    std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv) {
    Options o;
    for (int k = 1; k < argc; ++k) {
        const auto arg = [&](const char* name) {
            return std::strcmp(argv[k], name) == 0 && k + 1 < argc;
        };
        if (arg("--dimension")) {
            o.dimension = std::stoi(argv[++k]);
        } else if (arg("--sizes")) {
            o.sizes = parse_list<std::size_t>(argv[++k]);
        } else if (arg("--phi")) {
            o.phis = parse_list<double>(argv[++k]);
        } else if (arg("--collisions")) {
            o.collisions = static_cast<std::uint64_t>(std::stod(argv[++k]));
        } else if (arg("--repeats")) {
            o.repeats = std::stoi(argv[++k]);
        } else if (arg("--neighbours")) {
            o.neighbours = argv[++k];
        } else if (arg("--skin")) {
            o.skin = std::stod(argv[++k]);
        } else if (arg("--renumber")) {
            o.renumber = std::stoll(argv[++k]);
        } else if (arg("--seed")) {
            o.seed = static_cast<std::uint64_t>(std::stoull(argv[++k]));
        } else {
            std::fprintf(stderr, "unknown or incomplete option %s\n", argv[k]);
            return 2;
        }
    }
    for (const std::size_t n : o.sizes) {
        for (const double phi : o.phis) {
            if (o.dimension == 2) {
                run<2>(o, n, phi);
            } else {
                run<3>(o, n, phi);
            }
        }
    }
    return 0;
}
