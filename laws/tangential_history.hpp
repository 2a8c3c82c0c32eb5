#pragma once
// Transport of the tangential spring of a lasting contact (PHYSICS.md §1: objectivity).
//
// The elastic tangential force F_T is stored with the contact, in space coordinates. Between two
// steps the pair moves: its normal turns from n⁰ to n, and the pair spins about n. Before the
// increment of the step is added, F_T is carried along with the pair's rigid motion:
//   1. rotated by the smallest rotation taking n⁰ to n (Rodrigues: axis n⁰ × n), which is what
//      rolling or a rigid rotation of the pair about an axis ⊥ n does to the contact frame;
//   2. in 3D, rotated about n by the angle ω̄·n Δt, with ω̄ = (ω_i + ω_j)/2 the mean spin of the
//      pair (a rigid rotation of the pair about n turns the tangent plane by exactly that);
//   3. cleaned of the normal component that round-off leaves, keeping its magnitude.
// Under any rigid motion of the pair the stored force then turns with the pair and keeps its
// magnitude, so that the spring neither creates nor destroys energy (tested).
// In 2D the tangent plane is a line: step 1 alone is the exact rotation, step 2 does not exist.
#include "core/space.hpp"

#include <cmath>

namespace grains::tangential_history {

// Rotates v by the rotation of smallest angle that takes the unit vector a to the unit vector b.
template <int D>
inline Vec<D> rotate_between(const Vec<D>& v, const Vec<D>& a, const Vec<D>& b) {
    if constexpr (D == 2) {
        const double c = a.dot(b), s = cross(a, b);
        return Vec<2>(c * v.x() - s * v.y(), s * v.x() + c * v.y());
    } else {
        const Vec<3> axis = a.cross(b); // sin θ k
        const double c = a.dot(b);      // cos θ
        if (c <= -1.0 + 1e-12) {
            return -v; // a half turn: no contact normal flips within one step in practice
        }
        // Rodrigues with k sin θ = axis, (1 − cos θ)/sin²θ = 1/(1 + cos θ).
        return v * c + axis.cross(v) + axis * (axis.dot(v) / (1.0 + c));
    }
}

// Rotation of v about the unit vector n by the angle φ. The angle of one step is small (ω̄·n Δt,
// about 10⁻³ for a grain spinning at a turn per fifty contact durations): below |φ| = 5·10⁻³
// the series 1 − cos φ = φ²/2 − φ⁴/24 and sin φ = φ − φ³/6 + φ⁵/120 are exact to round-off (the
// next terms, φ⁶/720 and φ⁷/5040, are below 2.2·10⁻¹⁷), and cost no sin or cos.
inline Vec<3> rotate_about(const Vec<3>& v, const Vec<3>& n, double phi) {
    const double phi2 = phi * phi;
    double one_minus_c, s;
    if (phi2 < 2.5e-5) {
        constexpr double sixth = 1.0 / 6.0, twenty_fourth = 1.0 / 24.0;
        constexpr double hundred_twentieth = 1.0 / 120.0;
        one_minus_c = phi2 * (0.5 - phi2 * twenty_fourth);
        s = phi * (1.0 - phi2 * (sixth - phi2 * hundred_twentieth));
    } else {
        one_minus_c = 1.0 - std::cos(phi);
        s = std::sin(phi);
    }
    return v * (1.0 - one_minus_c) + n.cross(v) * s + n * (n.dot(v) * one_minus_c);
}

// Carries the stored tangential force f from the old normal n0 to the new normal n, with the
// pair's mean spin ω̄ over the step Δt (3D only).
template <int D>
inline Vec<D> transport(const Vec<D>& f, const Vec<D>& n0, const Vec<D>& n,
                        const Spin<D>& mean_spin, double dt) {
    Vec<D> g = rotate_between<D>(f, n0, n);
    if constexpr (D == 3) {
        g = rotate_about(g, n, mean_spin.dot(n) * dt);
    } else {
        (void)mean_spin;
        (void)dt;
    }
    const double magnitude2 = g.squaredNorm();
    g -= g.dot(n) * n;
    const double cleaned2 = g.squaredNorm();
    if (cleaned2 > 0.0) {
        g *= std::sqrt(magnitude2 / cleaned2);
    }
    return g;
}

} // namespace grains::tangential_history
