#pragma once
// Boundaries: the box (with its periodic axes), walls as half-spaces, and rigid bodies of glued
// grains; how each is driven (imposed motion, or a response to the grains' load).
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
#include "core/cell.hpp"
#include "core/errors.hpp"
#include "core/number_text.hpp"
#include "core/space.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace grains {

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

// How an axis of a body, or the normal of a wall, is driven (docs/theory/boundaries.md):
//   velocity  the motion is imposed: a velocity, constant or piecewise linear in time;
//   force     the motion responds to the load of the grains F and an imposed external force
//             F_ext, by the servo law v = (F_ext + F)/g_p (the seed's v_n = (P L − N)/g_p), or
//             as a mass, M dv/dt = F_ext + F.
enum class AxisControl : std::uint8_t { velocity, force };

// The response of a force-controlled axis: exactly one of servo_gain, mass is > 0.
struct LoadResponse {
    double external = 0.0;   // F_ext along the axis (force)
    double servo_gain = 0.0; // g_p (force / velocity); 0: massive
    double mass = 0.0;       // M; used when servo_gain = 0

    bool servo() const { return servo_gain > 0.0; }

    // Over a step of length dt under a load F constant over the step, the velocity at its end
    // is v⁺ = free_velocity(v⁻, dt) + compliance(dt) · F dt:
    //   servo   v⁺ = (F_ext + F)/g_p          free F_ext/g_p,      compliance 1/(g_p dt)
    //   mass    v⁺ = v⁻ + (F_ext + F) dt/M    free v⁻ + F_ext dt/M, compliance 1/M
    // The split is what an implicit method needs (cd puts the compliance into its Delassus
    // operator, F dt being the percussion of the step); respond() is the explicit use.
    double free_velocity(double v, double dt) const {
        return servo() ? external / servo_gain : v + external * dt / mass;
    }
    double compliance(double dt) const { return servo() ? 1.0 / (servo_gain * dt) : 1.0 / mass; }
    // The same, written without the split (defined at dt = 0 for a servo: the velocity of the
    // present load).
    double respond(double v, double load, double dt) const {
        return servo() ? (external + load) / servo_gain : v + (external + load) * dt / mass;
    }
};

// An imposed velocity in time: constant, or piecewise linear through (t_k, v_k) (t_0 = 0 <
// t_1 < …), constant after the last point. displacement(t) = ∫₀ᵗ v is exact (trapezoids on
// the segments), so that imposed positions carry no integration error whatever the step.
template <int D>
struct VelocityProgram {
    std::vector<double> time;  // empty: constant `constant`
    std::vector<Vec<D>> value; // (time.size())
    Vec<D> constant = Vec<D>::Zero();

    bool scheduled() const { return !time.empty(); }

    Vec<D> at(double t) const {
        if (!scheduled()) {
            return constant;
        }
        if (t >= time.back()) {
            return value.back();
        }
        const std::size_t k = segment(t);
        const double u = (t - time[k]) / (time[k + 1] - time[k]);
        return value[k] + u * (value[k + 1] - value[k]);
    }

    Vec<D> displacement(double t) const {
        if (!scheduled()) {
            return constant * t;
        }
        Vec<D> x = Vec<D>::Zero();
        for (std::size_t k = 0; k + 1 < time.size() && time[k] < t; ++k) {
            const double end = std::min(t, time[k + 1]);
            x += 0.5 * (end - time[k]) * (value[k] + at(end));
        }
        if (t > time.back()) {
            x += (t - time.back()) * value.back();
        }
        return x;
    }

    // dv/dt on the segment that holds t (time[k] ≤ t < time[k + 1]): constant there, zero for a
    // constant program and after the last point. A method that flies a body exactly between
    // the points (ed) uses it with next_change().
    Vec<D> acceleration(double t) const {
        if (!scheduled() || t >= time.back()) {
            return Vec<D>::Zero();
        }
        const std::size_t k = segment(t);
        return (value[k + 1] - value[k]) / (time[k + 1] - time[k]);
    }

    // The first point time[k] > t, where the acceleration changes; +∞ if there is none.
    double next_change(double t) const {
        const auto it = std::upper_bound(time.begin(), time.end(), t);
        return it == time.end() ? std::numeric_limits<double>::infinity() : *it;
    }

  private:
    // The k with time[k] ≤ t < time[k + 1], for time[0] ≤ t < time.back().
    std::size_t segment(double t) const {
        const auto it = std::upper_bound(time.begin(), time.end(), t);
        return it == time.begin() ? 0 : static_cast<std::size_t>(it - time.begin()) - 1;
    }
};

// A rigid body of glued grains (the seed's rough walls): its grains (GrainProperties::body)
// translate as one; its rotation is held (torque reported, not applied). Per axis its motion is
// imposed or responds to the load (AxisControl). Gravity does not act on a body: a heavy lid is
// a force axis with F_ext = M g.
template <int D>
struct Body {
    std::array<AxisControl, D> control{}; // all velocity by default
    VelocityProgram<D> velocity;          // imposed on velocity axes; on massive force axes,
                                          // the initial velocity (constant part)
    Vec<D> force = Vec<D>::Zero();        // F_ext on force axes
    double servo_gain = 0.0;              // g_p on force axes; 0: massive
    double mass = 0.0;                    // M on force axes when servo_gain = 0

    bool any_force_axis() const {
        for (AxisControl c : control) {
            if (c == AxisControl::force) {
                return true;
            }
        }
        return false;
    }
    LoadResponse response(int axis) const { return {force[axis], servo_gain, mass}; }
};

// A wall is the half-space {x : (x − p)·n ≥ 0}: grains stay on the side the unit normal n points
// to. Its reference point p moves with the imposed velocity; a load-controlled wall (pressure >
// 0) instead moves along n in response to the normal load N of the grains, with F_ext = P A
// (A the wall's area: the product of the periodic lengths across it, its length in 2D), the
// tangential part of `velocity` still imposed.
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
    double pressure = 0.0;   // > 0: the normal is load-controlled (compression positive)
    double area = 0.0;       // A, derived from the box by the reader (C++ scenes set it)
    double servo_gain = 0.0; // g_p; 0: massive
    double mass = 0.0;       // M when servo_gain = 0

    bool load_controlled() const { return pressure > 0.0; }
    // The normal's response: F_ext = P A pushes the wall towards the grains (along +n).
    LoadResponse response() const { return {pressure * area, servo_gain, mass}; }
    // The reference point at time t of a wall whose motion is imposed, in a run from t = 0 with
    // this drive throughout (ed); a continued run's or a stage's drive goes on from where the
    // frame left the wall (BoundaryMotion::imposed_wall_point). A load-controlled wall's point
    // lives in State::wall_point.
    Vec<D> point_at(double t) const { return point + velocity * t; }
};

} // namespace grains
