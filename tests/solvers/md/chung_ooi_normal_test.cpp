// Chung & Ooi (2011) tests 1–3 with md's Hertz law: elastic normal impacts of two spheres and of
// a sphere on a rigid wall against the closed forms of laws/hertz_impact.hpp, and the restitution
// sweep of the Tsuji damping (validation/md/chung_ooi/README.md gives set-ups and tolerances).
#include "core/errors.hpp"
#include "laws/hertz_impact.hpp"
#include "tests/solvers/md/chung_ooi_support.hpp"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>

using namespace grains;
using namespace grains::chung_ooi;

namespace {

struct HertzReference {
    double max_overlap, max_force, duration;
};

// Closed forms for the scene's pair at its initial approach speed (two equal spheres: m* = m/2,
// R* = R/2, E* from both; a sphere on a rigid wall: m* = m, R* = R, 1/E* = (1 − ν²)/E).
HertzReference hertz_reference(const Scene<3>& scene) {
    const double m = scene.grains.mass[0], r = 0.5 * scene.grains.diameter[0];
    const double e = scene.law.youngs_modulus, nu = scene.law.poisson_ratio;
    const bool pair = scene.grain_count() == 2;
    const double v = pair ? (scene.initial.velocity[0] - scene.initial.velocity[1]).norm()
                          : scene.initial.velocity[0].norm();
    const double m_star = pair ? m / 2 : m, r_star = pair ? r / 2 : r;
    const double e_star = pair ? hertz_impact::effective_modulus(e, nu, e, nu)
                               : hertz_impact::effective_modulus_on_rigid(e, nu);
    return {hertz_impact::max_overlap(m_star, r_star, e_star, v),
            hertz_impact::max_force(m_star, r_star, e_star, v),
            hertz_impact::duration(m_star, r_star, e_star, v)};
}

// Normal restitution from the normal velocities before and after.
double restitution(const Scene<3>& scene, const Impact<3>& r) {
    if (scene.grain_count() == 2) {
        const Vec<3> n = (scene.initial.position[1] - scene.initial.position[0]).normalized();
        return (r.velocity[1] - r.velocity[0]).dot(n) /
               (scene.initial.velocity[0] - scene.initial.velocity[1]).dot(n);
    }
    const Vec<3> n = scene.walls[0].normal;
    return -r.velocity[0].dot(n) / scene.initial.velocity[0].dot(n);
}

} // namespace

// At md's default step (τ_c/50) the peak force, the maximum overlap and the duration are second
// order in Δt: measured within 3·10⁻⁴ of the closed forms (τ_c/100: 7·10⁻⁵); e = 1 within
// 5·10⁻⁵. The issue asks 1 %; 10⁻³ is asserted, which a wrong factor in k_n (4/3, √R*, E*) or in
// m* would break by far (a factor 2 in k_n moves F_max by 32 %, t_c by 24 %).
TEST_CASE("Chung & Ooi test 1: two elastic spheres, Hertz peak force and duration",
          "[md][validation][chung-ooi]") {
    const auto name = GENERATE(as<std::string>{}, "test1_glass", "test1_limestone");
    INFO(name);
    const Scene<3> scene = load(name);
    const Impact<3> r = measure_impact(scene, scene.duration);
    const HertzReference h = hertz_reference(scene);
    // md's default τ_c/50, lowered to divide the output interval (1 µs: two steps of 0.5 µs).
    CHECK(r.timestep == scene.output_interval / std::ceil(scene.output_interval * 50 / h.duration));
    CHECK(r.peak_force == Approx(h.max_force).epsilon(1e-3));
    CHECK(r.max_overlap == Approx(h.max_overlap).epsilon(1e-3));
    CHECK(r.duration() == Approx(h.duration).epsilon(1e-3));
    CHECK(restitution(scene, r) == Approx(1.0).epsilon(1e-3));
    if (name == "test1_glass") {
        // Chung & Ooi's printed values (4 digits): 10.70 kN, 40.34 µs.
        CHECK(r.peak_force == Approx(10.70e3).epsilon(1e-3));
        CHECK(r.duration() == Approx(40.34e-6).epsilon(1e-3));
    }
}

TEST_CASE("Chung & Ooi test 2: a sphere on a rigid wall, Hertz peak force, overlap, duration",
          "[md][validation][chung-ooi]") {
    const auto name = GENERATE(as<std::string>{}, "test2_al_alloy", "test2_mg_alloy");
    INFO(name);
    const Scene<3> scene = load(name);
    const Impact<3> r = measure_impact(scene, scene.duration);
    const HertzReference h = hertz_reference(scene);
    CHECK(r.peak_force == Approx(h.max_force).epsilon(1e-3));
    CHECK(r.max_overlap == Approx(h.max_overlap).epsilon(1e-3));
    CHECK(r.duration() == Approx(h.duration).epsilon(1e-3));
    CHECK(restitution(scene, r) == Approx(1.0).epsilon(1e-3));
    if (name == "test2_al_alloy") {
        // Chung & Ooi's printed values: 11.37 kN, δ_max = 49.7 µm (3 digits), 731.6 µs.
        CHECK(r.peak_force == Approx(11.37e3).epsilon(1e-3));
        CHECK(r.max_overlap == Approx(49.7e-6).epsilon(2e-3));
        CHECK(r.duration() == Approx(731.6e-6).epsilon(1e-3));
    }
}

// The restitution that md returns against the one requested, over the range the Tsuji mapping
// covers. At τ_c/200 (the scene files' step) the worst of 17 values per material from 0.01 to 1
// is 1.9·10⁻³ relative (0.0025: 8·10⁻⁴; τ_c/50 gives up to 1.4 %: the h^{1/4} dashpot switches on
// steeply at contact, which makes the error erratic and about first order in Δt). Asserted: the
// issue's 1 %. The full sweep is the hidden [chung-ooi-sweep] case.
TEST_CASE("Chung & Ooi test 3: the restitution md returns is the one requested",
          "[md][validation][chung-ooi]") {
    const auto name = GENERATE(as<std::string>{}, "test3_al_oxide", "test3_cast_iron");
    INFO(name);
    for (double e : {0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0}) {
        INFO("e = " << e);
        const Scene<3> scene = load(name, {"law.restitution=" + number(e)});
        const Impact<3> r = measure_impact(scene, scene.duration);
        CHECK(restitution(scene, r) == Approx(e).epsilon(1e-2));
    }
}

TEST_CASE("Chung & Ooi test 3: e = 0 is out of the Hertz dashpot's reach and refused",
          "[md][validation][chung-ooi]") {
    // A viscous force cannot bring the grains to rest at h = 0: e(c) > 0 for every finite c,
    // and md's mapping stops at 0.01 (laws/hertz_damping.hpp).
    for (double e : {0.0, 0.005}) {
        const Scene<3> scene = load("test3_al_oxide", {"law.restitution=" + number(e)});
        CHECK_THROWS_AS(MolecularDynamics<3>(scene), SceneError);
    }
}
