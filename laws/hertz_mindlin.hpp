#pragma once
// Hertz normal force and Mindlin tangential stiffness (PHYSICS.md §1; Johnson 1985 §4.2, §7.2;
// Mindlin & Deresiewicz 1953), for a pair of spheres of radii R_i, R_j, moduli E_i, E_j and
// Poisson ratios ν_i, ν_j at overlap h:
//
//     1/R* = 1/R_i + 1/R_j          (a wall: 1/R_j = 0)
//     1/E* = (1 − ν_i²)/E_i + (1 − ν_j²)/E_j     (a rigid wall: 1/E_j = 0)
//     1/G* = (2 − ν_i)/G_i + (2 − ν_j)/G_j,  G = E / (2(1 + ν))
//     F_N  = (4/3) E* √R* h^{3/2} = k_n h^{3/2},    elastic energy (2/5) k_n h^{5/2}
//     dF_T/dδ = 8 G* √(R* h) = k_t √h               (the "no-slip" Mindlin stiffness)
//
// For two equal grains of diameter d, E, ν these are the seed's forms:
// F_N = E d^{1/2} h^{3/2} / (3(1 − ν²)) and dF_T/dδ = E d^{1/2} h^{1/2} / ((2 − ν)(1 + ν)).
#include <cmath>

namespace grains::hertz_mindlin {

struct Material {
    double youngs_modulus = 0.0; // E; 0 with rigid = true
    double poisson_ratio = 0.3;  // ν
    bool rigid = false;          // 1/E = 0, 1/G = 0 (an undeformable wall)
};

inline double shear_modulus(const Material& m) {
    return m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
}

// 1/E* contributions; a rigid body contributes 0.
inline double compliance(const Material& m) {
    return m.rigid ? 0.0 : (1.0 - m.poisson_ratio * m.poisson_ratio) / m.youngs_modulus;
}
inline double shear_compliance(const Material& m) {
    return m.rigid ? 0.0 : (2.0 - m.poisson_ratio) / shear_modulus(m);
}

inline double effective_modulus(const Material& a, const Material& b) {
    return 1.0 / (compliance(a) + compliance(b));
}
inline double effective_shear_modulus(const Material& a, const Material& b) {
    return 1.0 / (shear_compliance(a) + shear_compliance(b));
}

// Prefactors of a pair: F_N = normal * h^{3/2}, dF_T/dδ = tangential * h^{1/2}.
struct PairStiffness {
    double normal = 0.0;     // (4/3) E* √R*
    double tangential = 0.0; // 8 G* √R*
};

inline PairStiffness pair_stiffness(const Material& a, const Material& b, double reduced_radius) {
    const double root = std::sqrt(reduced_radius);
    return {4.0 / 3.0 * effective_modulus(a, b) * root, 8.0 * effective_shear_modulus(a, b) * root};
}

inline double normal_force(const PairStiffness& k, double h) {
    return k.normal * h * std::sqrt(h);
}
inline double normal_energy(const PairStiffness& k, double h) {
    return 0.4 * k.normal * h * h * std::sqrt(h);
}
inline double tangential_stiffness(const PairStiffness& k, double h) {
    return k.tangential * std::sqrt(h);
}

} // namespace grains::hertz_mindlin
