#include "laws/linear_dashpot.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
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

namespace {

// The damped oscillator of a linear spring–dashpot collision, m* = 1, K_N = 1, from h = 0 at
// t = 0 with approach speed 1: h(t) = e^{−ζt} sin(ω_d t)/ω_d.
struct DampedImpact {
    double zeta, omega_d;
    explicit DampedImpact(double e)
        : zeta(grains::linear_dashpot::damping_ratio(e)), omega_d(std::sqrt(1.0 - zeta * zeta)) {}
    double overlap(double t) const { return std::exp(-zeta * t) * std::sin(omega_d * t) / omega_d; }
    double rate(double t) const {
        return std::exp(-zeta * t) *
               (std::cos(omega_d * t) - zeta / omega_d * std::sin(omega_d * t));
    }
    double duration() const { return std::numbers::pi / omega_d; }
};

} // namespace

// Over a whole contact the dashpot's impulse is ∫ α ḣ dt = α (h(t_e) − h(t_s)) = 0. Sampled at
// t_k with the window rates, a contact starting at any phase of a step (the first sample seeing
// the free-flight h = u a, ḣ = u, as in md) gets Σ ḣ_w Δt = 0 up to the error of the quadratic
// overlaps at the ends, |h'''| s³/6 with s ≤ 3Δt/2 and |h'''| ≤ (1 + 4ζ²) u ω₀²: the bound
// 2 (1 + 4ζ²) (ω₀Δt)² u Δt. Plain sampling, Σ ḣ_k Δt, is off by up to a step's u Δt (asserted
// above 0.2 u Δt at some phase, so that the case tells the two apart).
TEST_CASE("the dashpot window rates sum to the exact impulse of a contact, whatever its phase",
          "[laws][linear]") {
    using namespace grains::linear_dashpot;
    for (double e : {0.9, 0.5, 0.1}) {
        const DampedImpact impact(e);
        const double alpha = 2.0 * impact.zeta;
        for (double steps : {50.0, 50.5, 100.5}) {
            const double dt = impact.duration() / steps;
            const double bound = 2.0 * (1.0 + 4.0 * impact.zeta * impact.zeta) * dt * dt * dt;
            double plain_worst = 0.0;
            for (int p = 0; p < 32; ++p) {
                const double a = dt * (p + 0.5) / 32; // the first sample, a after the start
                double sum = 0.0, plain = 0.0;
                DashpotPhase phase = DashpotPhase::inside;
                for (int k = 0;; ++k) {
                    const double t = a + k * dt;
                    const double h = k == 0 ? a : impact.overlap(t);
                    if (h <= 0.0 || t > impact.duration() + dt) {
                        break;
                    }
                    const double hdot = k == 0 ? 1.0 : impact.rate(t);
                    const DashpotRate w = dashpot_rate(h, hdot, 1.0, alpha, 1.0, dt, phase, k == 0);
                    sum += w.rate * dt;
                    plain += hdot * dt;
                    phase = w.phase;
                }
                INFO("e_N = " << e << ", τ_c/Δt = " << steps << ", start phase " << a / dt);
                CHECK(std::abs(sum) < bound);
                plain_worst = std::max(plain_worst, std::abs(plain));
            }
            CHECK(plain_worst > 0.2 * dt);
        }
    }
}

TEST_CASE("the dashpot rate is the sampled rate inside a contact", "[laws][linear]") {
    using namespace grains::linear_dashpot;
    const double dt = 1e-3;
    const DashpotRate deep =
        dashpot_rate(1.0, -2.0, 1.0, 0.5, 1.0, dt, DashpotPhase::inside, false);
    CHECK(deep.rate == -2.0);
    CHECK(deep.inside);
    CHECK(deep.phase == DashpotPhase::inside);
    // Near an end but with both window bounds in contact: still ḣ, exactly.
    const DashpotRate near =
        dashpot_rate(1.5e-3, -1.0, 1.0, 0.5, 1.0, dt, DashpotPhase::inside, false);
    CHECK(near.rate == -1.0);
    CHECK(near.inside);
    // The contact ends before the next sample: the rest of the impulse, −h̃(−Δt/2)/Δt.
    const DashpotRate end =
        dashpot_rate(0.4e-3, -1.0, 1.0, 0.5, 1.0, dt, DashpotPhase::inside, false);
    CHECK(end.phase == DashpotPhase::ended);
    CHECK(end.rate == Approx(-(0.4e-3 + 0.5e-3) / dt).epsilon(1e-3));
    // A sample after an `ended` one, still in contact, counts from h⁺ = 0.
    const DashpotRate after =
        dashpot_rate(0.4e-3, 1.0, 1.0, 0.5, 1.0, dt, DashpotPhase::ended, false);
    CHECK(after.rate > 0.0);
    CHECK(after.rate == Approx((0.4e-3 + 0.5e-3) / dt).epsilon(1e-3));
    // A first sample that cannot have started by free flight within the step (an initial
    // overlap at rest) is taken about the sample alone: no impulse from a guessed start.
    const DashpotRate rest = dashpot_rate(1.0, 0.0, 1.0, 0.5, 1.0, dt, DashpotPhase::inside, true);
    CHECK(rest.rate == 0.0);
}

// The first window's h(t_k + Δt/2) = u s (1 − g s/2) against the exact overlap of the damped
// impact, to its third-order error (|h'''| s³/6 with h''' = −ḣ − α ḧ ≈ α² − 1 near the start,
// so |h'''| ≤ 1 + 4ζ²; s ≤ 3Δt/2); and the second-sample rate, given the exact secant rate of the
// step before, against the exact ḣ(t_k): the secant is ḣ at mid-step up to h''' Δt²/24, the
// half step's extrapolation adds h''' Δt²/8, and the acceleration taken with the mid-step rate is
// off by α ḧ Δt/2 ≈ α² Δt/2: in all |h'''| Δt²/6 + α² Δt²/4 ≤ ((1 + 4ζ²)/6 + ζ²) Δt².
TEST_CASE("the first window's overlap and the second sample's rate follow the impact",
          "[laws][linear]") {
    using namespace grains::linear_dashpot;
    const DampedImpact impact(0.1);
    const double alpha = 2.0 * impact.zeta, dt = impact.duration() / 50.5;
    const double third = (1.0 + 4.0 * impact.zeta * impact.zeta);
    for (int p = 0; p < 16; ++p) {
        const double a = dt * (p + 0.5) / 16;
        const double s = a + 0.5 * dt;
        INFO("start phase " << a / dt);
        CHECK(std::abs(first_window_overlap(a, 1.0, alpha, dt) - impact.overlap(s)) <
              third * s * s * s / 6);
        const double t = a + dt; // the second sample
        const double half_rate = (impact.overlap(t) - impact.overlap(a)) / dt;
        CHECK(std::abs(second_sample_rate(impact.overlap(t), half_rate, 1.0, alpha, 1.0, dt) -
                       impact.rate(t)) < (third / 6 + impact.zeta * impact.zeta) * dt * dt);
    }
}
