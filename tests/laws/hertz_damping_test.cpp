#include "laws/hertz_damping.hpp"
#include "laws/hertz_mindlin.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <stdexcept>

using namespace grains;

TEST_CASE("the Hertz damping mapping inverts e(c)", "[laws][hertz_damping]") {
    CHECK(hertz_damping::restitution(0.0) == Approx(1.0).epsilon(1e-6));
    double previous = 1.0;
    for (double c : {0.05, 0.2, 0.5, 1.0, 1.5}) {
        const double e = hertz_damping::restitution(c);
        CHECK(e < previous); // decreasing
        previous = e;
    }
    for (double e : {0.98, 0.9, 0.5, 0.1, 0.01}) {
        CHECK(hertz_damping::restitution(hertz_damping::coefficient(e)) == Approx(e).epsilon(1e-9));
    }
    CHECK(hertz_damping::coefficient(1.0) == 0.0);
    CHECK_THROWS_AS(hertz_damping::coefficient(0.0), std::invalid_argument);
    CHECK_THROWS_AS(hertz_damping::coefficient(1.1), std::invalid_argument);
}

TEST_CASE("a dimensional Hertz impact with the mapped damping returns the requested e",
          "[laws][hertz_damping]") {
    // m* ḧ = −k h^{3/2} − c √(m* k) h^{1/4} ḣ, integrated in physical units (steel beads,
    // 1 mm, 1 m/s): the restitution does not depend on v, m*, k (the scaling of the header).
    const hertz_mindlin::Material steel{208e9, 0.3, false};
    const double r = 5e-4, m = 7850 * 4.0 / 3.0 * 3.14159265358979 * r * r * r;
    const double m_star = m / 2;
    const double k = hertz_mindlin::pair_stiffness(steel, steel, r / 2).normal;
    for (double e : {0.9, 0.3}) {
        const double c = hertz_damping::coefficient(e);
        for (double v0 : {0.1, 3.0}) {
            double h = 0.0, v = v0;
            const double dt = 1e-10 / std::pow(v0, 0.2);
            while (true) {
                // Semi-implicit Euler is enough here: the step is ~10⁻⁴ of the contact.
                const double root = std::sqrt(std::max(h, 0.0));
                const double force =
                    -k * h * root - c * std::sqrt(m_star * k) * std::sqrt(root) * v;
                v += force / m_star * dt;
                h += v * dt;
                if (h <= 0.0 && v < 0.0) {
                    break;
                }
            }
            CHECK(-v / v0 == Approx(e).epsilon(1e-3));
        }
    }
}
