// Neighbour search against an O(n²) brute force over all pairs and all images, on random
// configurations drawn to hit the hard cases: few cells on a periodic axis (one or two, where the
// same cell is met under several shifts), grains clamped outside a non-periodic box, no box,
// flat and far-flung grain clouds, capped sparse grids, pairs placed at the threshold distance to
// within an ulp, and lattices where pairs sit exactly on the threshold. Then the same under a
// Lees–Edwards shear offset, swept over [−L_0/2, L_0/2] for each configuration.
#include "core/neighbour_search.hpp"

#include "core/cell.hpp"

#include <catch2/catch.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace grains;

namespace {

template <int D>
struct Configuration {
    Box<D> box;
    std::vector<Vec<D>> position;
    std::vector<double> diameter;
    double margin = 0.0;
    std::string description;
};

// The contract of core/neighbour_search.hpp, written out: every i < j and every image
// s ∈ {−1, 0, 1}^D (zero on non-periodic axes), the test evaluated in the documented order.
// Loops in (i, j, s) order, so the list comes out sorted.
// Decisions within 10⁻¹² (relative) of the threshold, kept and rejected: the cases where a
// search that lost a neighbour cell to rounding would show.
struct NearThreshold {
    std::size_t kept = 0;
    std::size_t rejected = 0;
};

template <int D>
std::vector<CandidatePair> brute_force_pairs(const Configuration<D>& c,
                                             NearThreshold* near = nullptr) {
    std::vector<CandidatePair> pairs;
    const std::size_t n = c.position.size();
    const int span[3] = {
        c.box.defined && c.box.periodic[0] ? 1 : 0,
        D > 1 && c.box.defined && c.box.periodic[1] ? 1 : 0,
        D > 2 && c.box.defined && c.box.periodic[D > 2 ? 2 : 0] ? 1 : 0,
    };
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
            const double reach = (0.5 * c.diameter[i] + 0.5 * c.diameter[j]) + c.margin;
            for (int s0 = -span[0]; s0 <= span[0]; ++s0) {
                for (int s1 = -span[1]; s1 <= span[1]; ++s1) {
                    for (int s2 = -span[2]; s2 <= span[2]; ++s2) {
                        const std::array<std::int8_t, 3> s{static_cast<std::int8_t>(s0),
                                                           static_cast<std::int8_t>(s1),
                                                           static_cast<std::int8_t>(s2)};
                        double d2 = 0.0;
                        for (int a = 0; a < D; ++a) {
                            const double L = c.box.upper[a] - c.box.lower[a];
                            const double l = (c.position[j][a] + static_cast<double>(s[a]) * L) -
                                             c.position[i][a];
                            d2 = d2 + l * l;
                        }
                        if (d2 < reach * reach) {
                            pairs.push_back(CandidatePair{static_cast<std::uint32_t>(i),
                                                          static_cast<std::uint32_t>(j), s});
                        }
                        if (near && std::abs(d2 - reach * reach) <= 1e-12 * reach * reach) {
                            ++(d2 < reach * reach ? near->kept : near->rejected);
                        }
                    }
                }
            }
        }
    }
    return pairs;
}

std::string describe(const CandidatePair& p) {
    std::ostringstream s;
    s << "(" << p.i << ", " << p.j << ", [" << int(p.shift[0]) << " " << int(p.shift[1]) << " "
      << int(p.shift[2]) << "])";
    return s.str();
}

// Empty when the lists are equal, else the first difference.
std::string first_difference(std::span<const CandidatePair> got,
                             std::span<const CandidatePair> expected) {
    const std::size_t n = std::min(got.size(), expected.size());
    for (std::size_t k = 0; k < n; ++k) {
        if (got[k] != expected[k]) {
            return "entry " + std::to_string(k) + ": got " + describe(got[k]) + ", expected " +
                   describe(expected[k]);
        }
    }
    if (got.size() != expected.size()) {
        return "got " + std::to_string(got.size()) + " pairs, expected " +
               std::to_string(expected.size()) +
               "; first extra: " + describe(got.size() > n ? got[n] : expected[n]);
    }
    return {};
}

double uniform(std::mt19937_64& rng, double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
}

bool chance(std::mt19937_64& rng, double p) {
    return uniform(rng, 0.0, 1.0) < p;
}

template <int D>
Vec<D> random_unit(std::mt19937_64& rng) {
    std::normal_distribution<double> normal;
    Vec<D> u;
    do {
        for (int a = 0; a < D; ++a) {
            u[a] = normal(rng);
        }
    } while (u.norm() < 1e-3);
    return u / u.norm();
}

template <int D>
Configuration<D> random_configuration(std::mt19937_64& rng, std::size_t max_grains) {
    Configuration<D> c;
    std::ostringstream what;
    const std::size_t n = chance(rng, 0.05)
                              ? std::uniform_int_distribution<std::size_t>(0, 2)(rng)
                              : std::uniform_int_distribution<std::size_t>(3, max_grains)(rng);
    const double d_min = std::pow(10.0, uniform(rng, -2.0, 2.0));
    const double ratio = chance(rng, 0.3) ? (chance(rng, 0.5) ? 1.0 : 3.0) : uniform(rng, 1.0, 3.0);
    const bool lattice = chance(rng, 0.1);
    c.diameter.resize(n);
    double volume = 0.0;
    for (double& d : c.diameter) {
        d = lattice ? d_min : uniform(rng, d_min, ratio * d_min);
        volume += grain_volume<D>(d);
    }
    if (!lattice && n > 0 && chance(rng, 0.05)) {
        c.diameter[n / 2] = 0.0;
    }
    double d_max = 0.0;
    for (double d : c.diameter) {
        d_max = std::max(d_max, d);
    }
    c.margin = chance(rng, 0.35)  ? 0.0
               : chance(rng, 0.8) ? uniform(rng, 0.0, 0.5) * d_min
                                  : uniform(rng, 0.0, 2.0) * d_max;
    if (lattice && chance(rng, 0.5)) {
        c.margin = 0.0;
    }
    const double cutoff = d_max + c.margin;

    const bool dense = chance(rng, 0.6);
    const double fraction =
        dense ? uniform(rng, 0.3, 0.8) : std::pow(10.0, uniform(rng, -3.0, -1.5));
    const double side = std::pow(std::max(volume, grain_volume<D>(d_min)) / fraction, 1.0 / D);
    c.box.defined = chance(rng, 0.8);
    const double corner =
        (chance(rng, 0.5) ? -1.0 : 1.0) * std::pow(10.0, uniform(rng, -1.0, 3.0)) * side;
    for (int a = 0; a < D; ++a) {
        double L = side * std::pow(2.0, uniform(rng, -1.0, 1.0));
        c.box.periodic[a] = c.box.defined && chance(rng, 0.5);
        if (c.box.periodic[a]) {
            if (chance(rng, 0.25)) {
                L = cutoff * uniform(rng, 2.0001, 2.999); // two cells
            } else if (chance(rng, 0.1)) {
                L = 2.0 * cutoff * (1.0 + 1e-7); // one cell, under three shifts
            }
            if (!(L > 2.0 * cutoff)) {
                L = (cutoff > 0.0 ? cutoff : d_min) * uniform(rng, 2.01, 4.0);
            }
        }
        if (lattice) {
            // A whole number of sites, so that periodic images sit on sites too.
            L = std::max(std::ceil(L / d_min), std::floor(2.0 * cutoff / d_min) + 1.0) * d_min;
        }
        c.box.lower[a] = lattice ? std::round(corner / d_min) * d_min : corner;
        c.box.upper[a] = c.box.lower[a] + L;
    }
    const bool outside = c.box.defined && chance(rng, 0.3);
    const bool outliers = !c.box.defined && chance(rng, 0.15);
    const int flat_axis =
        chance(rng, 0.05) ? std::uniform_int_distribution<int>(0, D - 1)(rng) : -1;

    c.position.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        for (int a = 0; a < D; ++a) {
            const double lo = c.box.lower[a];
            const double L = c.box.upper[a] - lo;
            double x = 0.0;
            if (lattice) {
                const auto sites = static_cast<int>(std::llround(L / d_min));
                x = lo + std::uniform_int_distribution<int>(0, sites - 1)(rng) * d_min;
            } else {
                x = uniform(rng, lo, lo + L);
            }
            if (!c.box.periodic[a] && (outside && chance(rng, 0.1))) {
                x = uniform(rng, lo - 2.0 * L, lo + 3.0 * L); // clamped into the edge cells
            }
            if (outliers && i % 97 == 5) {
                x = uniform(rng, lo - 50.0 * L, lo + 50.0 * L); // stretches the grid
            }
            if (a == flat_axis && !c.box.periodic[a]) {
                x = lo;
            }
            c.position[i][a] = x;
        }
    }
    // Pairs at the threshold, to an ulp: j placed at (d_max + margin)(1 + δ) from an earlier
    // grain, both at d_max, the largest reach, which lies closest to the cell size.
    const bool threshold = !lattice && n > 1 && chance(rng, 0.3);
    if (threshold) {
        for (std::size_t i = 1; i < n; i += 3) {
            const std::size_t p = std::uniform_int_distribution<std::size_t>(0, i - 1)(rng);
            c.diameter[i] = d_max;
            c.diameter[p] = d_max;
            const double delta = uniform(rng, -4.0, 4.0) * 1e-16;
            c.position[i] = c.position[p] + (cutoff * (1.0 + delta)) * random_unit<D>(rng);
        }
    }
    ImageCount<D> image = ImageCount<D>::Zero();
    for (Vec<D>& x : c.position) {
        c.box.wrap(x, image);
    }
    what << "D=" << D << " n=" << n << " d_min=" << d_min << " ratio=" << ratio
         << " margin=" << c.margin << " fraction=" << fraction << " box=" << c.box.defined
         << " periodic=";
    for (int a = 0; a < D; ++a) {
        what << c.box.periodic[a];
    }
    what << " L/cutoff=";
    for (int a = 0; a < D; ++a) {
        what << (c.box.upper[a] - c.box.lower[a]) / cutoff << " ";
    }
    what << (lattice ? "lattice " : "") << (outside ? "outside " : "")
         << (outliers ? "outliers " : "") << (threshold ? "threshold " : "")
         << (flat_axis >= 0 ? "flat" : "");
    c.description = what.str();
    return c;
}

template <int D>
void check_against_brute_force(int configurations, std::uint64_t seed, std::size_t max_grains) {
    std::mt19937_64 rng(seed);
    NeighbourSearch<D> search; // one object for all: stale buffers would show
    std::size_t total_pairs = 0;
    NearThreshold near;
    int two_cell_axes = 0;
    int one_cell_axes = 0;
    int no_box = 0;
    int periodic_axes[4] = {};
    int outside = 0;
    int enlarged = 0;
    for (int k = 0; k < configurations; ++k) {
        const Configuration<D> c = random_configuration<D>(rng, max_grains);
        search.rebuild(c.box, c.position, c.diameter, c.margin);
        const std::vector<CandidatePair> expected = brute_force_pairs(c, &near);
        INFO("configuration " << k << ": " << c.description);
        const std::string difference = first_difference(search.pairs(), expected);
        CHECK(difference == "");
        CHECK(search.statistics().pairs == expected.size());
        if (c.position.size() >= 2) {
            CHECK(search.statistics().cells <=
                  NeighbourSearch<D>::max_cells_per_grain * c.position.size());
        }
        int periodic = 0;
        for (int a = 0; a < D; ++a) {
            periodic += c.box.periodic[a] ? 1 : 0;
            if (c.box.periodic[a] && search.statistics().cells_per_axis[a] == 2) {
                ++two_cell_axes;
            }
            if (c.box.periodic[a] && search.statistics().cells_per_axis[a] == 1) {
                ++one_cell_axes;
            }
        }
        no_box += c.box.defined ? 0 : 1;
        periodic_axes[periodic] += c.box.defined ? 1 : 0;
        outside += c.description.find("outside") != std::string::npos ? 1 : 0;
        enlarged += search.statistics().cells_enlarged ? 1 : 0;
        total_pairs += expected.size();
    }
    // The draw must reach the cases it is meant for.
    CHECK(total_pairs > 10000);
    CHECK(near.kept > 50);
    CHECK(near.rejected > 50);
    CHECK(two_cell_axes > 20);
    CHECK(one_cell_axes > 20);
    CHECK(no_box > 100);
    for (int p = 0; p <= D; ++p) {
        INFO(p << " periodic axes");
        CHECK(periodic_axes[p] > 50);
    }
    CHECK(outside > 100);
    CHECK(enlarged > 100);
}

template <int D>
Configuration<D> dense_periodic(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    Configuration<D> c;
    c.box.defined = true;
    const double side = std::pow(static_cast<double>(n) * grain_volume<D>(1.0) / 0.5, 1.0 / D);
    for (int a = 0; a < D; ++a) {
        c.box.lower[a] = -side / 2;
        c.box.upper[a] = side / 2;
        c.box.periodic[a] = a != 1; // walls across axis 1
    }
    c.margin = 0.1;
    for (std::size_t i = 0; i < n; ++i) {
        Vec<D> x;
        for (int a = 0; a < D; ++a) {
            x[a] = uniform(rng, -side / 2, side / 2);
        }
        c.position.push_back(x);
        c.diameter.push_back(uniform(rng, 0.5, 1.5));
    }
    ImageCount<D> image = ImageCount<D>::Zero();
    for (Vec<D>& x : c.position) {
        c.box.wrap(x, image);
    }
    return c;
}

template <class F>
std::string invalid_argument_message(F f) {
    try {
        f();
    } catch (const std::invalid_argument& e) {
        return e.what();
    } catch (...) {
        return "another exception";
    }
    return "no exception";
}

// Restores the OpenMP thread count on scope exit.
struct ThreadCount {
    int saved = omp_get_max_threads();
    explicit ThreadCount(int n) { omp_set_num_threads(n); }
    ~ThreadCount() { omp_set_num_threads(saved); }
    void set(int n) { omp_set_num_threads(n); }
};

} // namespace

TEST_CASE("neighbour search matches brute force in 2D", "[core][neighbours]") {
    check_against_brute_force<2>(/*configurations=*/2000, /*seed=*/20240601, /*max_grains=*/500);
}

TEST_CASE("neighbour search matches brute force in 3D", "[core][neighbours]") {
    check_against_brute_force<3>(/*configurations=*/2000, /*seed=*/20240602, /*max_grains=*/400);
}

TEST_CASE("neighbour search cell grid", "[core][neighbours]") {
    Configuration<2> c;
    c.box.defined = true;
    c.box.lower = Vec<2>(0.0, 0.0);
    c.box.upper = Vec<2>(2.5, 10.0);
    c.box.periodic = {true, false};
    c.diameter = std::vector<double>(40, 1.0);
    for (int i = 0; i < 40; ++i) {
        c.position.push_back(Vec<2>(0.0625 * i, 0.25 * i));
    }
    NeighbourSearch<2> search;
    search.rebuild(c.box, c.position, c.diameter, /*margin=*/0.0);
    // Periodic: h = L / floor(L / c) = 2.5 / 2; non-periodic: the grains' extent 0 … 9.75.
    CHECK(search.statistics().cells_per_axis[0] == 2);
    CHECK(search.statistics().cell_size[0] == 1.25);
    CHECK(search.statistics().cells_per_axis[1] == 9);
    CHECK(search.statistics().cell_size[1] == 9.75 / 9);
    CHECK(!search.statistics().cells_enlarged);
    CHECK(search.statistics().rebuilds == 1);

    // Just above 2 c: one cell, met under the shifts −1, 0 and +1.
    c.box.upper[0] = 2.0 * (1.0 + 1e-9);
    for (Vec<2>& x : c.position) {
        x[0] = std::fmod(x[0], 2.0);
    }
    search.rebuild(c.box, c.position, c.diameter, /*margin=*/0.0);
    CHECK(search.statistics().cells_per_axis[0] == 1);
    CHECK(first_difference(search.pairs(), brute_force_pairs(c)) == "");

    // A huge sparse box: cells enlarged to respect the cap.
    c.box.upper = Vec<2>(1e6, 1e6);
    search.rebuild(c.box, c.position, c.diameter, /*margin=*/0.0);
    CHECK(search.statistics().cells_enlarged);
    CHECK(search.statistics().cells <= NeighbourSearch<2>::max_cells_per_grain * 40);
    CHECK(first_difference(search.pairs(), brute_force_pairs(c)) == "");
}

TEST_CASE("neighbour search wall candidates match brute force", "[core][neighbours]") {
    std::mt19937_64 rng(77);
    NeighbourSearch<3> search;
    for (int k = 0; k < 200; ++k) {
        const std::size_t n = std::uniform_int_distribution<std::size_t>(0, 300)(rng);
        const std::size_t walls = std::uniform_int_distribution<std::size_t>(0, 6)(rng);
        std::vector<Vec<3>> position(n);
        std::vector<double> diameter(n);
        for (std::size_t i = 0; i < n; ++i) {
            position[i] = Vec<3>(uniform(rng, -5, 5), uniform(rng, -5, 5), uniform(rng, -5, 5));
            diameter[i] = uniform(rng, 0.5, 1.5);
        }
        std::vector<Wall<3>> wall(walls);
        std::vector<Vec<3>> point(walls);
        for (std::size_t w = 0; w < walls; ++w) {
            wall[w].normal = random_unit<3>(rng);
            wall[w].point = Vec<3>::Zero();
            point[w] = -uniform(rng, 3.0, 6.0) * wall[w].normal;
        }
        const double margin = chance(rng, 0.3) ? 0.0 : uniform(rng, 0.0, 0.5);
        search.find_wall_candidates(wall, point, position, diameter, margin);
        std::vector<WallCandidate> expected;
        for (std::size_t i = 0; i < n; ++i) {
            for (std::size_t w = 0; w < walls; ++w) {
                double gap = 0.0;
                for (int a = 0; a < 3; ++a) {
                    gap = gap + (position[i][a] - point[w][a]) * wall[w].normal[a];
                }
                if (gap < 0.5 * diameter[i] + margin) {
                    expected.push_back(WallCandidate{static_cast<std::uint32_t>(i),
                                                     static_cast<std::uint32_t>(w)});
                }
            }
        }
        INFO("configuration " << k);
        REQUIRE(search.wall_candidates().size() == expected.size());
        CHECK(std::equal(expected.begin(), expected.end(), search.wall_candidates().begin()));
    }
}

// The list of one thread, then of two and three (uneven split), in the same object (buffers
// sized for another count) and in a fresh one.
template <int D>
void check_thread_independence(std::size_t n) {
    ThreadCount threads(1);
    for (const auto seed : {1u, 2u}) {
        const Configuration<D> c = dense_periodic<D>(n, seed);
        std::vector<Wall<D>> walls(2);
        walls[0].normal = Vec<D>::UnitY();
        walls[1].normal = -Vec<D>::UnitY();
        const std::vector<Vec<D>> points{c.box.lower, c.box.upper};

        threads.set(1);
        REQUIRE(omp_get_max_threads() == 1);
        NeighbourSearch<D> search;
        search.rebuild(c.box, c.position, c.diameter, c.margin);
        search.find_wall_candidates(walls, points, c.position, c.diameter, c.margin);
        const std::vector<CandidatePair> serial(search.pairs().begin(), search.pairs().end());
        const std::vector<WallCandidate> serial_walls(search.wall_candidates().begin(),
                                                      search.wall_candidates().end());
        const NeighbourSearchStatistics statistics = search.statistics();
        CHECK(serial.size() > n); // enough pairs for the split to matter
        CHECK(serial_walls.size() > 50);

        for (const int count : {2, 3}) {
            threads.set(count);
            REQUIRE(omp_get_max_threads() == count);
            INFO("D = " << D << ", seed " << seed << ", " << count << " threads");
            search.rebuild(c.box, c.position, c.diameter, c.margin);
            search.find_wall_candidates(walls, points, c.position, c.diameter, c.margin);
            CHECK(first_difference(search.pairs(), serial) == "");
            CHECK(std::equal(serial_walls.begin(), serial_walls.end(),
                             search.wall_candidates().begin(), search.wall_candidates().end()));
            CHECK(search.statistics().candidates_examined == statistics.candidates_examined);
            CHECK(search.statistics().max_grains_in_cell == statistics.max_grains_in_cell);
            CHECK(search.statistics().cells == statistics.cells);

            NeighbourSearch<D> fresh;
            fresh.rebuild(c.box, c.position, c.diameter, c.margin);
            CHECK(first_difference(fresh.pairs(), serial) == "");
        }
    }
}

TEST_CASE("neighbour search list does not depend on the thread count", "[core][neighbours]") {
    check_thread_independence<2>(/*n=*/30000);
    check_thread_independence<3>(/*n=*/20000);
}

TEST_CASE("neighbour search matches brute force on two threads", "[core][neighbours]") {
    // Above the size where the search goes parallel: the threaded paths against brute force.
    ThreadCount threads(2);
    NeighbourSearch<2> search2;
    const Configuration<2> c2 = dense_periodic<2>(8000, 11);
    search2.rebuild(c2.box, c2.position, c2.diameter, c2.margin);
    CHECK(first_difference(search2.pairs(), brute_force_pairs(c2)) == "");
    NeighbourSearch<3> search3;
    const Configuration<3> c3 = dense_periodic<3>(6000, 12);
    search3.rebuild(c3.box, c3.position, c3.diameter, c3.margin);
    CHECK(first_difference(search3.pairs(), brute_force_pairs(c3)) == "");
}

TEST_CASE("neighbour search reuses its buffers", "[core][neighbours]") {
    const Configuration<2> c = dense_periodic<2>(5000, 3);
    std::vector<Wall<2>> walls(1);
    const std::vector<Vec<2>> points{c.box.lower};
    NeighbourSearch<2> search;
    search.rebuild(c.box, c.position, c.diameter, c.margin);
    search.find_wall_candidates(walls, points, c.position, c.diameter, c.margin);
    const std::size_t reserved = search.reserved_bytes();
    const CandidatePair* data = search.pairs().data();
    const std::size_t pairs = search.pairs().size();
    CHECK(reserved > 0);
    for (int k = 0; k < 3; ++k) {
        search.rebuild(c.box, c.position, c.diameter, c.margin);
        search.find_wall_candidates(walls, points, c.position, c.diameter, c.margin);
        CHECK(search.reserved_bytes() == reserved);
        CHECK(search.pairs().data() == data);
        CHECK(search.pairs().size() == pairs);
    }
    CHECK(search.statistics().rebuilds == 4);
    // Fewer grains: nothing shrinks, nothing grows.
    const std::size_t fewer = 3000;
    search.rebuild(c.box, std::span(c.position).first(fewer), std::span(c.diameter).first(fewer),
                   c.margin);
    CHECK(search.reserved_bytes() == reserved);
}

TEST_CASE("neighbour search preconditions", "[core][neighbours]") {
    using Catch::Matchers::Contains;
    NeighbourSearch<2> search;
    Box<2> box;
    box.defined = true;
    box.lower = Vec<2>(0.0, 0.0);
    box.upper = Vec<2>(10.0, 10.0);
    box.periodic = {true, true};
    std::vector<Vec<2>> x{Vec<2>(1.0, 1.0), Vec<2>(2.0, 2.0)};
    std::vector<double> d{1.0, 2.0};
    const auto rebuild = [&](double margin) {
        return invalid_argument_message([&] { search.rebuild(box, x, d, margin); });
    };
    CHECK(rebuild(0.1) == "no exception");
    const std::vector<CandidatePair> before(search.pairs().begin(), search.pairs().end());
    REQUIRE(before.size() == 1); // |ℓ| = √2 < 1.5 + 0.1

    d.push_back(1.0);
    CHECK_THAT(rebuild(0.1), Contains("2 positions but 3 diameters"));
    d.pop_back();

    CHECK_THAT(rebuild(-0.5), Contains("margin = -0.5"));
    CHECK_THAT(rebuild(std::nan("")), Contains("margin = nan"));
    // A refused call changes nothing.
    CHECK(first_difference(search.pairs(), before) == "");
    CHECK(search.statistics().rebuilds == 1);

    x[1][1] = 10.0; // on the upper face: outside [lower, upper)
    CHECK_THAT(rebuild(0.1), Contains("grain 1, periodic axis 1") && Contains("position = 10 ") &&
                                 Contains("[0, 10)"));
    x[1][1] = -0.25;
    CHECK_THAT(rebuild(0.1),
               Contains("grain 1, periodic axis 1") && Contains("position = -0.25 outside"));
    x[1][1] = 2.0;
    x[0][0] = std::nan("");
    CHECK_THAT(rebuild(0.1), Contains("grain 0, axis 0") && Contains("nan"));
    x[0][0] = 1.0;

    d[1] = -1.0;
    CHECK_THAT(rebuild(0.1), Contains("grain 1: diameter = -1"));
    d[1] = std::numeric_limits<double>::infinity();
    CHECK_THAT(rebuild(0.1), Contains("grain 1: diameter = inf"));
    d[1] = 2.0;

    // L = 2 (d_max + margin) exactly: refused, the inequality is strict.
    box.upper[1] = 5.0;
    CHECK_THAT(rebuild(0.5),
               Contains("periodic axis 1: length L = 5") && Contains("2 (2 + 0.5) = 5"));
    CHECK(rebuild(0.49) == "no exception");
    box.periodic[1] = false; // a non-periodic axis has no such bound
    CHECK(rebuild(2.9) == "no exception");
    box.upper[1] = 10.0;

    box.defined = false;
    CHECK_THAT(rebuild(0.1), Contains("box not defined but an axis is marked periodic"));
    box.periodic = {false, false};
    CHECK(rebuild(0.1) == "no exception");

    std::vector<Wall<2>> walls(2);
    std::vector<Vec<2>> points(1);
    CHECK_THAT(
        invalid_argument_message([&] { search.find_wall_candidates(walls, points, x, d, 0.0); }),
        Contains("2 walls but 1 wall points"));
    points.resize(2);
    CHECK_THAT(
        invalid_argument_message([&] { search.find_wall_candidates(walls, points, x, d, -1.0); }),
        Contains("margin = -1"));
    d.pop_back();
    CHECK_THAT(
        invalid_argument_message([&] { search.find_wall_candidates(walls, points, x, d, 0.0); }),
        Contains("2 positions but 1 diameters"));
}

// Lees–Edwards images (shear offset Δ along axis 0 across the axis-1 boundary).
namespace {

// The sheared contract of core/neighbour_search.hpp, written out over every i < j and every
// image s_0 ∈ {−2, …, 2}, s_1, s_2 ∈ {−1, 0, 1} (s_2 zero on a non-periodic axis 2): the images
// listed are those with |s_0| ≤ 1 that pass; those with |s_0| = 2 that pass are counted in
// far_images, which the contract says is never needed (zero).
template <int D>
std::vector<CandidatePair> brute_force_sheared_pairs(const Configuration<D>& c, double shear_offset,
                                                     NearThreshold& near, std::size_t& far_images) {
    std::vector<CandidatePair> pairs;
    const std::size_t n = c.position.size();
    const int span2 = D > 2 && c.box.periodic[D > 2 ? 2 : 0] ? 1 : 0;
    const Vec<D> L = c.box.upper - c.box.lower;
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
            const double reach = (0.5 * c.diameter[i] + 0.5 * c.diameter[j]) + c.margin;
            for (int s0 = -2; s0 <= 2; ++s0) {
                for (int s1 = -1; s1 <= 1; ++s1) {
                    for (int s2 = -span2; s2 <= span2; ++s2) {
                        const std::array<std::int8_t, 3> s{static_cast<std::int8_t>(s0),
                                                           static_cast<std::int8_t>(s1),
                                                           static_cast<std::int8_t>(s2)};
                        double d2 = 0.0;
                        for (int a = 0; a < D; ++a) {
                            double offset = static_cast<double>(s[a]) * L[a];
                            if (a == 0) {
                                offset = offset + static_cast<double>(s1) * shear_offset;
                            }
                            const double l = (c.position[j][a] + offset) - c.position[i][a];
                            d2 = d2 + l * l;
                        }
                        const bool pass = d2 < reach * reach;
                        if (std::abs(s0) == 2) {
                            far_images += pass ? 1 : 0;
                            continue;
                        }
                        if (pass) {
                            pairs.push_back(CandidatePair{static_cast<std::uint32_t>(i),
                                                          static_cast<std::uint32_t>(j), s});
                        }
                        if (std::abs(d2 - reach * reach) <= 1e-12 * reach * reach) {
                            ++(pass ? near.kept : near.rejected);
                        }
                    }
                }
            }
        }
    }
    return pairs;
}

// A polydisperse configuration in a box periodic along axes 0 and 1 (axis 2 periodic or walled),
// each axis drawn with 1, 2, 3, 4 or more cells, dense or dilute, sometimes on a lattice (pairs
// exactly at the threshold when Δ is a whole number of sites), far from the origin or not.
template <int D>
Configuration<D> random_sheared_configuration(std::mt19937_64& rng, std::size_t max_grains) {
    Configuration<D> c;
    const double d_min = std::pow(10.0, uniform(rng, -1.0, 1.0));
    const bool lattice = chance(rng, 0.1);
    const double ratio = lattice ? 1.0 : (chance(rng, 0.2) ? 1.0 : uniform(rng, 1.0, 3.0));
    const double d_max = ratio * d_min;
    c.margin = lattice || chance(rng, 0.3) ? 0.0 : uniform(rng, 0.0, 0.5) * d_min;
    const double cutoff = d_max + c.margin;
    c.box.defined = true;
    const double corner = chance(rng, 0.3) ? 0.0 : uniform(rng, -1e3, 1e3) * cutoff;
    double volume = 1.0;
    for (int a = 0; a < D; ++a) {
        c.box.periodic[a] = a < 2 || chance(rng, 0.5);
        const int cells = chance(rng, 0.6)
                              ? std::uniform_int_distribution<int>(1, 4)(rng)
                              : std::uniform_int_distribution<int>(5, D == 2 ? 12 : 7)(rng);
        double L = cells == 1   ? 2.0 * cutoff * (1.0 + 1e-7)
                   : cells == 2 ? cutoff * uniform(rng, 2.0001, 2.999)
                                : cutoff * (cells + uniform(rng, 0.0001, 0.999));
        if (lattice) {
            L = std::max(std::ceil(L / d_min), std::floor(2.0 * cutoff / d_min) + 1.0) * d_min;
        }
        c.box.lower[a] = lattice ? std::round(corner / d_min) * d_min : corner;
        c.box.upper[a] = c.box.lower[a] + L;
        volume *= L;
    }
    const double fraction =
        chance(rng, 0.7) ? uniform(rng, 0.3, 0.8) : std::pow(10.0, uniform(rng, -2.0, -0.5));
    const double mean_volume = grain_volume<D>(0.5 * (d_min + d_max));
    const auto n = static_cast<std::size_t>(
        std::clamp(fraction * volume / mean_volume, 2.0, static_cast<double>(max_grains)));
    c.diameter.resize(n);
    c.position.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        // Grain 0 at d_max, so that the cutoff, and the cell counts drawn, are the nominal ones.
        c.diameter[i] = lattice ? d_min : (i == 0 ? d_max : uniform(rng, d_min, d_max));
        for (int a = 0; a < D; ++a) {
            const double lo = c.box.lower[a];
            const double L = c.box.upper[a] - lo;
            if (lattice) {
                const auto sites = static_cast<int>(std::llround(L / d_min));
                c.position[i][a] =
                    lo + std::uniform_int_distribution<int>(0, sites - 1)(rng) * d_min;
            } else {
                c.position[i][a] = uniform(rng, lo, lo + L);
            }
        }
    }
    std::ostringstream what;
    what << "D=" << D << " n=" << n << " d_min=" << d_min << " ratio=" << ratio
         << " margin=" << c.margin << " fraction=" << fraction << " corner=" << corner
         << (lattice ? " lattice" : "") << " periodic=";
    for (int a = 0; a < D; ++a) {
        what << c.box.periodic[a];
    }
    what << " L/cutoff=";
    for (int a = 0; a < D; ++a) {
        what << (c.box.upper[a] - c.box.lower[a]) / cutoff << " ";
    }
    c.description = what.str();
    return c;
}

// Shear offsets to sweep for one box: 0, the ends ±L_0/2 and an ulp inside them, whole and
// nearly whole numbers of cells and of lattice sites (the displaced row's cell faces on the
// cells' faces, or an ulp off), the cutoff, and random values.
template <int D>
std::vector<double> shear_offsets(std::mt19937_64& rng, const Configuration<D>& c,
                                  std::uint32_t cells_0, double site) {
    const double L0 = c.box.upper[0] - c.box.lower[0];
    const double half = 0.5 * L0;
    const double h = L0 / cells_0;
    std::vector<double> offsets{0.0, -half, half, std::nextafter(half, 0.0),
                                std::nextafter(-half, 0.0)};
    for (int k = 0; k < 3; ++k) {
        const double cells = std::floor(uniform(rng, -0.5, 0.5) * cells_0);
        const double on_face = cells * h;
        offsets.push_back(on_face);
        offsets.push_back(std::nextafter(on_face, half));
        offsets.push_back(std::nextafter(on_face, -half));
        offsets.push_back(on_face + uniform(rng, -1e-9, 1e-9) * h);
        const double sites = std::floor(uniform(rng, -0.5, 0.5) * L0 / site);
        offsets.push_back(sites * site);
    }
    double d_max = 0.0;
    for (double d : c.diameter) {
        d_max = std::max(d_max, d);
    }
    offsets.push_back(std::min(d_max + c.margin, half));
    offsets.push_back(-std::min(d_max + c.margin, half));
    for (int k = 0; k < 6; ++k) {
        offsets.push_back(uniform(rng, -half, half));
    }
    for (double& o : offsets) {
        o = std::clamp(o, -half, half);
    }
    return offsets;
}

// The cell of a box sheared by Δ (at rest otherwise): its wrap and offsets are the ones md and
// cd use (core/cell.hpp).
template <int D>
Cell<D> sheared_cell(const Box<D>& box, double shear_offset) {
    Cell<D> cell;
    cell.lower = box.lower;
    cell.upper = box.upper;
    cell.periodic = box.periodic;
    cell.shear_offset = shear_offset;
    cell.shear_rate = 1.0; // any nonzero rate: the wrap shifts by Δ only when sheared
    return cell;
}

// Grains placed at the threshold distance, to an ulp, from the sheared image of an earlier grain
// near a y face: the decisions a displaced stencil that lost a cell would get wrong.
template <int D>
void place_at_threshold_across(std::mt19937_64& rng, Configuration<D>& c, double shear_offset) {
    double d_max = 0.0;
    for (double d : c.diameter) {
        d_max = std::max(d_max, d);
    }
    const double cutoff = d_max + c.margin;
    const std::size_t n = c.position.size();
    ImageCount<D> image = ImageCount<D>::Zero();
    Vec<D> velocity = Vec<D>::Zero();
    for (std::size_t i = 1; i < n; i += 4) {
        const std::size_t p = std::uniform_int_distribution<std::size_t>(0, i - 1)(rng);
        c.diameter[i] = d_max;
        c.diameter[p] = d_max;
        const bool top = chance(rng, 0.5);
        c.position[p][1] =
            top ? std::nextafter(c.box.upper[1], c.box.lower[1]) - uniform(rng, 0.0, 0.5) * cutoff
                : c.box.lower[1] + uniform(rng, 0.0, 0.5) * cutoff;
        Vec<D> u = random_unit<D>(rng);
        u[1] = (top ? 1.0 : -1.0) * std::abs(u[1]);
        const double delta = uniform(rng, -4.0, 4.0) * 1e-16;
        c.position[i] = c.position[p] + (cutoff * (1.0 + delta)) * u;
        velocity += sheared_cell(c.box, shear_offset).wrap(c.position[i], image);
    }
}

struct ShearCoverage {
    std::size_t pairs = 0;
    std::size_t across = 0;         // pairs with s_1 ≠ 0 under Δ ≠ 0
    std::size_t across_wrapped = 0; // … and s_0 ≠ 0
    std::size_t offsets = 0;
    std::size_t far_images = 0;
    std::size_t repeated = 0;     // (i, j) listed under two images
    std::array<int, 5> cells_0{}; // configurations with 1, 2, 3, 4, more cells along x
    std::array<int, 5> cells_1{};
    NearThreshold near;
};

template <int D>
void check_sheared_against_brute_force(int configurations, std::uint64_t seed,
                                       std::size_t max_grains, ShearCoverage& coverage) {
    std::mt19937_64 rng(seed);
    NeighbourSearch<D> search; // one object for all: stale buffers would show
    for (int k = 0; k < configurations; ++k) {
        Configuration<D> c = random_sheared_configuration<D>(rng, max_grains);
        const Configuration<D> base = c;
        search.rebuild(c.box, c.position, c.diameter, c.margin);
        const std::uint32_t m0 = search.statistics().cells_per_axis[0];
        const std::uint32_t m1 = search.statistics().cells_per_axis[1];
        ++coverage.cells_0[std::min<std::uint32_t>(m0, 5) - 1];
        ++coverage.cells_1[std::min<std::uint32_t>(m1, 5) - 1];
        const bool lattice = c.description.find("lattice") != std::string::npos;
        for (const double offset : shear_offsets(rng, c, m0, c.diameter[0])) {
            c = base;
            if (!lattice && chance(rng, 0.5)) {
                place_at_threshold_across(rng, c, offset);
            }
            search.rebuild(c.box, c.position, c.diameter, c.margin, /*shear_offset=*/offset);
            std::size_t far = 0;
            const std::vector<CandidatePair> expected =
                brute_force_sheared_pairs(c, offset, coverage.near, far);
            INFO("configuration " << k << ": " << c.description << " shear offset "
                                  << std::setprecision(17) << offset);
            CHECK(first_difference(search.pairs(), expected) == "");
            CHECK(search.statistics().pairs == expected.size());
            coverage.far_images += far;
            ++coverage.offsets;
            coverage.pairs += expected.size();
            for (std::size_t p = 0; p < expected.size(); ++p) {
                if (offset != 0.0 && expected[p].shift[1] != 0) {
                    ++coverage.across;
                    coverage.across_wrapped += expected[p].shift[0] != 0 ? 1 : 0;
                }
                if (p > 0 && expected[p].i == expected[p - 1].i &&
                    expected[p].j == expected[p - 1].j) {
                    ++coverage.repeated;
                }
            }
        }
    }
}

// A dense polydisperse packing, periodic on every axis, for the threaded paths.
template <int D>
Configuration<D> dense_sheared(std::size_t n, std::uint64_t seed) {
    Configuration<D> c = dense_periodic<D>(n, seed);
    c.box.periodic.fill(true);
    return c;
}

} // namespace

TEST_CASE("neighbour search with a shear offset matches brute force in 2D",
          "[core][neighbours][neighbour_search][lees_edwards]") {
    ShearCoverage coverage;
    check_sheared_against_brute_force<2>(/*configurations=*/300, /*seed=*/20261219,
                                         /*max_grains=*/250, coverage);
    CHECK(coverage.far_images == 0);
    CHECK(coverage.repeated == 0);
    CHECK(coverage.offsets > 300 * 25);
    CHECK(coverage.pairs > 100000);
    CHECK(coverage.across > 10000);
    CHECK(coverage.across_wrapped > 1000);
    CHECK(coverage.near.kept > 100);
    CHECK(coverage.near.rejected > 100);
    for (int m = 0; m < 5; ++m) {
        INFO(m + 1 << " cells (5: more)");
        CHECK(coverage.cells_0[m] > 10);
        CHECK(coverage.cells_1[m] > 10);
    }
}

TEST_CASE("neighbour search with a shear offset matches brute force in 3D",
          "[core][neighbours][neighbour_search][lees_edwards]") {
    ShearCoverage coverage;
    check_sheared_against_brute_force<3>(/*configurations=*/100, /*seed=*/20261220,
                                         /*max_grains=*/180, coverage);
    CHECK(coverage.far_images == 0);
    CHECK(coverage.repeated == 0);
    CHECK(coverage.offsets > 100 * 25);
    CHECK(coverage.pairs > 100000);
    CHECK(coverage.across > 10000);
    CHECK(coverage.across_wrapped > 1000);
    CHECK(coverage.near.kept > 100);
    CHECK(coverage.near.rejected > 100);
    for (int m = 0; m < 5; ++m) {
        INFO(m + 1 << " cells (5: more)");
        CHECK(coverage.cells_0[m] > 5);
        CHECK(coverage.cells_1[m] > 5);
    }
}

TEST_CASE("neighbour search finds a pair only through the sheared image",
          "[core][neighbours][neighbour_search][lees_edwards]") {
    Box<2> box;
    box.defined = true;
    box.lower = Vec<2>(0.0, 0.0);
    box.upper = Vec<2>(10.0, 10.0);
    box.periodic = {true, true};
    // Grain 1's image above the box is at (6 + 5 − 10, 10.25) = (1, 10.25): 0.5 from grain 0.
    const std::vector<Vec<2>> x{Vec<2>(1.0, 9.75), Vec<2>(6.0, 0.25)};
    const std::vector<double> d{1.0, 1.0};
    NeighbourSearch<2> search;
    search.rebuild(box, x, d, /*margin=*/0.0);
    CHECK(search.pairs().empty());
    search.rebuild(box, x, d, /*margin=*/0.0, /*shear_offset=*/5.0);
    REQUIRE(search.pairs().size() == 1);
    CHECK(search.pairs()[0] == CandidatePair{0, 1, {-1, 1, 0}});
    // Δ = −5 = −L_0/2 reaches the same point under s_0 = 0: (6 − 5, 10.25).
    search.rebuild(box, x, d, /*margin=*/0.0, /*shear_offset=*/-5.0);
    REQUIRE(search.pairs().size() == 1);
    CHECK(search.pairs()[0] == CandidatePair{0, 1, {0, 1, 0}});
    search.rebuild(box, x, d, /*margin=*/0.0, /*shear_offset=*/3.0);
    CHECK(search.pairs().empty());
}

TEST_CASE("neighbour search with a zero shear offset is the plain periodic search",
          "[core][neighbours][neighbour_search][lees_edwards]") {
    const Configuration<3> c = dense_sheared<3>(3000, 5);
    NeighbourSearch<3> plain;
    NeighbourSearch<3> zero;
    plain.rebuild(c.box, c.position, c.diameter, c.margin);
    for (const double offset : {0.0, -0.0}) {
        zero.rebuild(c.box, c.position, c.diameter, c.margin, offset);
        CHECK(first_difference(zero.pairs(), plain.pairs()) == "");
        CHECK(zero.statistics().candidates_examined == plain.statistics().candidates_examined);
    }
    // A sheared box examines a few more candidates (four cells along x in two rows of cells).
    const double L0 = c.box.upper[0] - c.box.lower[0];
    zero.rebuild(c.box, c.position, c.diameter, c.margin, 0.3 * L0);
    CHECK(zero.statistics().candidates_examined > plain.statistics().candidates_examined);
}

// The list of one thread, then of two and three (uneven split), in the same object and in a
// fresh one, at several offsets; and the threaded path against brute force.
template <int D>
void check_sheared_thread_independence(std::size_t n) {
    ThreadCount threads(1);
    const Configuration<D> c = dense_sheared<D>(n, 21);
    const double L0 = c.box.upper[0] - c.box.lower[0];
    NeighbourSearch<D> search;
    for (const double offset : {-0.5 * L0, -0.3141 * L0, 0.0, 0.123 * L0, 0.5 * L0}) {
        threads.set(1);
        REQUIRE(omp_get_max_threads() == 1);
        search.rebuild(c.box, c.position, c.diameter, c.margin, offset);
        const std::vector<CandidatePair> serial(search.pairs().begin(), search.pairs().end());
        const NeighbourSearchStatistics statistics = search.statistics();
        CHECK(serial.size() > n);
        for (const int count : {2, 3}) {
            threads.set(count);
            REQUIRE(omp_get_max_threads() == count);
            INFO("D = " << D << ", offset " << offset << ", " << count << " threads");
            search.rebuild(c.box, c.position, c.diameter, c.margin, offset);
            CHECK(first_difference(search.pairs(), serial) == "");
            CHECK(search.statistics().candidates_examined == statistics.candidates_examined);
            NeighbourSearch<D> fresh;
            fresh.rebuild(c.box, c.position, c.diameter, c.margin, offset);
            CHECK(first_difference(fresh.pairs(), serial) == "");
        }
    }
}

TEST_CASE("neighbour search with a shear offset does not depend on the thread count",
          "[core][neighbours][neighbour_search][lees_edwards]") {
    check_sheared_thread_independence<2>(/*n=*/30000);
    check_sheared_thread_independence<3>(/*n=*/20000);
}

TEST_CASE("neighbour search with a shear offset matches brute force on two threads",
          "[core][neighbours][neighbour_search][lees_edwards]") {
    ThreadCount threads(2);
    NearThreshold near;
    std::size_t far = 0;
    NeighbourSearch<2> search2;
    const Configuration<2> c2 = dense_sheared<2>(5000, 13); // above the parallel threshold
    const double offset2 = 0.377 * (c2.box.upper[0] - c2.box.lower[0]);
    search2.rebuild(c2.box, c2.position, c2.diameter, c2.margin, offset2);
    CHECK(first_difference(search2.pairs(), brute_force_sheared_pairs(c2, offset2, near, far)) ==
          "");
    NeighbourSearch<3> search3;
    const Configuration<3> c3 = dense_sheared<3>(4200, 14);
    const double offset3 = -0.5 * (c3.box.upper[0] - c3.box.lower[0]);
    search3.rebuild(c3.box, c3.position, c3.diameter, c3.margin, offset3);
    CHECK(first_difference(search3.pairs(), brute_force_sheared_pairs(c3, offset3, near, far)) ==
          "");
    CHECK(far == 0);
    // lees_edwards_offset gives a caller the branch vector the search tested, bitwise.
    std::size_t reproduced = 0;
    for (const CandidatePair& p : search3.pairs()) {
        const Vec<3> l =
            (c3.position[p.j] + sheared_cell(c3.box, offset3).offset(p.shift)) - c3.position[p.i];
        const double reach = (0.5 * c3.diameter[p.i] + 0.5 * c3.diameter[p.j]) + c3.margin;
        reproduced += ((l[0] * l[0] + l[1] * l[1]) + l[2] * l[2]) < reach * reach ? 1 : 0;
    }
    CHECK(reproduced == search3.pairs().size());
}

TEST_CASE("neighbour search shear offset preconditions",
          "[core][neighbours][neighbour_search][lees_edwards]") {
    using Catch::Matchers::Contains;
    NeighbourSearch<2> search;
    Box<2> box;
    box.defined = true;
    box.lower = Vec<2>(0.0, 0.0);
    box.upper = Vec<2>(10.0, 8.0);
    box.periodic = {true, true};
    const std::vector<Vec<2>> x{Vec<2>(1.0, 1.0), Vec<2>(2.0, 2.0)};
    const std::vector<double> d{1.0, 2.0};
    const auto rebuild = [&](double offset) {
        return invalid_argument_message(
            [&] { search.rebuild(box, x, d, /*margin=*/0.1, /*shear_offset=*/offset); });
    };
    CHECK(rebuild(5.0) == "no exception");
    CHECK(rebuild(-5.0) == "no exception");
    const std::vector<CandidatePair> before(search.pairs().begin(), search.pairs().end());
    CHECK_THAT(rebuild(std::nextafter(5.0, 6.0)),
               Contains("shear offset = 5.0000000000000009 outside [-L_0/2, L_0/2] = [-5, 5]"));
    CHECK_THAT(rebuild(-7.0), Contains("shear offset = -7 outside"));
    CHECK_THAT(rebuild(std::nan("")), Contains("shear offset = nan outside"));
    CHECK(first_difference(search.pairs(), before) == ""); // a refused call changes nothing
    box.periodic = {true, false};
    CHECK_THAT(rebuild(1.0),
               Contains("shear offset = 1 but axis 1 is not periodic") && Contains("axes 0 and 1"));
    CHECK(rebuild(0.0) == "no exception"); // no shear: no requirement
    box.periodic = {false, true};
    CHECK_THAT(rebuild(1.0), Contains("shear offset = 1 but axis 0 is not periodic"));
    box.defined = false;
    box.periodic = {false, false};
    CHECK_THAT(rebuild(1.0), Contains("axis 0 is not periodic"));
}
