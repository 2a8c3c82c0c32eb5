// validation/fclib: the six public FCLib problems, solved by nsgs as the reference sweep counts of
// validation/fclib/README.md were obtained (Alart–Curnier local Newton, contacts in file order,
// cold start, residual every sweep). The counts are those of Siconos' NSGS with the same local
// solver; an nsgs that needs a different count does not compute the same iterates (another
// sweep order, local solver, residual or scaling), so the counts are asserted exactly.
//
// Each tolerance continues from the previous one's iterate: nsgs on an explicit W keeps its
// state in r, so that a run to 10⁻⁴ then on to 10⁻⁶ makes the same sweeps as one run to 10⁻⁶,
// and each file costs its deepest run only.
#include "solvers/cd/fclib_io.hpp"
#include "solvers/cd/solver.hpp"
#include "solvers/cd/sparse_problem.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

using namespace grains;
using namespace grains::cd;

namespace {

std::filesystem::path fclib_file(const std::string& name) {
    return std::filesystem::path(GRAINS_SOURCE_DIR) / "validation/fclib" / (name + ".hdf5");
}

struct Target {
    double tolerance;
    int sweeps; // cumulative from the cold start
};

// Solves the file to each target in turn, asserting the cumulative sweep count; then, if
// `stall_sweeps` > 0, goes on to that many sweeps in all at `stall_tolerance` and asserts that
// the residual has not reached it but stays within a factor 10 above it.
void check_file(const std::string& name, std::size_t contacts, const std::vector<Target>& targets,
                double stall_tolerance = 0.0, int stall_sweeps = 0) {
    const FclibProblem fc = read_fclib(fclib_file(name));
    REQUIRE(fc.dimension == 3);
    REQUIRE(fc.contacts == contacts);
    SparseProblem<3> problem(fc.contacts, fc.W, fc.q, fc.mu);
    std::vector<Vec<3>> r(fc.contacts, Vec<3>::Zero());
    SolverSettings settings;
    int done = 0;
    for (const Target& t : targets) {
        settings.tolerance = t.tolerance;
        settings.max_iterations = t.sweeps - done + 100;
        const SolverStats s = nsgs<3>(problem, problem.contacts(), r, settings);
        done += s.iterations;
        INFO(name << " to " << t.tolerance << ": " << done << " sweeps (reference " << t.sweeps
                  << "), residual " << s.residual);
        REQUIRE(s.converged);
        CHECK(s.residual <= t.tolerance);
        CHECK(done == t.sweeps);
    }
    if (stall_sweeps > 0) {
        settings.tolerance = stall_tolerance;
        settings.max_iterations = stall_sweeps - done;
        const SolverStats s = nsgs<3>(problem, problem.contacts(), r, settings);
        INFO(name << ": residual " << s.residual << " after " << stall_sweeps << " sweeps");
        CHECK(!s.converged);
        CHECK(s.residual > stall_tolerance);
        CHECK(s.residual < 10.0 * stall_tolerance);
    }
}

} // namespace

TEST_CASE("fclib Box_Stacks: nsgs sweeps as the reference", "[solvers][cd][fclib][validation]") {
    check_file("Box_Stacks-i0122-82-5", 82, {{1e-4, 13}, {1e-6, 22}, {1e-8, 32}});
}

TEST_CASE("fclib Capsules: nsgs sweeps as the reference", "[solvers][cd][fclib][validation]") {
    check_file("Capsules-i125-1213", 286, {{1e-4, 12}, {1e-6, 1240}, {1e-8, 2302}});
}

TEST_CASE("fclib Spheres: nsgs sweeps as the reference", "[solvers][cd][fclib][validation]") {
    check_file("Spheres-i099-356-679", 356, {{1e-4, 93}, {1e-6, 161}, {1e-8, 229}});
}

TEST_CASE("fclib LMGC PerioBox: nsgs sweeps as the reference", "[solvers][cd][fclib][validation]") {
    check_file("LMGC_100_PR_PerioBox-i00361-60-03000", 60, {{1e-4, 1}, {1e-6, 3}, {1e-8, 34}});
}

TEST_CASE("fclib spheres-in-a-box: 1e-4 as the reference then stalls near 1e-5",
          "[solvers][cd][fclib][validation]") {
    // Reference: stalls near 10⁻⁵; after 2000 sweeps the residual is 1.0e-5.
    check_file("spheres-in-a-box-98-i10000-256-10", 256, {{1e-4, 754}}, 1e-6, 2000);
}

TEST_CASE("fclib local_problem_test: stalls near 3e-4", "[solvers][cd][fclib][validation]") {
    // Reference: stalls near 3·10⁻⁴; after 2000 sweeps the residual is 3.8e-4.
    check_file("fclib-local_problem_test", 48, {}, 1e-4, 2000);
}
