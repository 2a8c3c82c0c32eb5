#pragma once
// The collision operator of ed: an instantaneous binary collision of rough disks or spheres with
// normal restitution e_N, tangential restitution e_T (−1 ≤ e_T ≤ 1) and Coulomb friction μ, in
// the two branches of Walton's model (O. R. Walton, Mech. Mater. 16 (1993) 239; S. Luding et al.,
// Phys. Rev. E 58 (1998) 3416, eqs. 2–8). docs/theory/ed.md derives every formula.
//
// Grain i meets body j (a grain, a fixed grain or a wall: infinite mass has inverse mass 0) along
// the unit normal n from i to j. The contact point moves, on j relative to i, at
//     g = v_j − v_i − (R_i ω_i + R_j ω_j) × n,      g_n = g·n < 0 approaching,  g_t = g − g_n n.
// An impulse P on j (−P on i) changes
//     v_i −= P/m_i,  v_j += P/m_j,  ω_i −= R_i (n × P)/I_i,  ω_j −= R_j (n × P)/I_j,
// hence g += P_n/m* + P_t/m_t, with 1/m* = 1/m_i + 1/m_j, 1/m_t = 1/m* + R_i²/I_i + R_j²/I_j
// (equal spheres m_t = m/7, equal disks m/6). The collision law:
//     normal       P_n = −(1 + e_N) m* g_n                             (g_n' = −e_N g_n)
//     sticking     P_t = −(1 + e_T) m_t g_t                            (g_t' = −e_T g_t)
//     sliding      P_t = −μ P_n t̂,  t̂ = g_t/|g_t|,   when μ P_n < (1 + e_T) m_t |g_t|
// i.e. |P_t| = min((1 + e_T) m_t |g_t|, μ P_n): Coulomb's bound decides the branch. Luding's
// tangential restitution β = min(e_T, −1 + μ (1 + e_N)(m*/m_t) |g_n|/|g_t|) is the same rule.
// e_T = −1 (or μ = 0) is the smooth collision: no tangential impulse.
//
// Energy. The kinetic energy lost in the relative motion is
//     𝒟 = (1 − e_N²) m* g_n²/2 + p (|g_t| − p/(2 m_t)),   p = |P_t|,
// (the second term is (1 − e_T²) m_t |g_t|²/2 when sticking), ≥ 0 for e_N ≤ 1 and |e_T| ≤ 1. A
// body of imposed motion (wall, fixed grain) also does work 𝒲 = −P·u_j on grain i, u_j the
// velocity of its contact point; then ΔE_i = 𝒲 − 𝒟.
//
// A massive load-controlled wall (docs/theory/ed.md, "Driven boundaries") has mass M along its
// normal and infinite mass across it (its tangential velocity is imposed): its inverse mass is
// the tensor n nᵀ/M, which the contact frame diagonalises, so the law above holds with
//     1/m* = 1/m_i + 1/M,     1/m_t = 1/m_i + R_i²/I_i
// (ImpactBody::normal_inverse_mass = 1/M), and 𝒟 keeps its form (the energy lost is
// −P·(g⁻ + g⁺)/2, which splits into the normal and tangential terms when n nᵀ/M is diagonal in
// that frame). The wall's velocity changes, so its work on grain i is 𝒲 = −P·(u⁻ + u⁺)/2.
#include "core/space.hpp"

#include <cmath>

namespace grains::ed {

// What the operator reads of each body at the instant of the collision.
template <int D>
struct ImpactBody {
    Vec<D> v = Vec<D>::Zero();
    Spin<D> w = zero_spin<D>();
    double inverse_mass = 0.0;        // 0: infinite mass (wall, fixed grain)
    double inverse_inertia = 0.0;     // 0 likewise
    double radius = 0.0;              // lever arm to the contact point; 0 for a wall
    double normal_inverse_mass = 0.0; // inverse mass along the contact normal only (1/M of a
                                      // massive wall; 0 otherwise)
};

struct ImpactLaw {
    double restitution = 1.0;            // e_N ∈ [0, 1]
    double tangential_restitution = 0.0; // e_T ∈ [−1, 1]
    double friction = 0.0;               // μ ≥ 0
};

template <int D>
struct Impact {
    Vec<D> impulse = Vec<D>::Zero();    // P = P_n n + P_t, on j (−P on i)
    Vec<D> tangential = Vec<D>::Zero(); // P_t: the part that turns the grains
    bool rough = false;                 // P_t ≠ 0 (else the spins are left exactly alone)
    double normal_velocity = 0.0;       // g_n before the collision (< 0 approaching)
    double dissipated = 0.0;            // 𝒟 ≥ 0
    bool sliding = false;               // Coulomb's bound μ P_n was below the sticking impulse
};

// Relative velocity of the contact point of j with respect to that of i (see above).
template <int D>
inline Vec<D> contact_velocity(const Vec<D>& n, const ImpactBody<D>& i, const ImpactBody<D>& j) {
    const Spin<D> w = i.radius * i.w + j.radius * j.w;
    return j.v - i.v - cross(w, n);
}

// The impulse of the collision, from the bodies' velocities; changes nothing. The normal
// approach speed g_n is the caller's: the same number its event detection used (u·ℓ/|ℓ|, or a
// wall's gap rate), so that detection and collision agree on whether the bodies approach; with
// g_n ≥ 0 the impulse is zero.
template <int D>
inline Impact<D> collision_impulse(const Vec<D>& n, double gn, const ImpactBody<D>& i,
                                   const ImpactBody<D>& j, const ImpactLaw& law) {
    Impact<D> out;
    out.normal_velocity = gn;
    if (!(gn < 0.0)) {
        return out;
    }
    const Vec<D> g = contact_velocity<D>(n, i, j);
    const double inverse_m_star =
        i.inverse_mass + j.inverse_mass + i.normal_inverse_mass + j.normal_inverse_mass;
    const double m_star = 1.0 / inverse_m_star;
    const double pn = -(1.0 + law.restitution) * m_star * gn;
    out.dissipated = 0.5 * (1.0 - law.restitution * law.restitution) * m_star * gn * gn;
    out.impulse = pn * n;

    const Vec<D> gt = g - g.dot(n) * n;
    const double gt_norm = gt.norm();
    const double inverse_m_t = i.inverse_mass + j.inverse_mass +
                               i.radius * i.radius * i.inverse_inertia +
                               j.radius * j.radius * j.inverse_inertia;
    const double stick = (1.0 + law.tangential_restitution) * gt_norm / inverse_m_t;
    const double coulomb = law.friction * pn;
    out.sliding = !(stick <= coulomb);
    const double p = out.sliding ? coulomb : stick;
    if (p > 0.0 && gt_norm > 0.0) {
        out.tangential = -(p / gt_norm) * gt;
        out.rough = true;
        out.impulse += out.tangential;
        out.dissipated += p * (gt_norm - 0.5 * p * inverse_m_t);
    }
    return out;
}

// Applies the impulse P on j (−P on i) to the two bodies' velocities and spins. The spins see
// n × P = n × P_t, computed from P_t: a smooth collision leaves them exactly as they were (n × P
// from P = P_n n would leave round-off spins).
template <int D>
inline void apply_impulse(const Vec<D>& n, const Impact<D>& impact, ImpactBody<D>& i,
                          ImpactBody<D>& j) {
    i.v -= i.inverse_mass * impact.impulse;
    j.v += j.inverse_mass * impact.impulse;
    if (i.normal_inverse_mass > 0.0 || j.normal_inverse_mass > 0.0) {
        const Vec<D> pn = impact.impulse.dot(n) * n;
        i.v -= i.normal_inverse_mass * pn;
        j.v += j.normal_inverse_mass * pn;
    }
    if (impact.rough) {
        const auto nxP = cross(n, impact.tangential);
        i.w -= (i.radius * i.inverse_inertia) * nxP;
        j.w -= (j.radius * j.inverse_inertia) * nxP;
    }
}

} // namespace grains::ed
