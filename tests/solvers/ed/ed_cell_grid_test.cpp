// ed's cell grid: every pair closer than the cutoff lies in a stencil cell with the right shift,
// faces bound the cells, moves across faces wrap periods.
#include "solvers/ed/ed_cell_grid.hpp"

#include <catch2/catch.hpp>

#include <random>
#include <set>
#include <tuple>

using namespace grains;
using namespace grains::ed;

namespace {

template <int D>
void check_stencils(const Box<D>& box, double cutoff, std::size_t n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<Vec<D>> x(n);
    for (Vec<D>& p : x) {
        for (int a = 0; a < D; ++a) {
            std::uniform_real_distribution<double> u(box.lower[a], box.upper[a]);
            // On non-periodic axes some grains lie outside the box: edge cells hold them.
            p[a] = box.periodic[a] ? u(rng) : 1.2 * u(rng);
        }
    }
    CellGrid<D> grid;
    grid.set_up(box, x, cutoff);
    for (std::uint32_t i = 0; i < n; ++i) {
        grid.insert(i, grid.cell_of_point(x[i]));
    }
    const Vec<D> L = box.length();
    // Brute force: every (i, j, s), s ∈ {−1, 0, 1}^D on periodic axes, closer than the cutoff.
    std::set<std::tuple<std::uint32_t, std::uint32_t, int>> expected, found;
    for (std::uint32_t i = 0; i < n; ++i) {
        for (std::uint32_t j = 0; j < n; ++j) {
            for (int code = 0; code < shift_codes<D>; ++code) {
                const auto s = shift_of_code<D>(code);
                bool allowed = true;
                Vec<D> l = x[j] - x[i];
                for (int a = 0; a < D; ++a) {
                    allowed = allowed && (box.periodic[a] || s[a] == 0);
                    l[a] += s[a] * L[a];
                }
                if (allowed && (i != j || code != shift_codes<D> / 2) && l.norm() < cutoff) {
                    expected.insert({i, j, code});
                }
            }
        }
    }
    std::array<typename CellGrid<D>::Neighbour, 27> stencil;
    for (std::uint32_t i = 0; i < n; ++i) {
        const int cells = grid.stencil(grid.cell(i), stencil);
        for (int c = 0; c < cells; ++c) {
            for (std::uint32_t j = grid.first(stencil[c].cell); j != CellGrid<D>::empty;
                 j = grid.next(j)) {
                Vec<D> l = x[j] - x[i];
                const auto s = shift_of_code<D>(stencil[c].shift);
                for (int a = 0; a < D; ++a) {
                    l[a] += s[a] * L[a];
                }
                if ((i != j || stencil[c].shift != shift_codes<D> / 2) && l.norm() < cutoff) {
                    // Each (i, j, s) is met once.
                    CHECK(found.insert({i, j, stencil[c].shift}).second);
                }
            }
        }
    }
    CHECK(found == expected);
    CHECK(expected.size() > n / 2);
}

} // namespace

TEST_CASE("cell stencils meet every pair closer than the cutoff, with its image",
          "[solvers][ed][cells]") {
    SECTION("3D, periodic, many cells") {
        Box<3> box;
        box.defined = true;
        box.lower = Vec<3>(0, 0, 0);
        box.upper = Vec<3>(6, 5, 7);
        box.periodic = {true, true, true};
        check_stencils<3>(box, 1.0, 400, 1);
    }
    SECTION("3D, one and two cells on periodic axes (two images of one grain)") {
        Box<3> box;
        box.defined = true;
        box.lower = Vec<3>(0, 0, 0);
        box.upper = Vec<3>(1.5, 2.5, 6);
        box.periodic = {true, true, true};
        check_stencils<3>(box, 1.2, 60, 2);
    }
    SECTION("2D, periodic along x only, grains outside the box along y") {
        Box<2> box;
        box.defined = true;
        box.lower = Vec<2>(-3, -2);
        box.upper = Vec<2>(4, 5);
        box.periodic = {true, false};
        check_stencils<2>(box, 0.9, 300, 3);
    }
}

TEST_CASE("cell faces and moves across them", "[solvers][ed][cells]") {
    Box<2> box;
    box.defined = true;
    box.lower = Vec<2>(0, 0);
    box.upper = Vec<2>(10, 10);
    box.periodic = {true, false};
    CellGrid<2> grid;
    // Ten grains: the cap of 8 cells a grain leaves the 4 × 4 cells alone.
    std::vector<Vec<2>> x(10, Vec<2>(9.5, 0.5));
    grid.set_up(box, x, 2.0);
    grid.insert(0, grid.cell_of_point(x[0]));
    REQUIRE(grid.cells_per_axis()[0] == 4); // 10 / 2.0000002 → 4 cells of 2.5
    CHECK(grid.upper_face(grid.cell(0), 0) == 10.0);
    CHECK(grid.lower_face(grid.cell(0), 0) == 7.5);
    CHECK(grid.lower_face(grid.cell(0), 1) == -std::numeric_limits<double>::infinity());
    CHECK(grid.upper_face(grid.cell(0), 1) == 2.5);
    // Through the upper face of the box along x: cell 0, one period crossed.
    CHECK(grid.move_across(0, 0, true) == 1);
    CHECK(grid.lower_face(grid.cell(0), 0) == 0.0);
    CHECK(grid.move_across(0, 0, false) == -1);
    CHECK(grid.upper_face(grid.cell(0), 0) == 10.0);
    // Up through y into the top cell, whose upper face is at infinity.
    for (int k = 0; k < 3; ++k) {
        CHECK(grid.move_across(0, 1, true) == 0);
    }
    CHECK(grid.upper_face(grid.cell(0), 1) == std::numeric_limits<double>::infinity());
    CHECK(grid.first(grid.cell(0)) == 0);
}
