// validation/cd/pile: the step problems of a settled pile of 1000 polydisperse disks (2D) or
// spheres (3D) in a box of walls, solved by nsgs and by apgd from the same state and the same
// warm start (a copy of the method; validation/cd/README.md).
//
// Frictionless (μ = 0), the forces of the step problem are unique: the normal part of its
// Delassus operator W̃ is positive definite (the dumped step of the 2D pile: 1686 contacts,
// λ_min = 6.6e-3, ‖W̃‖ = 8.7, of its normal part; a frictional pile has fewer contacts than a
// frictionless one needs to be rigid, so its normals are independent). For a strongly monotone
// complementarity problem the natural-map residual bounds the error, ‖r − r*‖ ≤ (1 + ‖W̃‖)/λ_min ‖ε‖
// (Pang 1986), and both solutions have ‖ε‖ ≤ τ max(‖q̃‖, ‖r‖, ‖U‖) = τ ‖r‖ here, so ‖r_nsgs −
// r_apgd‖/‖r‖ ≤ 2 τ (1 + ‖W̃‖)/λ_min = 3.0e-5 at τ = 1e-8: asserted; measured 2.2e-6. The 3D pile's
// step (2364 contacts, λ_min = 2.5e-2, ‖W̃‖ = 15.2): bound 1.27e-5, 1.3e-5 asserted, 5.4e-7
// measured.
#include "tests/solvers/cd/cd_validation_support.hpp"

#include <cmath>

using namespace grains;
using namespace grains::cd_validation;

namespace {

template <int D>
std::vector<Vec<D>> forces(const ContactDynamics<D>& cd, const State<D>& s) {
    FrameContacts<D> c;
    cd.contacts(s, c);
    return c.force;
}

struct Outcome {
    cd::SolverStats nsgs, apgd;
    double force_difference = 0.0; // ‖F_nsgs − F_apgd‖ / ‖F_nsgs‖
    int energy_rises = 0;
};

// `warm` steps by `warm_solver` from the settled state (the energy checked at each), then one
// more step by each solver from copies of the method and state.
template <int D>
Outcome compare(const std::vector<std::string>& overrides, int warm,
                cd::SolverKind warm_solver = cd::SolverKind::nsgs) {
    const Scene<D> scene =
        load<D>(D == 2 ? "pile/settled_2d.toml" : "pile/settled_3d.toml", overrides);
    ContactDynamics<D> cd(scene);
    State<D> s = scene.initial;
    cd.start(s);
    EnergyWatch<D> watch(scene, cd, s);
    cd.set_solver(warm_solver);
    for (int k = 0; k < warm; ++k) {
        watch.step();
    }
    cd.set_solver(cd::SolverKind::nsgs);
    ContactDynamics<D> other = cd;
    State<D> t = s;
    other.set_solver(cd::SolverKind::apgd);
    watch.step();
    step_once(other, t);
    Outcome o{cd.last_solve(), other.last_solve(), 0.0, watch.rises()};
    const std::vector<Vec<D>> a = forces(cd, s), b = forces(other, t);
    REQUIRE(a.size() == b.size());
    double d2 = 0.0, f2 = 0.0;
    for (std::size_t c = 0; c < a.size(); ++c) {
        d2 += (a[c] - b[c]).squaredNorm();
        f2 += a[c].squaredNorm();
    }
    o.force_difference = std::sqrt(d2 / f2);
    WARN(D << "D, " << overrides[0] << ", " << warm << " warm steps: nsgs " << o.nsgs.iterations
           << " sweeps to " << o.nsgs.residual << ", apgd " << o.apgd.iterations
           << " iterations to " << o.apgd.residual << "; force difference " << o.force_difference
           << "; energy rises " << o.energy_rises);
    return o;
}

template <int D>
void check_frictionless(int warm, double bound) {
    const Outcome o = compare<D>({"law.friction=0", "cd.max_iterations=50000"}, warm);
    CHECK(o.nsgs.converged);
    CHECK(o.apgd.converged);
    CHECK(o.force_difference < bound);
    CHECK(o.energy_rises == 0);
}

} // namespace

TEST_CASE("cd pile 2D: on a frictionless step nsgs and apgd reach 1e-8 with the same forces",
          "[solvers][cd][validation][pile]") {
    // One nsgs step first, so that both start from its percussions (a cd step's warm start):
    // from r = 0, apgd needs more than 5·10⁴ iterations (README).
    check_frictionless<2>(1, 3.0e-5);
}

TEST_CASE("cd pile 3D: on a frictionless step nsgs and apgd reach 1e-8 with the same forces",
          "[solvers][cd][validation][pile]") {
    check_frictionless<3>(1, 1.3e-5);
}

TEST_CASE("cd pile 2D: on a frictional step after 10 steps nsgs reaches 1e-8",
          "[.][long][solvers][cd][validation][pile]") {
    const Outcome o = compare<2>({"law.friction=0.3", "cd.max_iterations=50000"}, 10);
    CHECK(o.nsgs.converged);
    CHECK(o.energy_rises == 0);
}

TEST_CASE("cd pile 2D: on a frictional step after 10 steps apgd reaches 1e-8",
          "[.][long][solvers][cd][validation][pile]") {
    const Outcome o = compare<2>({"law.friction=0.3", "cd.max_iterations=50000"}, 10);
    CHECK(o.apgd.converged);
}

TEST_CASE("cd pile 2D: on a frictionless step from r = 0 nsgs reaches 1e-8",
          "[.][long][solvers][cd][validation][pile]") {
    const Outcome o = compare<2>({"law.friction=0", "cd.max_iterations=50000"}, 0);
    CHECK(o.nsgs.converged);
}

TEST_CASE("cd pile 2D: on a frictionless step from r = 0 apgd reaches 1e-8",
          "[.][long][solvers][cd][validation][pile]") {
    const Outcome o = compare<2>({"law.friction=0", "cd.max_iterations=50000"}, 0);
    CHECK(o.apgd.converged);
}

// The first frictional step of the settled pile from r = 0, by apgd alone: nsgs leaves 2.3e-6
// after 2·10⁴ sweeps there in 2D (README), apgd's fixed point on the de Saxcé term reaches 1e-8
// (≈ 4·10³ iterations in 2D, 5·10³ in 3D, 1–5 s: long tests).
template <int D>
cd::SolverStats frictional_cold_apgd(int most_iterations) {
    const Scene<D> scene =
        load<D>(D == 2 ? "pile/settled_2d.toml" : "pile/settled_3d.toml",
                {"law.friction=0.3", "cd.max_iterations=" + std::to_string(most_iterations)});
    ContactDynamics<D> cd(scene);
    cd.set_solver(cd::SolverKind::apgd);
    State<D> s = scene.initial;
    cd.start(s);
    EnergyWatch<D> watch(scene, cd, s);
    watch.step();
    WARN(D << "D, μ = 0.3, from r = 0: apgd " << cd.last_solve().iterations << " iterations to "
           << cd.last_solve().residual << ", energy rises " << watch.rises());
    CHECK(watch.rises() == 0);
    return cd.last_solve();
}

TEST_CASE("cd pile 2D: on a frictional step from r = 0 apgd reaches 1e-8",
          "[.][long][solvers][cd][validation][pile]") {
    CHECK(frictional_cold_apgd<2>(10000).converged);
}

TEST_CASE("cd pile 3D: on a frictional step from r = 0 apgd reaches 1e-8",
          "[.][long][solvers][cd][validation][pile]") {
    CHECK(frictional_cold_apgd<3>(10000).converged);
}

// The 3D pile's first frictional steps are too hard for a cold nsgs (1.0e-4 after 3000 sweeps,
// README), so the 10 warm steps are apgd's; then both solvers on the same step.
TEST_CASE("cd pile 3D: on a frictional step after 10 steps nsgs and apgd reach 1e-8",
          "[.][long][solvers][cd][validation][pile]") {
    const Outcome o =
        compare<3>({"law.friction=0.3", "cd.max_iterations=50000"}, 10, cd::SolverKind::apgd);
    CHECK(o.nsgs.converged);
    CHECK(o.apgd.converged);
    CHECK(o.energy_rises == 0);
}
