#include "laws/linear_dashpot.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace grains;

TEST_CASE("damping ratio and restitution are inverse of each other", "[laws][linear]") {
    for (double e : {1.0, 0.99, 0.9, 0.5, 0.1, 1e-3}) {
        const double zeta = linear_dashpot::damping_ratio(e);
        CHECK(zeta >= 0.0);
        CHECK(zeta < 1.0);
        CHECK(linear_dashpot::restitution(zeta) == Approx(e).epsilon(1e-14));
    }
    CHECK(linear_dashpot::damping_ratio(1.0) == 0.0);
    CHECK(linear_dashpot::damping_ratio(0.0) == 1.0);
    CHECK(linear_dashpot::restitution(1.0) == 0.0);
    // e_N = 0.1 is the seed's dense-flow value: ζ ≈ 0.59.
    CHECK(linear_dashpot::damping_ratio(0.1) == Approx(0.5911).epsilon(1e-4));
}

TEST_CASE("collision duration of two equal grains matches eq. 6 of the seed", "[laws][linear]") {
    const double m = 2.0, kn = 1e5;
    for (double e : {1.0, 0.9, 0.5, 0.1}) {
        const double ms = linear_dashpot::reduced_mass(m, m);
        CHECK(ms == m / 2);
        const double alpha =
            linear_dashpot::damping_ratio(e) * linear_dashpot::critical_damping(ms, kn);
        CHECK(linear_dashpot::critical_damping(ms, kn) == Approx(std::sqrt(2 * m * kn)));
        const double eq6 = std::numbers::pi / std::sqrt(2 * kn / m - (alpha / m) * (alpha / m));
        CHECK(linear_dashpot::collision_duration(ms, kn, alpha) == Approx(eq6).epsilon(1e-14));
    }
    CHECK(std::isinf(linear_dashpot::collision_duration(1.0, 1.0, 2.0)));
}
