// The one-contact Signorini–Coulomb solvers against the law itself.
#include "solvers/cd/coulomb_local.hpp"

#include <catch2/catch.hpp>

#include <random>

using namespace grains;
using namespace grains::cd;

namespace {

// The Delassus block of one contact between two random grains: W = Σ_b (1/m_b I + [a_b]×ᵀ
// [a_b]×/I_b) in a random local frame — symmetric positive definite, with the rotational
// coupling between normal and tangential components that makes sliding non-trivial.
Block<3> random_delassus_3d(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.2, 2.0);
    std::normal_distribution<double> g;
    Block<3> W = Block<3>::Zero();
    for (int b = 0; b < 2; ++b) {
        const Vec<3> arm = Vec<3>(g(rng), g(rng), g(rng)).normalized() * u(rng);
        Block<3> cross;
        cross << 0, -arm.z(), arm.y(), arm.z(), 0, -arm.x(), -arm.y(), arm.x(), 0;
        W += Block<3>::Identity() / u(rng) + cross.transpose() * cross / u(rng);
    }
    return W;
}

Block<2> random_delassus_2d(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.2, 2.0);
    std::normal_distribution<double> g;
    Block<2> W = Block<2>::Zero();
    for (int b = 0; b < 2; ++b) {
        const Vec<2> arm = Vec<2>(g(rng), g(rng)).normalized() * u(rng);
        const Vec<2> perp(-arm.y(), arm.x());
        W += Block<2>::Identity() / u(rng) + perp * perp.transpose() / u(rng);
    }
    return W;
}

template <int D>
double relative_residual(const Block<D>& W, const Vec<D>& q, double mu, const Vec<D>& r) {
    const Vec<D> u = W * r + q;
    return std::sqrt(natural_map_residual2<D>(r, u, mu)) / std::max({q.norm(), r.norm(), u.norm()});
}

} // namespace

TEST_CASE("projection onto the Coulomb cone", "[solvers][cd][local]") {
    CHECK(project_on_cone<3>(Vec<3>(1, 0.1, 0.1), 0.5) == Vec<3>(1, 0.1, 0.1));
    CHECK(project_on_cone<3>(Vec<3>(-1, 0.1, 0.0), 0.5) == Vec<3>::Zero());
    const Vec<3> p = project_on_cone<3>(Vec<3>(1, 2, 0), 0.5);
    CHECK(p[1] == Approx(0.5 * p[0]));                                // on the boundary
    CHECK((Vec<3>(1, 2, 0) - p).dot(p) == Approx(0.0).margin(1e-15)); // orthogonal projection
    CHECK(project_on_cone<2>(Vec<2>(2, -3), 0.0) == Vec<2>(2, 0));
}

TEST_CASE("the residual vanishes on each branch of the law", "[solvers][cd][local]") {
    // Separation, sticking, sliding.
    CHECK(natural_map_residual2<3>(Vec<3>::Zero(), Vec<3>(1, 0.3, 0), 0.5) == 0.0);
    CHECK(natural_map_residual2<3>(Vec<3>(1, 0.2, 0), Vec<3>::Zero(), 0.5) == 0.0);
    CHECK(natural_map_residual2<3>(Vec<3>(1, -0.5, 0), Vec<3>(0, 2, 0), 0.5) ==
          Approx(0.0).margin(1e-30));
    // A sliding force along the velocity violates the law.
    CHECK(natural_map_residual2<3>(Vec<3>(1, 0.5, 0), Vec<3>(0, 2, 0), 0.5) > 0.1);
}

TEST_CASE("2D local solver: exact on random contacts in every regime", "[solvers][cd][local]") {
    std::mt19937_64 rng(1);
    std::normal_distribution<double> g;
    int regimes[3] = {0, 0, 0};
    for (int trial = 0; trial < 5000; ++trial) {
        const Block<2> W = random_delassus_2d(rng);
        const Vec<2> q(g(rng), 3 * g(rng));
        const double mu = trial % 10 == 0 ? 0.0 : std::abs(g(rng));
        Vec<2> r = Vec<2>::Zero();
        const LocalOutcome o = solve_local(W, q, mu, r);
        INFO("trial " << trial);
        CHECK(o.converged);
        CHECK(relative_residual<2>(W, q, mu, r) < 1e-13);
        const Vec<2> u = W * r + q;
        regimes[r[0] == 0.0 ? 0 : (u.norm() < 1e-12 * q.norm() ? 1 : 2)]++;
    }
    // Every branch was exercised (at least 5 % of the draws each).
    CHECK(regimes[0] > 250);
    CHECK(regimes[1] > 250);
    CHECK(regimes[2] > 250);
}

TEST_CASE("3D local solver: converges on random contacts in every regime", "[solvers][cd][local]") {
    std::mt19937_64 rng(2);
    std::normal_distribution<double> g;
    int sliding = 0;
    for (int trial = 0; trial < 5000; ++trial) {
        const Block<3> W = random_delassus_3d(rng);
        const Vec<3> q(g(rng), 3 * g(rng), 3 * g(rng));
        const double mu = trial % 10 == 0 ? 0.0 : std::abs(g(rng));
        Vec<3> r = trial % 2 ? Vec<3>::Zero() : Vec<3>(std::abs(g(rng)), g(rng), g(rng));
        const LocalOutcome o = solve_local(W, q, mu, r);
        INFO("trial " << trial << " iterations " << o.iterations);
        CHECK(o.converged);
        CHECK(relative_residual<3>(W, q, mu, r) < 1e-13);
        const Vec<3> u = W * r + q;
        sliding += r[0] > 0.0 && u.tail<2>().norm() > 1e-9;
    }
    CHECK(sliding > 1000);
}

TEST_CASE("a frictionless contact takes the normal solution", "[solvers][cd][local]") {
    Block<3> W;
    W << 2, 0.3, 0, 0.3, 1, 0, 0, 0, 1;
    Vec<3> r = Vec<3>::Zero();
    solve_local(W, Vec<3>(-1, 5, 0), 0.0, r);
    CHECK(r == Vec<3>(0.5, 0, 0));
}
