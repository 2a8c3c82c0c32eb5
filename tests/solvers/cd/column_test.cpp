// validation/cd/column: a column of k grains at rest on a wall under gravity (validation/cd/
// README.md). The contact below the j-th grain from the top carries exactly j m g, upwards on
// the upper body: the unique solution (the Delassus operator of a chain is positive definite,
// so the percussions are unique, and the tangential ones vanish by symmetry).
//
// Tolerances. The solver stops at the normalised natural-map residual τ = 1e-10. At closed
// contacts well inside the cone the natural map is Û itself, so ‖U‖ ≤ τ · max(‖q̃‖, ‖r‖, ‖U‖),
// and with U* = 0 at the solution, ‖r − r*‖ ≤ ‖U‖/λ_min(W̃). Only the normal part is loaded (no
// tangential free velocity, and the lever arms are along the normals, so W̃ has no normal–
// tangential coupling and r_T stays exactly 0): W̃_N = (1/((1 + e_N) m)) T with T the
// tridiagonal matrix of the chain on a wall (diagonal 1 for the wall contact, 2 otherwise, −1
// off the diagonal), λ_min(T) = 0.0223 for k = 10. The test computes that bound,
// τ max(‖q̃‖, ‖r*‖) / λ_min(W̃_N) — 1.03e-7 m g Δt in 2D, 6.9e-8 m g Δt in 3D — and asserts the
// 2-norm over the contacts of the force errors, times Δt, below it. Measured: 8.5e-8 and
// 5.6e-8 m g after the cold first step (776 and 793 sweeps: Gauss–Seidel leaves the error along
// the chain's slowest mode, where the bound is nearly reached), the same at every later step
// (the warm start keeps the solution, which already meets the tolerance).
//
// Drift: the grains move by Δt |v| per step with |v| ≤ ‖U‖(1 + e_N) ≤ (1 + e_N) τ ‖r*‖ ≈ 2.3e-12
// (2D, ‖r*‖ = 19.6 m g Δt), so by at most 10⁴ Δt · 2.3e-12 = 2.3e-11 d over 10⁴ steps; asserted
// 3e-11 d, measured 2.0e-14 d (2D) and 1.3e-14 d (3D).
#include "tests/solvers/cd/cd_validation_support.hpp"

#include <Eigen/Eigenvalues>

#include <cmath>
#include <utility>

using namespace grains;
using namespace grains::cd_validation;

namespace {

// 2-norm over the contacts of the error of the forces on the upper bodies against j m g ŷ,
// and the largest tangential force.
template <int D>
std::pair<double, double> load_error(const Scene<D>& scene, const ContactDynamics<D>& cd,
                                     const State<D>& s) {
    FrameContacts<D> contacts;
    cd.contacts(s, contacts);
    const std::size_t k = s.size();
    REQUIRE(contacts.size() == k); // k − 1 grain pairs and the wall
    const double weight = scene.grains.mass[0] * -scene.gravity[1];
    double e2 = 0.0, tangential = 0.0;
    for (std::size_t c = 0; c < contacts.size(); ++c) {
        // The body above: grain j for a pair (i, j = i + 1), grain i for the wall below it.
        const bool wall = contacts.j[c] >= k;
        const std::size_t above = wall ? contacts.i[c] : contacts.j[c];
        const Vec<D> on_above = wall ? Vec<D>(-contacts.force[c]) : contacts.force[c];
        Vec<D> up = Vec<D>::Zero();
        up[1] = static_cast<double>(k - above) * weight;
        e2 += (on_above - up).squaredNorm();
        Vec<D> t = on_above;
        t[1] = 0.0;
        tangential = std::max(tangential, t.norm());
    }
    return {std::sqrt(e2), tangential};
}

// τ max(‖q̃‖, ‖r*‖) / λ_min(W̃_N): the bound on ‖r − r*‖ (top of the file).
template <int D>
double percussion_bound(const Scene<D>& scene, double dt) {
    const int k = static_cast<int>(scene.grain_count());
    const double m = scene.grains.mass[0], g = -scene.gravity[1], e = scene.law.restitution;
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
    for (int c = 0; c < k; ++c) {
        T(c, c) = c == 0 ? 1.0 : 2.0;
        if (c + 1 < k) {
            T(c, c + 1) = T(c + 1, c) = -1.0;
        }
    }
    const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T).eigenvalues()[0];
    double r2 = 0.0;
    for (int j = 1; j <= k; ++j) {
        r2 += std::pow(j * m * g * dt, 2);
    }
    const double q = g * dt / (1.0 + e);
    return scene.cd.tolerance * std::max(q, std::sqrt(r2)) / (lambda / ((1.0 + e) * m));
}

template <int D>
void check_column() {
    const Scene<D> scene = load<D>(D == 2 ? "column/column_2d.toml" : "column/column_3d.toml");
    ContactDynamics<D> cd(scene);
    State<D> s = scene.initial;
    cd.start(s);
    EnergyWatch<D> watch(scene, cd, s);
    watch.step();
    const double dt = cd.timestep();
    const double bound = percussion_bound(scene, dt) / dt;
    const auto [first, first_tangential] = load_error(scene, cd, s);
    const int first_sweeps = cd.last_solve().iterations;
    double worst = first, tangential = first_tangential, drift = 0.0;
    int most_sweeps = 0;
    for (int step = 2; step <= 10000; ++step) {
        watch.step();
        if (step % 100 == 0) {
            const auto [error, t] = load_error(scene, cd, s);
            worst = std::max(worst, error);
            tangential = std::max(tangential, t);
        }
        most_sweeps = std::max(most_sweeps, cd.last_solve().iterations);
        for (std::size_t i = 0; i < s.size(); ++i) {
            drift = std::max(drift, (s.position[i] - scene.initial.position[i]).norm());
        }
    }
    const double weight = scene.grains.mass[0] * -scene.gravity[1];
    INFO(D << "D: force error " << first / weight << " m g after the first step (" << first_sweeps
           << " sweeps), " << worst / weight << " m g over 10^4 steps (at most " << most_sweeps
           << " sweeps after the first), bound " << bound / weight << " m g; drift " << drift);
    CHECK(cd.last_solve().converged);
    CHECK(worst <= bound);
    CHECK(tangential == 0.0);
    CHECK(drift <= 3e-11);
    CHECK(watch.rises() == 0);
}

} // namespace

TEST_CASE("cd column: contact loads j m g from the top, no drift over 10^4 steps",
          "[solvers][cd][validation]") {
    check_column<2>();
    check_column<3>();
}
