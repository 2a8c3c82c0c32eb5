// validation/fclib: apgd on the frictional FCLib problems (validation/fclib/README.md). From
// r = 0 it must reach the tolerance 10⁻⁸ of the common stopping rule (solver.hpp) on the five
// problems where it can — including fclib-local_problem_test, where nsgs (grains' and
// Siconos') stalls near 3·10⁻⁴ — within a budget of about twice the iterations measured on
// this branch (docs/performance.md), so that a change that slows the fixed point on the de
// Saxcé term (apgd.hpp) down shows. The residual apgd reports is checked against the one nsgs
// would compute from the returned percussions (`residual`, an independent pass through the
// problem's own velocities).
#include "solvers/cd/apgd.hpp"
#include "solvers/cd/fclib_io.hpp"
#include "solvers/cd/sparse_problem.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>
#include <vector>

using namespace grains;
using namespace grains::cd;

namespace {

void check_apgd(const std::string& name, int budget) {
    const FclibProblem fc = read_fclib(std::filesystem::path(GRAINS_SOURCE_DIR) /
                                       "validation/fclib" / (name + ".hdf5"));
    REQUIRE(fc.dimension == 3);
    SparseProblem<3> problem(fc.contacts, fc.W, fc.q, fc.mu);
    std::vector<Vec<3>> r(fc.contacts, Vec<3>::Zero());
    SolverSettings settings;
    settings.tolerance = 1e-8;
    settings.max_iterations = budget;
    ApgdWorkspace<3> w;
    const SolverStats s = apgd<3>(problem, problem.contacts(), r, settings, w);
    const double check = residual<3>(problem, problem.contacts(), r).normalised;
    WARN(name << ": apgd " << s.iterations << " iterations to " << s.residual << " (budget "
              << budget << ")");
    CHECK(s.converged);
    CHECK(s.residual <= 1e-8);
    CHECK(check == Approx(s.residual).epsilon(1e-6));
}

} // namespace

TEST_CASE("fclib apgd: Box_Stacks to 1e-8", "[solvers][cd][fclib][apgd]") {
    check_apgd("Box_Stacks-i0122-82-5", 200);
}

TEST_CASE("fclib apgd: Capsules to 1e-8", "[solvers][cd][fclib][apgd]") {
    check_apgd("Capsules-i125-1213", 2000);
}

TEST_CASE("fclib apgd: Spheres to 1e-8", "[solvers][cd][fclib][apgd]") {
    check_apgd("Spheres-i099-356-679", 500);
}

TEST_CASE("fclib apgd: LMGC PerioBox to 1e-8", "[solvers][cd][fclib][apgd]") {
    check_apgd("LMGC_100_PR_PerioBox-i00361-60-03000", 200);
}

TEST_CASE("fclib apgd: local_problem_test to 1e-8, where nsgs stalls",
          "[solvers][cd][fclib][apgd]") {
    check_apgd("fclib-local_problem_test", 7000);
}
