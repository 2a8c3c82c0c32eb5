// What md derives from a scene: time step, pair constants, refusals.
#include "core/errors.hpp"
#include "core/scene_reader.hpp"
#include "laws/hertz_impact.hpp"
#include "laws/linear_dashpot.hpp"
#include "solvers/md/md_model.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <numbers>

using namespace grains;

namespace {

const std::string two_disks = R"(dimension = 2
duration = 1.0
[law]
kn = 1e5
restitution = 0.5
[[grain]]
position = [0, 0]
velocity = [1, 0]
diameter = 1
density = 1
[[grain]]
position = [2, 0]
diameter = 2
density = 1
)";

template <int D>
MdModel<D> model_of(const std::string& text, std::vector<std::string> overrides = {}) {
    return make_md_model(std::get<Scene<D>>(read_scene_text(text, "m.toml", overrides)));
}

std::string error_of(const std::string& text, std::vector<std::string> overrides) {
    try {
        model_of<2>(text, overrides);
    } catch (const SceneError& e) {
        return e.what();
    }
    return "(no error)";
}

std::string exact(double x) {
    char buffer[40];
    std::snprintf(buffer, sizeof buffer, "%.17g", x);
    return buffer;
}

} // namespace

TEST_CASE("the automatic time step is τ_c/50 of the lightest pair", "[solvers][md][model]") {
    const MdModel<2> m = model_of<2>(two_disks);
    // Lightest free grain: d = 1, m = π/4; two of them: m* = π/8.
    const double ms = std::numbers::pi / 8;
    const double zeta = linear_dashpot::damping_ratio(0.5);
    const double tau =
        std::numbers::pi / std::sqrt(1e5 / ms - std::pow(zeta * std::sqrt(1e5 / ms), 2));
    CHECK(m.collision_time == Approx(tau).epsilon(1e-12));
    // τ_c/50, lowered to divide the output interval (duration/100 = 0.01).
    CHECK(m.steps_per_interval ==
          static_cast<std::uint64_t>(std::ceil(0.01 / (m.collision_time / 50))));
    CHECK(m.timestep == 0.01 / static_cast<double>(m.steps_per_interval));
    CHECK(m.timestep <= m.collision_time / 50);
    CHECK(m.timestep_notice.empty()); // automatic: nothing to report
    CHECK(m.kt == 5e4);
    CHECK(m.damping_ratio == Approx(zeta));
    CHECK(m.skin == Approx(0.1 * 1.5)); // 0.1 × mean diameter
    const MdModel<2> half = model_of<2>(two_disks, {"md.timestep_fraction=0.01"});
    CHECK(half.timestep == 0.01 / std::ceil(0.01 / (m.collision_time / 100)));
}

TEST_CASE("a time step above τ_c/10 is refused unless allowed", "[solvers][md][model]") {
    const MdModel<2> m = model_of<2>(two_disks);
    const std::string big = "md.timestep=" + exact(m.collision_time / 5);
    const std::string why = error_of(two_disks, {big});
    CHECK(why.rfind("md: [md] timestep = ", 0) == 0);
    CHECK(why.find("exceeds τ_c/10") != std::string::npos);
    CHECK(why.find("allow_large_timestep = true") != std::string::npos);
    // Allowed, then lowered to divide the output interval 0.01 (the notice says so).
    const MdModel<2> large = model_of<2>(two_disks, {big, "md.allow_large_timestep=true"});
    CHECK(large.timestep == 0.01 / std::ceil(0.01 / (m.collision_time / 5)));
    CHECK(large.timestep_notice.find("does not divide output_interval") != std::string::npos);
    const std::string fine = "md.timestep=" + exact(m.collision_time / 20);
    CHECK(model_of<2>(two_disks, {fine}).timestep ==
          0.01 / std::ceil(0.01 / (m.collision_time / 20)));
    // A given step that divides the interval is kept as given, without a notice.
    const MdModel<2> divides = model_of<2>(two_disks, {"md.timestep=1e-4"});
    CHECK(divides.timestep == 1e-4);
    CHECK(divides.steps_per_interval == 100);
    CHECK(divides.timestep_notice.empty());
}

TEST_CASE("md needs the parameters of its law", "[solvers][md][model]") {
    CHECK(error_of(R"(dimension = 2
duration = 1
[[grain]]
position = [0, 0]
diameter = 1
density = 1
)",
                   {}) == "md: [law] kn is required by the linear law");
    CHECK(error_of(two_disks, {"law.normal=hertz", "law.kn=1", "law.restitution=1"})
              .find("is a parameter of normal = \"linear\"") != std::string::npos);
}

TEST_CASE("Hertz: τ_c at the reference speed, rigid walls stiffer", "[solvers][md][model]") {
    const std::string sphere = R"(dimension = 3
duration = 1.0
[law]
normal = "hertz"
youngs_modulus = 70e9
poisson_ratio = 0.3
restitution = 0.9
[[wall]]
point = [0, 0, 0]
normal = [0, 0, 1]
youngs_modulus = inf
[[grain]]
position = [0, 0, 0.2]
velocity = [0, 0, -0.2]
diameter = 0.2
density = 2699
)";
    const MdModel<3> m = model_of<3>(sphere);
    REQUIRE(m.wall_material.size() == 1);
    CHECK(m.wall_material[0].rigid);
    const double mass = 2699 * std::numbers::pi * 0.008 / 6;
    // A single grain on a rigid wall at twice its speed (the reference speed rule).
    const double expected =
        hertz_impact::duration(mass, 0.1, hertz_impact::effective_modulus_on_rigid(70e9, 0.3), 0.4);
    CHECK(m.collision_time == Approx(expected).epsilon(1e-12));
    const MdModel<3> given = model_of<3>(sphere, {"md.reference_speed=0.2"});
    CHECK(given.collision_time ==
          Approx(hertz_impact::duration(mass, 0.1,
                                        hertz_impact::effective_modulus_on_rigid(70e9, 0.3), 0.2))
              .epsilon(1e-12));
    CHECK(m.hertz_damping > 0.0);
    try {
        model_of<3>(sphere, {"law.restitution=0.001"});
        FAIL("no error");
    } catch (const SceneError& e) {
        CHECK(std::string(e.what()).find("e_N >= 0.01") != std::string::npos);
    }
}

TEST_CASE("md reports what it ignores", "[solvers][md][model]") {
    const MdModel<2> m = model_of<2>(two_disks, {"law.tangential_restitution=0.5"});
    REQUIRE(m.ignored.size() == 1);
    CHECK(m.ignored[0].find("tangential_restitution") != std::string::npos);
}

TEST_CASE("md lists cd's cohesion keys as ignored, its own cohesion as used",
          "[solvers][md][model]") {
    const MdModel<2> rigid_cohesion =
        model_of<2>(two_disks, {"law.cohesion_force=1", "law.cohesion_range=0.01"});
    REQUIRE(rigid_cohesion.ignored.size() == 1);
    CHECK(rigid_cohesion.ignored[0].find("[law] cohesion_force, cohesion_range") == 0);
    const MdModel<2> soft_cohesion = model_of<2>(two_disks, {"law.cohesion=2"});
    CHECK(soft_cohesion.ignored.empty());
    CHECK(soft_cohesion.cohesion == 2.0);
}

TEST_CASE("md refuses a collision time that underflows to 0", "[solvers][md][model]") {
    try {
        model_of<2>(two_disks,
                    {"grain.0.density=1e-307", "grain.1.density=1e-307", "law.kn=1e300"});
        FAIL("no error");
    } catch (const SceneError& e) {
        CHECK(std::string(e.what()).find("τ_c = 0 (two lightest grains): the grains' masses "
                                         "(lightest 7.85398e-308) and [law] kn = 1e+300 give no "
                                         "finite collision time") != std::string::npos);
    }
}
