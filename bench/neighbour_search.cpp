// Rebuild time of the neighbour search (core/neighbour_search.hpp) on dense packing-like
// configurations of 10^4, 10^5 and 10^6 grains, 2D and 3D, with 1 and 2 OpenMP threads.
//
// Configuration: a periodic box filled with a lattice (triangular in 2D, face-centred cubic in
// 3D) of nearest-neighbour distance a = 1, diameters uniform in [0.85, 1] a, each grain moved by
// a random displacement of at most (a − d)/2 so that no two grains overlap: solid fraction ≈ 0.78
// in 2D and ≈ 0.59 in 3D. Margin 0.1 × the mean diameter. Grains are numbered either in lattice
// order (neighbours in space have nearby indices, as after a spatial sort of the state) or in a
// random order (as after long mixing without re-sorting), which changes the memory traffic of a
// scan that visits grains in index order.
//
// Each line: the median (and the fastest) of several rebuilds, after one warm-up rebuild that
// sizes the buffers; ns/grain from the median; pairs/g the pairs listed per grain (each pair
// once), scanned/g the grains met in the 3^D cells around each grain.
// Usage: grains_bench_neighbour_search [largest n, default 1000000]
#include "core/neighbour_search.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>
#include <vector>

using namespace grains;

namespace {

template <int D>
struct Packing {
    Box<D> box;
    std::vector<Vec<D>> position;
    std::vector<double> diameter;
    double margin = 0.0;
};

// Lattice sites with nearest-neighbour distance 1 in a periodic box, about n of them.
template <int D>
Packing<D> lattice(std::size_t n) {
    Packing<D> p;
    p.box.defined = true;
    p.box.periodic.fill(true);
    if constexpr (D == 2) {
        // Triangular lattice: rows of nx sites, ny rows (even, for periodicity), row height √3/2.
        const auto side = static_cast<std::size_t>(std::llround(std::sqrt(double(n))));
        const std::size_t nx = side;
        const std::size_t ny = side + side % 2;
        const double h = std::sqrt(3.0) / 2.0;
        p.box.upper = Vec<2>(double(nx), double(ny) * h);
        for (std::size_t r = 0; r < ny; ++r) {
            for (std::size_t c = 0; c < nx; ++c) {
                p.position.push_back(Vec<2>(double(c) + 0.5 * double(r % 2), double(r) * h));
            }
        }
    } else {
        // Face-centred cubic: k³ cubic cells of side √2, four sites each.
        const auto k = static_cast<std::size_t>(std::llround(std::cbrt(double(n) / 4.0)));
        const double b = std::sqrt(2.0);
        p.box.upper = Vec<3>::Constant(double(k) * b);
        const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
        for (std::size_t z = 0; z < k; ++z) {
            for (std::size_t y = 0; y < k; ++y) {
                for (std::size_t x = 0; x < k; ++x) {
                    for (const auto& s : basis) {
                        p.position.push_back(
                            b * Vec<3>(double(x) + s[0], double(y) + s[1], double(z) + s[2]));
                    }
                }
            }
        }
    }
    return p;
}

template <int D>
Packing<D> packing(std::size_t n, bool shuffled, std::uint64_t seed) {
    Packing<D> p = lattice<D>(n);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> normal;
    double sum = 0.0;
    ImageCount<D> image = ImageCount<D>::Zero();
    for (Vec<D>& x : p.position) {
        const double d = 0.85 + 0.15 * unit(rng);
        Vec<D> u;
        for (int a = 0; a < D; ++a) {
            u[a] = normal(rng);
        }
        // Uniform in the ball of radius (1 − d)/2.
        const double r = 0.5 * (1.0 - d) * std::pow(unit(rng), 1.0 / D);
        x += (r / u.norm()) * u;
        p.box.wrap(x, image);
        p.diameter.push_back(d);
        sum += d;
    }
    p.margin = 0.1 * sum / double(p.diameter.size());
    if (shuffled) {
        std::vector<std::size_t> order(p.position.size());
        std::iota(order.begin(), order.end(), 0);
        std::shuffle(order.begin(), order.end(), rng);
        Packing<D> q = p;
        for (std::size_t i = 0; i < order.size(); ++i) {
            q.position[i] = p.position[order[i]];
            q.diameter[i] = p.diameter[order[i]];
        }
        p = std::move(q);
    }
    return p;
}

template <int D>
void run(std::size_t n, bool shuffled) {
    const Packing<D> p = packing<D>(n, shuffled, /*seed=*/42);
    double fraction = 0.0;
    for (double d : p.diameter) {
        fraction += grain_volume<D>(d);
    }
    fraction /= p.box.length().prod();
    const std::size_t grains = p.position.size();
    // Enough rebuilds for a stable median, few enough to keep the whole run short.
    const int repeats = grains >= 1000000 ? 5 : grains >= 100000 ? 11 : 31;
    for (int threads : {1, 2}) {
        omp_set_num_threads(threads);
        NeighbourSearch<D> search;
        search.rebuild(p.box, p.position, p.diameter, p.margin);
        std::vector<double> seconds;
        for (int r = 0; r < repeats; ++r) {
            const auto start = std::chrono::steady_clock::now();
            search.rebuild(p.box, p.position, p.diameter, p.margin);
            const auto stop = std::chrono::steady_clock::now();
            seconds.push_back(std::chrono::duration<double>(stop - start).count());
        }
        std::sort(seconds.begin(), seconds.end());
        const double median = seconds[repeats / 2];
        const double fastest = seconds.front();
        const NeighbourSearchStatistics& s = search.statistics();
        std::printf("%d  %8zu  %5.3f  %-8s  %7d  %9.2f  %6.2f  %8.1f  %7.2f  %9.1f  %11.2f\n", D,
                    grains, fraction, shuffled ? "shuffled" : "lattice", threads, 1e3 * median,
                    1e3 * fastest, 1e9 * median / double(grains), double(s.pairs) / double(grains),
                    double(s.candidates_examined) / double(grains),
                    double(grains) / double(s.cells));
        std::fflush(stdout);
    }
}

} // namespace

int main(int argc, char** argv) {
    const std::size_t largest = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1000000;
    std::printf("D    grains    phi  order     threads  median_ms  min_ms  ns/grain  pairs/g  "
                "scanned/g  grains/cell\n");
    for (const bool shuffled : {false, true}) {
        for (std::size_t n = 10000; n <= largest; n *= 10) {
            run<2>(n, shuffled);
        }
        for (std::size_t n = 10000; n <= largest; n *= 10) {
            run<3>(n, shuffled);
        }
    }
    return 0;
}
