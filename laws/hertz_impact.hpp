#pragma once
// Closed-form Hertz impact of two elastic spheres (Johnson 1985, §11.4; the form used by Chung
// & Ooi 2011, "Benchmark tests for verifying discrete element modelling codes at particle impact
// level", Granular Matter 13, eqs. for tests 1–3):
//
//     1/m* = 1/m1 + 1/m2,   1/R* = 1/R1 + 1/R2,   1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2
//     F_N  = (4/3) E* √R* δ^{3/2}
//     δ_max = (15 m* v² / (16 E* √R*))^{2/5}       v: relative normal approach speed
//     t_c  = 2.94328 δ_max / v                     (2.94328… = 2 ∫₀¹ dx/√(1 − x^{5/2}))
//     F_max = (4/3) E* √R* δ_max^{3/2}
//
// A rigid wall has 1/R2 = 0 and 1/E2 = 0. The seed writes the same law with the diameter:
// F_N = E d^{1/2} h^{3/2} / (3(1 − ν²)) for two equal spheres of diameter d (R* = d/4,
// E* = E/(2(1 − ν²))): (4/3) · E/(2(1 − ν²)) · (d/4)^{1/2} = E d^{1/2}/(3(1 − ν²)).
#include <cmath>

namespace grains::hertz_impact {

// 2 ∫₀¹ dx / √(1 − x^{5/2}) = 2 √π Γ(7/5) / Γ(9/10), the Hertz duration coefficient
// (Chung & Ooi print it truncated as 2.9432).
inline constexpr double duration_coefficient = 2.943275184324706;

inline double effective_modulus(double e1, double nu1, double e2, double nu2) {
    return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
}

// Sphere of modulus e1, ν1 on a rigid body (1/E2 = 0).
inline double effective_modulus_on_rigid(double e1, double nu1) {
    return e1 / (1.0 - nu1 * nu1);
}

inline double max_overlap(double m_star, double r_star, double e_star, double v) {
    return std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
}

inline double duration(double m_star, double r_star, double e_star, double v) {
    return duration_coefficient * max_overlap(m_star, r_star, e_star, v) / v;
}

inline double max_force(double m_star, double r_star, double e_star, double v) {
    const double d = max_overlap(m_star, r_star, e_star, v);
    return 4.0 / 3.0 * e_star * std::sqrt(r_star) * d * std::sqrt(d);
}

} // namespace grains::hertz_impact
