#pragma once
// The geometry of a contact, written once for every method and measurement.
//
// A contact joins grain i (centre x_i, radius r_i) to body j: a grain seen through periodic image
// s (centre x_j + offset(s), core/cell.hpp) or a flat wall (point p, outward unit normal n_w).
//
//   grain–grain   ℓ = x_j + offset(s) − x_i,   n = ℓ/|ℓ|,   g = |ℓ| − r_i − r_j
//   grain–wall    n = −n_w,                      g = (x_i − p)·n_w − r_i
//
// n points from i towards j and g < 0 is an overlap (h = −g, exactly: IEEE negation is exact,
// so a method that works with h and one that works with g see the same number). The branch
// vector of the stress σ = (1/V) Σ f ⊗ ℓ is (r_i + r_j + g) n between grains and the arm
// (r_i + g) n from i's centre to a wall (docs/theory/measurements.md).
//
// The velocity of the material point of a body at a n from its centre is v + (ω × n) a; the
// contact's relative velocity is that of j's point less that of i's, with the velocity jump J of
// j's periodic image added to v_j (core/cell.hpp).
//
// The stage that applies these to a Verlet list's candidates is core/contact_geometry_stage.hpp.
#include "core/space.hpp"

#include <cmath>

namespace grains {

template <int D>
struct ContactGeometry {
    Vec<D> normal; // unit, from i towards j
    double gap;    // < 0 is an overlap
};

// Grain–grain, from the branch ℓ = x_j + offset − x_i, its squared length ℓ², and the contact
// distance r_i + r_j (callers that test ℓ² against (r_i + r_j)² first pass the ℓ² they have).
template <int D>
inline ContactGeometry<D> grain_pair_geometry(const Vec<D>& branch, double branch2, double reach) {
    const double distance = std::sqrt(branch2);
    return {branch / distance, distance - reach};
}

template <int D>
inline ContactGeometry<D> grain_pair_geometry(const Vec<D>& branch, double reach) {
    return grain_pair_geometry<D>(branch, branch.squaredNorm(), reach);
}

// Grain–wall: grain of centre x and radius r on the wall through `point` of outward normal
// `wall_normal`.
template <int D>
inline ContactGeometry<D> grain_wall_geometry(const Vec<D>& x, double r, const Vec<D>& point,
                                              const Vec<D>& wall_normal) {
    return {-wall_normal, (x - point).dot(wall_normal) - r};
}

// The branch vector of the stress: (r_i + r_j + g) n; r_j = 0 for a wall gives i's arm.
template <int D>
inline Vec<D> branch_vector(const Vec<D>& normal, double gap, double ri, double rj) {
    return (ri + rj + gap) * normal;
}

// Velocity of the material point at a n from the centre of a body moving at (v, ω).
template <int D>
inline Vec<D> surface_point_velocity(const Vec<D>& v, const Spin<D>& w, const Vec<D>& normal,
                                     double a) {
    return v + cross(w, normal) * a;
}

} // namespace grains
