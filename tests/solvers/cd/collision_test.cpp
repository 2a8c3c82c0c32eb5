// validation/cd/collision: head-on collisions of two grains, and a grain bouncing on a wall,
// against the restitution law that cd imposes at velocity level (validation/cd/README.md).
//
// What is exact. At the step that activates a contact, Newton's law U_N = (u⁺ + e_N u⁻)/(1 + e_N)
// with Signorini (r_N > 0 ⇒ U_N = 0) gives u⁺_N = −e_N u⁻_N, u⁻ the relative velocity at the
// start of the step; with the momentum kept, the post-collision velocities are those of the
// textbook impact, whatever Δt. A single contact is solved by the local solver in closed form
// (one nsgs sweep), so they come out to round-off; the tests assert the scene's solver tolerance
// (1e-10) relative to the approach speed, and measure ≈ 1e-16.
//
// What is not. The activation happens at a grid step, when the predicted gap closes within the
// step, not at the instant of contact: a dropped grain hits with the velocity of the start of
// that step, while its gap G_k is anywhere in (0, Δt(|v_k| + g Δt/2)]. The flights themselves
// are exact (the θ = ½ update of a constant acceleration is the parabola: x + v²/2g is kept to
// round-off), so the apex gap after an impact is, exactly,
//     h' = e² h + (1 − e²) G_k − (1 − e) Δt |v_k| / 2,
// and the tests bound h' − e² h by the range of G_k: (−(1 − e) Δt|v_k|/2, (1 − e²) Δt(|v_k| +
// g Δt/2) − (1 − e) Δt|v_k|/2] — an O(Δt) error, zero for e = 1.
#include "tests/solvers/cd/cd_validation_support.hpp"

#include <cmath>

using namespace grains;
using namespace grains::cd_validation;

namespace {

const char* name(int D) {
    return D == 2 ? "2d" : "3d";
}

// The two-grain collision: steps until the velocities change (the contact step), compares them
// with the impact law, then runs on to the end checking the energy at every step and that
// nothing else happens.
template <int D>
void check_pair(const std::string& file, double e) {
    const Scene<D> scene = load<D>(file, {"law.restitution=" + std::to_string(e)});
    ContactDynamics<D> cd(scene);
    State<D> s = scene.initial;
    cd.start(s);
    EnergyWatch<D> watch(scene, cd, s);
    const double m0 = scene.grains.mass[0], m1 = scene.grains.mass[1];
    Vec<D> v0 = s.velocity[0], v1 = s.velocity[1];
    Vec<D> n = Vec<D>::Zero();
    while (s.velocity[0] == v0 && s.time < scene.duration) {
        n = (s.position[1] - s.position[0]).normalized();
        watch.step();
    }
    REQUIRE(s.velocity[0] != v0);
    const double approach = (v0 - v1).dot(n);
    const double j = (1.0 + e) * m0 * m1 / (m0 + m1) * approach; // impulse on grain 1 along n
    const Vec<D> expected0 = v0 - j / m0 * n, expected1 = v1 + j / m1 * n;
    const double error =
        std::max((s.velocity[0] - expected0).norm(), (s.velocity[1] - expected1).norm()) / approach;
    INFO(file << ", e_N = " << e << ": contact at step " << cd.steps() << ", velocity error "
              << error << " of the approach speed");
    CHECK(error <= scene.cd.tolerance);
    CHECK(cd.last_solve().iterations == 1);
    // Relative normal velocity after: −e_N times before.
    CHECK((s.velocity[1] - s.velocity[0]).dot(n) == Approx(e * approach).margin(1e-15));
    v0 = s.velocity[0];
    v1 = s.velocity[1];
    watch.run_until(scene.duration);
    CHECK(watch.rises() == 0);
    // No further impulse: the grains separate (e > 0) or move on together (e = 0).
    CHECK((s.velocity[0] - v0).norm() <= 1e-15 * approach);
    CHECK((s.velocity[1] - v1).norm() <= 1e-15 * approach);
}

struct Bounce {
    double speed_before; // |v_k| at the start of the contact step
    double apex;         // gap at the apex of the following flight (or at rest)
};

// The dropped grain, stepped to the end: impacts found as the steps whose velocity change is not
// the free −g Δt; flights checked exact; every step checked not to raise the energy.
template <int D>
std::vector<Bounce> check_drop(double e, double duration) {
    const Scene<D> scene =
        load<D>(std::string("collision/drop_") + name(D) + ".toml",
                {"law.restitution=" + std::to_string(e), "duration=" + std::to_string(duration)});
    ContactDynamics<D> cd(scene);
    State<D> s = scene.initial;
    cd.start(s);
    EnergyWatch<D> watch(scene, cd, s);
    const double g = -scene.gravity[1], dt = cd.timestep(), R = 0.5 * scene.grains.diameter[0];
    const double h0 = s.position[0][1] - R;
    auto apex_of = [&] {
        return s.position[0][1] - R + s.velocity[0][1] * s.velocity[0][1] / (2 * g);
    };
    std::vector<Bounce> bounces;
    double h = h0;             // apex gap of the current flight
    double worst_flight = 0.0; // largest change of x + v²/2g over a flight step
    while (s.time < scene.duration - 0.5 * dt) {
        const double v = s.velocity[0][1];
        watch.step();
        const double dv = s.velocity[0][1] - v;
        if (std::abs(dv + g * dt) <= 1e-12 * g * dt) {
            worst_flight = std::max(worst_flight, std::abs(apex_of() - h));
            continue;
        }
        if (std::abs(v) < 100 * g * dt) {
            break; // the bounces have come down to the size of a step: the resting phase
        }
        // An impact: u⁺ = −e u⁻ exactly, and the apex gap within the activation bound.
        INFO(name(D) << ", e_N = " << e << ": impact " << bounces.size() + 1 << " at step "
                     << cd.steps() << ", speed " << -v);
        CHECK(std::abs(s.velocity[0][1] + e * v) <= 1e-12 * std::abs(v));
        const double h_next = apex_of();
        const double delta = h_next - e * e * h, a = std::abs(v) * dt;
        CHECK(delta > -(1 - e) * a / 2 - 1e-12);
        CHECK(delta <= (1 - e * e) * (a + g * dt * dt / 2) - (1 - e) * a / 2 + 1e-12);
        bounces.push_back({-v, h_next});
        h = h_next;
    }
    CHECK(worst_flight <= 1e-12 * h0);
    CHECK(watch.rises() == 0);
    if (e == 1.0) {
        CHECK(std::abs(watch.energy() - mechanical_energy(scene, scene.initial)) <=
              1e-12 * scene.grains.mass[0] * g * h0);
    }
    if (e == 0.0) {
        // Lands and stays: at rest from the impact on, at the gap h' of the bound.
        REQUIRE(bounces.size() == 1);
        CHECK(s.velocity[0].norm() <= 1e-15);
        CHECK(s.position[0][1] - R == Approx(bounces[0].apex).margin(1e-15));
    }
    return bounces;
}

} // namespace

TEST_CASE("cd collision: post-collision velocities exact for e_N = 0 and 0.5 and 1",
          "[solvers][cd][validation]") {
    for (const double e : {0.0, 0.5, 1.0}) {
        check_pair<2>("collision/pair_2d.toml", e);
        check_pair<3>("collision/pair_3d.toml", e);
        check_pair<2>("collision/unequal_2d.toml", e);
        check_pair<3>("collision/unequal_3d.toml", e);
    }
}

TEST_CASE("cd collision: a dropped grain bounces to e_N^2k h_0 within the activation error",
          "[solvers][cd][validation]") {
    for (const double e : {0.0, 0.5, 1.0}) {
        const double duration = e == 1.0 ? 12.0 : 6.0;
        const std::vector<Bounce> b2 = check_drop<2>(e, duration);
        const std::vector<Bounce> b3 = check_drop<3>(e, duration);
        REQUIRE(b2.size() == b3.size());
        CHECK(b2.size() >= (e == 0.0 ? 1u : 4u));
        // The accumulated bound: |h_k − e^{2k} h₀| ≤ Σ_j e^{2(k−j)} b_j, b_j the larger end of
        // the per-impact range above.
        double bound = 0.0, expected = 1.0;
        for (std::size_t k = 0; k < b2.size(); ++k) {
            const double a = b2[k].speed_before * 1e-3;
            bound = e * e * bound +
                    std::max((1 - e) * a / 2, (1 - e * e) * (a + 5e-7) - (1 - e) * a / 2);
            expected *= e * e;
            INFO("e_N = " << e << ", bounce " << k + 1 << ": apex " << b2[k].apex << " (2D), "
                          << b3[k].apex << " (3D), e^2k h0 = " << expected << ", bound " << bound);
            CHECK(std::abs(b2[k].apex - expected) <= bound + 1e-12);
            CHECK(b3[k].apex == Approx(b2[k].apex).margin(1e-12));
        }
    }
}
