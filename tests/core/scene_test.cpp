#include "core/errors.hpp"
#include "core/scene.hpp"

#include <catch2/catch.hpp>

#include <numbers>

using namespace grains;

TEST_CASE("disk and sphere mass and inertia", "[core][scene]") {
    // disk: m = ρ π d²/4, I = m d²/8; sphere: m = ρ π d³/6, I = m d²/10
    CHECK(grain_mass<2>(2.0, 3.0) == Approx(3.0 * std::numbers::pi).epsilon(1e-15));
    CHECK(grain_inertia<2>(5.0, 2.0) == Approx(2.5).epsilon(1e-15));
    CHECK(grain_mass<3>(2.0, 3.0) == Approx(4.0 * std::numbers::pi).epsilon(1e-15));
    CHECK(grain_inertia<3>(5.0, 2.0) == Approx(2.0).epsilon(1e-15));
}

TEST_CASE("add_grain derives mass and inertia", "[core][scene]") {
    Scene<3> s;
    s.duration = 1.0;
    s.output_interval = 0.1;
    add_grain<3>(s, Vec<3>::Zero(), Vec<3>::UnitX(), 1.0, 6.0 / std::numbers::pi);
    REQUIRE(s.grain_count() == 1);
    CHECK(s.grains.mass[0] == Approx(1.0).epsilon(1e-15));
    CHECK(s.grains.inertia[0] == Approx(0.1).epsilon(1e-15));
    CHECK_NOTHROW(validate(s));
    s.grains.diameter[0] = -1.0;
    CHECK_THROWS_AS(validate(s), SceneError);
}
