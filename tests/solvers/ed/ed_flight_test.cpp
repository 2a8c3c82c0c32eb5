// Event times of ed against brute force: the first instant a clearance becomes ≤ 0 while
// decreasing, found by dense sampling and bisection in long double.
#include "solvers/ed/ed_flight.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <random>

using namespace grains;
using namespace grains::ed;

namespace {

// Brute force: samples f on [0, T], finds the first sample interval where f ends ≤ 0 with
// f decreasing, bisects it. `f` and `fp` in long double.
double brute_first_entry(const std::function<long double(long double)>& f,
                         const std::function<long double(long double)>& fp, double T,
                         int samples = 200000) {
    if (f(0) <= 0 && fp(0) < 0) {
        return 0.0;
    }
    long double prev = 0;
    for (int k = 1; k <= samples; ++k) {
        const long double t = T * static_cast<long double>(k) / samples;
        if (f(t) <= 0 && fp(t) < 0) {
            long double lo = prev, hi = t;
            // Entered inside (prev, t]: either f crossed 0 from above, or f started
            // decreasing while ≤ 0 (then the entry is where f' changes sign).
            const bool crossed = f(prev) > 0;
            for (int b = 0; b < 200; ++b) {
                const long double mid = 0.5L * (lo + hi);
                const bool in = crossed ? f(mid) <= 0 : fp(mid) < 0;
                (in ? hi : lo) = mid;
            }
            return static_cast<double>(hi);
        }
        prev = t;
    }
    return never;
}

} // namespace

TEST_CASE("quadratic clearances: every sign case against brute force", "[solvers][ed][flight]") {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int found = 0;
    for (int trial = 0; trial < 3000; ++trial) {
        const double h0 = trial % 7 == 0 ? 0.0 : u(rng);
        const double w = 2.0 * u(rng);
        const double alpha = trial % 5 == 0 ? 0.0 : 3.0 * u(rng);
        const double T = 20.0;
        const double exact = first_entry_quadratic(h0, w, alpha);
        const double brute =
            brute_first_entry([&](long double t) { return h0 + w * t + 0.5L * alpha * t * t; },
                              [&](long double t) { return w + alpha * t; }, T, 20000);
        INFO("h0 " << h0 << " w " << w << " α " << alpha);
        if (brute == never) {
            CHECK((exact == never || exact > T * (1 - 1e-9)));
        } else {
            ++found;
            // Sampling resolves T/20000 before bisection: beyond that, the two must agree to
            // round-off of the closed form.
            CHECK(exact == Approx(brute).margin(1e-12).epsilon(1e-10));
        }
    }
    CHECK(found > 1000);
}

TEST_CASE("a face is crossed in the direction of motion only", "[solvers][ed][flight]") {
    // Just past the upper face by round-off, moving up: crossed now.
    CHECK(first_entry_quadratic(/*h0=*/-1e-17, /*w=*/-1.0, /*α=*/0.0) == 0.0);
    // Just past the lower face of the new cell (it came from below), moving up: the lower face
    // is not crossed back.
    CHECK(first_entry_quadratic(-1e-17, 1.0, 0.0) == never);
    // Same, under gravity pulling back down: it comes back at v/g... through the lower face,
    // at the time it has fallen back to it, not at once.
    const double v = 1.0, g = 9.81;
    CHECK(first_entry_quadratic(1e-17, v, -g) == Approx(2 * v / g).epsilon(1e-12));
    // Hovering a hair below the face at the top of its flight: it re-enters at the top.
    CHECK(first_entry_quadratic(-1e-6, 1e-5, -g) == Approx(1e-5 / g).epsilon(1e-12));
}

TEST_CASE("linear grain–grain contact: root, receding pairs, overlaps", "[solvers][ed][flight]") {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int hits = 0;
    for (int trial = 0; trial < 2000; ++trial) {
        const Vec<3> l0(3 * u(rng), 3 * u(rng), 3 * u(rng));
        const Vec<3> v(u(rng), u(rng), u(rng));
        const double sigma = 1.0 + 0.5 * u(rng);
        if (l0.norm() < sigma) {
            continue;
        }
        const double exact = first_contact_linear<3>(l0, v, sigma, never);
        const double brute = brute_first_entry(
            [&](long double t) {
                long double s = 0;
                for (int a = 0; a < 3; ++a) {
                    const long double x = l0[a] + v[a] * t;
                    s += x * x;
                }
                return s - static_cast<long double>(sigma) * sigma;
            },
            [&](long double t) {
                long double s = 0;
                for (int a = 0; a < 3; ++a) {
                    s += (l0[a] + v[a] * t) * v[a];
                }
                return 2 * s;
            },
            30.0, 30000);
        if (brute == never) {
            CHECK((exact == never || exact > 30.0));
        } else {
            ++hits;
            CHECK(exact == Approx(brute).epsilon(1e-10));
            // The bound tmax: a contact after tmax is not reported.
            CHECK(first_contact_linear<3>(l0, v, sigma, 0.5 * exact) == never);
        }
    }
    CHECK(hits > 50);
    // Just collided: touching and receding, not found again even a hair inside.
    const Vec<2> l(1.0 - 1e-16, 0.0), away(0.5, 0.1);
    CHECK(first_contact_linear<2>(l, away, 1.0, never) == never);
    // Overlapping by round-off and approaching: at once.
    CHECK(first_contact_linear<2>(l, -away, 1.0, never) == 0.0);
    // Grazing: the relative path misses by a hair.
    CHECK(first_contact_linear<2>(Vec<2>(-5.0, 1.0 + 1e-9), Vec<2>(1.0, 0.0), 1.0, never) == never);
}

TEST_CASE("degree 4: a free grain and a fixed one under gravity", "[solvers][ed][flight]") {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int hits = 0;
    for (int trial = 0; trial < 600; ++trial) {
        const Vec<2> l0(2.5 * u(rng), 2.5 * u(rng));
        const Vec<2> v(2 * u(rng), 2 * u(rng));
        const Vec<2> da(0.0, trial % 2 ? 9.81 : -9.81);
        const double sigma = 1.0;
        const double T = 3.0;
        const Quartic f = contact_clearance<2>(l0, v, da, sigma);
        const double exact = first_entry(f, T);
        auto ld = [&](long double t) {
            const long double x = l0[0] + v[0] * t + 0.5L * da[0] * t * t;
            const long double y = l0[1] + v[1] * t + 0.5L * da[1] * t * t;
            return x * x + y * y - 1.0L;
        };
        auto ldp = [&](long double t) {
            const long double x = l0[0] + v[0] * t + 0.5L * da[0] * t * t;
            const long double y = l0[1] + v[1] * t + 0.5L * da[1] * t * t;
            return 2 * (x * (v[0] + da[0] * t) + y * (v[1] + da[1] * t));
        };
        const double brute = brute_first_entry(ld, ldp, T, 100000);
        INFO("l0 " << l0.transpose() << " v " << v.transpose() << " da " << da.transpose());
        if (brute == never) {
            CHECK(exact == never);
        } else {
            ++hits;
            CHECK(exact == Approx(brute).margin(1e-11).epsilon(1e-9));
            // Never late: from outside, the clearance at the returned time is still ≥ 0, up to
            // round-off of f (from inside, the entry is where f starts decreasing, ≤ 0).
            if (f.c[0] > 0.0) {
                CHECK(f(exact) >= -1e-12);
            }
        }
    }
    CHECK(hits > 100);
}

TEST_CASE("shell exit, straight and parabolic", "[solvers][ed][flight]") {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 500; ++trial) {
        const double R = 0.2;
        Vec<3> delta(u(rng), u(rng), u(rng));
        delta *= 0.9 * R * std::abs(u(rng)) / delta.norm();
        const Vec<3> v(u(rng), u(rng), u(rng));
        const Vec<3> a = trial % 2 ? Vec<3>(0.0, 0.0, -9.81) : Vec<3>::Zero();
        const double exact = shell_exit<3>(delta, v, a, R);
        const double T = escape_bound<3>(delta, v, a, R);
        auto r2 = [&](long double t) {
            long double s = 0;
            for (int k = 0; k < 3; ++k) {
                const long double x = delta[k] + v[k] * t + 0.5L * a[k] * t * t;
                s += x * x;
            }
            return static_cast<long double>(R) * R - s;
        };
        auto r2p = [&](long double t) {
            long double s = 0;
            for (int k = 0; k < 3; ++k) {
                const long double x = delta[k] + v[k] * t + 0.5L * a[k] * t * t;
                s += x * (v[k] + a[k] * t);
            }
            return -2 * s;
        };
        const double brute = brute_first_entry(r2, r2p, T * 1.01, 50000);
        REQUIRE(brute < never);
        CHECK(exact == Approx(brute).epsilon(1e-9));
        CHECK(exact <= brute * (1 + 1e-12)); // never late
    }
    // At rest without gravity: never leaves.
    CHECK(shell_exit<2>(Vec<2>(0.1, 0.0), Vec<2>::Zero(), Vec<2>::Zero(), 0.5) == never);
}
