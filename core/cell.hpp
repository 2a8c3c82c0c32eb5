#pragma once
// The periodic cell: its drive (CellDrive, in the scene: the [cell] table) and its current
// geometry (Cell, in the state), with the one answer every method uses to where a periodic image
// is and how fast it moves (docs/theory/boundaries.md, "Periodic cell").
//
// Geometry. The cell is the box [lower, upper) with L = upper − lower, periodic on the axes the
// scene says (every axis for a [cell] table). A deformable cell is h(t) = diag(L(t)) plus the
// Lees–Edwards shear term: the image of grain j across the gradient axis 1 (raw shift s_1 = ±1)
// is displaced along the flow axis 0 by s_1 Δ, Δ the Lees–Edwards offset, kept in
// [−L_0/2, L_0/2) with its wraps counted (Δ_total = Δ + w L_0, continuous in time). So
//     offset(s)         = s ⊙ L + s_1 Δ e_0,
//     velocity_jump(s)  = s ⊙ L̇ + s_1 γ̇ L_1 e_0,
// and the image of grain j is at x_j + offset(s) moving at v_j + velocity_jump(s). Velocities
// are the grains' lab-frame velocities; the mean flow of the cell is the affine field
//     u(x) = (L̇ ⊙ (x − c)) ⊘ L + γ̇ (x_1 − c_1) e_0        (c the cell's centre),
// which the peculiar velocity v − u(x) is taken from. The cell's faces move at ±L̇/2 about its
// fixed centre; L̇ is constant on a strain-rate axis, L̇ = ε̇ L(0) (ε̇ an engineering strain rate:
// L(t) = L(0)(1 + ε̇ t), so that grains flying at u(x(0)) stay on the affine map of their start,
// to round-off), and set at every step from the stress on a stress axis.
//
// Wrapping. A grain that leaves the cell through a face becomes its image on the other side:
// across axis a by k periods, x_a −= k L_a and its velocity changes by −k L̇_a e_a; across the
// gradient axis, also x_0 −= k Δ and v_0 −= k γ̇ L_1 (the Lees–Edwards jump), then x_0 is wrapped
// along the flow axis. Image counters count the wraps; on the flow axis a Lees–Edwards crossing
// by k also counts −k w (the whole periods of Δ_total not in Δ), so that the wrap-invariant image
// of a contact, s' = s + n_i − n_j with s'_0 taken against Δ_total (s̃_0 = s_0 − s_1 w), keeps
// its value when either grain wraps and when Δ wraps (core/contact_network.hpp).
#include "core/errors.hpp"
#include "core/number_text.hpp"
#include "core/space.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace grains {

template <int D>
using ImageCount = Eigen::Matrix<std::int32_t, D, 1>;

// How an axis of a [cell] is driven.
enum class CellControl : std::uint8_t { strain_rate, stress };

// The [cell] table: a periodic cell on every axis whose size is driven per axis, and the
// Lees–Edwards shear. On a strain-rate axis L(t) = L(0)(1 + ε̇ t). On a stress axis the rate
// follows L̇_a/L_a = (σ_aa − σ_a*)/η (σ the measured stress, compression positive, σ* the
// target, η the cell's stress viscosity), bounded by max_strain_rate when given.
template <int D>
struct CellDrive {
    bool defined = false;
    std::array<CellControl, D> control{}; // all strain_rate by default
    Vec<D> strain_rate = Vec<D>::Zero();  // ε̇ on strain-rate axes: L̇ = ε̇ L(0) (T⁻¹)
    Vec<D> stress = Vec<D>::Zero();       // σ* on stress axes, compression positive
    double shear_rate = 0.0;              // γ̇: flow along axis 0, gradient along axis 1
    double stress_viscosity = 0.0;        // η (stress × time) on stress axes
    double max_strain_rate = 0.0;         // bound on |ε̇| of stress axes; 0: none
    bool initial_mean_flow = false;       // add u(x) to the free grains' velocities at t = 0

    bool any_stress_axis() const {
        for (CellControl c : control) {
            if (c == CellControl::stress) {
                return true;
            }
        }
        return false;
    }
    // The cell changes: a rate, a stress axis or a shear.
    bool moving() const {
        return defined && (any_stress_axis() || strain_rate != Vec<D>::Zero() || shear_rate != 0.0);
    }
};

// The cell of a state.
template <int D>
struct Cell {
    Vec<D> lower = Vec<D>::Zero();
    Vec<D> upper = Vec<D>::Zero();
    std::array<bool, D> periodic{};
    Vec<D> length_rate = Vec<D>::Zero();     // L̇ now
    double shear_rate = 0.0;                 // γ̇
    double shear_offset = 0.0;               // Δ ∈ [−L_0/2, L_0/2)
    std::int64_t shear_wraps = 0;            // w: Δ_total = Δ + w L_0
    Vec<D> measured_stress = Vec<D>::Zero(); // σ_aa the drive last saw (stress axes)

    Vec<D> length() const { return upper - lower; }
    Vec<D> strain_rate() const { return length_rate.cwiseQuotient(length()); } // L̇/L
    Vec<D> centre() const { return 0.5 * (lower + upper); }
    bool sheared() const { return shear_rate != 0.0; }

    // s ⊙ L + s_1 Δ e_0 for a raw shift s (zero on non-periodic axes by construction of s).
    template <class Shift>
    Vec<D> offset(const Shift& s) const {
        Vec<D> o;
        for (int a = 0; a < D; ++a) {
            o[a] = static_cast<double>(s[a]) * (upper[a] - lower[a]);
        }
        if constexpr (D >= 2) {
            o[0] += static_cast<double>(s[1]) * shear_offset;
        }
        return o;
    }

    // s ⊙ L̇ + s_1 γ̇ L_1 e_0: the velocity of image s relative to its grain.
    template <class Shift>
    Vec<D> velocity_jump(const Shift& s) const {
        Vec<D> u;
        for (int a = 0; a < D; ++a) {
            u[a] = static_cast<double>(s[a]) * length_rate[a];
        }
        u[0] += static_cast<double>(s[1]) * shear_rate * (upper[1] - lower[1]);
        return u;
    }

    // The mean flow u(x) = (L̇ ⊙ (x − c)) ⊘ L + γ̇ (x_1 − c_1) e_0.
    Vec<D> affine_velocity(const Vec<D>& x) const {
        const Vec<D> r = x - centre();
        Vec<D> u = Vec<D>::Zero();
        for (int a = 0; a < D; ++a) {
            if (length_rate[a] != 0.0) {
                u[a] = length_rate[a] * r[a] / (upper[a] - lower[a]);
            }
        }
        u[0] += shear_rate * r[1];
        return u;
    }

    static constexpr double max_wraps = 1 << 30;

    // Wraps x into [lower, upper) on periodic axes, counting the wraps in n, and returns the
    // change of the grain's velocity (zero in a cell at rest). The gradient axis goes first,
    // since its Lees–Edwards shift moves x_0. A non-finite coordinate is left alone: divergence is
    // the method's to report, not the cell's.
    Vec<D> wrap(Vec<D>& x, ImageCount<D>& n) const {
        Vec<D> dv = Vec<D>::Zero();
        const int order[3] = {1, 0, 2};
        for (int k = 0; k < D; ++k) {
            const int a = D == 1 ? 0 : order[k];
            if (!periodic[a] || !std::isfinite(x[a])) {
                continue;
            }
            const double L = upper[a] - lower[a];
            if (x[a] >= lower[a] && x[a] < upper[a]) {
                continue;
            }
            double periods = std::floor((x[a] - lower[a]) / L);
            // Image counters are 32-bit, and x − k L keeps no digit of x once k L is 2⁵³ times
            // L: a grain that far out has diverged (a velocity far too large for the step).
            if (!(std::abs(periods) < max_wraps)) {
                throw RunFailure("a grain reached " + six_digits(x[a]) + " on periodic axis " +
                                 std::to_string(a) + ", " + six_digits(periods) +
                                 " box lengths away: the run diverged " +
                                 "(a velocity too large for the time step)");
            }
            x[a] -= periods * L;
            // Rounding can leave x exactly on the upper face or a hair below the lower one.
            if (x[a] >= upper[a]) {
                x[a] -= L;
                periods += 1.0;
            } else if (x[a] < lower[a]) {
                x[a] += L;
                periods -= 1.0;
            }
            const auto count = static_cast<std::int32_t>(periods);
            n[a] += count;
            dv[a] -= periods * length_rate[a];
            if (a == 1 && sheared()) {
                x[0] -= periods * shear_offset;
                dv[0] -= periods * shear_rate * L;
                n[0] -= static_cast<std::int32_t>(static_cast<std::int64_t>(count) * shear_wraps);
            }
        }
        return dv;
    }
};

} // namespace grains
