#pragma once
// Linear unilateral spring with a normal viscous dashpot (PHYSICS.md §1; seed §2.1.2, eq. 6):
//
//     F_N = K_N h + α_N dh/dt      while the contact lasts,
//
// for a pair of reduced mass m* = m_i m_j/(m_i + m_j) (m* = m for a grain on a wall). The
// relative normal motion is a damped oscillator of natural frequency ω0 = √(K_N/m*) and
// critical damping α_c = 2 √(m* K_N) (= √(2 m K_N) for two equal grains of mass m). With the
// damping ratio ζ = α_N/α_c < 1 and the contact lasting until h returns to 0:
//
//     duration     τ_c = π / √(K_N/m* − (α_N/(2 m*))²)   (= π [2K_N/m − (α_N/m)²]^{−1/2}, eq. 6)
//     restitution  e_N = exp(−π ζ / √(1 − ζ²))           (the seed's formula corrected)
//     inverse      ζ   = −ln e_N / √(π² + ln² e_N)
//
// These closed forms are for the "h back to 0" end of contact; a law that ends the contact
// when the total force vanishes has other ones (see the md method's documentation).
//
// Time-stepped dashpot (docs/theory/linear-dashpot.md, "The dashpot in a time-stepped run").
// Velocity Verlet applies the force sampled at t_k over the kick window [t_k − Δt/2, t_k + Δt/2].
// The dashpot force α ḣ jumps from 0 to α u where the contact starts and back to 0 where it
// ends; sampled as it is, its first and last samples act over whole windows whatever part of them
// the contact covers, an impulse error α u (φ − 1/2) Δt at each end (φ the phase of the end within
// a step) and a first-order error of e_N. Its exact impulse over a window is α times the change of
// h⁺ across the part of the window in contact, α [h⁺(t_k + Δt/2) − h⁺(t_k − Δt/2)]; md applies it
// as the force α ḣ_w, ḣ_w that change divided by Δt (dashpot_rate), with the overlaps at the
// window's bounds taken from the pair's own quadratic motion about the sample,
//     h̃(s) = h + ḣ s + ḧ s²/2,   ḧ = −(K_N h + α ḣ)/m*,
// and, at the first sample, from the start: the pair was in free flight at speed u = ḣ until
// t_s = t_k − h/u (exact: the samples before had no contact force), then decelerated by the
// dashpot at the rate α u/m*, so that h(t_k + Δt/2) = u s (1 − α s/2m*), s = t_k + Δt/2 − t_s.
// Inside a contact (h̃ > 0 at both bounds) the rate is ḣ itself. A sample whose h̃(t_k + Δt) ≤ 0
// (the contact ends before the next sample) takes the rest of the impulse, −α h̃⁺(t_k − Δt/2);
// it is then `ended`, and a sample still in contact after it counts its window from h⁺ = 0.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace grains::linear_dashpot {

// ζ such that a binary collision returns e_N; ζ = 1 (critical) for e_N = 0.
inline double damping_ratio(double restitution) {
    if (restitution <= 0.0) {
        return 1.0;
    }
    const double l = -std::log(restitution);
    return l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

inline double restitution(double damping_ratio) {
    if (damping_ratio >= 1.0) {
        return 0.0;
    }
    return std::exp(-std::numbers::pi * damping_ratio /
                    std::sqrt(1.0 - damping_ratio * damping_ratio));
}

inline double critical_damping(double reduced_mass, double kn) {
    return 2.0 * std::sqrt(reduced_mass * kn);
}

// τ_c; infinite when the pair is critically or over-damped (the contact never ends by h = 0).
// Computed through ζ = α/α_c, τ_c = π / (ω0 √(1 − ζ²)), so that a critical dashpot (α = α_c,
// e_N = 0) gives ζ = 1 exactly: the difference k_n/m* − (α/2m*)² rounds to a tiny number of
// either sign there, and a tiny positive one would give a huge finite τ_c.
inline double collision_duration(double reduced_mass, double kn, double alpha) {
    const double zeta = alpha / critical_damping(reduced_mass, kn);
    if (!(zeta < 1.0)) {
        return std::numeric_limits<double>::infinity();
    }
    return std::numbers::pi / (std::sqrt(kn / reduced_mass) * std::sqrt(1.0 - zeta * zeta));
}

inline double reduced_mass(double mi, double mj) {
    return mi * mj / (mi + mj);
}

// Where a sample stands in its contact, carried from one sample to the next.
enum class DashpotPhase : std::uint8_t {
    inside = 0,  // the previous window ended inside the contact (or no previous sample)
    started = 1, // the previous sample was the first of the contact
    ended = 2,   // the previous sample took the dashpot impulse up to the predicted end
};

// h(t_k + Δt/2) at the first sample of a contact that started within the last step, overlap
// 0 < h ≤ ḣ Δt, free-flight approach speed ḣ > 0 (see the header), for the dashpot deceleration
// rate g = α/m*: s = h/ḣ + Δt/2 ≤ 3Δt/2 since the start, and u s (1 − g s/2), which peaks at
// s = 1/g, is increasing there for Δt ≤ τ_c/10 (g Δt ≤ 0.63); s is capped at 1/g beyond.
inline double first_window_overlap(double h, double hdot, double g, double dt) {
    const double s = (h + 0.5 * hdot * dt) / hdot;
    const double capped = g > 0.0 ? std::min(s, 1.0 / g) : s;
    return hdot * capped * (1.0 - 0.5 * g * capped);
}

// ḣ at the second sample of a contact: the first sample's force is its window's impulse over Δt,
// not the force at t_k, so that the end-of-step estimate v_{k+1/2} + F_k Δt/2m, which assumes F_k
// goes on, is off by a first-order amount; the pair's own acceleration at overlap h is used
// instead, ḣ = ḣ_{k+1/2} − (Δt/2)(K_N h + α ḣ_{k+1/2})/m*, from the half-step rate hdot_half.
inline double second_sample_rate(double h, double hdot_half, double kn, double alpha,
                                 double inverse_reduced_mass, double dt) {
    return hdot_half - 0.5 * dt * inverse_reduced_mass * (kn * h + alpha * hdot_half);
}

struct DashpotRate {
    double rate;        // ḣ_w: the dashpot force is α ḣ_w
    DashpotPhase phase; // for the next sample
    bool inside;        // the window lies inside the contact: ḣ_w = ḣ
};

// The dashpot rate ḣ_w of a sample of a contact at overlap h > 0, rate ḣ (see the header): the
// first sample of the contact (`first`), or one after a sample of the given phase. A sample deeper
// than 2 |ḣ| Δt is inside the contact at both bounds of its window and at t_k + Δt, and costs a
// comparison: |ḧ| Δt² ≤ (ω₀Δt)² h + 2ζω₀Δt |ḣ| Δt < h/4 + |ḣ| Δt for Δt ≤ τ_c/10, so that
// h̃(Δt) > 7h/8 − 3|ḣ| Δt/2 > 0 (a larger step, allowed by [md] allow_large_timestep, may take
// a sample near an end for an inside one: md's plain sampling there).
inline DashpotRate dashpot_rate(double h, double hdot, double kn, double alpha,
                                double inverse_reduced_mass, double dt, DashpotPhase previous,
                                bool first) {
    const double g = alpha * inverse_reduced_mass;
    if (first) {
        if (hdot > 0.0 && h <= hdot * dt) {
            return {first_window_overlap(h, hdot, g, dt) / dt, DashpotPhase::started, false};
        }
        // Not a start from free flight within the last step (an initial overlap, a grazing
        // contact already separating): the window is taken about the sample alone.
        previous = DashpotPhase::inside;
    }
    if (previous == DashpotPhase::inside && h > 2.0 * std::abs(hdot) * dt) {
        return {hdot, DashpotPhase::inside, true};
    }
    const double hddot = -inverse_reduced_mass * (kn * h + alpha * hdot);
    auto overlap = [&](double s) { return h + s * (hdot + 0.5 * hddot * s); };
    const double lower = previous == DashpotPhase::ended ? 0.0 : std::max(overlap(-0.5 * dt), 0.0);
    if (overlap(dt) <= 0.0) {
        return {-lower / dt, DashpotPhase::ended, false};
    }
    const double upper = std::max(overlap(0.5 * dt), 0.0);
    if (previous != DashpotPhase::ended && lower > 0.0 && upper > 0.0) {
        return {hdot, DashpotPhase::inside, true}; // h̃(Δt/2) − h̃(−Δt/2) = ḣ Δt
    }
    return {(upper - lower) / dt, DashpotPhase::inside, false};
}

} // namespace grains::linear_dashpot
