#include "laws/hertz_impact.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace grains;

TEST_CASE("the Hertz duration coefficient is 2 ∫ dx/√(1 − x^{5/2})", "[laws][hertz]") {
    // Substituting x = 1 − u² removes the endpoint singularity: the integrand becomes
    // 2u/√(1 − (1 − u²)^{5/2}), finite at u = 0 (limit 2/√(5/2)). Composite Simpson, 20000 cells.
    auto f = [](double u) {
        if (u == 0.0) {
            return 2.0 / std::sqrt(2.5);
        }
        return 2.0 * u / std::sqrt(1.0 - std::pow(1.0 - u * u, 2.5));
    };
    const int n = 20000;
    double s = f(0.0) + f(1.0);
    for (int k = 1; k < n; ++k) {
        s += (k % 2 ? 4.0 : 2.0) * f(static_cast<double>(k) / n);
    }
    const double integral = 2.0 * s / (3.0 * n);
    CHECK(integral == Approx(hertz_impact::duration_coefficient).epsilon(1e-7));
    const double closed = 2.0 * std::sqrt(std::numbers::pi) * std::tgamma(1.4) / std::tgamma(0.9);
    CHECK(closed == Approx(hertz_impact::duration_coefficient).epsilon(1e-15));
}

TEST_CASE("Chung & Ooi test 1 and 2 reference values", "[laws][hertz]") {
    // Test 1: two glass spheres R = 10 mm, E = 48 GPa, ν = 0.2, ρ = 2800, ±10 m/s:
    // F_max = 10.70 kN, t_c = 40.34 µs (../shared/chung-ooi/README.md).
    const double r = 0.010, rho = 2800.0;
    const double m = rho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const double e_star = hertz_impact::effective_modulus(48e9, 0.2, 48e9, 0.2);
    const double v = 20.0; // relative approach speed
    CHECK(hertz_impact::max_force(m / 2, r / 2, e_star, v) == Approx(10.70e3).epsilon(5e-3));
    CHECK(hertz_impact::duration(m / 2, r / 2, e_star, v) == Approx(40.34e-6).epsilon(5e-3));
    // Test 2: Al alloy sphere R = 0.1 m, E = 70 GPa, ν = 0.3, ρ = 2699 on a rigid wall at
    // 0.2 m/s: F_max = 11.37 kN, δ_max = 49.7 µm, t_c = 731.6 µs.
    const double r2 = 0.1;
    const double m2 = 2699.0 * 4.0 / 3.0 * std::numbers::pi * r2 * r2 * r2;
    const double e2 = hertz_impact::effective_modulus_on_rigid(70e9, 0.3);
    CHECK(hertz_impact::max_overlap(m2, r2, e2, 0.2) == Approx(49.7e-6).epsilon(5e-3));
    CHECK(hertz_impact::max_force(m2, r2, e2, 0.2) == Approx(11.37e3).epsilon(5e-3));
    CHECK(hertz_impact::duration(m2, r2, e2, 0.2) == Approx(731.6e-6).epsilon(5e-3));
}

TEST_CASE("the seed's diameter form of the Hertz law is the same law", "[laws][hertz]") {
    const double E = 70e9, nu = 0.3, d = 0.002, h = 1e-6;
    const double seed = E * std::sqrt(d) * std::pow(h, 1.5) / (3.0 * (1.0 - nu * nu));
    const double e_star = hertz_impact::effective_modulus(E, nu, E, nu);
    const double johnson = 4.0 / 3.0 * e_star * std::sqrt(d / 4.0) * std::pow(h, 1.5);
    CHECK(seed == Approx(johnson).epsilon(1e-14));
}
