#include "laws/coulomb.hpp"

#include <catch2/catch.hpp>

using namespace grains;

TEST_CASE("Coulomb projection keeps a force inside the cone and scales it back outside",
          "[laws][coulomb]") {
    Vec<3> inside(0.3, 0.1, 0.0);
    CHECK_FALSE(coulomb::project<3>(inside, 0.5, 1.0));
    CHECK(inside == Vec<3>(0.3, 0.1, 0.0));

    Vec<3> outside(3.0, 4.0, 0.0); // ‖F_T‖ = 5, bound μ F_N = 0.5 × 2 = 1
    CHECK(coulomb::project<3>(outside, 0.5, 2.0));
    CHECK(outside.norm() == Approx(1.0).epsilon(1e-15));
    CHECK(outside.normalized().isApprox(Vec<3>(0.6, 0.8, 0.0), 1e-15));

    // A tensile elastic part gives no friction at all.
    Vec<2> tensile(1e-3, 0.0);
    CHECK(coulomb::project<2>(tensile, 0.5, -1.0));
    CHECK(tensile == Vec<2>::Zero());
    // μ = 0: frictionless.
    Vec<2> any(1.0, 0.0);
    CHECK(coulomb::project<2>(any, 0.0, 10.0));
    CHECK(any == Vec<2>::Zero());
}
