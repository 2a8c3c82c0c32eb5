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
#include <cmath>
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

} // namespace grains::linear_dashpot
