// validation/cd/cradle: a Newton's cradle of 6 equal grains (validation/cd/README.md), for the
// impact law of a chain and for the stopping rule on problems whose data are round-off.
//
// The impact. Grain 0 (speed 1) reaches the chain 1–5, at rest with its contacts closed. The
// step that activates the contact 0–1 has all five contacts active; with e_N = 1, Newton's law
// U_N = (u⁺_N + u⁻_N)/2 ≥ 0 ⊥ r_N ≥ 0 and the momentum kept, the solution is u⁺ = 1 at 0–1
// (u⁻ = −1) and u⁺ = 0 in the chain (u⁻ = 0, all loaded): v₀ = −2/3 and the chain 1/3 as one
// block — the kinetic energy ½ is kept. The normal Delassus block of the chain is tridiagonal
// and positive definite, so these velocities are unique, and nsgs and apgd meet them to the
// solver tolerance τ: at loaded contacts inside the cone the natural map is Û, so
// ‖U‖ ≤ τ max(‖q̃‖, ‖r‖, ‖U‖), and ‖r − r*‖ ≤ ‖U‖/λ_min(W̃_N) with U* = 0. Here W̃_N = T/(2m)
// (S = 1/2; T tridiagonal, 2 and −1, of order 5: λ_min(T) = 2 − 2 cos(π/6) = 0.268), m = π/4
// (2D) or π/6 (3D), ‖q̃‖ = 1 and ‖r*‖ = m √55/3; a grain's velocity changes by at most
// √2 ‖r − r*‖/m. So the velocity error is below 20.5 τ (2D) and 13.7 τ (3D): asserted 21 τ.
//
// After the impact the chain moves on as one block: its four contacts touch at zero relative
// velocity and carry no load, and the warm start (the impact's percussions, ≈ 1) must be
// driven to zero. With the residual normalised by max(‖q̃‖, ‖r‖, ‖U‖) this step ran nsgs to
// max_iterations (10⁴ sweeps, residual 6e-8). With Siconos'
// rule alone (absolute residual once that scale is below DBL_EPSILON, solver.hpp) it does too:
// the chain's relative velocities are not round-off but the impact's solver error, 10⁻¹⁰, so
// the scale is 10⁻¹⁰ while U, a difference of body velocities of size 1/3, is known to
// 10⁻¹⁷ only — τ s is out of reach. With the round-off floor of solver.hpp (‖ε‖ ≤ 16 ε_mach ‖ū‖)
// every step converges. Asserted: at most 130 sweeps for nsgs — Gauss–Seidel on the chain's
// tridiagonal block contracts by cos²(π/6) = 0.75 per sweep (Young's theorem), and from
// ‖r‖ ≈ 1 to the floor (≈ 10⁻¹⁵) that is ln(10⁻¹⁵)/ln(0.75) = 120 sweeps; measured 76 — and
// 200 iterations for apgd (measured 10 in 2D, 39 in 3D).
//
// Energy. e_N = 1 keeps it exactly in the exact solution; a solution to τ moves the velocities
// by at most 21 τ (above), so the energy by at most Σ m |v| 21 τ ≤ 6 m · 21 τ, which is 42 τ of
// the EnergyWatch scale (6 × ½ m v₀²): asserted as the largest rise (measured: 0 for nsgs,
// apgd's impact step below 10⁻¹⁰ of the scale).
#include "tests/solvers/cd/cd_validation_support.hpp"

#include <cmath>

using namespace grains;
using namespace grains::cd_validation;

namespace {

struct Cradle {
    double impact_error = 0.0; // of the velocities after the impact step, over the 6 grains
    int worst_iterations = 0;  // of the steps after the impact
    bool all_converged = true;
    double largest_energy_rise = 0.0; // relative to the EnergyWatch scale
};

template <int D>
Cradle run_cradle(cd::SolverKind kind) {
    const Scene<D> scene = load<D>(D == 2 ? "cradle/cradle_2d.toml" : "cradle/cradle_3d.toml");
    ContactDynamics<D> cd(scene);
    cd.set_solver(kind);
    State<D> s = scene.initial;
    cd.start(s);
    EnergyWatch<D> watch(scene, cd, s);
    Cradle out;
    const Vec<D> v0 = s.velocity[0];
    while (s.velocity[0] == v0 && s.time < scene.duration) {
        watch.step();
        out.all_converged = out.all_converged && cd.last_solve().converged;
    }
    REQUIRE(s.velocity[0] != v0);
    for (std::size_t i = 0; i < s.size(); ++i) {
        Vec<D> expected = Vec<D>::Zero();
        expected[0] = i == 0 ? -2.0 / 3.0 : 1.0 / 3.0;
        out.impact_error = std::max(out.impact_error, (s.velocity[i] - expected).norm());
    }
    while (s.time < scene.duration - 0.5 * cd.timestep()) {
        watch.step();
        out.worst_iterations = std::max(out.worst_iterations, cd.last_solve().iterations);
        out.all_converged = out.all_converged && cd.last_solve().converged;
    }
    out.largest_energy_rise = watch.largest_rise();
    WARN(D << "D cradle, " << (kind == cd::SolverKind::nsgs ? "nsgs" : "apgd")
           << ": impact velocity error " << out.impact_error << ", at most " << out.worst_iterations
           << " iterations per step after it");
    return out;
}

template <int D>
void check_cradle(cd::SolverKind kind, int most_iterations) {
    const Cradle c = run_cradle<D>(kind);
    CHECK(c.impact_error <= 21.0 * 1e-10); // the scene's tolerance τ = 1e-10
    CHECK(c.all_converged);
    CHECK(c.worst_iterations <= most_iterations);
    CHECK(c.largest_energy_rise <= 42.0 * 1e-10);
}

} // namespace

TEST_CASE("cd cradle 2D: exact impact; the touching chain converges in a few sweeps",
          "[solvers][cd][validation][cradle]") {
    check_cradle<2>(cd::SolverKind::nsgs, 130);
    check_cradle<2>(cd::SolverKind::apgd, 200);
}

TEST_CASE("cd cradle 3D: exact impact; the touching chain converges in a few sweeps",
          "[solvers][cd][validation][cradle]") {
    check_cradle<3>(cd::SolverKind::nsgs, 130);
    check_cradle<3>(cd::SolverKind::apgd, 200);
}
