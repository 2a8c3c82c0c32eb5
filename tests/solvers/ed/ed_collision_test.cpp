// Validation case 4 (validation/ed/README.md): binary rough collisions against two independent
// references — the closed form of Luding et al. (PRE 58, 3416, 1998, tangential restitution β),
// and the impulse solved from the collision laws with the Delassus operator built column by
// column from Newton–Euler — in both branches, 2D and 3D, unequal grains, with spins; and the
// conservation laws.
#include "solvers/ed/ed_collision.hpp"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <random>

using namespace grains;
using namespace grains::ed;

namespace {

template <int D>
struct Grain {
    Vec<D> x, v;
    Spin<D> w;
    double m, I, R;
};

template <int D>
ImpactBody<D> body(const Grain<D>& g, bool infinite = false) {
    return {g.v, g.w, infinite ? 0.0 : 1.0 / g.m, infinite ? 0.0 : 1.0 / g.I, g.R};
}

// Contact-point velocity of j relative to i, written out again (not the library's helper).
template <int D>
Vec<D> slip(const Grain<D>& i, const Grain<D>& j, const Vec<D>& n) {
    if constexpr (D == 2) {
        // ω × r in the plane: ω (−r_y, r_x); contact points at +R_i n on i, −R_j n on j.
        const Vec<2> ri = i.R * n, rj = -j.R * n;
        return (j.v + j.w * Vec<2>(-rj.y(), rj.x())) - (i.v + i.w * Vec<2>(-ri.y(), ri.x()));
    } else {
        return (j.v + j.w.cross(-j.R * n)) - (i.v + i.w.cross(i.R * n));
    }
}

// Newton–Euler: impulse P on j at its contact point, −P on i at its own.
template <int D>
void push(Grain<D>& i, Grain<D>& j, const Vec<D>& n, const Vec<D>& P, bool j_infinite) {
    i.v -= P / i.m;
    if constexpr (D == 2) {
        i.w += (i.R * n.x() * -P.y() - i.R * n.y() * -P.x()) / i.I;
    } else {
        i.w += (i.R * n).cross(-P) / i.I;
    }
    if (!j_infinite) {
        j.v += P / j.m;
        if constexpr (D == 2) {
            j.w += (-j.R * n.x() * P.y() + j.R * n.y() * P.x()) / j.I;
        } else {
            j.w += (-j.R * n).cross(P) / j.I;
        }
    }
}

template <int D>
Grain<D> random_grain(std::mt19937_64& rng, double mass, double radius) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Grain<D> g;
    g.x = Vec<D>::Zero();
    for (int a = 0; a < D; ++a) {
        g.v[a] = u(rng);
    }
    if constexpr (D == 2) {
        g.w = 3.0 * u(rng);
        g.I = mass * 4 * radius * radius / 8;
    } else {
        g.w = Vec<3>(u(rng), u(rng), u(rng)) * 3.0;
        g.I = mass * 4 * radius * radius / 10;
    }
    g.m = mass;
    g.R = radius;
    return g;
}

template <int D>
double energy(const Grain<D>& g) {
    return 0.5 * g.m * g.v.squaredNorm() + 0.5 * g.I * squared_norm(g.w);
}

template <int D>
void check_branches(bool wall) {
    std::mt19937_64 rng(D * 100 + wall);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int sticking = 0, sliding = 0;
    for (int trial = 0; trial < 400; ++trial) {
        Grain<D> gi = random_grain<D>(rng, 1.0 + 0.7 * u(rng), 0.5 + 0.2 * u(rng));
        Grain<D> gj = random_grain<D>(rng, 2.0 + 0.7 * u(rng), 0.8 + 0.3 * u(rng));
        if (wall) {
            gj.R = 0.0;
            gj.w = zero_spin<D>();
        }
        Vec<D> n;
        for (int a = 0; a < D; ++a) {
            n[a] = u(rng);
        }
        n.normalize();
        gj.x = gi.x + (gi.R + gj.R) * n;
        // Approaching: make sure g·n < 0.
        const double gn0 = slip<D>(gi, gj, n).dot(n);
        if (gn0 >= 0.0) {
            gj.v -= (gn0 + 0.3) * n;
        }
        const ImpactLaw law{0.3 + 0.6 * std::abs(u(rng)), u(rng), 0.05 + 0.6 * std::abs(u(rng))};

        const Vec<D> g = slip<D>(gi, gj, n);
        const double gn = g.dot(n);
        const Vec<D> gt = g - gn * n;
        const Impact<D> impact = collision_impulse<D>(n, gn, body(gi), body(gj, wall), law);

        // Reference 1: Luding's closed form with β.
        const double inv_m_star = 1 / gi.m + (wall ? 0 : 1 / gj.m);
        const double m_star = 1 / inv_m_star;
        const double inv_m_t = inv_m_star + gi.R * gi.R / gi.I + (wall ? 0.0 : gj.R * gj.R / gj.I);
        const double m_t = 1 / inv_m_t;
        const double beta_slide =
            -1 + law.friction * (1 + law.restitution) * (m_star / m_t) * std::abs(gn) / gt.norm();
        const double beta = std::min(law.tangential_restitution, beta_slide);
        const Vec<D> P_luding = -(1 + law.restitution) * m_star * gn * n - (1 + beta) * m_t * gt;
        CHECK((impact.impulse - P_luding).norm() < 1e-12 * P_luding.norm());
        CHECK(impact.sliding == (beta_slide < law.tangential_restitution));
        (impact.sliding ? sliding : sticking)++;

        // Reference 2: the Delassus operator W (g' = g + W P) from unit impulses.
        Eigen::Matrix<double, D, D> W;
        for (int k = 0; k < D; ++k) {
            Grain<D> a = gi, b = gj;
            push<D>(a, b, n, Vec<D>::Unit(k), wall);
            W.col(k) = slip<D>(a, b, n) - g;
        }
        Vec<D> P_solved;
        if (!impact.sliding) {
            // g' = −e_N g_n n − e_T g_t.
            const Vec<D> target = -law.restitution * gn * n - law.tangential_restitution * gt;
            P_solved = W.fullPivLu().solve(target - g);
        } else {
            // P = p_n (n − μ t̂), with n·g' = −e_N g_n.
            const Vec<D> dir = n - law.friction * gt.normalized();
            const double pn = -(1 + law.restitution) * gn / n.dot(W * dir);
            P_solved = pn * dir;
            // Sliding is consistent: the tangential slip does not reverse beyond −e_T g_t.
            const Vec<D> gp = g + W * P_solved;
            CHECK((gp - gp.dot(n) * n).dot(gt) >
                  -law.tangential_restitution * gt.squaredNorm() - 1e-12);
        }
        CHECK((impact.impulse - P_solved).norm() < 1e-10 * P_solved.norm());

        // Apply with the library, compare with Newton–Euler, and check the balances.
        ImpactBody<D> bi = body(gi), bj = body(gj, wall);
        apply_impulse<D>(n, impact, bi, bj);
        Grain<D> ai = gi, aj = gj;
        push<D>(ai, aj, n, impact.impulse, wall);
        CHECK((bi.v - ai.v).norm() < 1e-13);
        CHECK(std::abs(squared_norm(Spin<D>(bi.w - ai.w))) < 1e-24);
        const Vec<D> g_after = slip<D>(ai, aj, n);
        CHECK(g_after.dot(n) == Approx(-law.restitution * gn).margin(1e-12));
        const double before = energy(gi) + (wall ? 0.0 : energy(gj));
        const double after = energy(ai) + (wall ? 0.0 : energy(aj));
        // A wall at rest does no work: the grain loses exactly 𝒟 (a moving body: see the
        // engine tests). Two grains lose 𝒟 between them.
        if (!wall || gj.v.squaredNorm() == 0.0) {
            CHECK(before - after == Approx(impact.dissipated).margin(1e-12));
        } else {
            const double work = -impact.impulse.dot(gj.v);
            CHECK(after - before == Approx(work - impact.dissipated).margin(1e-12));
        }
        CHECK(impact.dissipated >= -1e-15);
        if (!wall) {
            // Momentum, and angular momentum about the origin (x × m v + I ω).
            CHECK((gi.m * ai.v + gj.m * aj.v - gi.m * gi.v - gj.m * gj.v).norm() < 1e-13);
            auto L = [](const Grain<D>& q) {
                if constexpr (D == 2) {
                    return q.m * (q.x.x() * q.v.y() - q.x.y() * q.v.x()) + q.I * q.w;
                } else {
                    return Vec<3>(q.m * q.x.cross(q.v) + q.I * q.w);
                }
            };
            CHECK(std::sqrt(squared_norm(Spin<D>(L(ai) + L(aj) - L(gi) - L(gj)))) < 1e-12);
        }
    }
    // Both branches were exercised.
    CHECK(sticking > 50);
    CHECK(sliding > 50);
}

} // namespace

TEST_CASE("rough collisions of unequal grains equal the closed form in both branches",
          "[solvers][ed][collision]") {
    SECTION("2D grains") {
        check_branches<2>(false);
    }
    SECTION("3D grains") {
        check_branches<3>(false);
    }
    SECTION("2D on a moving wall") {
        check_branches<2>(true);
    }
    SECTION("3D on a moving wall") {
        check_branches<3>(true);
    }
}

TEST_CASE("limits of the collision law", "[solvers][ed][collision]") {
    const Vec<3> n(1.0, 0.0, 0.0);
    ImpactBody<3> i{Vec<3>(1.0, 0.3, 0.0), Vec<3>(0.0, 0.0, 2.0), 1.0, 10.0, 0.5};
    ImpactBody<3> j{Vec<3>(-1.0, 0.0, 0.2), Vec<3>::Zero(), 1.0, 10.0, 0.5};
    const double gn = (j.v - i.v).dot(n);
    SECTION("smooth (μ = 0): only the normal impulse, elastic: nothing dissipated") {
        const Impact<3> a = collision_impulse<3>(n, gn, i, j, {1.0, 0.5, 0.0});
        CHECK(a.impulse.y() == 0.0);
        CHECK(a.impulse.z() == 0.0);
        CHECK(a.impulse.x() == Approx(2.0)); // (1 + e) m* |g_n|, m* = 1/2, |g_n| = 2
        CHECK(a.dissipated == 0.0);
    }
    SECTION("e_T = −1 is smooth, e_T = 1 sticking is elastic") {
        CHECK(collision_impulse<3>(n, gn, i, j, {1.0, -1.0, 10.0}).impulse.tail<2>().norm() == 0.0);
        const Impact<3> rough = collision_impulse<3>(n, gn, i, j, {1.0, 1.0, 100.0});
        CHECK_FALSE(rough.sliding);
        CHECK(rough.dissipated == Approx(0.0).margin(1e-14));
    }
    SECTION("not approaching: no impulse") {
        CHECK(collision_impulse<3>(n, 0.0, i, j, {0.5, 0.0, 0.5}).impulse.norm() == 0.0);
        CHECK(collision_impulse<3>(n, 0.1, i, j, {0.5, 0.0, 0.5}).impulse.norm() == 0.0);
    }
    SECTION("equal spheres: m_t = m/7; equal disks: m_t = m/6") {
        // A pure tangential slip g_t, sticking with e_T = 0: P_t = −m_t g_t.
        const double m = 2.0, R = 0.5;
        ImpactBody<3> a{Vec<3>::Zero(), Vec<3>::Zero(), 1 / m, 1 / (0.4 * m * R * R), R};
        ImpactBody<3> b{Vec<3>(-1.0, 1.0, 0.0), Vec<3>::Zero(), 1 / m, 1 / (0.4 * m * R * R), R};
        const Impact<3> s = collision_impulse<3>(n, -1.0, a, b, {1.0, 0.0, 100.0});
        CHECK(s.impulse.y() == Approx(-m / 7));
        ImpactBody<2> c{Vec<2>::Zero(), 0.0, 1 / m, 1 / (0.5 * m * R * R), R};
        ImpactBody<2> d{Vec<2>(-1.0, 1.0), 0.0, 1 / m, 1 / (0.5 * m * R * R), R};
        const Impact<2> t = collision_impulse<2>(Vec<2>(1.0, 0.0), -1.0, c, d, {1.0, 0.0, 100.0});
        CHECK(t.impulse.y() == Approx(-m / 6));
    }
}
