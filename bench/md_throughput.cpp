// md throughput: particle-steps per second on dense periodic packings of 10³ … 10⁶ grains.
//
//   grains_bench_md_throughput [--dimension 2|3] [--sizes 1000,10000,...] [--steps N]
//                              [--threads T] [--shuffle]
//
// Scene: grains of diameter d = 1 on a jittered simple-cubic (square) lattice of spacing 1.05 d
// in a fully periodic box (solid fraction 0.45 in 3D, 0.71 in 2D), random velocities of unit
// variance, no gravity; linear law k_n = 2·10⁵ m g/d (m = 1, g = 1: LAMMPS chute units),
// k_t = 2/7 k_n, μ = 0.5, e_N = 0.7; Δt = 10⁻⁴ (≈ τ_c/50). The grains are numbered in lattice
// order (spatially coherent, as a data file of a packing usually is) unless --shuffle numbers
// them at random (a worst case for caches). Each size runs 50 untimed steps, then `steps` timed
// ones (fewer above 10⁵ grains); the figures are the medians of three timed runs: wall-clock
// and process CPU time per particle-step (all threads' CPU time summed).
#include "core/scene.hpp"
#include "solvers/md/molecular_dynamics.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace grains;

namespace {

template <int D>
Scene<D> packing(std::size_t target, bool shuffle) {
    const int side = static_cast<int>(std::round(std::pow(static_cast<double>(target), 1.0 / D)));
    const double spacing = 1.05, d = 1.0;
    Scene<D> s;
    s.duration = 1.0;
    s.output_interval = 1.0;
    s.box.defined = true;
    s.box.lower = Vec<D>::Zero();
    s.box.upper = Vec<D>::Constant(side * spacing);
    s.box.periodic.fill(true);
    // m = 1 for d = 1: ρ = 4/π (2D) or 6/π (3D).
    const double density = D == 2 ? 4.0 / std::numbers::pi : 6.0 / std::numbers::pi;
    s.law.kn = 2e5;
    s.law.kt = 2.0 / 7.0 * 2e5;
    s.law.friction = 0.5;
    s.law.restitution = 0.7;
    s.md.timestep = 1e-4;
    s.md.skin = 0.1;
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> jitter(-0.02, 0.02);
    std::normal_distribution<double> gauss;
    std::vector<Vec<D>> sites;
    std::array<int, 3> k{};
    const std::size_t count = static_cast<std::size_t>(std::pow(side, D));
    for (std::size_t idx = 0; idx < count; ++idx) {
        std::size_t rest = idx;
        Vec<D> x;
        for (int a = 0; a < D; ++a) {
            k[a] = static_cast<int>(rest % side);
            rest /= side;
            x[a] = (k[a] + 0.5) * spacing + jitter(rng);
        }
        sites.push_back(x);
    }
    if (shuffle) {
        std::shuffle(sites.begin(), sites.end(), rng);
    }
    for (const Vec<D>& x : sites) {
        Vec<D> v;
        for (int a = 0; a < D; ++a) {
            v[a] = gauss(rng);
        }
        add_grain<D>(s, x, v, d, density);
    }
    return s;
}

// CPU seconds of the whole process (all threads): on a shared machine, where another job may
// hold a core, it moves less than the wall clock, and for one thread it is the cost itself.
double process_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Cost {
    double wall_ns = 0.0; // wall-clock nanoseconds per particle-step
    double cpu_ns = 0.0;  // process CPU nanoseconds per particle-step
};

template <int D>
Cost cost_per_particle_step(const Scene<D>& scene, int steps, std::size_t& contacts) {
    MolecularDynamics<D> md(scene);
    State<D> state = scene.initial;
    md.start(state);
    const double dt = md.model().timestep;
    md.advance(state, 50 * dt);
    const auto t0 = std::chrono::steady_clock::now();
    const double cpu0 = process_cpu_seconds();
    md.advance(state, (50 + steps) * dt);
    const double cpu = process_cpu_seconds() - cpu0;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::vector<double> series(md.series_names().size());
    md.series_values(series);
    contacts = static_cast<std::size_t>(series[4]);
    const double per = 1e9 / (static_cast<double>(steps) * scene.grain_count());
    return {seconds * per, cpu * per};
}

template <int D>
void run(const std::vector<std::size_t>& sizes, int steps, bool shuffle) {
    std::printf("%dD%s, %d thread(s)\n", D, shuffle ? ", shuffled numbering" : "",
                omp_get_max_threads());
    std::printf("%10s %10s %12s %14s %16s %14s\n", "grains", "steps", "contacts",
                "ns/particle-step", "particle-steps/s", "CPU ns/p-step");
    for (std::size_t n : sizes) {
        const Scene<D> scene = packing<D>(n, shuffle);
        const int s = n > 200000 ? std::max(steps / 10, 20) : steps;
        std::vector<double> ns, cpu;
        std::size_t contacts = 0;
        for (int repeat = 0; repeat < 3; ++repeat) {
            const Cost c = cost_per_particle_step<D>(scene, s, contacts);
            ns.push_back(c.wall_ns);
            cpu.push_back(c.cpu_ns);
        }
        std::sort(ns.begin(), ns.end());
        std::sort(cpu.begin(), cpu.end());
        std::printf("%10zu %10d %12zu %14.1f %16.3g %14.1f\n", scene.grain_count(), s, contacts,
                    ns[1], 1e9 / ns[1], cpu[1]);
        std::fflush(stdout);
    }
}

std::vector<std::size_t> parse_sizes(const char* text) {
    std::vector<std::size_t> sizes;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        sizes.push_back(std::stoul(item));
    }
    return sizes;
}

} // namespace

int main(int argc, char** argv) {
    int dimension = 3, steps = 1000;
    bool shuffle = false;
    std::vector<std::size_t> sizes = {1000, 10000, 100000, 1000000};
    for (int a = 1; a < argc; ++a) {
        if (!std::strcmp(argv[a], "--dimension") && a + 1 < argc) {
            dimension = std::atoi(argv[++a]);
        } else if (!std::strcmp(argv[a], "--sizes") && a + 1 < argc) {
            sizes = parse_sizes(argv[++a]);
        } else if (!std::strcmp(argv[a], "--steps") && a + 1 < argc) {
            steps = std::atoi(argv[++a]);
        } else if (!std::strcmp(argv[a], "--threads") && a + 1 < argc) {
            omp_set_num_threads(std::atoi(argv[++a]));
        } else if (!std::strcmp(argv[a], "--shuffle")) {
            shuffle = true;
        } else {
            std::fprintf(stderr,
                         "usage: %s [--dimension 2|3] [--sizes a,b,...] [--steps N] "
                         "[--threads T] [--shuffle]\n",
                         argv[0]);
            return 1;
        }
    }
    if (dimension == 2) {
        run<2>(sizes, steps, shuffle);
    } else {
        run<3>(sizes, steps, shuffle);
    }
    return 0;
}
