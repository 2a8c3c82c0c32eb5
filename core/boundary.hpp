#pragma once
// Boundaries: the box (with its periodic axes) and walls as half-spaces.
//
// Periodic axes. Positions are kept wrapped into [lower, upper) on periodic axes; each grain
// counts how many box lengths it has been wrapped by (State::image), like LAMMPS's image flags,
// so that unwrapped trajectories can be recovered and contacts keep their identity across wraps.
//
// A contact between grain i and the periodic image of grain j uses the branch vector
//     ℓ = x_j + s ⊙ L − x_i,        s ∈ ℤ^D (the "shift"), L = upper − lower,
// with s nonzero only on periodic axes. In contact keys the shift is stored in its
// wrap-invariant form  s' = s + n_i − n_j  (n = image counters), which does not change when
// either grain is wrapped.
#include "core/errors.hpp"
#include "core/number_text.hpp"
#include "core/space.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

namespace grains {

template <int D>
using ImageCount = Eigen::Matrix<std::int32_t, D, 1>;

template <int D>
struct Box {
    bool defined = false; // no [box] table: no periodic axes, grid bounds from the grains
    Vec<D> lower = Vec<D>::Zero();
    Vec<D> upper = Vec<D>::Zero();
    std::array<bool, D> periodic{};

    Vec<D> length() const { return upper - lower; }

    bool any_periodic() const {
        for (bool p : periodic) {
            if (p) {
                return true;
            }
        }
        return false;
    }

    static constexpr double max_wraps = 1 << 30;

    // Wraps x into [lower, upper) on periodic axes, counting the wraps in n. A non-finite
    // coordinate is left alone: divergence is the method's to report, not the box's.
    void wrap(Vec<D>& x, ImageCount<D>& n) const {
        for (int a = 0; a < D; ++a) {
            if (!periodic[a] || !std::isfinite(x[a])) {
                continue;
            }
            const double L = upper[a] - lower[a];
            if (x[a] >= lower[a] && x[a] < upper[a]) {
                continue;
            }
            const double k = std::floor((x[a] - lower[a]) / L);
            // Image counters are 32-bit, and x − k L keeps no digit of x once k L is 2⁵³ times
            // L: a grain that far out has diverged (a velocity far too large for the step).
            if (!(std::abs(k) < max_wraps)) {
                throw RunFailure("a grain reached " + six_digits(x[a]) + " on periodic axis " +
                                 std::to_string(a) + ", " + six_digits(k) +
                                 " box lengths away: the run diverged " +
                                 "(a velocity too large for the time step)");
            }
            x[a] -= k * L;
            n[a] += static_cast<std::int32_t>(k);
            // Rounding can leave x exactly on the upper face or a hair below the lower one.
            if (x[a] >= upper[a]) {
                x[a] -= L;
                ++n[a];
            } else if (x[a] < lower[a]) {
                x[a] += L;
                --n[a];
            }
        }
    }

    // s ⊙ L for an integer shift s (zero on non-periodic axes by construction of s).
    template <class Shift>
    Vec<D> offset(const Shift& s) const {
        Vec<D> o;
        for (int a = 0; a < D; ++a) {
            o[a] = static_cast<double>(s[a]) * (upper[a] - lower[a]);
        }
        return o;
    }
};

// A wall is the half-space {x : (x − p)·n ≥ 0}: grains stay on the side the unit normal n points
// to. Its reference point moves with the imposed velocity: p(t) = point + velocity · t.
//
// Its material, for the Hertz law: youngs_modulus ≤ 0 means "the grains' material", +∞ a rigid
// wall (1/E = 0); poisson_ratio < 0 likewise means the grains' ν.
template <int D>
struct Wall {
    Vec<D> point = Vec<D>::Zero();
    Vec<D> normal = Vec<D>::UnitY();
    Vec<D> velocity = Vec<D>::Zero();
    double youngs_modulus = 0.0;
    double poisson_ratio = -1.0;

    // The reference point at time t: the one law of a wall's imposed motion, which every method
    // and the neighbour search use.
    Vec<D> point_at(double t) const { return point + velocity * t; }
};

} // namespace grains
