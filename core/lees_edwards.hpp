#pragma once
// Lees–Edwards boundary conditions: a periodic box sheared along axis 0 (flow, x) with its
// gradient along axis 1 (y), both axes periodic (Lees & Edwards, J. Phys. C 5, 1921 (1972);
// Allen & Tildesley, Computer Simulation of Liquids, 2nd ed., §3.10.2 and code 3.6).
//
// The images of the box above (below) it along y move along x at +u (−u), u = γ̇ L_1 the
// velocity jump across the box, and are displaced along x by +Δ (−Δ), the shear offset
// Δ(t) = γ̇ L_1 t, kept wrapped into [−L_0/2, L_0/2) (wrap_shear_offset). The image of grain j
// under the shift s (s ∈ ℤ^D, nonzero only on periodic axes) is then at
//     x_j + s ⊙ L + s_1 Δ e_0,        velocity v_j + s_1 u e_0,
// the branch vector the neighbour search lists (core/neighbour_search.hpp).
//
// Wrap (wrap_lees_edwards). A grain that leaves the box through the y faces by k periods
// (k = floor((x_1 − lower_1) / L_1), k > 0 upward) re-enters as its image under s_1 = −k:
//     x_1 ← x_1 − k L_1,    x_0 ← x_0 − k Δ,    v_0 ← v_0 − k u,    n_1 ← n_1 + k,
// then x_0, and any other periodic axis, is wrapped as Box::wrap does, n_a counting those wraps.
// The axis-0 counter n_0 thus counts whole periods L_0 only, removed after the shift by −k Δ; the
// Lees–Edwards displacements are not in any counter. At a fixed Δ this keeps the wrap-invariant
// shift s′ = s + n_i − n_j of core/boundary.hpp: the image x_j + s ⊙ L + s_1 Δ e_0 of the wrapped
// grain, with s shifted by the wraps, is the same point. When Δ itself is wrapped by ∓L_0, the
// image named s across the y boundary becomes s + (±s_1) e_0: callers that key contacts by shift
// re-key those pairs then.
#include "core/boundary.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace grains {

// Δ wrapped into [−L_0/2, L_0/2) (length_0 = L_0 > 0). A non-finite Δ is returned as is.
inline double wrap_shear_offset(double offset, double length_0) {
    if (!std::isfinite(offset)) {
        return offset;
    }
    const double half = 0.5 * length_0;
    if (offset >= -half && offset < half) {
        return offset;
    }
    double wrapped = offset - std::floor((offset + half) / length_0) * length_0;
    // Rounding can leave the result on the upper end or a hair below the lower one.
    if (wrapped >= half) {
        wrapped -= length_0;
    } else if (wrapped < -half) {
        wrapped += length_0;
    }
    return wrapped;
}

// s ⊙ L + s_1 Δ e_0, the offset of the image of grain j under the shift s (branch vector
// ℓ = x_j + offset − x_i), its axis-0 component summed as s_0 L_0 + s_1 Δ: the order of the
// neighbour search's contract (core/neighbour_search.hpp), so that ℓ is the vector it tested.
template <int D, class Shift>
Vec<D> lees_edwards_offset(const Box<D>& box, const Shift& s, double shear_offset) {
    Vec<D> o = box.offset(s);
    o[0] = o[0] + static_cast<double>(s[1]) * shear_offset;
    return o;
}

// Wraps x into [lower, upper) on the periodic axes of a Lees–Edwards box (axes 0 and 1 periodic,
// else std::invalid_argument), with the velocity jump and shift across the y faces of the header
// comment: shear_offset = Δ (length), velocity_jump = u = γ̇ L_1 (length / time). n counts the
// wraps of each axis: n_1 the crossings of the y faces (upward positive), n_0 the periods L_0
// removed from x_0 after the shift. A non-finite coordinate is left alone, as Box::wrap does; a
// grain more than Box::max_wraps periods away throws RunFailure (a diverged run).
template <int D>
void wrap_lees_edwards(const Box<D>& box, Vec<D>& x, Vec<D>& v, ImageCount<D>& n,
                       double shear_offset, double velocity_jump) {
    if (!(box.defined && box.periodic[0] && box.periodic[1])) {
        throw std::invalid_argument("Lees-Edwards wrap: axes 0 and 1 must be periodic");
    }
    const double lower = box.lower[1];
    const double upper = box.upper[1];
    if (std::isfinite(x[1]) && !(x[1] >= lower && x[1] < upper)) {
        const double L = upper - lower;
        double k = std::floor((x[1] - lower) / L);
        if (!(std::abs(k) < Box<D>::max_wraps)) {
            throw RunFailure("a grain reached " + six_digits(x[1]) + " on periodic axis 1, " +
                             six_digits(k) + " box lengths away: the run diverged " +
                             "(a velocity too large for the time step)");
        }
        x[1] -= k * L;
        // Rounding can leave x exactly on the upper face or a hair below the lower one.
        if (x[1] >= upper) {
            x[1] -= L;
            k += 1.0;
        } else if (x[1] < lower) {
            x[1] += L;
            k -= 1.0;
        }
        x[0] -= k * shear_offset;
        v[0] -= k * velocity_jump;
        n[1] += static_cast<std::int32_t>(k);
    }
    // Axis 1 is now inside [lower, upper): Box::wrap leaves it and wraps axis 0 (and axis 2).
    box.wrap(x, n);
}

} // namespace grains
