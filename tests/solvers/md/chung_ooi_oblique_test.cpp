// Chung & Ooi (2011) tests 4–7 with md's Hertz–Mindlin law: oblique impacts of a sphere on a
// wall (incident angle, tangential velocity, spin) and of two spinning spheres. Gross sliding has
// rigid-body answers for any normal law; the sticking branch is checked against the ODE of md's
// own tangential model (chung_ooi_reference.hpp). validation/md/chung_ooi/README.md gives the
// set-ups, the formulas and why each tolerance.
#include "tests/solvers/md/chung_ooi_oblique.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace grains;
using namespace grains::chung_ooi;

namespace {

// The exact consequences of a tangential force that stays on Coulomb's cap, μ F_e, at every step
// with a fixed direction t: the momentum and the moment it transfers are μ J_e and μ A_e up to
// round-off (Σ of the same products md forms). Checked for any oblique result that slid
// throughout.
void check_gross_sliding(const ObliqueResult& o) {
    REQUIRE(o.impact.gross_sliding());
    CHECK(o.tangential_impulse == Approx(o.friction * o.impact.elastic_impulse).epsilon(1e-9));
    CHECK(o.spin_change == Approx(o.friction * o.impact.elastic_moment / o.inertia).epsilon(1e-9));
}

} // namespace

// Gross sliding: tan θ > 3.5 μ (1 + e) = 0.638 (θ > 32.5°) for the rigid body; md slides at
// every step from θ ≈ 30°. Then Δω = R μ J_e / I and, since the Tsuji dashpot's impulse
// ∫ h^{1/4} ḣ dt vanishes over a contact, J_e = J_N = (1 + e) m v_n: Δω = 2.5 μ (1 + e) v_n / R.
// The lever arm R − h/2 of md makes Δω smaller than R μ J_e/I by ⟨h⟩_F/(2R) ≤ 0.34 % here.
TEST_CASE("Chung & Ooi test 4: gross sliding of an Al oxide sphere on an Al alloy wall",
          "[md][validation][chung-ooi]") {
    for (double angle : {35.0, 50.0, 70.0, 85.0}) {
        INFO("incident angle " << angle << "°");
        const ObliqueResult o = test4_impact(angle);
        check_gross_sliding(o);
        const double mu = o.friction, e = o.restitution;
        CHECK(std::abs(o.spin_change) ==
              Approx(o.radius * mu * o.impact.elastic_impulse / o.inertia).epsilon(1e-2));
        // J_e = J_N: measured within 3·10⁻⁵ at this step.
        CHECK(o.impact.elastic_impulse == Approx(o.impact.normal_impulse).epsilon(1e-3));
        CHECK(o.normal_restitution == Approx(e).epsilon(1e-2));
        // The rigid-body curves of the published figures: e_t = 1 − μ (1 + e) / tan θ and
        // ω' = −2.5 μ (1 + e) v_n / R (sign as published: spin about x for motion along +y).
        const double theta = angle * std::numbers::pi / 180;
        CHECK(o.tangential_restitution == Approx(1 - mu * (1 + e) / std::tan(theta)).epsilon(1e-2));
        CHECK(o.published_spin ==
              Approx(-2.5 * mu * (1 + e) * 3.9 * std::cos(theta) / o.radius).epsilon(1e-2));
    }
}

// Sticking branch against md's model integrated as an ODE (chung_ooi_reference.hpp). md's
// incremental spring is first order in Δt there: it takes k_t at the end of each displacement
// increment (with k_t at mid-step the error falls to second order; not md's choice). At the
// scene's step (τ_c/420) md is within 0.0017 in e_t, 0.6 rad/s in ω' and 0.03° in the rebound
// angle of the converged ODE; asserted 0.005, 3.6 rad/s (0.5 % of the gross-sliding scale
// 2.5 μ (1 + e) |v| / R = 717 rad/s) and 0.2°. A 10 % smaller k_t moves e_t at 5° by 0.06.
TEST_CASE("Chung & Ooi test 4: sticking branch against md's tangential model",
          "[md][validation][chung-ooi]") {
    for (double angle : {5.0, 10.0, 20.0}) {
        INFO("incident angle " << angle << "°");
        const ObliqueResult o = test4_impact(angle);
        const ObliqueResult ref = test4_reference(angle);
        CHECK_FALSE(o.impact.gross_sliding());
        CHECK(o.tangential_restitution == Approx(ref.tangential_restitution).margin(5e-3));
        CHECK(o.published_spin == Approx(ref.published_spin).margin(3.6));
        CHECK(o.rebound_angle == Approx(ref.rebound_angle).margin(0.2));
    }
}

// Test 5 plots R ω'_x/(μ V_n) against V_st/(μ V_n) (ω'_x < 0: the sphere spins up rolling
// towards +y): −2.5 (1 + e) = −5 in gross sliding. Steel: within 0.3 % of −5 (the lever arm);
// polyethylene overlaps 2.7 % of R and the lever arm R − h/2 takes 1.1 % off: there the spin is
// checked against μ A_e / I (exact) and the lever-arm factor A_e / (R J_e) is bounded by 1 −
// h_max/(2R) and 1.
TEST_CASE("Chung & Ooi test 5: gross sliding, the spin saturates at 5 μ v_n / R",
          "[md][validation][chung-ooi]") {
    for (const char* material : {"steel", "polyethylene"}) {
        for (double x : {10.0, 20.0, 40.0}) {
            INFO(material << ", V_st/(μ V_n) = " << x);
            const ObliqueResult o = test5_impact(material, x);
            check_gross_sliding(o);
            CHECK(o.impact.elastic_impulse ==
                  Approx(2 * o.mass * o.normal_speed).epsilon(1e-3)); // e = 1
            const double lever = o.impact.elastic_moment / (o.radius * o.impact.elastic_impulse);
            CHECK(lever <= 1.0);
            CHECK(lever >= 1.0 - o.impact.max_overlap / (2 * o.radius));
            if (std::string(material) == "steel") {
                CHECK(o.published_quantity == Approx(-5.0).epsilon(1e-2));
            } else {
                CHECK(o.published_quantity == Approx(-5.0 * lever).epsilon(2e-3));
            }
        }
    }
}

// Sticking branch of test 5 against the ODE: within 0.0044 of −R ω'/(μ V_n) at τ_c/400 (first
// order in Δt, see test 4); asserted 0.01. A 10 % change in k_t moves these points by ≥ 0.03.
TEST_CASE("Chung & Ooi test 5: sticking branch against md's tangential model",
          "[md][validation][chung-ooi]") {
    for (const char* material : {"steel", "polyethylene"}) {
        for (double x : {0.5, 1.0, 2.0, 4.0}) {
            INFO(material << ", V_st/(μ V_n) = " << x);
            const ObliqueResult o = test5_impact(material, x);
            const ObliqueResult ref = test5_reference(material, x);
            CHECK_FALSE(o.impact.gross_sliding());
            CHECK(o.published_quantity == Approx(ref.published_quantity).margin(1e-2));
        }
    }
}

// Test 6: a spinning sphere dropped normally, e = 0.5, μ = 0.4; x = 3.5 μ (1 + e) V_n / V_st and
// β = −V'_st / V_st of the contact point. Gross sliding for x < 1: β = x − 1 and
// Δω = R μ J_e / I = 2.5 μ (1 + e) V_n / R = 3 rad/s.
TEST_CASE("Chung & Ooi test 6: gross sliding of a spinning sphere, beta = x - 1",
          "[md][validation][chung-ooi]") {
    for (const char* material : {"al_alloy", "nylon"}) {
        for (double x : {0.2, 0.5, 0.8}) {
            INFO(material << ", x = " << x);
            const ObliqueResult o = test6_impact(material, x);
            check_gross_sliding(o);
            CHECK(
                std::abs(o.spin_change) ==
                Approx(o.radius * o.friction * o.impact.elastic_impulse / o.inertia).epsilon(1e-2));
            CHECK(std::abs(o.spin_change) == Approx(3.0).epsilon(1e-2));
            CHECK(o.normal_restitution == Approx(0.5).epsilon(1e-2));
            // e to 4·10⁻⁴ at this step: β = x − 1 to x·4·10⁻⁴ (+ the lever arm, 10⁻⁵ here).
            CHECK(o.published_quantity == Approx(x - 1).margin(2e-3));
        }
    }
}

// Sticking branch of test 6 against the ODE: within 0.0064 in β at τ_c/400 (first order, see
// test 4); asserted 0.015. Changing ν from 0.33 to 0.40 (k_t/k_n from 0.80 to 0.75) moves β at
// x = 24 by 0.15.
TEST_CASE("Chung & Ooi test 6: sticking branch against md's tangential model",
          "[md][validation][chung-ooi]") {
    for (const char* material : {"al_alloy", "nylon"}) {
        for (double x : {1.5, 3.0, 8.0, 24.0}) {
            INFO(material << ", x = " << x);
            const ObliqueResult o = test6_impact(material, x);
            const ObliqueResult ref = test6_reference(material, x);
            CHECK_FALSE(o.impact.gross_sliding());
            CHECK(o.published_quantity == Approx(ref.published_quantity).margin(1.5e-2));
        }
    }
}

// Test 7: ±0.2 m/s with spins ±ω about y: the contact points move together (no slip), so no
// tangential force arises and the spins and tangential velocities stay what they were — exactly:
// the relative tangential velocity md forms is exactly 0 (same lever arms, opposite spins).
TEST_CASE("Chung & Ooi test 7: equal and opposite spins, no slip, spins unchanged",
          "[md][validation][chung-ooi]") {
    for (const char* material : {"al_alloy", "copper"}) {
        for (double spin : {0.175, 2.0, 22.4}) {
            INFO(material << ", ω = " << spin << " rad/s");
            const Scene<3> scene =
                load(std::string("test7_") + material,
                     {"grain.0.angular_velocity=" + vector3(Vec<3>(0, spin, 0)),
                      "grain.1.angular_velocity=" + vector3(Vec<3>(0, -spin, 0))});
            const Impact<3> r = measure_impact(scene, scene.duration);
            CHECK(r.sliding_steps == 0);
            CHECK(r.spin[0] == Vec<3>(0, spin, 0));
            CHECK(r.spin[1] == Vec<3>(0, -spin, 0));
            CHECK(r.velocity[0].y() == 0.0);
            CHECK(r.velocity[0].z() == 0.0);
            CHECK(r.velocity[1].z() == 0.0);
            const double e = (r.velocity[1].x() - r.velocity[0].x()) / 0.4;
            CHECK(e == Approx(0.5).epsilon(1e-2));
        }
    }
}

// Gross sliding does not depend on the normal law: a disk (I = m R²/2) with the linear law on a
// wall, e = 1, no initial spin, gets Δω = R μ J_e / I = 4 μ v_n / R; e = 0.5: 2 μ (1 + e) v_n / R.
TEST_CASE("Gross sliding of a disk with the linear law: the spin change is 4 mu v_n / R",
          "[md][validation][chung-ooi]") {
    for (double e : {1.0, 0.5}) {
        INFO("e = " << e);
        const Scene<2> scene = disk_on_wall_scene(e);
        const Impact<2> r = measure_impact(scene, scene.duration);
        REQUIRE(r.gross_sliding());
        const double m = scene.grains.mass[0], inertia = scene.grains.inertia[0];
        const double radius = 0.5 * scene.grains.diameter[0], mu = scene.law.friction;
        const double vn = -scene.initial.velocity[0].y();
        const double dw = r.spin[0] - scene.initial.angular_velocity[0];
        CHECK(m * (scene.initial.velocity[0].x() - r.velocity[0].x()) ==
              Approx(mu * r.elastic_impulse).epsilon(1e-9));
        CHECK(-dw == Approx(mu * r.elastic_moment / inertia).epsilon(1e-9));
        CHECK(-dw == Approx(radius * mu * r.elastic_impulse / inertia).epsilon(1e-2));
        CHECK(-dw == Approx(2 * mu * (1 + e) * vn / radius).epsilon(1e-2));
    }
}
